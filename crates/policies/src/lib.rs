//! kestrel-policies: parameterised controllers for kestrel's tasks.
//!
//! - [`HoverController`]: the lecture's 12-parameter helicopter hover controller.
//! - [`GaitLocus`] and [`GaitController`]: Kohl & Stone's 12-parameter trot, with leg
//!   inverse kinematics ([`LegIk`]) computed from whatever URDF is loaded.
//! - [`Policy`] and [`Parameterised`]: what every controller implements.

#![warn(missing_docs)]

pub mod gait;
pub mod hover;
pub mod ik;
pub mod policy;

pub use gait::{GaitController, GaitLocus, PARAM_NAMES};
pub use hover::{
    HOVER_PARAM_CONTROL, HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, HoverController,
    HoverControllerConfig, WEAK_BASELINE,
};
pub use ik::{IkSolution, LegIk};
pub use policy::{Parameterised, Policy};
