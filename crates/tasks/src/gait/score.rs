//! What a gait run reports about held-out episodes: the score of a gait, the robustness
//! sweep, and the run's evaluation block.

use std::fmt;

use kestrel_config::{KeyError, Valid};
use kestrel_optim::{Evaluation, RolloutStatus};
use kestrel_sim::quadruped::QuadrupedConfig;
use serde::Serialize;

use super::objective::metric;
use super::velocity::{Commanded, GRAVITY_M_S2, cost_of_transport};

/// The held-out metrics of one gait.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitScore {
    /// Mean search score (speed over the full episode, minus penalties), m/s.
    pub objective: f64,
    /// Mean forward speed over the episodes, m/s.
    pub speed_m_s: f64,
    /// Episodes that fell (or diverged, or were not a valid gait).
    pub falls: u32,
    /// Mean foot slip while in contact, m/s.
    pub foot_slip_m_s: f64,
    /// Largest torso tilt seen, degrees.
    pub max_tilt_deg: f64,
    /// Mean fraction of joint-substeps where the servos could not give the PD torque.
    pub saturation: f64,
    /// The gait's peak commanded joint speed over the servos' no-load speed.
    pub servo_demand: f64,
    /// Forward speed in leg lengths per second: comparable across robot sizes.
    pub speed_leg_lengths_per_s: f64,
    /// Froude number v^2 / (g h), h the gait's hip height: equal Froude numbers are
    /// dynamically similar gaits.
    pub froude: f64,
    /// The motion in the torso's own frame, and what it cost.
    pub travel: Travel,
}

/// How a gait travelled in its own heading's frame, and its cost of transport: measured
/// whatever the objective (the velocity objective scores them).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Travel {
    /// Positive mechanical work of the joint motors over m g times the distance walked along
    /// the heading, over all the episodes together (dimensionless).
    pub cost_of_transport: f64,
    /// Mean speed along the torso's own heading, m/s: the forward speed a command asks for.
    pub heading_speed_m_s: f64,
    /// Mean speed normal to the heading, left positive, m/s.
    pub sideways_speed_m_s: f64,
    /// Mean yaw rate, counter-clockwise positive, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Heading change per metre walked (|change| summed over the episodes over their
    /// distance along the heading), degrees per metre: 0 is straight.
    pub heading_drift_deg_per_m: f64,
    /// The command, when the objective is a velocity (`objective.kind = "velocity"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commanded_speed_m_s: Option<f64>,
    /// See `commanded_speed_m_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commanded_yaw_rate_rad_s: Option<f64>,
    /// Mean heading speed less the commanded speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_error_m_s: Option<f64>,
    /// Radius of the least-squares circle through each episode's torso path, the mean over
    /// the episodes, m; absent when a path fixes no circle (straight to rounding).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turning_radius_m: Option<f64>,
    /// The commanded path's radius, v* / |w*|, m, when a turn is commanded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commanded_turning_radius_m: Option<f64>,
}

