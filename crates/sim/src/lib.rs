//! kestrel-sim: rapier worlds for kestrel's tasks.
//!
//! - [`helicopter`]: the published XCell hover model as one rapier rigid body loaded from URDF.
//! - [`quadruped`]: a URDF robot as a rapier multibody with servo-modelled PD motors, on flat
//!   or rough ground.
//! - [`urdf`]: URDF loading, validation, repair and leg discovery.
//! - [`mjcf`]: MJCF (MuJoCo XML) loading into the same robot model; [`robot_file`]: a file
//!   in either format.
//! - [`Env`], [`Policy`], [`Observer`] and [`run_episode`]: the Gymnasium-like protocol every
//!   task implements and the one loop that runs an episode of it.
//! - [`EnvPool`]: environments built once per worker and reused across rollouts.
//! - [`seeding`]: one independent random stream per source of a scenario's randomness.
//! - [`rapier_build`]: which rapier3d a binary was built with (kestrel's patch or not).
//!
//! Config sections validate to a [`KeyError`](kestrel_config::KeyError) naming the key.

#![warn(missing_docs)]

pub mod autodiff;
pub mod env;
pub mod helicopter;
pub mod mjcf;
mod pool;
pub mod quadruped;
pub mod rapier_build;
pub mod robot_file;
pub mod seeding;
pub mod terrain;
pub mod urdf;
mod world;

pub use env::{Env, Episode, Observer, Policy, Step, run_episode};
pub use pool::EnvPool;

// The README's examples run as doctests, so that what crates.io shows compiles.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
