//! Every estimator on the hover task: the per-estimator configs load and validate, the
//! lr-action score agrees with finite differences, and `kestrel hover` runs lr-action.

use crate::common::{kestrel, stderr, summary};
use kestrel_config::Validate;

use std::path::Path;

use kestrel::config::file::load;
use kestrel::optim::linalg::cosine;
use kestrel::optim::prelude::*;
use kestrel::tasks::{HoverConfig, HoverTask, Task};
use kestrel_policies::WEAK_BASELINE;

const METHODS: [&str; 7] = [
    "forward",
    "central",
    "regression",
    "lr-action",
    "lr-parameter",
    "kohl-stone",
    "analytic",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_estimator_config_loads_validates_and_names_its_method() {
    for name in METHODS {
        let path = root().join(format!("configs/hover-{name}.toml"));
        let (config, _) =
            load::<HoverConfig>(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(config.search.method.name(), name, "{}", path.display());
        HoverTask::new(config.clone()).expect("the task builds");
        // Every variant keeps the default config's environment: the estimators are compared
        // on the same helicopter.
        let (default, _) = load::<HoverConfig>(&root().join("configs/hover.toml"), &[]).unwrap();
        assert_eq!(config.env, default.env, "{name}");
        assert_eq!(config.eval, default.eval, "{name}");
    }
}

/// A 10 s hover episode: short enough for many explorations, long enough for the gains to
/// matter.
fn short_task() -> HoverTask {
    let mut config = HoverConfig::default();
    config.env.episode_steps = 100;
    HoverTask::new(config.validated().unwrap()).unwrap()
}

fn estimate(method: Method, episodes: usize, perturbations: usize, iteration: u64) -> Vec<f64> {
    let task = short_task();
    let space = task.space().clone();
    let settings = EstimatorSettings {
        method,
        seeding: Seeding::Fixed,
        episodes,
        eps: 0.01,
        perturbations,
        sigma: 0.01,
    };
    let eval = LocalEvaluator::new(2).unwrap();
    let est = Estimator::new(settings)
        .estimate(
            &eval,
            task.objective(),
            &space,
            &WEAK_BASELINE,
            &SeedStreams::new(9),
            iteration,
            false,
        )
        .unwrap();
    space.to_scaled(&est.gradient)
}

/// With the same fixed scenarios, the mean lr-action estimate (exploration sigma 0.01 in
/// control units) points where central differences of the deterministic return do: the
/// pre-clip score is right, in sign and in size.
#[test]
fn lr_action_agrees_with_central_differences_on_hover() {
    let episodes = 4;
    let central = estimate(Method::Central, episodes, 0, 0);
    let iterations = 8;
    let mut mean = vec![0.0; 12];
    for it in 0..iterations {
        // Each iteration explores afresh; the fixed scenarios stay the same.
        for (m, g) in mean
            .iter_mut()
            .zip(estimate(Method::LrAction, episodes, 64, it))
        {
            *m += g / iterations as f64;
        }
    }
    let c = cosine(&mean, &central);
    let ratio = mean.iter().map(|g| g * g).sum::<f64>().sqrt()
        / central.iter().map(|g| g * g).sum::<f64>().sqrt();
    eprintln!("lr-action vs central: cosine {c:.3}, norm ratio {ratio:.3}");
    eprintln!("central   {central:.3?}\nlr-action {mean:.3?}");
    assert!(c > 0.95, "cosine {c}");
    assert!((0.8..1.25).contains(&ratio), "norm ratio {ratio}");
}

#[test]
fn kestrel_hover_runs_lr_action() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lr-action");
    let o = kestrel(&[
        "hover",
        "--config",
        "configs/hover-lr-action.toml",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "search.iterations=3",
        "--set",
        "search.episodes=2",
        "--set",
        "env.episode_steps=100",
        "--set",
        "eval.episodes=2",
        "--threads",
        "2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = summary(&dir);
    assert_eq!(summary["method"], "lr-action");
    assert_eq!(summary["iterations"], 3);
    // 3 iterations of 2 scenarios x 4 explorations, plus theta scored on each iteration's 2.
    assert_eq!(summary["rollouts"], 3 * (2 * 4 + 2));
}
