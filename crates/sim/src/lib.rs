//! kestrel-sim: rapier worlds for kestrel's tasks.
//!
//! - [`helicopter`]: the published XCell hover model as one rapier rigid body loaded from URDF.
//! - [`Env`]: the Gymnasium-like interface every task implements.

mod config_error;
pub mod env;
pub mod helicopter;
pub mod seeding;

pub use config_error::InvalidValue;
pub use env::{Env, Step};
