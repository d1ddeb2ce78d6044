//! kestrel's own rollout code allocates nothing per step: once an environment is built and
//! warm, resetting and stepping it, and whole pooled rollouts, never touch the heap.
//!
//! A counting global allocator counts the calls made on the current thread only, so tests
//! running in parallel in this binary do not see each other's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use kestrel::optim::Objective;
use kestrel::policies::{HoverController, HoverControllerConfig, Policy, WEAK_BASELINE};
use kestrel::sim::Env;
use kestrel::sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
use kestrel::tasks::hover::HoverTask;

struct Counting;

thread_local! {
    // Const-initialised and without a destructor: safe to touch from inside the allocator.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call forwards to the system allocator unchanged; counting has no effect on
// the memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Heap allocations (alloc, alloc_zeroed, realloc) `f` makes on this thread.
fn allocations_in(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn fly(env: &mut HoverEnv, seed: u64) -> f64 {
    let controller = HoverController::weak_baseline();
    let mut obs = env.reset(seed);
    let mut total = 0.0;
    loop {
        let step = env.step(&controller.act(&obs));
        total += step.reward;
        obs = step.observation;
        if step.terminated || step.truncated {
            return total;
        }
    }
}

#[test]
fn the_counter_sees_allocations() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);
}

#[test]
fn resetting_and_stepping_a_warm_hover_env_allocates_nothing() {
    for config in [
        HoverEnvConfig::default(),
        toml::from_str("wind.kind = \"sinusoidal\"").unwrap(),
    ] {
        let mut env = HoverEnv::new(&HelicopterBody::bundled(), config).unwrap();
        fly(&mut env, 0);
        let mut total = 0.0;
        let n = allocations_in(|| {
            for seed in 1..4 {
                total += fly(&mut env, seed);
            }
        });
        assert!(total.is_finite() && total < 0.0);
        assert_eq!(env.pipeline_substeps(), 0, "the episodes stayed airborne");
        assert_eq!(n, 0, "{n} allocations in 3 episodes of 600 control steps");
    }
}

#[test]
fn a_warm_pooled_hover_rollout_allocates_nothing() {
    let task = HoverTask::new(
        HelicopterBody::bundled(),
        HoverEnvConfig::default(),
        HoverControllerConfig::default(),
    )
    .unwrap();
    task.rollout(&WEAK_BASELINE, 0);
    let mut returns = Vec::with_capacity(3);
    let n = allocations_in(|| {
        for seed in 1..4 {
            returns.push(task.rollout(&WEAK_BASELINE, seed).episode_return);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 3 rollouts");
    assert!(returns.iter().all(|r| r.is_finite()));
}
