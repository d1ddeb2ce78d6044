//! Criterion benchmarks of the quadruped (the bundled Aibo, default config: dt 0.005, contacts
//! and the servo model on): one 8 s episode standing and trotting with the default gait, and
//! a batch of gait rollouts on 1 thread and on all threads, each worker on a reused world.
//! `cargo bench --bench quadruped`.

use kestrel_config::Validate;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use kestrel_optim::{Evaluator, LocalEvaluator};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedObservation, QuadrupedRobot};
use kestrel_sim::run_episode;
use kestrel_tasks::gait::{
    GaitEpisode, GaitObjective, GaitObjectiveSection, GaitPolicySection, default_gait,
};

const BATCH: u64 = 4;

fn aibo() -> GaitObjective {
    let config = QuadrupedConfig::default().validated().unwrap();
    let robot = QuadrupedRobot::aibo(&config).unwrap();
    GaitObjective::new(
        robot,
        config,
        GaitPolicySection::default(),
        GaitObjectiveSection::default(),
    )
}

/// One whole episode per iteration, reported per physics step.
fn step(c: &mut Criterion) {
    let objective = aibo();
    let gait = default_gait(objective.robot());
    let substeps = objective.env_config().control_substeps as u64;
    let mut env = objective.env();
    let mut group = c.benchmark_group("quad_episode_steps");
    group.sample_size(10);
    let mut controller = objective.controller(&gait).unwrap();
    let posture = controller.starting_posture();
    let stand = |env: &mut _| {
        kestrel_sim::quadruped::QuadrupedEnv::set_initial_joints(env, posture);
        run_episode(env, 0, &mut |_: &QuadrupedObservation| posture, &mut ()).outcome
    };
    group.throughput(Throughput::Elements(
        stand(&mut env).steps as u64 * substeps,
    ));
    group.bench_function("standing", |b| b.iter(|| black_box(stand(&mut env))));
    let trot = |env: &mut _| match objective.walk(env, &gait, 0, &mut ()) {
        GaitEpisode::Ran(m, _) => m,
        GaitEpisode::Invalid(e) => panic!("the default gait is valid: {e}"),
    };
    group.throughput(Throughput::Elements(trot(&mut env).steps as u64 * substeps));
    group.bench_function("trotting", |b| b.iter(|| black_box(trot(&mut env))));
    group.finish();
}

/// A batch of gait rollouts on 1 thread and on all threads, through the evaluator.
fn batch(c: &mut Criterion) {
    let objective = aibo();
    let gait = default_gait(objective.robot());
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let seeds: Vec<u64> = (0..BATCH).collect();
    let mut group = c.benchmark_group("gait_batch");
    group.sample_size(10);
    group.throughput(Throughput::Elements(BATCH));
    for threads in [1, all] {
        let evaluator = LocalEvaluator::new(threads).unwrap();
        group.bench_function(format!("{threads}t"), |b| {
            b.iter(|| black_box(evaluator.evaluate(&objective, &gait, &seeds).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, step, batch);
criterion_main!(benches);
