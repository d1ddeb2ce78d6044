//! kestrel-policies: parameterised controllers for kestrel's tasks.
//!
//! - [`HoverController`]: the lecture's 12-parameter helicopter hover controller.
//! - [`Policy`] and [`Parameterised`]: what every controller implements.

pub mod hover;
pub mod policy;

pub use hover::{
    HOVER_PARAM_CONTROL, HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, HoverController,
    HoverControllerConfig, WEAK_BASELINE,
};
pub use policy::{Parameterised, Policy};
