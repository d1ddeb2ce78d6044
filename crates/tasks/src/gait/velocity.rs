//! The commanded-velocity objective (`objective.kind = "velocity"`): how closely an episode
//! held a forward speed, no sideways speed and a yaw rate, and what its walking cost.
//!
//! Every quantity is the torso's, in its own heading's frame, averaged over the whole
//! episode length (so a fall also loses the motion it did not make, as the max-speed score
//! does):
//!
//! - forward speed v: distance along the heading / episode length,
//! - sideways speed u: displacement normal to the heading / episode length,
//! - yaw rate w: heading change / episode length.
//!
//! - path curvature k: 1 / the radius of the least-squares circle through the torso's path
//!   ([`CircleFit`](kestrel_sim::quadruped::CircleFit)).
//!
//! The score of an episode commanded (v*, w*) is
//!
//! v* - K |v - v*| - |u| - W |w - w*| - R v* min(|k - k*| / |k*|, 2) - P v* CoT* - (the
//! fall, saturation, slip, servo-demand and tilt penalties of the max-speed score),
//!
//! K = `speed_error_weight`, W = `yaw_rate_error_weight_m` (m: m/s of score per rad/s),
//! R = `turning_radius_error_weight` (the radius term only when a turn is commanded,
//! k* = w* / v*), P = `cost_of_transport_penalty`, and CoT* the cost of transport at the
//! commanded distance: the motors' positive work / (m g v* T), so P v* CoT* is P times the
//! mean positive power over the weight, m/s.
//!
//! Why these terms: a gait that holds the command exactly scores v* less its energy cost.
//! The energy term costs P CoT per m/s of speed (power is about CoT m g v), so with K well
//! above P CoT slowing down to save energy never pays and the speed is held, while among
//! gaits at the commanded speed the cheapest scores best; with K = 1 against a CoT weight
//! strong enough to matter the search traded a fifth of the speed for energy. P v* scales
//! the energy term with the command, so one P serves every speed and robot. The radius term
//! holds the path itself: the yaw rate and the speed along the heading are averages that a
//! swaying, crabbing trot can meet on a tighter circle than v* / w*. Absolute errors (not
//! squared) keep the search's finite differences pulling as hard near the command as far
//! from it. CoT* rather than the measured CoT: a gait that stands still has an unbounded
//! measured cost of transport, and at the commanded speed the two are equal. The curvature
//! error is relative and capped so that a path too noisy to fit costs no more than a fall.
//!
//! A commanded turn is also the controller's input: its loci follow the commanded circle
//! ([`GaitController::with_turn`](kestrel_policies::GaitController::with_turn), applied by
//! [`GaitObjective::controller`](super::objective::GaitObjective::controller)), and the search
//! tunes the 12 parameters on top.

use kestrel_sim::quadruped::EpisodeMetrics;

/// Gravity, m/s^2: the Froude number and the cost of transport.
pub const GRAVITY_M_S2: f64 = 9.81;

/// The speed a velocity command asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CommandedSpeed {
    /// A speed, m/s (`objective.speed_m_s`).
    MetresPerSecond(f64),
    /// A Froude number v^2 / (g h) (`objective.froude`), h the gait's hip height.
    Froude(f64),
}

/// `objective.kind = "velocity"`'s command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// The forward speed.
    pub speed: CommandedSpeed,
    /// The yaw rate, rad/s, counter-clockwise seen from above.
    pub yaw_rate_rad_s: f64,
}

/// A command for one gait: the speed in m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Commanded {
    /// Forward speed along the torso's heading, m/s.
    pub speed_m_s: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_rad_s: f64,
}

impl Commanded {
    /// The commanded path's curvature w* / v*, 1/m (counter-clockwise positive; 0 straight).
    pub fn curvature_per_m(&self) -> f64 {
        if self.yaw_rate_rad_s == 0.0 {
            0.0
        } else {
            self.yaw_rate_rad_s / self.speed_m_s.max(f64::MIN_POSITIVE)
        }
    }
}

impl Command {
    /// The command for a gait with hip height `hip_height_m`.
    pub fn for_hip_height(&self, hip_height_m: f64) -> Commanded {
        let speed_m_s = match self.speed {
            CommandedSpeed::MetresPerSecond(v) => v,
            CommandedSpeed::Froude(froude) => (froude * GRAVITY_M_S2 * hip_height_m).sqrt(),
        };
        Commanded {
            speed_m_s,
            yaw_rate_rad_s: self.yaw_rate_rad_s,
        }
    }
}

/// Cost of transport: `work_j` / (m g `distance_m`), dimensionless; NaN when the robot did
/// not move forward.
pub fn cost_of_transport(work_j: f64, mass_kg: f64, distance_m: f64) -> f64 {
    if distance_m > 0.0 {
        work_j / (mass_kg * GRAVITY_M_S2 * distance_m)
    } else {
        f64::NAN
    }
}

