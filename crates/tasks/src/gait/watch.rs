//! One gait episode recorded: trajectory.csv's rows, the samples gait.svg plots, and the
//! replay's frames.
//!
//! The quadruped world is z-up with x and y horizontal, the display frame itself, so poses
//! go into the scene unchanged. The ground is drawn as a flat grid at z = 0: the top of flat
//! ground, and the mean level of rough terrain, whose bumps (`env.terrain.amplitude_m`, 1 cm
//! by default) stay within half their amplitude of it; the bumps themselves are not drawn.

use kestrel_sim::quadruped::{
    EpisodeMetrics, LEGS, QuadrupedEnv, QuadrupedObservation, heading_rad, walking_direction,
};
use kestrel_sim::urdf::Legs;
use kestrel_sim::{Observer, Step};
use rapier3d::math::{Pose, Real, Rotation, Vector};
use serde::Serialize;

use super::velocity::Commanded;
use crate::scene::{Frame, Primitive, Scene, SceneBody, pose_array};

/// One control step of a recorded gait episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitTrajectoryRow {
    /// Time, s.
    pub time_s: f32,
    /// Torso position, world, m.
    pub x_m: f32,
    /// See `x_m`.
    pub y_m: f32,
    /// See `x_m`.
    pub z_m: f32,
    /// Torso roll, degrees.
    pub roll_deg: f32,
    /// Torso pitch, degrees.
    pub pitch_deg: f32,
    /// Torso world velocity along x, m/s.
    pub vx_m_s: f32,
    /// Foot contacts (1 = touching), legs in front-left, front-right, rear-left, rear-right
    /// order.
    pub contact_fl: u8,
    /// See `contact_fl`.
    pub contact_fr: u8,
    /// See `contact_fl`.
    pub contact_rl: u8,
    /// See `contact_fl`.
    pub contact_rr: u8,
}

impl GaitTrajectoryRow {
    /// The row for an observation.
    pub fn from_observation(o: &QuadrupedObservation) -> Self {
        let [x, y, z] = o.torso_position;
        Self {
            time_s: o.time,
            x_m: x,
            y_m: y,
            z_m: z,
            roll_deg: o.roll_pitch[0].to_degrees(),
            pitch_deg: o.roll_pitch[1].to_degrees(),
            vx_m_s: o.torso_linvel[0],
            contact_fl: u8::from(o.foot_contacts[0]),
            contact_fr: u8::from(o.foot_contacts[1]),
            contact_rl: u8::from(o.foot_contacts[2]),
            contact_rr: u8::from(o.foot_contacts[3]),
        }
    }
}

/// One instant of a recorded gait episode, as the plots and the replay show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSample {
    /// Time, s.
    pub time_s: f32,
    /// Torso (hip centre) position in the world, m.
    pub position_m: [f32; 3],
    /// Forward progress since the start along the initial walking direction, m: the
    /// episode's distance as the env scores it.
    pub distance_m: f32,
    /// Torso velocity along the initial walking direction, m/s.
    pub forward_speed_m_s: f32,
    /// Torso velocity along its own heading now, m/s: what a velocity command asks for.
    pub heading_speed_m_s: f32,
    /// The torso's heading: its walking direction's angle from world +x, counter-clockwise
    /// seen from above, degrees, unwrapped from the heading at the reset on.
    pub heading_deg: f32,
    /// Torso roll and pitch, degrees.
    pub roll_pitch_deg: [f32; 2],
    /// Each foot point relative to the hip centre in the body frame (forward, left, up), m,
    /// legs in [`LEGS`] order. From the measured joint angles through the leg chain's forward
    /// kinematics: where the feet went, not where the locus asked them to go.
    pub feet_m: [[f32; 3]; 4],
    /// Whether each foot bears load.
    pub contacts: [bool; 4],
}

