//! The gait episode as a replay scene.
//!
//! The quadruped world is z-up with x and y horizontal, the display frame itself, so poses
//! go in unchanged. The ground is drawn as a flat grid at z = 0: the top of flat ground, and
//! the mean level of rough terrain, whose bumps (`env.terrain.amplitude_m`, 1 cm by
//! default) stay within half their amplitude of it; the bumps themselves are not drawn.

use kestrel_sim::quadruped::{LEGS, QuadrupedObservation};
use rapier3d::prelude::Pose;

use super::scene::{Frame, Primitive, Scene, SceneBody, pose_array};
use crate::error::InputError;
use crate::tasks::gait::{GaitEpisode, GaitSample, GaitTask, gait_samples};

/// The torso's colour; the legs take one of two by trot pair, so the diagonal pairs that
/// swing together read as such.
const TORSO_COLOR: &str = "#d9822b";
const PAIR_COLORS: [&str; 2] = ["#2f6fd0", "#35a06a"];

/// Short leg names for the caption, in [`LEGS`] order.
const LEG_TAGS: [&str; 4] = ["FL", "FR", "RL", "RR"];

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

/// Walks `params` on held-out scenario `seed` and records every control step: the 13
/// simulated bodies (torso, then three per leg) and their world poses, one frame after the
/// reset and one per step.
pub fn gait_scene(task: &GaitTask, params: &[f64], seed: u64) -> Result<Scene, InputError> {
    let mut bodies: Option<Vec<SceneBody>> = None;
    let mut poses: Vec<[Pose; 13]> = Vec::new();
    let mut observations: Vec<QuadrupedObservation> = Vec::new();
    let episode = task.episode_watched(params, seed, |env, obs, _| {
        bodies.get_or_insert_with(|| {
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
        });
        poses.push(env.body_poses());
        observations.push(*obs);
    });
    let metrics = match episode {
        GaitEpisode::Ran(m) => m,
        GaitEpisode::Invalid(message) => {
            return Err(InputError::new(format!(
                "the run's parameters are not a valid gait: {message}"
            )));
        }
    };
    let samples = gait_samples(&task.robot().legs, &observations);
    // A diverged step leaves non-finite poses, which the page cannot draw: the replay ends
    // at the last finite frame.
    let finite = poses
        .iter()
        .take_while(|p| p.iter().all(Pose::is_finite))
        .count();
    let mut frames: Vec<Frame> = poses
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
    Ok(Scene {
        title: format!(
            "kestrel gait: {} (held-out episode)",
            task.robot().model.name
        ),
        ground_z: 0.0,
        ground_half_width: 1.5,
        grid_m: 0.1,
        bodies: bodies.unwrap_or_default(),
        frames,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tasks::gait::GaitRunConfig;

    fn short_task(episode_s: f32) -> GaitTask {
        let mut config: GaitRunConfig = toml::from_str("task = \"gait\"").unwrap();
        config.robot.urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aibo.urdf").into();
        config.env.episode_s = episode_s;
        config.task_instance().unwrap()
    }

    #[test]
    fn scene_has_every_body_and_a_finite_frame_per_step() {
        let task = short_task(0.3);
        let params = task.default_params();
        let scene = gait_scene(&task, &params, 7).unwrap();
        assert_eq!(scene.bodies.len(), 13);
        assert!(scene.bodies.iter().all(|b| !b.shapes.is_empty()));
        let steps = task.env_config().episode_steps();
        assert_eq!(
            scene.frames.len(),
            steps + 1,
            "the reset, then one per step"
        );
        for frame in &scene.frames {
            assert_eq!(frame.poses.len(), 13);
            assert!(frame.poses.iter().flatten().all(|v| v.is_finite()));
        }
        assert_eq!(scene.frames[0].t, 0.0);
        assert!(scene.frames.windows(2).all(|w| w[1].t > w[0].t));
        // The robot moves: the torso's pose at the end is not the one at the start.
        let (first, last) = (&scene.frames[0].poses[0], &scene.frames[steps].poses[0]);
        assert!(first != last);
        // The same episode the search scores: the last caption's distance is the env's.
        let GaitEpisode::Ran(m) = task.episode(&params, 7, |_, _| {}) else {
            panic!("the default gait is valid");
        };
        let shown = format!("distance {:.3} m", m.distance_m);
        assert!(
            scene.frames[steps].caption.starts_with(&shown),
            "{} vs {shown}",
            scene.frames[steps].caption
        );
    }

    #[test]
    fn an_invalid_gait_is_refused() {
        let task = short_task(0.1);
        let mut params = task.default_params();
        params[10] = -1.0; // a negative period
        let err = gait_scene(&task, &params, 0).unwrap_err().to_string();
        assert!(err.contains("not a valid gait"), "{err}");
    }
}
