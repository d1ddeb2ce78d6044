//! The helicopter hover task: the published XCell Tempest hover model on one rapier body.

mod airborne;
mod body;
mod config;
mod disturbance;
mod env;
mod flight;
mod rotation;
mod world;

pub use airborne::{AirborneEpisode, AirborneModel, AirborneState, GenericObservation};
pub use body::{BUNDLED_URDF, BodyError, HelicopterBody};
pub use config::{
    CrashConfig, GustConfig, HoverEnvConfig, Integrator, WindConfig, WindKind, XCellModel,
};
pub use disturbance::{Gusts, Wind};
pub use env::{FlightStatus, HoverAction, HoverEnv, HoverOutcome};
pub use flight::{FlightState, HoverObservation};
pub use rotation::{Quat, Vec3};
pub use world::PhysicsPath;
