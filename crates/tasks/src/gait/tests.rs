use super::*;
use crate::Watched;
use kestrel_sim::quadruped::LEGS;

/// The bundled Aibo's gait task with `episode_s` episodes.
fn short_task(episode_s: f32) -> GaitTask {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/aibo.urdf");
    let mut config = GaitConfig::for_robot(urdf);
    config.env.episode_s = episode_s;
    GaitTask::new(config.validated().unwrap()).unwrap()
}

#[test]
fn the_watched_episode_is_the_one_the_search_scores() {
    let t = short_task(1.0);
    let params = t.default_params();
    let watched = t.watch(&params, 5).unwrap();
    let m = watched.metrics;
    let steps = t.gait().env_config().episode_steps();
    assert_eq!(m.steps, steps);
    assert_eq!(watched.rows().len(), steps, "one row per step");
    assert_eq!(
        watched.samples.len(),
        steps + 1,
        "the reset, then every step"
    );
    let scored = t.gait().rollout(&params, 5);
    assert_eq!(scored.metrics[metric::DISTANCE_M], f64::from(m.distance_m));
    let last = watched.samples.last().unwrap();
    assert!(m.distance_m > 0.02, "{m:?}");
    assert!(
        (last.distance_m - m.distance_m).abs() < 1e-5,
        "{last:?} vs {m:?}"
    );
    assert_eq!(watched.samples[0].distance_m, 0.0);
    // Feet below the hips, front feet ahead of them and rear feet behind, left feet to
    // the left: the body frame's axes, from the joint angles.
    for s in &watched.samples {
        for (l, foot) in s.feet_m.iter().enumerate() {
            let leg = LEGS[l];
            assert!(foot[2] < -0.05, "{leg:?} {foot:?}");
            assert_eq!(foot[0] > 0.0, leg.is_front(), "{leg:?} {foot:?}");
            assert_eq!(foot[1] > 0.0, leg.is_left(), "{leg:?} {foot:?}");
        }
    }
    // Some foot bears load at some time, and not every foot all the time: a trot.
    assert!(
        watched
            .samples
            .iter()
            .any(|s| s.contacts.iter().any(|&c| c))
    );
    assert!(
        watched
            .samples
            .iter()
            .any(|s| s.contacts.iter().any(|&c| !c))
    );
}

#[test]
fn the_scene_has_every_body_and_a_finite_frame_per_step() {
    let t = short_task(0.3);
    let watched = t.watch(&t.default_params(), 7).unwrap();
    let scene = watched.scene();
    assert_eq!(scene.bodies.len(), 13);
    assert!(scene.bodies.iter().all(|b| !b.shapes.is_empty()));
    let steps = t.gait().env_config().episode_steps();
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
    // The robot moves, and the last caption's distance is the env's.
    let (first, last) = (&scene.frames[0].poses[0], &scene.frames[steps].poses[0]);
    assert!(first != last);
    let shown = format!("distance {:.3} m", watched.metrics.distance_m);
    assert!(
        scene.frames[steps].caption.starts_with(&shown),
        "{} vs {shown}",
        scene.frames[steps].caption
    );
}

#[test]
fn an_invalid_gait_is_refused_by_watch_and_scored_as_a_fall() {
    let t = short_task(0.1);
    let mut gait = GaitParams::from_slice(&t.default_params()).unwrap();
    gait.period = -1.0;
    let params = gait.to_array();
    let err = t.watch(&params, 0).unwrap_err().to_string();
    assert!(err.contains("not a valid gait"), "{err}");
    let r = t.gait().rollout(&params, 0);
    assert_eq!(r.status, kestrel_optim::RolloutStatus::Terminated);
    // The fall penalty, scaled to the robot (`objective.scale_to_robot`).
    let penalty = t.config().objective.fall_penalty_m_s * t.gait().speed_scale();
    assert_eq!(r.episode_return, -penalty);
}

#[test]
fn a_sweep_setting_that_a_valid_config_cannot_run_is_refused_naming_it() {
    // A 2 s control period is valid, but at the sweep's dt 0.0025 it needs 800 substeps:
    // the derived setting is checked where it is derived, not run.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/aibo.urdf");
    let mut config = GaitConfig::for_robot(urdf);
    config.env.dt = 0.02;
    config.env.control_substeps = 100;
    let e = GaitTask::new(config.validated().unwrap())
        .err()
        .expect("refused");
    let TaskError::Config(e) = e else {
        panic!("{e}")
    };
    assert_eq!(e.key, "env.control_substeps");
    assert!(e.expected.contains("(got 800)"), "{e}");
    assert!(e.expected.contains("setting dt=0.0025"), "{e}");
}

#[test]
fn a_velocity_search_starts_from_the_default_gait_stepping_slower() {
    let env = QuadrupedConfig::default().validated().unwrap();
    let robot = QuadrupedRobot::aibo(&env).unwrap();
    let mut objective = GaitObjectiveSection {
        initial_period_scale: 1.5,
        ..Default::default()
    };
    let default = gait_point(&default_gait(&robot));
    assert_eq!(
        starting_gait(&robot, &objective),
        default.to_array().to_vec()
    );
    objective.kind = ObjectiveKind::Velocity;
    let slower = gait_point(&starting_gait(&robot, &objective));
    assert_eq!(slower.period, 1.5 * default.period);
    assert_eq!(slower.locus_length, default.locus_length);
}

#[test]
fn objectives_are_the_search_then_the_sweep_in_a_fixed_order() {
    let t = short_task(0.2);
    let all = t.objectives();
    let sweep = robustness_settings(&t.config().part()).unwrap();
    assert_eq!(all.len(), 2 + sweep.len());
    assert!(std::ptr::addr_eq(all[0], t.objective()));
    assert_eq!(t.initial(), &t.default_params()[..]);
}

#[test]
fn the_gradient_study_skips_analytic_on_the_gait_saying_why() {
    use kestrel_optim::study::{NOT_DIFFERENTIABLE, StudyConfig, run_study};
    use kestrel_optim::{LocalEvaluator, Method, Seeding};
    // Contacts switch on and off: the gait's return has no exact gradient in rapier.
    let t = short_task(0.2);
    assert!(t.objective().as_differentiable().is_none());
    let config = StudyConfig {
        estimators: vec![Method::Central, Method::Analytic],
        seedings: vec![Seeding::Fixed],
        min_rollouts: 24,
        max_rollouts: 24,
        budgets: 1,
        repetitions: 2,
        eps_grid: vec![0.1],
        reference_episodes: 2,
        ..StudyConfig::default()
    }
    .validated()
    .unwrap();
    let eval = LocalEvaluator::new(2).unwrap();
    let report = run_study(&eval, t.objective(), t.space(), t.initial(), &config).unwrap();
    assert_eq!(report.reference.estimator, Method::Central);
    assert!(report.rows.iter().all(|r| r.estimator == Method::Central));
    assert_eq!(report.skipped.len(), 1);
    assert_eq!(
        (
            report.skipped[0].estimator,
            report.skipped[0].reason.as_str()
        ),
        (Method::Analytic, NOT_DIFFERENTIABLE)
    );
}
