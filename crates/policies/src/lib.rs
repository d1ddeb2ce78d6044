//! kestrel-policies: parameterised controllers for kestrel's tasks.
//!
//! - [`HoverController`]: the lecture's 12-parameter helicopter hover controller, and
//!   [`IntegralHoverController`], the 15-parameter one with integral action on the position
//!   error; [`HoverClass`] (`policy.class`) says which a search tunes, [`HoverPolicy`] flies
//!   either.
//! - [`GaitLocus`] and [`GaitController`]: Kohl & Stone's 12-parameter trot, with leg
//!   inverse kinematics ([`LegIk`]) computed from whatever URDF is loaded; [`GaitParams`]
//!   names a search point's 12 values.
//!
//! Both controllers implement [`Policy`] (kestrel-sim's, re-exported here), so either runs
//! through [`kestrel_sim::run_episode`]. Each parameter list has its names
//! ([`HOVER_PARAM_NAMES`], [`GAIT_PARAM_NAMES`]) and its search scale
//! ([`HOVER_PARAM_SCALE`], [`GaitLocus::search_scale`]).

#![warn(missing_docs)]

pub mod gait;
pub mod hover;
pub mod hover_class;
pub mod hover_generic;
pub mod hover_integral;
pub mod ik;

pub use gait::{GAIT_PARAM_NAMES, GaitController, GaitLocus, GaitParams};
pub use hover::{
    HOVER_PARAM_CONTROL, HOVER_PARAM_NAMES, HOVER_PARAM_SCALE, HoverController,
    HoverControllerConfig, WEAK_BASELINE,
};
pub use hover_class::{
    HoverClass, HoverPolicy, INTEGRAL_INITIAL, INTEGRAL_PARAM_NAMES, INTEGRAL_PARAM_SCALE,
    MAX_HOVER_PARAMS,
};
pub use hover_generic::GenericHoverPolicy;
pub use hover_integral::{INTEGRAL_PARAM_CONTROL, IntegralHoverController};
pub use ik::{IkSolution, LegIk};
pub use kestrel_sim::Policy;

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