/// The samples of an episode's observations, the first being the state after the reset
/// (it fixes the start and the walking direction, as the env does at reset).
pub fn gait_samples(legs: &Legs, observations: &[QuadrupedObservation]) -> Vec<GaitSample> {
    let Some(first) = observations.first() else {
        return Vec::new();
    };
    let start = Vector::from_array(first.torso_position);
    let [qx, qy, qz, qw] = first.torso_orientation;
    let forward = walking_direction(Rotation::from_xyzw(qx, qy, qz, qw));
    let rotation = |o: &QuadrupedObservation| {
        let [qx, qy, qz, qw] = o.torso_orientation;
        Rotation::from_xyzw(qx, qy, qz, qw)
    };
    let mut last_heading = heading_rad(rotation(first));
    let mut heading = last_heading;
    observations
        .iter()
        .map(|o| {
            let now = heading_rad(rotation(o));
            let turned = now - last_heading;
            // Unwrapped: the step's change is the short way round.
            heading += (turned + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                - std::f32::consts::PI;
            last_heading = now;
            let q = &o.joint_positions;
            let feet = std::array::from_fn(|l| {
                legs.foot_in_body(l, [q[3 * l], q[3 * l + 1], q[3 * l + 2]])
                    .to_array()
            });
            let p = Vector::from_array(o.torso_position);
            GaitSample {
                time_s: o.time,
                position_m: o.torso_position,
                distance_m: (p - start).dot(forward),
                forward_speed_m_s: Vector::from_array(o.torso_linvel).dot(forward),
                heading_speed_m_s: Vector::from_array(o.torso_linvel)
                    .dot(walking_direction(rotation(o))),
                heading_deg: heading.to_degrees(),
                roll_pitch_deg: o.roll_pitch.map(Real::to_degrees),
                feet_m: feet,
                contacts: o.foot_contacts,
            }
        })
        .collect()
}

/// A recorded gait episode.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitWatched {
    /// One row per control step.
    pub rows: Vec<GaitTrajectoryRow>,
    /// The state after the reset and every step, up to the last finite one.
    pub samples: Vec<GaitSample>,
    /// The replay: the 13 simulated bodies (torso, then three per leg) and their poses.
    pub scene: Scene,
    /// What the env measured.
    pub metrics: EpisodeMetrics,
    /// The velocity the gait was commanded (`objective.kind = "velocity"`).
    pub commanded: Option<Commanded>,
}

impl crate::Watched for GaitWatched {
    type Row = GaitTrajectoryRow;

    fn rows(&self) -> &[GaitTrajectoryRow] {
        &self.rows
    }

    fn scene(&self) -> &Scene {
        &self.scene
    }
}

/// The torso's colour; the legs take one of two by trot pair, so the diagonal pairs that
/// swing together read as such.
const TORSO_COLOR: &str = "#d9822b";
const PAIR_COLORS: [&str; 2] = ["#2f6fd0", "#35a06a"];

/// Short leg names for the caption, in [`LEGS`] order.
const LEG_TAGS: [&str; 4] = ["FL", "FR", "RL", "RR"];

/// Records rows, observations and body poses as the episode runs.
#[derive(Default)]
pub(crate) struct Recorder {
    bodies: Vec<SceneBody>,
    rows: Vec<GaitTrajectoryRow>,
    observations: Vec<QuadrupedObservation>,
    poses: Vec<[Pose; 13]>,
}

impl Observer<QuadrupedEnv> for Recorder {
    fn on_reset(&mut self, env: &QuadrupedEnv, observation: &QuadrupedObservation) {
        self.bodies = scene_bodies(env);
        self.observations.push(*observation);
        self.poses.push(env.body_poses());
    }

    fn on_step(
        &mut self,
        env: &QuadrupedEnv,
        _action: &[Real; 12],
        step: &Step<QuadrupedObservation>,
    ) {
        self.rows
            .push(GaitTrajectoryRow::from_observation(&step.observation));
        self.observations.push(step.observation);
        self.poses.push(env.body_poses());
    }
}

