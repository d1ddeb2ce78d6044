//! The helicopter hover task: the published XCell Tempest hover model on one rapier body.

mod body;
mod config;
mod disturbance;
mod env;
mod flight;
mod world;

pub use body::{BUNDLED_URDF, BodyError, HelicopterBody};
pub use config::{
    CrashConfig, GustConfig, HoverEnvConfig, Integrator, WindConfig, WindKind, XCellModel,
};
pub use disturbance::{Gusts, Wind};
pub use env::{FlightStatus, HoverAction, HoverEnv, HoverOutcome};
pub use flight::{FlightState, HoverObservation};
pub use world::PhysicsPath;