/// The weights of the velocity score, for one robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityWeights {
    /// K: m/s of score per m/s of speed error.
    pub speed_error: f64,
    /// W: m/s of score per rad/s of yaw-rate error, m.
    pub yaw_rate_error_m: f64,
    /// R: fraction of the commanded speed per unit of relative path-curvature error.
    pub turning_radius_error: f64,
    /// P: fraction of the commanded speed per unit of cost of transport.
    pub cost_of_transport: f64,
    /// The robot's mass, kg.
    pub mass_kg: f64,
}

/// Largest relative path-curvature error the score counts (module docs).
const MAX_CURVATURE_ERROR: f64 = 2.0;

/// The command-holding part of the score of an episode of `episode_s` that measured `m`
/// (module docs): v* - K |v - v*| - |u| - W |w - w*| - R v* min(|k - k*| / |k*|, 2)
/// - P v* CoT*.
pub fn velocity_score(
    m: &EpisodeMetrics,
    episode_s: f64,
    commanded: &Commanded,
    weights: &VelocityWeights,
) -> f64 {
    let per_second = |x: f32| f64::from(x) / episode_s;
    let forward = per_second(m.heading_distance_m);
    let sideways = per_second(m.sideways_m);
    let yaw_rate = per_second(m.heading_change_rad);
    let target = commanded.speed_m_s;
    let cost = f64::from(m.positive_work_j)
        / (weights.mass_kg * GRAVITY_M_S2 * target * episode_s).max(f64::MIN_POSITIVE);
    target
        - weights.speed_error * (forward - target).abs()
        - sideways.abs()
        - weights.yaw_rate_error_m * (yaw_rate - commanded.yaw_rate_rad_s).abs()
        - weights.turning_radius_error * target * curvature_error(m, commanded)
        - weights.cost_of_transport * target * cost
}

/// The relative error of the path's curvature against a commanded turn's, w* / v*, capped
/// at [`MAX_CURVATURE_ERROR`]; 0 when no turn is commanded (straightness is the yaw-rate
/// term's).
fn curvature_error(m: &EpisodeMetrics, commanded: &Commanded) -> f64 {
    if commanded.yaw_rate_rad_s == 0.0 {
        return 0.0;
    }
    let target = commanded.curvature_per_m();
    let error = (f64::from(m.path_curvature_per_m) - target).abs() / target.abs();
    error.min(MAX_CURVATURE_ERROR)
}

#[cfg(test)]
mod tests {
    use super::*;