impl Travel {
    /// The travel of held-out `rollouts` of a robot of `mass_kg`, `commanded` or not.
    fn of(
        rollouts: &[kestrel_optim::Rollout],
        mass_kg: f64,
        commanded: Option<&Commanded>,
    ) -> Self {
        let n = rollouts.len().max(1) as f64;
        let sum = |slot: usize| rollouts.iter().map(|r| r.metrics[slot]).sum::<f64>();
        let mean_rate = |slot: usize| {
            rollouts
                .iter()
                .map(|r| r.metrics[slot] / r.metrics[metric::TIME_S].max(f64::MIN_POSITIVE))
                .sum::<f64>()
                / n
        };
        let distance = sum(metric::HEADING_DISTANCE_M);
        let turned: f64 = rollouts
            .iter()
            .map(|r| r.metrics[metric::HEADING_CHANGE_RAD].abs())
            .sum();
        let heading_speed = mean_rate(metric::HEADING_DISTANCE_M);
        Self {
            cost_of_transport: cost_of_transport(sum(metric::POSITIVE_WORK_J), mass_kg, distance),
            heading_speed_m_s: heading_speed,
            sideways_speed_m_s: mean_rate(metric::SIDEWAYS_M),
            yaw_rate_rad_s: mean_rate(metric::HEADING_CHANGE_RAD),
            heading_drift_deg_per_m: if distance > 0.0 {
                turned.to_degrees() / distance
            } else {
                f64::NAN
            },
            commanded_speed_m_s: commanded.map(|c| c.speed_m_s),
            commanded_yaw_rate_rad_s: commanded.map(|c| c.yaw_rate_rad_s),
            speed_error_m_s: commanded.map(|c| heading_speed - c.speed_m_s),
            turning_radius_m: mean_turning_radius(rollouts),
            commanded_turning_radius_m: commanded
                .filter(|c| c.yaw_rate_rad_s != 0.0)
                .map(|c| c.speed_m_s / c.yaw_rate_rad_s.abs()),
        }
    }
}

/// The mean over `rollouts` of the radius of the circle fitted to each one's torso path, m;
/// `None` if any path fixed no circle.
fn mean_turning_radius(rollouts: &[kestrel_optim::Rollout]) -> Option<f64> {
    let radii: Option<Vec<f64>> = rollouts
        .iter()
        .map(|r| {
            let curvature = r.metrics[metric::PATH_CURVATURE_PER_M].abs();
            (curvature > 0.0).then(|| 1.0 / curvature)
        })
        .collect();
    radii
        .filter(|r| !r.is_empty())
        .map(|r| r.iter().sum::<f64>() / r.len() as f64)
}

impl fmt::Display for Travel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cost of transport {:.3}, heading speed {:.3} m/s, sideways {:+.4} m/s, yaw rate \
             {:+.4} rad/s, heading drift {:.2} deg/m",
            self.cost_of_transport,
            self.heading_speed_m_s,
            self.sideways_speed_m_s,
            self.yaw_rate_rad_s,
            self.heading_drift_deg_per_m
        )?;
        if let (Some(v), Some(w), Some(e)) = (
            self.commanded_speed_m_s,
            self.commanded_yaw_rate_rad_s,
            self.speed_error_m_s,
        ) {
            write!(
                f,
                " (commanded {v:.3} m/s, {w:+.3} rad/s: speed error {e:+.4} m/s, {:+.1}%)",
                100.0 * e / v
            )?;
        }
        if let Some(r) = self.turning_radius_m {
            write!(f, ", turning radius {r:.3} m")?;
            if let Some(commanded) = self.commanded_turning_radius_m {
                write!(
                    f,
                    " (commanded {commanded:.3} m, {:+.1}%)",
                    100.0 * (r / commanded - 1.0)
                )?;
            }
        }
        Ok(())
    }
}

impl GaitScore {
    /// The score of held-out rollouts of a gait on a robot of `robot`'s size (its hip height
    /// the gait's), reduced in seed order, with the velocity `commanded` if one was.
    pub fn of(evaluation: &Evaluation, robot: &RobotSize, commanded: Option<&Commanded>) -> Self {
        let (leg_length_m, hip_height_m) = (robot.leg_length_m, robot.hip_height_m);
        let rollouts = &evaluation.rollouts;
        let n = rollouts.len().max(1) as f64;
        let mean = |slot: usize| rollouts.iter().map(|r| r.metrics[slot]).sum::<f64>() / n;
        let speed = mean(metric::SPEED_M_S);
        Self {
            objective: evaluation.mean_return,
            speed_m_s: speed,
            falls: rollouts
                .iter()
                .filter(|r| r.status != RolloutStatus::Completed)
                .count() as u32,
            foot_slip_m_s: mean(metric::FOOT_SLIP_M_S),
            max_tilt_deg: rollouts
                .iter()
                .map(|r| r.metrics[metric::MAX_TILT_DEG])
                .fold(0.0, f64::max),
            saturation: mean(metric::SATURATION),
            servo_demand: rollouts
                .iter()
                .map(|r| r.metrics[metric::SERVO_DEMAND])
                .fold(0.0, f64::max),
            speed_leg_lengths_per_s: speed / leg_length_m,
            froude: speed * speed / (GRAVITY_M_S2 * hip_height_m),
            travel: Travel::of(rollouts, robot.mass_kg, commanded),
        }
    }
}

