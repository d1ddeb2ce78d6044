//! The renderer draws the robots as the scene describes them, follows them, and refuses
//! what it cannot draw.

use kestrel_config::Validate;
use kestrel_render::{RenderError, Renderer};
use kestrel_sim::Env;
use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedEnv, QuadrupedRobot};
use kestrel_tasks::gait::{gait_poses, gait_scene};
use kestrel_tasks::hover::{hover_poses, hover_scene};

/// Pixels of `rgb` within 12 of `color` in every channel, at any Lambert shade of it
/// (`color` times 0.35..=1).
fn shaded_pixels(rgb: &[u8], color: [u8; 3]) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| {
            (35..=100).any(|k| {
                p.iter()
                    .zip(color)
                    .all(|(&v, c)| (i32::from(v) - i32::from(c) * k / 100).abs() <= 12)
            })
        })
        .count()
}

fn aibo() -> QuadrupedEnv {
    let config = QuadrupedConfig::default().validated().unwrap();
    let mut env = QuadrupedEnv::new(QuadrupedRobot::aibo(&config).unwrap(), config).unwrap();
    env.reset(0);
    env
}

#[test]
fn the_quadruped_is_drawn_torso_and_both_trot_pairs_in_their_colours() {
    let env = aibo();
    let mut renderer = Renderer::new(&gait_scene(&env), 240, 200).unwrap();
    let rgb = renderer.render(&gait_poses(&env)).unwrap().to_vec();
    assert_eq!(rgb.len(), 240 * 200 * 3);
    let n = 240 * 200;
    let torso = shaded_pixels(&rgb, [0xd9, 0x82, 0x2b]);
    let pair_a = shaded_pixels(&rgb, [0x2f, 0x6f, 0xd0]);
    let pair_b = shaded_pixels(&rgb, [0x35, 0xa0, 0x6a]);
    // Framed to fill a good part of the image: the torso is large, every leg shows.
    assert!(torso > n / 50, "torso pixels {torso} of {n}");
    assert!(pair_a > n / 500 && pair_b > n / 500, "{pair_a} {pair_b}");
    // The background and the grid lines are there too.
    let background = rgb
        .chunks_exact(3)
        .filter(|p| *p == [0xee, 0xf1, 0xf5])
        .count();
    assert!(background > n / 3, "{background}");
    assert!(shaded_pixels(&rgb, [0xc5, 0xcc, 0xd6]) > background / 100);
}

#[test]
fn the_camera_follows_the_robot_over_a_grid_that_stays_put() {
    let env = aibo();
    let mut renderer = Renderer::new(&gait_scene(&env), 160, 160).unwrap();
    let poses = gait_poses(&env);
    let here = renderer.render(&poses).unwrap().to_vec();
    // Moved by exactly one grid spacing (0.1 m) along x: the same picture.
    let moved: Vec<[f32; 7]> = poses
        .iter()
        .map(|p| {
            let mut p = *p;
            p[0] += 0.1;
            p
        })
        .collect();
    let there = renderer.render(&moved).unwrap().to_vec();
    let differing = here
        .chunks_exact(3)
        .zip(there.chunks_exact(3))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 8))
        .count();
    assert!(differing < 160 * 160 / 200, "{differing} pixels differ");
    // Moved by half a spacing, the grid shows that it moved.
    let half: Vec<[f32; 7]> = moved
        .iter()
        .map(|p| {
            let mut p = *p;
            p[0] += 0.05;
            p
        })
        .collect();
    let halfway = renderer.render(&half).unwrap().to_vec();
    assert_ne!(halfway, there);
}

#[test]
fn the_helicopter_is_drawn_and_its_attitude_shows() {
    let body = HelicopterBody::bundled();
    let mut env = HoverEnv::new(&body, HoverEnvConfig::default().validated().unwrap()).unwrap();
    env.reset(3);
    let mut renderer = Renderer::new(&hover_scene(&body), 120, 90).unwrap();
    let level = renderer.render(&hover_poses(&env)).unwrap().to_vec();
    assert!(shaded_pixels(&level, [0xd9, 0x82, 0x2b]) > 120 * 90 / 100);
    // Rolled a quarter turn about its forward axis, it looks different from the same place.
    let mut rolled = hover_poses(&env);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    rolled[0][3..].copy_from_slice(&[h, h, 0.0, 0.0]);
    assert_ne!(renderer.render(&rolled).unwrap(), &level[..]);
}

#[test]
fn what_cannot_be_drawn_is_refused_with_the_reason() {
    let env = aibo();
    let scene = gait_scene(&env);
    assert_eq!(
        Renderer::new(&scene, 0, 10).err(),
        Some(RenderError::Size {
            width: 0,
            height: 10
        })
    );
    let mut renderer = Renderer::new(&scene, 8, 8).unwrap();
    let err = renderer.render(&gait_poses(&env)[..3]).unwrap_err();
    assert_eq!(err.to_string(), "3 poses given for a scene of 13 bodies");
    let mut bad = scene.clone();
    bad.bodies[0].color = "orange".into();
    let err = Renderer::new(&bad, 8, 8).err().unwrap().to_string();
    assert!(err.contains("`orange` is not #rrggbb"), "{err}");
    // A diverged (non-finite) pose is left out, not a panic.
    let mut poses = gait_poses(&env);
    poses[0] = [f32::NAN; 7];
    assert_eq!(renderer.render(&poses).unwrap().len(), 8 * 8 * 3);
}
