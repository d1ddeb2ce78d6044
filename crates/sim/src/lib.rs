//! kestrel-sim: rapier worlds for kestrel's tasks.

pub mod env;

pub use env::{Env, Step};
pub mod urdf;