impl fmt::Display for GaitScore {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "objective {}, speed {:.4} m/s, falls {}, foot slip {:.3} m/s, max tilt {:.1} deg, \
             saturation {:.1}%, servo demand {:.2}, Froude {:.3}, {}",
            self.objective,
            self.speed_m_s,
            self.falls,
            self.foot_slip_m_s,
            self.max_tilt_deg,
            100.0 * self.saturation,
            self.servo_demand,
            self.froude,
            self.travel
        )
    }
}

/// One setting of the robustness sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessRow {
    /// What was changed from the config, e.g. `dt=0.0025`.
    pub setting: String,
    /// Mean forward speed, m/s.
    pub speed_m_s: f64,
    /// Episodes that fell.
    pub falls: u32,
}

/// The simulator settings the final gait must hold across: dt 0.0025 and 0.005 (control
/// period kept), solver iterations 2 and 4, friction 0.6 and 1.0.
///
/// Each is checked here, where it is derived: a valid `base` can still give an invalid
/// setting (a long control period at dt 0.0025 needs more than 100 substeps). The error's key
/// is relative to `[env]`, and it names the setting.
pub fn robustness_settings(
    base: &Valid<QuadrupedConfig>,
) -> Result<Vec<(String, Valid<QuadrupedConfig>)>, KeyError> {
    derived_settings(base)
        .into_iter()
        .map(|(setting, config)| {
            let config = Valid::new(config).map_err(|e| KeyError {
                expected: format!("{} in the robustness sweep's setting {setting}", e.expected),
                ..e
            })?;
            Ok((setting, config))
        })
        .collect()
}

/// The robustness sweep's settings, unchecked.
fn derived_settings(base: &QuadrupedConfig) -> Vec<(String, QuadrupedConfig)> {
    let control_period = base.dt * base.control_substeps as f32;
    let mut out = Vec::new();
    for dt in [0.0025f32, 0.005] {
        let mut c = base.clone();
        c.dt = dt;
        c.control_substeps = ((control_period / dt).round() as usize).max(1);
        out.push((format!("dt={dt}"), c));
    }
    for iterations in [2usize, 4] {
        let mut c = base.clone();
        c.solver_iterations = iterations;
        out.push((format!("solver_iterations={iterations}"), c));
    }
    for friction in [0.6f32, 1.0] {
        let mut c = base.clone();
        c.friction = [friction, friction];
        out.push((format!("friction={friction}"), c));
    }
    out
}

/// The robot's size, for comparing gaits of different robots.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RobotSize {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Mean straight-leg length, m.
    pub leg_length_m: f64,
    /// The final gait's hip height (mean of its front and rear body heights), m.
    pub hip_height_m: f64,
}