    const COMMAND: Commanded = Commanded {
        speed_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    const WEIGHTS: VelocityWeights = VelocityWeights {
        speed_error: 3.0,
        yaw_rate_error_m: 2.0,
        turning_radius_error: 0.5,
        cost_of_transport: 0.2,
        mass_kg: 1.5,
    };

    /// An episode of 10 s that walked `ahead` m, `sideways` m and turned `turned` rad.
    fn walked(ahead: f32, sideways: f32, turned: f32, work_j: f32) -> EpisodeMetrics {
        EpisodeMetrics {
            heading_distance_m: ahead,
            sideways_m: sideways,
            heading_change_rad: turned,
            positive_work_j: work_j,
            ..Default::default()
        }
    }

    /// The positive work, J, of 1.5 kg walking `distance_m` at cost of transport `cot`.
    fn work(cot: f64, distance_m: f64) -> f32 {
        (cot * 1.5 * GRAVITY_M_S2 * distance_m) as f32
    }

    #[test]
    fn holding_the_command_scores_its_speed_less_the_energy() {
        let exact = velocity_score(&walked(3.0, 0.0, 0.0, 0.0), 10.0, &COMMAND, &WEIGHTS);
        assert!((exact - 0.3).abs() < 1e-9, "{exact}");
        // Cost of transport 0.5 over the commanded 3 m: 0.2 x 0.3 m/s x 0.5.
        let m = walked(3.0, 0.0, 0.0, work(0.5, 3.0));
        let costly = velocity_score(&m, 10.0, &COMMAND, &WEIGHTS);
        assert!((costly - (0.3 - 0.2 * 0.3 * 0.5)).abs() < 1e-6, "{costly}");
    }

    #[test]
    fn too_fast_scores_as_badly_as_too_slow_and_sideways_and_yaw_cost_too() {
        let score = |m: EpisodeMetrics| velocity_score(&m, 10.0, &COMMAND, &WEIGHTS);
        // 0.05 m/s off, either way, at K = 3.
        let slow = score(walked(2.5, 0.0, 0.0, 0.0));
        let fast = score(walked(3.5, 0.0, 0.0, 0.0));
        assert!(
            (slow - 0.15).abs() < 1e-6 && (fast - 0.15).abs() < 1e-6,
            "{slow} {fast}"
        );
        // Sideways speed costs m/s for m/s, either way.
        let crab = score(walked(3.0, -0.5, 0.0, 0.0));
        assert!((crab - 0.25).abs() < 1e-6, "{crab}");
        // Turning 0.5 rad in 10 s when straight was asked: 0.05 rad/s x 2 m; a straight
        // command has no curvature target, so the path's fit does not count.
        let veer = score(walked(3.0, 0.0, 0.5, 0.0));
        assert!((veer - 0.2).abs() < 1e-6, "{veer}");
        let curved = score(EpisodeMetrics {
            path_curvature_per_m: 0.4,
            ..walked(3.0, 0.0, 0.0, 0.0)
        });
        assert!((curved - 0.3).abs() < 1e-9, "{curved}");
    }

    #[test]
    fn slowing_down_to_save_energy_does_not_pay() {
        // The same gait family at 20% less speed and 40% less cost of transport (what the
        // search found with K = 1 and a strong energy weight) scores below the command held
        // at the dearer cost; the cheaper gait at the commanded speed scores best.
        let score = |m: EpisodeMetrics| velocity_score(&m, 10.0, &COMMAND, &WEIGHTS);
        let held = score(walked(3.05, 0.0, 0.0, work(1.30, 3.05)));
        let slowed = score(walked(2.41, 0.0, 0.0, work(0.79, 2.41)));
        let cheap = score(walked(3.05, 0.0, 0.0, work(0.79, 3.05)));
        assert!(slowed < held && held < cheap, "{slowed} {held} {cheap}");
        // With K = 1 and the energy weight of that search (0.1 m/s per unit at 0.3 m/s:
        // P = 1/3) the slowed gait wins.
        let k1 = VelocityWeights {
            speed_error: 1.0,
            cost_of_transport: 1.0 / 3.0,
            ..WEIGHTS
        };
        let score1 = |m: EpisodeMetrics| velocity_score(&m, 10.0, &COMMAND, &k1);
        let held1 = score1(walked(3.05, 0.0, 0.0, work(1.30, 3.05)));
        let slowed1 = score1(walked(2.41, 0.0, 0.0, work(0.79, 2.41)));
        assert!(slowed1 > held1, "{slowed1} {held1}");
    }

    #[test]
    fn a_turn_scores_best_at_the_commanded_rate_and_radius() {
        let turn = Commanded {
            speed_m_s: 0.2,
            yaw_rate_rad_s: 0.5,
        };
        // On the commanded circle (radius 0.4 m: curvature 2.5 / m).
        let on_circle = |turned: f32| EpisodeMetrics {
            path_curvature_per_m: 2.5,
            ..walked(2.0, 0.0, turned, 0.0)
        };
        let score = |m: EpisodeMetrics| velocity_score(&m, 10.0, &turn, &WEIGHTS);
        let rate = |turned: f32| score(on_circle(turned));
        assert!(rate(5.0) > rate(4.0) && rate(5.0) > rate(6.0));
        assert!(rate(0.0) < rate(4.0), "straight is worse than a slow turn");
        assert!((rate(5.0) - 0.2).abs() < 1e-6);
        // The same averages on a 0.3 m circle: a third too much curvature, 0.5 x 0.2 m/s
        // per unit.
        let tight = score(EpisodeMetrics {
            path_curvature_per_m: 2.5 / 0.75,
            ..walked(2.0, 0.0, 5.0, 0.0)
        });
        assert!((tight - (0.2 - 0.5 * 0.2 / 3.0)).abs() < 1e-6, "{tight}");
        // A straight path (no circle fixed) misses by all of the curvature; a path too
        // tight to be a walk costs at most twice that.
        let straight = score(walked(2.0, 0.0, 5.0, 0.0));
        assert!((straight - (0.2 - 0.5 * 0.2)).abs() < 1e-6, "{straight}");
        let spun = score(EpisodeMetrics {
            path_curvature_per_m: 500.0,
            ..walked(2.0, 0.0, 5.0, 0.0)
        });
        assert!((spun - (0.2 - 0.5 * 0.2 * 2.0)).abs() < 1e-6, "{spun}");
        // Clockwise: the curvature's sign is the turn's.
        let clockwise = Commanded {
            yaw_rate_rad_s: -0.5,
            ..turn
        };
        let right = EpisodeMetrics {
            path_curvature_per_m: -2.5,
            ..walked(2.0, 0.0, -5.0, 0.0)
        };
        assert!((velocity_score(&right, 10.0, &clockwise, &WEIGHTS) - 0.2).abs() < 1e-6);
    }

    #[test]
    fn a_froude_command_gives_the_speed_of_that_froude_number_at_the_hip_height() {
        let c = Command {
            speed: CommandedSpeed::Froude(0.25),
            yaw_rate_rad_s: 0.1,
        };
        let v = c.for_hip_height(0.4).speed_m_s;
        assert!((v * v / (GRAVITY_M_S2 * 0.4) - 0.25).abs() < 1e-12);
        assert_eq!(c.for_hip_height(0.4).yaw_rate_rad_s, 0.1);
        let fixed = Command {
            speed: CommandedSpeed::MetresPerSecond(0.3),
            yaw_rate_rad_s: 0.0,
        };
        assert_eq!(fixed.for_hip_height(0.4).speed_m_s, 0.3);
    }

    #[test]
    fn cost_of_transport_is_work_over_weight_times_distance() {
        assert!((cost_of_transport(9.81, 2.0, 0.5) - 1.0).abs() < 1e-12);
        assert!(cost_of_transport(1.0, 2.0, 0.0).is_nan());
    }
}
