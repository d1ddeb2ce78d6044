//! Criterion benchmarks of the quadruped (the bundled Aibo, default config: dt 0.005, contacts
//! and the servo model on): one control step standing and trotting, one 8 s gait rollout,
//! and a batch of rollouts on 1 thread and on all threads, each worker on a reused world.
//! `cargo bench --bench quadruped`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use kestrel::commands::bench::quad::{Walker, rollouts_per_s};
use kestrel::sim::EnvPool;
use kestrel::sim::quadruped::QuadrupedConfig;

const BATCH: u64 = 4;

/// One whole episode per iteration, reported per physics step.
fn step(c: &mut Criterion) {
    let config = QuadrupedConfig::default();
    let mut group = c.benchmark_group("quad_episode_steps");
    group.sample_size(10);
    let mut walker = Walker::new(&config).unwrap();
    let steps = walker.stand(0).steps as u64 * walker.substeps();
    group.throughput(Throughput::Elements(steps));
    group.bench_function("standing", |b| b.iter(|| black_box(walker.stand(0))));
    let steps = walker.trot(0).steps as u64 * walker.substeps();
    group.throughput(Throughput::Elements(steps));
    group.bench_function("trotting", |b| b.iter(|| black_box(walker.trot(0))));
    group.finish();
}

/// A batch of gait rollouts on 1 thread and on all threads.
fn batch(c: &mut Criterion) {
    let config = QuadrupedConfig::default();
    let walkers = EnvPool::new(move || Walker::new(&config).unwrap());
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let seeds: Vec<u64> = (0..BATCH).collect();
    let mut group = c.benchmark_group("gait_batch");
    group.sample_size(10);
    group.throughput(Throughput::Elements(BATCH));
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("{threads}t"), |b| {
            b.iter(|| black_box(rollouts_per_s(&pool, &walkers, &seeds)))
        });
    }
    group.finish();
}

criterion_group!(benches, step, batch);
criterion_main!(benches);
