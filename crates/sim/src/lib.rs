//! kestrel-sim: rapier worlds for kestrel's tasks.

pub mod env;

pub use env::{Env, Step};
pub mod quadruped;
pub mod terrain;
pub mod urdf;