/// summary.json's `eval` for a gait run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitEvaluation {
    /// Mean held-out score of the final gait (speed minus fall penalties), m/s.
    pub objective: f64,
    /// The same for the initial gait, same seeds.
    pub initial_objective: f64,
    /// Held-out episodes.
    pub episodes: usize,
    /// Episode length, s.
    pub episode_s: f32,
    /// Mean forward speed of the final gait, m/s.
    pub speed_m_s: f64,
    /// Mean forward speed of the initial gait, m/s.
    pub initial_speed_m_s: f64,
    /// Episodes of the final gait that fell.
    pub falls: u32,
    /// Episodes of the initial gait that fell.
    pub initial_falls: u32,
    /// Mean foot slip of the final gait while in contact, m/s.
    pub foot_slip_m_s: f64,
    /// Largest torso tilt of the final gait, degrees.
    pub max_tilt_deg: f64,
    /// Mean fraction of joint-substeps the final gait's servos were saturated.
    pub saturation: f64,
    /// The final gait's peak commanded joint speed over the servos' no-load speed.
    pub servo_demand: f64,
    /// The final gait's speed in leg lengths per second.
    pub speed_leg_lengths_per_s: f64,
    /// The final gait's Froude number, v^2 / (g h), h its hip height.
    pub froude: f64,
    /// The initial gait's Froude number.
    pub initial_froude: f64,
    /// Slowest mean speed of the final gait over the robustness sweep, m/s.
    pub robust_min_speed_m_s: Option<f64>,
    /// Falls of the final gait over the whole robustness sweep.
    pub robust_falls: Option<u32>,
    /// Each setting of the sweep.
    pub robustness: Vec<RobustnessRow>,
    /// How the final gait travelled in its own frame, its cost of transport, and the command.
    #[serde(flatten)]
    pub travel: Travel,
    /// The initial gait's cost of transport.
    pub initial_cost_of_transport: f64,
    /// The robot's size.
    pub robot: RobotSize,
}

impl GaitEvaluation {
    /// The block for the `initial` and `last` gaits scored on `episodes` episodes of
    /// `episode_s`, with the final gait's robustness `sweep`.
    pub fn new(
        initial: &GaitScore,
        last: &GaitScore,
        episodes: usize,
        episode_s: f32,
        sweep: Vec<RobustnessRow>,
        robot: RobotSize,
    ) -> Self {
        Self {
            objective: last.objective,
            initial_objective: initial.objective,
            episodes,
            episode_s,
            speed_m_s: last.speed_m_s,
            initial_speed_m_s: initial.speed_m_s,
            falls: last.falls,
            initial_falls: initial.falls,
            foot_slip_m_s: last.foot_slip_m_s,
            max_tilt_deg: last.max_tilt_deg,
            saturation: last.saturation,
            servo_demand: last.servo_demand,
            speed_leg_lengths_per_s: last.speed_leg_lengths_per_s,
            froude: last.froude,
            initial_froude: initial.froude,
            robust_min_speed_m_s: sweep.iter().map(|r| r.speed_m_s).reduce(f64::min),
            robust_falls: (!sweep.is_empty()).then(|| sweep.iter().map(|r| r.falls).sum()),
            robustness: sweep,
            travel: last.travel.clone(),
            initial_cost_of_transport: initial.travel.cost_of_transport,
            robot,
        }
    }
}

impl crate::Evaluation for GaitEvaluation {
    fn objectives(&self) -> [f64; 2] {
        [self.initial_objective, self.objective]
    }
}

impl fmt::Display for GaitEvaluation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "held-out ({} episodes of {} s): speed {:.3} m/s (initial {:.3}; Froude {:.3}, \
             initial {:.3}), falls {} \
             (initial {}), foot slip {:.3} m/s, max tilt {:.1} deg, saturation {:.1}%, servo \
             demand {:.2}",
            self.episodes,
            self.episode_s,
            self.speed_m_s,
            self.initial_speed_m_s,
            self.froude,
            self.initial_froude,
            self.falls,
            self.initial_falls,
            self.foot_slip_m_s,
            self.max_tilt_deg,
            100.0 * self.saturation,
            self.servo_demand
        )?;
        write!(
            f,
            "\n  {} (initial cost of transport {:.3})",
            self.travel, self.initial_cost_of_transport
        )?;
        for r in &self.robustness {
            write!(
                f,
                "\n  robustness {:<22} speed {:.3} m/s, falls {}",
                r.setting, r.speed_m_s, r.falls
            )?;
        }
        Ok(())
    }
}
