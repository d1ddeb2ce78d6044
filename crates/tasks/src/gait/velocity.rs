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
//! The score of an episode commanded (v*, w*) is
//!
//! v* - |v - v*| - |u| - W |w - w*| - P CoT* - (the fall, saturation, slip, servo-demand
//! penalties of the max-speed score),
//!
//! W = `yaw_rate_error_weight_m` (m: m/s of score per rad/s), P =
//! `cost_of_transport_penalty_m_s`, and CoT* the cost of transport at the commanded distance:
//! the motors' positive work / (m g v* T). A gait that holds the command exactly scores v*
//! less its energy cost; absolute errors (not squared) keep the search's finite differences
//! pulling as hard when the gait is near the command as far from it. CoT* rather than the
//! measured CoT: a gait that stands still has an unbounded measured cost of transport, and at
//! the commanded speed the two are equal.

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
    /// W: m/s of score per rad/s of yaw-rate error, m.
    pub yaw_rate_error_m: f64,
    /// P: m/s of score per unit of cost of transport.
    pub cost_of_transport_m_s: f64,
    /// The robot's mass, kg.
    pub mass_kg: f64,
}

/// The command-holding part of the score of an episode of `episode_s` that measured `m`
/// (module docs): v* - |v - v*| - |u| - W |w - w*| - P CoT*.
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
        - (forward - target).abs()
        - sideways.abs()
        - weights.yaw_rate_error_m * (yaw_rate - commanded.yaw_rate_rad_s).abs()
        - weights.cost_of_transport_m_s * cost
}

#[cfg(test)]
mod tests {
    use super::*;

    const COMMAND: Commanded = Commanded {
        speed_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    const WEIGHTS: VelocityWeights = VelocityWeights {
        yaw_rate_error_m: 2.0,
        cost_of_transport_m_s: 0.1,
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

    #[test]
    fn holding_the_command_scores_its_speed_less_the_energy() {
        let exact = velocity_score(&walked(3.0, 0.0, 0.0, 0.0), 10.0, &COMMAND, &WEIGHTS);
        assert!((exact - 0.3).abs() < 1e-9, "{exact}");
        // 4.4145 J over the commanded 3 m by 1.5 kg is a cost of transport of 0.1.
        let work = (0.1 * 1.5 * GRAVITY_M_S2 * 3.0) as f32;
        let costly = velocity_score(&walked(3.0, 0.0, 0.0, work), 10.0, &COMMAND, &WEIGHTS);
        assert!((costly - (0.3 - 0.1 * 0.1)).abs() < 1e-6, "{costly}");
    }

    #[test]
    fn too_fast_scores_as_badly_as_too_slow_and_sideways_and_yaw_cost_too() {
        let score = |m: EpisodeMetrics| velocity_score(&m, 10.0, &COMMAND, &WEIGHTS);
        let slow = score(walked(2.5, 0.0, 0.0, 0.0));
        let fast = score(walked(3.5, 0.0, 0.0, 0.0));
        assert!((slow - 0.25).abs() < 1e-6 && (fast - 0.25).abs() < 1e-6);
        // Sideways speed costs m/s for m/s, either way.
        let crab = score(walked(3.0, -0.5, 0.0, 0.0));
        assert!((crab - 0.25).abs() < 1e-6, "{crab}");
        // Turning 0.5 rad in 10 s when straight was asked: 0.05 rad/s x 2 m.
        let veer = score(walked(3.0, 0.0, 0.5, 0.0));
        assert!((veer - 0.2).abs() < 1e-6, "{veer}");
    }

    #[test]
    fn a_turn_scores_best_at_the_commanded_rate() {
        let turn = Commanded {
            speed_m_s: 0.2,
            yaw_rate_rad_s: 0.5,
        };
        let score =
            |turned: f32| velocity_score(&walked(2.0, 0.0, turned, 0.0), 10.0, &turn, &WEIGHTS);
        assert!(score(5.0) > score(4.0) && score(5.0) > score(6.0));
        assert!(
            score(0.0) < score(4.0),
            "straight is worse than a slow turn"
        );
        assert!((score(5.0) - 0.2).abs() < 1e-6);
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
