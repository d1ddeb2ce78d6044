//! Hand checks, run on demand: `cargo test -p kestrel-policies --test policies gait_explore
//! -- --ignored --nocapture`. They print speeds of hand-chosen gaits and rollout cost.

use kestrel_config::Validate;
use kestrel_policies::gait::{GaitController, GaitLocus};
use kestrel_sim::quadruped::{EpisodeMetrics, Gain, QuadrupedConfig, QuadrupedEnv};
use kestrel_sim::run_episode;

fn aibo() -> String {
    format!("{}/../../assets/aibo.urdf", env!("CARGO_MANIFEST_DIR"))
}

fn walk(env: &mut QuadrupedEnv, locus: GaitLocus, seed: u64) -> (EpisodeMetrics, f32) {
    let legs = env.robot().legs.clone();
    let mut gait = GaitController::new(&legs, locus).unwrap();
    env.set_initial_joints(gait.starting_posture());
    let m = run_episode(env, seed, &mut gait, &mut ()).outcome;
    (m, gait.worst_ik_error_m())
}

fn show(label: &str, m: &EpisodeMetrics, ik: f32) {
    println!(
        "{label}: speed {:.3} m/s fell {} t {:.2}s slip {:.3} tilt {:.1} sat {:.3} ik {:.4}",
        m.speed_m_s, m.fell, m.time_s, m.foot_slip_m_s, m.max_tilt_deg, m.saturation, ik
    );
}

#[test]
#[ignore]
fn grid() {
    let kp: f32 = std::env::var("KP")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6.0);
    let kd: f32 = std::env::var("KD")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.06);
    let armature: f32 = std::env::var("ARM")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.001);
    let config = QuadrupedConfig {
        kp: Gain::Value(kp),
        kd: Gain::Value(kd),
        armature,
        ..Default::default()
    };
    let mut env = QuadrupedEnv::from_urdf(aibo(), config.validated().unwrap()).unwrap();
    let base = GaitLocus::default();
    for period in [0.3f32, 0.5] {
        for len in [0.04f32, 0.08, 0.1] {
            for duty in [0.6f32] {
                for height in [0.015f32, 0.025] {
                    let mut l = base;
                    l.period = period;
                    l.locus_length = len;
                    l.duty_factor = duty;
                    l.front_locus_height = height;
                    l.rear_locus_height = height;
                    let (m, ik) = walk(&mut env, l, 1);
                    show(
                        &format!("T {period} len {len} duty {duty} h {height}"),
                        &m,
                        ik,
                    );
                }
            }
        }
    }
}

/// A gait across the robustness sweep's settings (dt, solver iterations, friction) and seeds.
fn sweep(label: &str, locus: GaitLocus, base: &QuadrupedConfig) {
    let mut settings = vec![("default", base.clone())];
    for (name, dt, iters, fr) in [
        ("dt0.0025", 0.0025, base.solver_iterations, base.friction),
        ("iter4", base.dt, 4, base.friction),
        ("fric0.6", base.dt, base.solver_iterations, [0.6, 0.6]),
        ("fric1.0", base.dt, base.solver_iterations, [1.0, 1.0]),
    ] {
        let mut c = base.clone();
        c.dt = dt;
        c.solver_iterations = iters;
        c.friction = fr;
        if dt != base.dt {
            c.control_substeps = base.control_substeps * 2;
        }
        settings.push((name, c));
    }
    let mut line = format!("{label}:");
    for (name, c) in settings {
        let mut env = QuadrupedEnv::from_urdf(aibo(), c.validated().unwrap()).unwrap();
        let (mut min, mut falls, mut slip) = (f32::INFINITY, 0, 0.0);
        for seed in 0..3 {
            let (m, _) = walk(&mut env, locus, seed);
            min = min.min(m.speed_m_s);
            falls += m.fell as usize;
            slip += m.foot_slip_m_s / 3.0;
        }
        line += &format!(" {name} {min:.3}/{falls}f/s{slip:.2}");
    }
    println!("{line}");
}

