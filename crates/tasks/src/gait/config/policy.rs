//! `[policy]`: how the gait's loci become joint targets.

use kestrel_config::KeyError;
use kestrel_config::check::non_negative;
use kestrel_sim::quadruped::Servo;
use serde::{Deserialize, Serialize};

/// `[policy]`: how the gait's loci become joint targets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitPolicySection {
    /// Each joint's target moves at most this fraction of its servo's no-load speed
    /// (`kestrel inspect` shows the speeds); 0: no limit.
    ///
    /// Why: a servo on its torque-speed line has no torque left near its no-load speed, so
    /// a locus that asks for more is not followed; it saturates the servo instead, and the
    /// feet no longer trace the locus the parameters describe. Held to half the no-load
    /// speed, the targets stay where the servo keeps half its torque in hand, and a fast
    /// locus is followed as fast as the servo can (the book's gait chapter has the measured
    /// effect).
    pub target_speed_fraction: f32,
}

impl Default for GaitPolicySection {
    fn default() -> Self {
        Self {
            target_speed_fraction: 0.5,
        }
    }
}

impl GaitPolicySection {
    /// Each joint's fastest target speed for `servos` (leg-major), rad/s; `None`: no limit.
    pub fn target_speed_limits(&self, servos: &[Servo; 12]) -> Option<[f32; 12]> {
        let fraction = self.target_speed_fraction;
        (fraction > 0.0).then(|| servos.map(|s| fraction * s.velocity))
    }

    /// Checks the values; keys are relative to `[policy]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        non_negative("target_speed_fraction", self.target_speed_fraction)
    }
}