impl Recorder {
    /// The recording of an episode of `robot_name` with `legs` that ended with `metrics`.
    pub(crate) fn finish(
        mut self,
        robot_name: &str,
        legs: &Legs,
        metrics: EpisodeMetrics,
    ) -> GaitWatched {
        // A diverged step's observation is blank (zeros), not a place the robot went.
        if metrics.diverged {
            self.observations.pop();
        }
        let samples = gait_samples(legs, &self.observations);
        // Non-finite poses cannot be drawn: the replay ends at the last finite frame.
        let finite = self
            .poses
            .iter()
            .take_while(|p| p.iter().all(Pose::is_finite))
            .count();
        let mut frames: Vec<Frame> = self
            .poses
            .iter()
            .zip(&samples)
            .take(finite)
            .map(|(p, s)| Frame {
                t: f64::from(s.time_s),
                poses: p.iter().map(pose_array).collect(),
                caption: caption(s),
            })
            .collect();
        if let Some(last) = frames.last_mut() {
            if metrics.diverged {
                last.caption
                    .push_str("   (the simulation diverged after this frame)");
            } else if metrics.fell {
                last.caption.push_str("   FELL");
            }
        }
        let scene = Scene {
            title: format!("kestrel gait: {robot_name} (held-out episode)"),
            bodies: self.bodies,
            frames,
            ..ground()
        };
        GaitWatched {
            rows: self.rows,
            samples,
            scene,
            metrics,
            commanded: None,
        }
    }
}

/// A scene with the gait's ground and nothing on it: a grid at z = 0 (see the module's
/// comment) at 0.1 m spacing, about an Aibo's leg, so its steps over it show.
fn ground() -> Scene {
    Scene {
        title: String::new(),
        ground_z: 0.0,
        ground_half_width: 1.5,
        grid_m: 0.1,
        bodies: Vec::new(),
        frames: Vec::new(),
    }
}

/// `env`'s robot as a scene with no frames yet: its bodies on the gait's ground, what the
/// replay draws, to be posed by [`gait_poses`].
pub fn gait_scene(env: &QuadrupedEnv) -> Scene {
    Scene {
        title: format!("kestrel gait: {}", env.robot().model.name),
        bodies: scene_bodies(env),
        ..ground()
    }
}

/// The world poses of `env`'s bodies now, in [`gait_scene`]'s body order.
pub fn gait_poses(env: &QuadrupedEnv) -> Vec<[f32; 7]> {
    env.body_poses().iter().map(pose_array).collect()
}

/// The simulated bodies as the replay draws them: torso first, legs coloured by trot pair.
fn scene_bodies(env: &QuadrupedEnv) -> Vec<SceneBody> {
    env.body_shapes()
        .into_iter()
        .enumerate()
        .map(|(i, body)| SceneBody {
            name: body.name,
            shapes: body
                .shapes
                .iter()
                .filter_map(|(shape, pose)| Primitive::from_shape(shape, pose))
                .collect(),
            color: match i {
                0 => TORSO_COLOR,
                _ => PAIR_COLORS[LEGS[(i - 1) / 3].trot_pair()],
            }
            .into(),
        })
        .collect()
}

/// The caption of one frame: how far and fast the robot has gone, its posture, and which
/// feet bear load.
fn caption(s: &GaitSample) -> String {
    let feet: Vec<&str> = LEG_TAGS
        .iter()
        .zip(s.contacts)
        .map(|(tag, on)| if on { *tag } else { "--" })
        .collect();
    let mean = if s.time_s > 0.0 {
        format!("{:.2}", s.distance_m / s.time_s)
    } else {
        "-".to_owned()
    };
    format!(
        "distance {:.3} m   speed {:+.2} m/s (mean {mean})   hips {:.3} m up   roll {:+.1} deg  \
         pitch {:+.1} deg   feet bearing load: {}",
        s.distance_m,
        s.forward_speed_m_s,
        s.position_m[2],
        s.roll_pitch_deg[0],
        s.roll_pitch_deg[1],
        feet.join(" ")
    )
}
