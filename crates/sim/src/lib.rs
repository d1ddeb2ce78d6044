//! kestrel-sim: rapier worlds for kestrel's tasks.
//!
//! - [`helicopter`]: the published XCell hover model as one rapier rigid body loaded from URDF.
//! - [`quadruped`]: a URDF robot as a rapier multibody with servo-modelled PD motors, on flat
//!   or rough ground.
//! - [`urdf`]: URDF loading, validation, repair and leg discovery.
//! - [`Env`]: the Gymnasium-like interface every task implements.
//! - [`EnvPool`]: environments built once per worker and reused across rollouts.

#![warn(missing_docs)]

mod config_error;
pub mod env;
pub mod helicopter;
mod pool;
pub mod quadruped;
pub mod seeding;
pub mod terrain;
pub mod urdf;

pub use config_error::InvalidValue;
pub use env::{Env, Step};
pub use pool::EnvPool;
