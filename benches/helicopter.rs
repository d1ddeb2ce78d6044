//! Criterion benchmarks of the helicopter: one control step (10 physics steps) on the direct
//! and the pipeline path, one 600-step hover rollout, and a batch of rollouts on 1 thread and
//! on all threads. `cargo bench --bench helicopter`; throughput is reported per physics step
//! or per rollout.

use kestrel_config::Validate;
use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use kestrel_optim::{Evaluator, LocalEvaluator, Objective};
use kestrel_policies::{HoverController, HoverControllerConfig, WEAK_BASELINE};
use kestrel_sim::Env;
use kestrel_sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig, Integrator};
use kestrel_tasks::hover::HoverObjective;

/// Rollouts per batch: several per thread, so a batch ends with little idle time.
const BATCH: u64 = 32;

fn env(integrator: Integrator) -> HoverEnv {
    let config = HoverEnvConfig {
        integrator,
        ..HoverEnvConfig::default()
    };
    HoverEnv::new(&HelicopterBody::bundled(), config.validated().unwrap()).unwrap()
}

fn task() -> HoverObjective {
    HoverObjective::new(
        HelicopterBody::bundled(),
        HoverEnvConfig::default().validated().unwrap(),
        HoverControllerConfig::default(),
    )
    .unwrap()
}

/// One control step of the weak baseline (10 physics steps), restarting the episode when it
/// ends; throughput in physics steps.
fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("heli_step");
    group.throughput(Throughput::Elements(u64::from(
        HoverEnvConfig::default().substeps,
    )));
    for (name, integrator) in [
        ("direct", Integrator::Direct),
        ("pipeline", Integrator::Pipeline),
    ] {
        let mut env = env(integrator);
        let controller = HoverController::weak_baseline();
        let mut seed = 0;
        let mut obs = env.reset(seed);
        group.bench_function(name, |b| {
            b.iter(|| {
                let step = env.step(&controller.action(&obs));
                obs = if step.terminated || step.truncated {
                    seed += 1;
                    env.reset(seed)
                } else {
                    step.observation
                };
                black_box(step.reward)
            })
        });
    }
    group.finish();
}

/// One 600-control-step hover rollout through the task (pooled environment).
fn rollout(c: &mut Criterion) {
    let task = task();
    let mut group = c.benchmark_group("hover_rollout");
    group.throughput(Throughput::Elements(1));
    let mut seed = 0;
    group.bench_function("weak_baseline", |b| {
        b.iter(|| {
            seed += 1;
            black_box(task.rollout(&WEAK_BASELINE, seed))
        })
    });
    group.finish();
}

/// A batch of rollouts on 1 thread and on all threads.
fn batch(c: &mut Criterion) {
    let task = task();
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let seeds: Vec<u64> = (0..BATCH).collect();
    let mut group = c.benchmark_group("hover_batch");
    group.throughput(Throughput::Elements(BATCH));
    group.sample_size(20);
    for threads in [1, all] {
        let evaluator = LocalEvaluator::new(threads).unwrap();
        group.bench_function(format!("{threads}t"), |b| {
            b.iter_batched(
                || seeds.clone(),
                |seeds| black_box(evaluator.evaluate(&task, &WEAK_BASELINE, &seeds).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, step, rollout, batch);
criterion_main!(benches);