fn config_from_env() -> QuadrupedConfig {
    let get = |k: &str, d: f32| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let d = QuadrupedConfig::default();
    QuadrupedConfig {
        kp: std::env::var("KP")
            .ok()
            .and_then(|v| v.parse().ok())
            .map_or(d.kp, Gain::Value),
        kd: std::env::var("KD")
            .ok()
            .and_then(|v| v.parse().ok())
            .map_or(d.kd, Gain::Value),
        armature: get("ARM", d.armature),
        ..d
    }
}

#[test]
#[ignore]
fn wider_points() {
    let c = config_from_env();
    let d = GaitLocus::default();
    for (p, len, duty, h, y, body, fx, rx) in [
        (
            0.25f32, 0.1f32, 0.6f32, 0.015f32, 0.02f32, 0.105f32, 0.0f32, 0.0f32,
        ),
        (0.25, 0.1, 0.6, 0.015, 0.01, 0.1, 0.0, 0.0),
        (0.25, 0.1, 0.6, 0.015, 0.01, 0.105, 0.01, -0.01),
        (0.25, 0.11, 0.55, 0.015, 0.015, 0.105, 0.0, 0.0),
        (0.28, 0.11, 0.6, 0.012, 0.015, 0.105, 0.005, 0.0),
        (0.22, 0.09, 0.6, 0.015, 0.015, 0.105, 0.0, 0.0),
    ] {
        let l = GaitLocus {
            period: p,
            locus_length: len,
            duty_factor: duty,
            front_locus_height: h,
            rear_locus_height: h,
            front_locus_y: y,
            rear_locus_y: y,
            front_body_height: body,
            rear_body_height: body,
            front_locus_x: fx,
            rear_locus_x: rx,
            ..d
        };
        sweep(
            &format!("T {p} len {len} duty {duty} h {h} y {y} body {body} fx {fx} rx {rx}"),
            l,
            &c,
        );
    }
}

#[test]
#[ignore]
fn hand_points() {
    let c = config_from_env();
    let d = GaitLocus::default();
    sweep("default", d, &c);
    let fast = |period, len, duty, h| GaitLocus {
        period,
        locus_length: len,
        duty_factor: duty,
        front_locus_height: h,
        rear_locus_height: h,
        ..d
    };
    for (p, len, duty, h) in [
        (0.3, 0.1, 0.6, 0.015),
        (0.3, 0.1, 0.5, 0.015),
        (0.3, 0.12, 0.6, 0.015),
        (0.25, 0.1, 0.6, 0.015),
        (0.35, 0.11, 0.6, 0.015),
    ] {
        sweep(
            &format!("T {p} len {len} duty {duty} h {h}"),
            fast(p, len, duty, h),
            &c,
        );
    }
}

/// Cost of one rollout of the default gait (IK included), release build, one thread.
#[test]
#[ignore]
fn rollout_cost() {
    for iters in [2usize, 4] {
        let c = QuadrupedConfig {
            solver_iterations: iters,
            ..config_from_env()
        };
        let mut env = QuadrupedEnv::from_urdf(aibo(), c.clone().validated().unwrap()).unwrap();
        let _ = walk(&mut env, GaitLocus::default(), 0);
        let n = 10;
        let start = std::time::Instant::now();
        let mut steps = 0;
        let mut speed = 0.0;
        for seed in 0..n {
            let (m, _) = walk(&mut env, GaitLocus::default(), seed);
            steps += m.steps * c.control_substeps;
            speed += m.speed_m_s / n as f32;
        }
        let s = start.elapsed().as_secs_f64();
        println!(
            "iterations {iters}: {n} rollouts of {} s in {s:.3} s: {:.3} s/rollout, {:.0} physics steps/s (dt {}), mean speed {speed:.3} m/s",
            c.episode_s,
            s / n as f64,
            steps as f64 / s,
            c.dt
        );
    }
}
