//! How long a search episode must be to rank gaits as the 8 s held-out episode does.
//!
//! A search only needs the order of the gaits it compares, not their exact speeds, so a
//! shorter episode that orders them the same way costs less and finds the same gait. Gaits
//! are drawn around the default gait and around a fast learned one (every parameter
//! perturbed by up to 3 search scales, clamped into the bounds), each scored on the same
//! scenario with the episode cut short and at 8 s; the claim is a Spearman rank correlation.

use kestrel_config::Validate;
use kestrel_optim::{Evaluator, Job, LocalEvaluator, Objective, ScenarioRng};
use kestrel_tasks::gait::GaitObjectiveSection;
use kestrel_tasks::{GaitConfig, GaitTask, Task};

/// The fast gait of tests/library/quadruped_fidelity.rs (0.48 m/s held out).
const LEARNED: [f64; 12] = [
    0.020270, 0.009137, 0.006875, 0.023205, -0.034809, 0.019588, 0.103651, 0.065548, 0.109801,
    0.092921, 0.323276, 0.586784,
];

fn task(episode_s: f32) -> GaitTask {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aibo.urdf");
    let mut config = GaitConfig::for_robot(urdf);
    // The search's episodes are the ones compared (`objective()`), held-out ones alike.
    config.env.episode_s = episode_s;
    config.objective.search_episode_s = episode_s;
    GaitTask::new(config.validated().unwrap()).unwrap()
}

/// `n` gaits, half around the default and half around [`LEARNED`], row-major.
fn gaits(task: &GaitTask, n: usize) -> Vec<f64> {
    let space = task.space();
    let mut rng = ScenarioRng::new(2026);
    let mut points = Vec::with_capacity(12 * n);
    for i in 0..n {
        let centre = if i % 2 == 0 {
            task.initial().to_vec()
        } else {
            LEARNED.to_vec()
        };
        for (j, c) in centre.iter().enumerate() {
            let delta = 3.0 * (2.0 * rng.uniform() - 1.0) * space.scale()[j];
            points.push(space.clamp_coord(j, c + delta));
        }
    }
    points
}

/// Each gait's search score on scenario `seed`.
fn scores(objective: &dyn Objective, points: &[f64], seed: u64) -> Vec<f64> {
    let jobs: Vec<Job> = (0..points.len() / 12)
        .map(|point| Job { point, seed })
        .collect();
    LocalEvaluator::new(2)
        .unwrap()
        .rollouts(objective, points, &jobs)
        .unwrap()
        .iter()
        .map(|r| r.episode_return)
        .collect()
}

/// Ranks 0..n of `v` (ties broken by position: scores of distinct gaits are continuous).
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut out = vec![0.0; v.len()];
    for (rank, &i) in order.iter().enumerate() {
        out[i] = rank as f64;
    }
    out
}

/// Spearman's rank correlation of `a` and `b`.
fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = a.len() as f64;
    let d2: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - y).powi(2)).sum();
    1.0 - 6.0 * d2 / (n * (n * n - 1.0))
}

/// The rank correlation of `episode_s` episodes with 8 s ones over `n` gaits.
fn correlation_with_8_s(episode_s: f32, n: usize) -> f64 {
    let long = task(8.0);
    let points = gaits(&long, n);
    let seed = long.held_out_seeds(1)[0];
    let reference = scores(long.objective(), &points, seed);
    let short = task(episode_s);
    spearman(&scores(short.objective(), &points, seed), &reference)
}

#[test]
fn spearman_of_identical_and_reversed_orders() {
    let a = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(spearman(&a, &a), 1.0);
    assert_eq!(spearman(&a, &[4.0, 3.0, 2.0, 1.0]), -1.0);
}

#[test]
fn the_shipped_search_episode_ranks_gaits_as_8_s_does() {
    let shipped = GaitObjectiveSection::default().search_episode_s;
    let rho = correlation_with_8_s(shipped, 60);
    println!("episode {shipped} s: Spearman {rho:.3} against 8 s over 60 gaits");
    assert!(
        rho >= 0.95,
        "{shipped} s episodes rank 60 gaits with Spearman {rho:.3}"
    );
}

/// Prints the correlation for several episode lengths:
/// `cargo test --test library episode_length -- --ignored --nocapture`.
#[test]
#[ignore]
fn correlation_by_episode_length() {
    for episode_s in [1.0, 1.5, 2.0, 3.0, 4.0, 6.0] {
        let rho = correlation_with_8_s(episode_s, 60);
        println!("episode {episode_s} s: Spearman {rho:.3} against 8 s over 60 gaits");
    }
}
