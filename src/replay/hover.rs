//! The hover episode as a replay scene.

use kestrel_policies::Policy;
use kestrel_sim::Env;
use kestrel_sim::helicopter::HelicopterBody;
use rapier3d::prelude::{Pose, Rotation, Vector};

use super::scene::{Frame, Primitive, Scene, SceneBody, pose_array};
use crate::error::InputError;
use crate::tasks::hover::{HoverRunConfig, HoverTask};

/// NED (and the FRD body frame) to the z-up display frame (and FLU): a half turn about x.
fn ned_to_display(pose: &Pose) -> Pose {
    let t = pose.translation;
    let q = pose.rotation;
    Pose::from_parts(
        Vector::new(t.x, -t.y, -t.z),
        Rotation::from_xyzw(q.x, -q.y, -q.z, q.w),
    )
}

/// Flies `params` on held-out scenario `seed` and records every control step.
pub fn hover_scene(
    config: &HoverRunConfig,
    task: &HoverTask,
    params: &[f64],
    seed: u64,
) -> Result<Scene, InputError> {
    let body = match &config.robot.urdf {
        Some(path) => {
            HelicopterBody::from_file(path).map_err(|e| InputError::new(e.to_string()))?
        }
        None => HelicopterBody::bundled(),
    };
    let shapes = body
        .shapes
        .iter()
        .filter_map(|(shape, pose)| Primitive::from_shape(shape, &ned_to_display(pose)))
        .collect();
    let controller = task.controller(params);
    let mut env = task.env();
    let mut obs = env.reset(seed);
    let mut frames = Vec::with_capacity(config.env.episode_steps as usize + 1);
    let mut record = |env: &kestrel_sim::helicopter::HoverEnv, action: Option<[f64; 4]>| {
        let s = env.state();
        let p = s.position_error;
        let q = s.attitude.quaternion();
        let pose = Pose::from_parts(
            Vector::new(p.x as f32, p.y as f32, p.z as f32),
            Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        );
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
        frames.push(Frame {
            t: env.time_s(),
            poses: vec![pose_array(&ned_to_display(&pose))],
            caption,
        });
    };
    record(&env, None);
    loop {
        let action = controller.act(&obs);
        let step = env.step(&action);
        record(&env, Some(action));
        obs = step.observation;
        if step.terminated || step.truncated {
            break;
        }
    }
    Ok(Scene {
        title: format!("kestrel hover: {} (held-out episode)", body.name),
        ground_z: -3.0,
        ground_half_width: 6.0,
        grid_m: 1.0,
        bodies: vec![SceneBody {
            name: body.name,
            shapes,
            color: "#d9822b".into(),
        }],
        frames,
    })
}
