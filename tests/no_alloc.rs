//! kestrel's own rollout code allocates nothing per step: once an environment is built and
//! warm, resetting and stepping it, and whole pooled rollouts, never touch the heap.
//!
//! A counting global allocator counts the calls made on the current thread only, so tests
//! running in parallel in this binary do not see each other's allocations.
//!
//! The quadruped steps rapier's multibody pipeline, which allocates inside its own solver
//! (nalgebra's dynamic mass matrix and LU, 16 times a physics step in a release build of
//! rapier 0.36; more with debug assertions, which add validation copies). There the test
//! attributes each allocation to the innermost engine or kestrel frame of its backtrace and
//! requires that none is kestrel's, and that rapier's are about the same number every step.

use kestrel_config::Validate;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use kestrel::optim::Objective;
use kestrel::policies::{HoverController, HoverControllerConfig, WEAK_BASELINE};
use kestrel::sim::Env;
use kestrel::sim::helicopter::{HelicopterBody, HoverEnv, HoverEnvConfig};
use kestrel::tasks::hover::HoverObjective;

struct Counting;

thread_local! {
    // Const-initialised and without a destructor: safe to touch from inside the allocator.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

thread_local! {
    /// Attribute allocations to their callers (slow: a backtrace each).
    static ATTRIBUTE: Cell<bool> = const { Cell::new(false) };
    /// Inside the attribution itself, whose own allocations are not counted.
    static ATTRIBUTING: Cell<bool> = const { Cell::new(false) };
    /// Attributed allocations: (kestrel's, the physics engine's).
    static ATTRIBUTED: Cell<(u64, u64)> = const { Cell::new((0, 0)) };
    /// The first kestrel-made allocation's backtrace, for the failure message.
    static CULPRIT: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// The physics engine and its linear algebra.
const ENGINE: [&str; 4] = ["rapier3d", "parry3d", "nalgebra", "simba"];

/// The crate of a symbol such as `rapier3d::x::Y::f`, `<rapier3d::x::Y as Clone>::clone` or
/// `<T as alloc::slice::ConvertVec>::to_vec` (whose "crate", `T as alloc`, is none).
fn crate_of(symbol: &str) -> &str {
    let s = symbol.trim_start_matches('<');
    s.split("::").next().unwrap_or(s)
}

/// Attributes the allocation being made to the innermost frame of the engine or of kestrel:
/// the std, alloc and generic frames between it and the allocator say nothing about who
/// asked. With neither on the stack (the test's own code), it counts as kestrel's.
fn attribute() {
    let trace = std::backtrace::Backtrace::force_capture().to_string();
    // Frames look like `  12: rapier3d::dynamics::Multibody::update_acceleration`, each
    // followed, with debug info, by `at FILE:LINE:COLUMN`.
    let asker = trace
        .lines()
        .filter_map(|l| {
            l.trim()
                .split_once(": ")
                .map(|(_, symbol)| crate_of(symbol))
        })
        .find(|c| ENGINE.contains(c) || c.starts_with("kestrel"));
    let (ours, engine) = ATTRIBUTED.with(Cell::get);
    if asker.is_some_and(|c| ENGINE.contains(&c)) {
        ATTRIBUTED.with(|a| a.set((ours, engine + 1)));
    } else {
        ATTRIBUTED.with(|a| a.set((ours + 1, engine)));
        CULPRIT.with(|c| {
            if c.borrow().is_empty() {
                *c.borrow_mut() = trace;
            }
        });
    }
}

fn count() {
    if ATTRIBUTING.try_with(Cell::get).unwrap_or(true) {
        return;
    }
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    if ATTRIBUTE.try_with(Cell::get).unwrap_or(false) {
        ATTRIBUTING.with(|a| a.set(true));
        attribute();
        ATTRIBUTING.with(|a| a.set(false));
    }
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
    let mut controller = HoverController::weak_baseline();
    kestrel::sim::run_episode(env, seed, &mut controller, &mut ()).episode_return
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
        let mut env =
            HoverEnv::new(&HelicopterBody::bundled(), config.validated().unwrap()).unwrap();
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
    let task = HoverObjective::new(
        HelicopterBody::bundled(),
        HoverEnvConfig::default().validated().unwrap(),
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

/// Allocations `f` makes on this thread, as (kestrel's, the physics engine's).
fn attributed_allocations_in(f: impl FnOnce()) -> (u64, u64) {
    ATTRIBUTED.with(|a| a.set((0, 0)));
    ATTRIBUTE.with(|a| a.set(true));
    f();
    ATTRIBUTE.with(|a| a.set(false));
    ATTRIBUTED.with(Cell::get)
}

#[test]
fn the_attribution_blames_the_right_crate() {
    let (ours, engine) = attributed_allocations_in(|| {
        drop(std::hint::black_box(vec![1u8; 64]));
    });
    assert_eq!((ours, engine), (1, 0), "a Vec made here is ours");
    CULPRIT.with(|c| c.take());
    let (ours, engine) = attributed_allocations_in(|| {
        drop(std::hint::black_box(
            rapier3d::prelude::PhysicsPipeline::new(),
        ));
    });
    let culprit = CULPRIT.with(|c| c.take());
    assert_eq!(
        ours, 0,
        "a pipeline rapier makes is the engine's:\n{culprit}"
    );
    assert!(engine >= 1);
}

#[test]
fn stepping_a_warm_quadruped_allocates_nothing_in_kestrel() {
    use kestrel::policies::{GaitController, GaitLocus, Policy};
    use kestrel::sim::quadruped::{QuadrupedConfig, QuadrupedEnv};
    let aibo = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/aibo.urdf");
    let mut env =
        QuadrupedEnv::from_urdf(aibo, QuadrupedConfig::default().validated().unwrap()).unwrap();
    let legs = env.robot().legs.clone();
    let mut gait = GaitController::new(&legs, GaitLocus::default_for(&legs)).unwrap();
    env.set_initial_joints(gait.starting_posture());
    let mut obs = env.reset(0);
    // Warm: the first steps size rapier's buffers and make the feet's contact pairs.
    for _ in 0..50 {
        obs = env.step(&gait.act(&obs)).observation;
    }
    let mut per_step = Vec::with_capacity(20);
    let (ours, engine) = attributed_allocations_in(|| {
        for _ in 0..20 {
            let before = ALLOCATIONS.with(Cell::get);
            obs = env.step(&gait.act(&obs)).observation;
            per_step.push(ALLOCATIONS.with(Cell::get) - before);
        }
    });
    let culprit = CULPRIT.with(|c| c.take());
    assert_eq!(
        ours, 0,
        "kestrel allocated {ours} times in 20 steps; first:\n{culprit}"
    );
    assert!(!env.is_done() && obs.time > 0.5);
    // rapier's own: about the same number every step (a foot touching down may add a
    // contact manifold), nothing that grows with the episode.
    println!("rapier's allocations per control step: {per_step:?}");
    assert!(engine > 0, "the engine's allocations were seen");
    let (low, high) = (per_step.iter().min(), per_step.iter().max());
    assert!(
        high.zip(low).is_some_and(|(h, l)| h - l <= 4),
        "allocations per step vary: {per_step:?}"
    );
}
