//! kestrel-policies's integration tests, one module per concern, in one test binary.

mod gait_explore;
mod gait_ik;
mod gait_locus;
mod gait_turn;
mod gait_walk;
mod hover_flight;
mod hover_integral;
