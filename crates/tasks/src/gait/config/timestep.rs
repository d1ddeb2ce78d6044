//! An MJCF robot's own time step as the default `env.dt`.
//!
//! A file that writes `<option timestep>` was tuned at that step; kestrel takes the largest
//! step not over it that divides the control period, and as many control substeps as that
//! takes, so the gait's targets still change at 100 Hz. A file that writes no `<option
//! timestep>` gets kestrel's default (5 ms, two substeps), not MuJoCo's 2 ms: the file did
//! not ask for a step, MuJoCo's default is its integrator's choice rather than the robot's,
//! and kestrel's solver settings are the ones measured at 5 ms. An `env.dt` the config sets
//! (in the file or with `--set`) always wins; so does its `env.control_substeps`, with the
//! file's step taken as written.

use kestrel_config::KeyError;
use kestrel_sim::mjcf::written_timestep;
use rapier3d::math::Real;

use super::GaitConfig;

/// The control period the gait's defaults give (two physics steps of 5 ms), s: what an MJCF
/// robot's time step is fitted into.
pub const CONTROL_PERIOD_S: f64 = 0.01;

/// The largest physics step an MJCF file may ask for with `env.control_substeps` set, s
/// (`env.dt`'s own limit).
const MAX_DT_S: f64 = 0.02;

/// The physics step and control substeps for a file's `timestep`, s: the fewest substeps
/// whose step is at most `timestep`, each [`CONTROL_PERIOD_S`] / substeps long.
pub fn fitted_step(timestep: f64) -> (Real, usize) {
    // The tolerance keeps a step that divides the period (2 ms: 5 substeps) from rounding
    // up to one substep more.
    let substeps = (CONTROL_PERIOD_S / timestep - 1e-6).ceil().max(1.0) as usize;
    ((CONTROL_PERIOD_S / substeps as f64) as Real, substeps)
}

impl GaitConfig {
    /// Sets `env.dt` (and `env.control_substeps`) from the MJCF robot's `<option timestep>`
    /// where the config sets no `env.dt` (`is_set`). A robot file that cannot be read is left
    /// to the robot's load to report.
    pub(super) fn timestep_from_robot(
        &mut self,
        is_set: &dyn Fn(&str) -> bool,
    ) -> Result<(), KeyError> {
        let Some(path) = &self.robot.mjcf else {
            return Ok(());
        };
        if is_set("env.dt") {
            return Ok(());
        }
        let Some(timestep) = std::fs::read_to_string(path)
            .ok()
            .and_then(|text| written_timestep(&text))
        else {
            return Ok(());
        };
        let refuse = |expected: String| {
            Err(KeyError::new(
                "robot.mjcf",
                format!("names {}, whose {expected}", path.display()),
            ))
        };
        if !(timestep.is_finite() && timestep > 0.0) {
            return refuse(format!(
                "<option timestep> {timestep} s is not a time step (expected a positive number of seconds)"
            ));
        }
        if is_set("env.control_substeps") {
            if timestep > MAX_DT_S {
                return refuse(format!(
                    "<option timestep> {timestep} s is over env.dt's limit of {MAX_DT_S} s: set env.dt"
                ));
            }
            self.env.dt = timestep as Real;
        } else {
            (self.env.dt, self.env.control_substeps) = fitted_step(timestep);
        }
        Ok(())
    }
}
