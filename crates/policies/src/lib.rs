//! kestrel-policies: parameterised controllers for kestrel's tasks.

pub mod gait;
pub mod ik;

pub use gait::{GaitController, GaitLocus, PARAM_NAMES};
pub use ik::{IkSolution, LegIk};
