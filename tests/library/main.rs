//! The crates as a library user meets them: physics checked against independent references,
//! and the book's library example built in a crate of its own.

mod episode_length;
mod hover_physics;
mod quadruped_fidelity;
mod rapier_fk_inputs;
mod rapier_patch;
mod readme_example;
mod time_to_gait;
