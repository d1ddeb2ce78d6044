//! One hover episode recorded: trajectory.csv's rows and the replay's frames.

use kestrel_sim::Observer;
use kestrel_sim::Step;
use kestrel_sim::helicopter::{HelicopterBody, HoverAction, HoverEnv, HoverObservation};
use rapier3d::prelude::{Pose, Rotation, Vector};
use serde::Serialize;

use crate::scene::{Frame, Primitive, Scene, SceneBody, pose_array};

/// One control step of a recorded episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HoverTrajectoryRow {
    /// Control step index.
    pub step: u32,
    /// Time, s.
    pub time_s: f64,
    /// Position error north, east, down, m.
    pub x_m: f64,
    /// See `x_m`.
    pub y_m: f64,
    /// See `x_m`.
    pub z_m: f64,
    /// World velocity, m/s.
    pub vn_m_s: f64,
    /// See `vn_m_s`.
    pub ve_m_s: f64,
    /// See `vn_m_s`.
    pub vd_m_s: f64,
    /// Attitude, degrees.
    pub roll_deg: f64,
    /// See `roll_deg`.
    pub pitch_deg: f64,
    /// See `roll_deg`.
    pub yaw_deg: f64,
    /// Body rates, rad/s.
    pub p_rad_s: f64,
    /// See `p_rad_s`.
    pub q_rad_s: f64,
    /// See `p_rad_s`.
    pub r_rad_s: f64,
    /// Controls sent at this step.
    pub aileron: f64,
    /// See `aileron`.
    pub elevator: f64,
    /// See `aileron`.
    pub rudder: f64,
    /// See `aileron`.
    pub collective: f64,
    /// Reward of this step.
    pub reward: f64,
}

/// A recorded hover episode.
#[derive(Clone, Debug, PartialEq)]
pub struct HoverWatched {
    /// One row per control step.
    pub rows: Vec<HoverTrajectoryRow>,
    /// The replay: the airframe's shapes and its pose after the reset and every step.
    pub scene: Scene,
}

impl crate::Watched for HoverWatched {
    type Row = HoverTrajectoryRow;

    fn rows(&self) -> &[HoverTrajectoryRow] {
        &self.rows
    }

    fn scene(&self) -> &Scene {
        &self.scene
    }
}

/// Records rows and frames as the episode runs.
#[derive(Default)]
pub(crate) struct Recorder {
    rows: Vec<HoverTrajectoryRow>,
    frames: Vec<Frame>,
}

impl Observer<HoverEnv> for Recorder {
    fn on_reset(&mut self, env: &HoverEnv, _observation: &HoverObservation) {
        self.frames.push(frame(env, None));
    }

    fn on_step(&mut self, env: &HoverEnv, action: &HoverAction, step: &Step<HoverObservation>) {
        self.rows.push(trajectory_row(env, action, step.reward));
        self.frames.push(frame(env, Some(action)));
    }
}

impl Recorder {
    /// The recording of `body`'s episode.
    pub(crate) fn finish(self, body: &HelicopterBody) -> HoverWatched {
        let mut scene = hover_scene(body);
        scene.title = format!("kestrel hover: {} (held-out episode)", body.name);
        scene.frames = self.frames;
        HoverWatched {
            rows: self.rows,
            scene,
        }
    }
}

/// `body`'s scene with no frames yet: the airframe's shapes in the display frame and the
/// ground 3 m below the hover point. What the replay draws, and the frames of
/// [`hover_poses`] posed in it.
pub fn hover_scene(body: &HelicopterBody) -> Scene {
    let shapes = body
        .shapes
        .iter()
        .filter_map(|(shape, pose)| Primitive::from_shape(shape, &ned_to_display(pose)))
        .collect();
    Scene {
        title: format!("kestrel hover: {}", body.name),
        ground_z: -3.0,
        ground_half_width: 6.0,
        grid_m: 1.0,
        bodies: vec![SceneBody {
            name: body.name.clone(),
            shapes,
            color: "#d9822b".into(),
        }],
        frames: Vec::new(),
    }
}

/// The pose of the airframe in [`hover_scene`] for the env's current state.
pub fn hover_poses(env: &HoverEnv) -> Vec<[f32; 7]> {
    let s = env.state();
    let p = s.position_error;
    let q = s.attitude.quaternion();
    let pose = Pose::from_parts(
        Vector::new(p.x as f32, p.y as f32, p.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
    );
    vec![pose_array(&ned_to_display(&pose))]
}

fn trajectory_row(env: &HoverEnv, action: &HoverAction, reward: f64) -> HoverTrajectoryRow {
    let s = env.state();
    let (roll, pitch, yaw) = s.attitude.euler_angles();
    HoverTrajectoryRow {
        step: env.steps_done(),
        time_s: env.time_s(),
        x_m: s.position_error.x,
        y_m: s.position_error.y,
        z_m: s.position_error.z,
        vn_m_s: s.velocity.x,
        ve_m_s: s.velocity.y,
        vd_m_s: s.velocity.z,
        roll_deg: roll.to_degrees(),
        pitch_deg: pitch.to_degrees(),
        yaw_deg: yaw.to_degrees(),
        p_rad_s: s.body_rate.x,
        q_rad_s: s.body_rate.y,
        r_rad_s: s.body_rate.z,
        aileron: action[0],
        elevator: action[1],
        rudder: action[2],
        collective: action[3],
        reward,
    }
}

/// NED (and the FRD body frame) to the z-up display frame (and FLU): a half turn about x.
fn ned_to_display(pose: &Pose) -> Pose {
    let t = pose.translation;
    let q = pose.rotation;
    Pose::from_parts(
        Vector::new(t.x, -t.y, -t.z),
        Rotation::from_xyzw(q.x, -q.y, -q.z, q.w),
    )
}

/// The replay frame of the env's current state; `action` is what led to it (none after the
/// reset).
fn frame(env: &HoverEnv, action: Option<&HoverAction>) -> Frame {
    let s = env.state();
    let p = s.position_error;
    let caption = match action {
        Some(a) => format!(
            "position error {:.3} m   speed {:.2} m/s   aileron {:+.3}  elevator {:+.3}  \
             rudder {:+.3}  collective {:+.3}",
            p.norm(),
            s.velocity.norm(),
            a[0],
            a[1],
            a[2],
            a[3]
        ),
        None => format!("start: position error {:.3} m", p.norm()),
    };
    Frame {
        t: env.time_s(),
        poses: hover_poses(env),
        caption,
    }
}
