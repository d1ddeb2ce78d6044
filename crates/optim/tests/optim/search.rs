//! The search loop: it improves objectives, it is bit-identical for any thread count, and a
//! checkpointed run resumes to exactly the uninterrupted result.

use kestrel_optim::prelude::*;
use kestrel_optim::testing::{LinearQuadratic, NoisyQuadratic};
use kestrel_optim::{Finish, Keep, is_held_out_seed};
use std::collections::HashSet;

fn quadratic() -> NoisyQuadratic {
    NoisyQuadratic::new(vec![1.0, -1.0, 0.5, 2.0], vec![1.0, 2.0, 0.5, 1.0], 0.3)
}

fn quadratic_space() -> ParamSpace {
    ParamSpace::new(vec![1.0, 0.5, 1.0, 2.0]).unwrap()
}

fn config(method: Method, seeding: Seeding) -> SearchConfig {
    SearchConfig {
        method,
        seeding,
        iterations: 40,
        episodes: 4,
        eps: 0.1,
        sigma: if method == Method::LrAction { 0.3 } else { 0.1 },
        seed: 11,
        ..SearchConfig::default()
    }
}

#[test]
fn every_method_improves_a_noisy_quadratic_on_held_out_seeds() {
    let q = quadratic();
    let eval = LocalEvaluator::new(2).unwrap();
    let best = q.expected_return(&[1.0, -1.0, 0.5, 2.0]);
    for method in Method::ALL {
        for seeding in Seeding::ALL {
            let mut search =
                Search::new(config(method, seeding), quadratic_space(), vec![0.0; 4]).unwrap();
            let held_out = search.seeds().held_out_seeds(400);
            let initial = eval
                .evaluate(&q, &search.state().theta, &held_out)
                .unwrap()
                .mean_return;
            assert_eq!(
                search.run(&eval, &q, |_, _| Control::Continue).unwrap(),
                Finish::Completed
            );
            let last = eval
                .evaluate(&q, &search.state().theta, &held_out)
                .unwrap()
                .mean_return;
            let remaining = (best - last) / (best - initial);
            assert!(
                // Fresh scenarios for every rollout drown finite differences in noise
                // (the lecture's point); shared scenarios do far better.
                remaining
                    < if seeding == Seeding::Independent {
                        0.5
                    } else {
                        0.05
                    },
                "{method}/{seeding}: held-out return {initial} -> {last} (best {best})"
            );
            assert_eq!(search.history().len(), 40);
            assert!(search.history().iter().all(|r| r.objective.is_finite()));
        }
    }
}

#[test]
fn kohl_stone_climbs_a_concave_objective_monotonically_on_average() {
    let q = quadratic();
    let eval = LocalEvaluator::new(2).unwrap();
    let config = SearchConfig {
        step_size: Some(1.0),
        iterations: 60,
        ..config(Method::KohlStone, Seeding::Common)
    };
    let mut search = Search::new(config, quadratic_space(), vec![0.0; 4]).unwrap();
    search.run(&eval, &q, |_, _| Control::Continue).unwrap();
    let h = search.history();
    let first: f64 = h[..10].iter().map(|r| r.objective).sum::<f64>() / 10.0;
    let last: f64 = h[50..].iter().map(|r| r.objective).sum::<f64>() / 10.0;
    assert!(last > first + 1.0, "{first} -> {last}");
    // eta = 1 in units of eps = 0.1: every step is 0.1 scale units long (unless at rest).
    assert!(h.iter().all(|r| r.step_norm < 0.1 + 1e-12));
}

#[test]
fn every_step_rule_converges() {
    let q = quadratic();
    let eval = LocalEvaluator::new(1).unwrap();
    for (rule, size) in [
        (StepRule::Fixed, 0.1),
        (StepRule::Normalised, 0.1),
        (StepRule::Adam, 0.1),
    ] {
        let config = SearchConfig {
            step_rule: rule,
            step_size: Some(size),
            iterations: 80,
            ..config(Method::Central, Seeding::Common)
        };
        let mut search = Search::new(config, quadratic_space(), vec![0.0; 4]).unwrap();
        search.run(&eval, &q, |_, _| Control::Continue).unwrap();
        let gap =
            q.expected_return(&[1.0, -1.0, 0.5, 2.0]) - q.expected_return(&search.state().theta);
        assert!(
            gap < 0.1,
            "{rule:?}: gap {gap} at {:?}",
            search.state().theta
        );
    }
}

#[test]
fn a_shrinking_step_settles_closer_to_the_optimum_than_a_constant_one() {
    let q = quadratic();
    let eval = LocalEvaluator::new(2).unwrap();
    let optimum = [1.0, -1.0, 0.5, 2.0];
    // Kohl & Stone's normalised step is as long at the optimum as far from it: a long one
    // reaches the optimum quickly and then circles it at its own length.
    let gap = |final_step_fraction: f64| {
        let config = SearchConfig {
            step_size: Some(6.0),
            iterations: 60,
            final_step_fraction,
            keep: Keep::Last,
            ..config(Method::KohlStone, Seeding::Common)
        };
        let mut search = Search::new(config, quadratic_space(), vec![0.0; 4]).unwrap();
        search.run(&eval, &q, |_, _| Control::Continue).unwrap();
        let h = search.history();
        let (first, last) = (h[0].step_scale, h[59].step_scale);
        assert!((first - 1.0).abs() < 1e-12 && (last - final_step_fraction).abs() < 1e-12);
        q.expected_return(&optimum) - q.expected_return(&search.state().theta)
    };
    let (constant, shrinking) = (gap(1.0), gap(0.05));
    assert!(
        shrinking < 0.25 * constant,
        "gap to the optimum: constant step {constant}, shrinking {shrinking}"
    );
}

fn run_to_json<O: Objective>(
    objective: &O,
    config: &SearchConfig,
    space: &ParamSpace,
    threads: usize,
) -> String {
    let eval = LocalEvaluator::new(threads).unwrap();
    let mut search = Search::new(config.clone(), space.clone(), vec![0.2, 0.1, 0.0]).unwrap();
    search
        .run(&eval, objective, |_, _| Control::Continue)
        .unwrap();
    let history: Vec<_> = search
        .history()
        .iter()
        .map(|r| {
            (
                r.objective.to_bits(),
                r.gradient_norm.to_bits(),
                r.step_norm.to_bits(),
                r.rollouts,
            )
        })
        .collect();
    format!(
        "{}\n{history:?}",
        serde_json::to_string(search.state()).unwrap()
    )
}

#[test]
fn results_are_bit_identical_for_any_thread_count() {
    let lq = LinearQuadratic;
    let space = ParamSpace::new(vec![0.5, 0.5, 0.2]).unwrap();
    for method in Method::ALL {
        for seeding in Seeding::ALL {
            let config = SearchConfig {
                iterations: 4,
                step_rule: StepRule::Adam,
                ..config(method, seeding)
            };
            let one = run_to_json(&lq, &config, &space, 1);
            assert_eq!(
                one,
                run_to_json(&lq, &config, &space, 2),
                "{method}/{seeding}"
            );
            assert_eq!(
                one,
                run_to_json(&lq, &config, &space, 4),
                "{method}/{seeding}"
            );
        }
    }
}

#[test]
fn a_resumed_checkpoint_ends_byte_identical_to_an_uninterrupted_run() {
    let lq = LinearQuadratic;
    let space = ParamSpace::new(vec![0.5, 0.5, 0.2])
        .unwrap()
        .with_bounds(vec![0.0, 0.0, -1.0], vec![2.0, 2.0, 1.0])
        .unwrap();
    let eval = LocalEvaluator::new(2).unwrap();
    for method in Method::ALL {
        let config = SearchConfig {
            iterations: 8,
            step_rule: StepRule::Adam,
            ..config(method, Seeding::Independent)
        };
        let mut straight = Search::new(config.clone(), space.clone(), vec![0.2, 0.1, 0.0]).unwrap();
        straight.run(&eval, &lq, |_, _| Control::Continue).unwrap();

        let mut first = Search::new(config.clone(), space.clone(), vec![0.2, 0.1, 0.0]).unwrap();
        let finish = first
            .run(&eval, &lq, |record, _| {
                if record.iteration == 2 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            })
            .unwrap();
        assert_eq!(finish, Finish::Stopped);
        assert_eq!(first.state().iteration, 3);
        let checkpoint = serde_json::to_string(first.state()).unwrap();
        let state: SearchState = serde_json::from_str(&checkpoint).unwrap();
        let mut resumed = Search::resume(config, space.clone(), state).unwrap();
        resumed.run(&eval, &lq, |_, _| Control::Continue).unwrap();
        assert_eq!(
            serde_json::to_string(straight.state()).unwrap(),
            serde_json::to_string(resumed.state()).unwrap(),
            "{method}"
        );
        assert_eq!(
            straight.state().counts.rollouts,
            straight.history()[7].rollouts
        );
    }
}

#[test]
fn lr_action_needs_an_exploring_objective() {
    struct Plain;
    impl Objective for Plain {
        fn dim(&self) -> usize {
            1
        }
        fn rollout(&self, p: &[f64], _: u64) -> Rollout {
            Rollout::completed(-p[0] * p[0], 1)
        }
    }
    let eval = LocalEvaluator::new(1).unwrap();
    let mut search = Search::new(
        config(Method::LrAction, Seeding::Common),
        ParamSpace::unit(1),
        vec![1.0],
    )
    .unwrap();
    let err = search.step(&eval, &Plain).unwrap_err();
    assert_eq!(err, OptimError::NotExploring);
    assert!(err.to_string().contains("lr-action"));
}

#[test]
fn diverged_and_terminated_rollouts_are_counted() {
    struct Fragile;
    impl Objective for Fragile {
        fn dim(&self) -> usize {
            1
        }
        fn rollout(&self, p: &[f64], seed: u64) -> Rollout {
            let status = match seed % 3 {
                0 => RolloutStatus::Diverged,
                1 => RolloutStatus::Terminated,
                _ => RolloutStatus::Completed,
            };
            Rollout::new(-p[0] * p[0], status, 10)
        }
    }
    let eval = LocalEvaluator::new(2).unwrap();
    let config = SearchConfig {
        iterations: 5,
        episodes: 30,
        seeding: Seeding::Independent,
        ..SearchConfig::default()
    };
    let mut search = Search::new(config, ParamSpace::unit(1), vec![1.0]).unwrap();
    search
        .run(&eval, &Fragile, |_, _| Control::Continue)
        .unwrap();
    let counts = search.state().counts;
    // Centre, two sides and the selection set's (keep = "best"), 30 episodes each, for 5
    // iterations.
    assert_eq!(counts.rollouts, 5 * 4 * 30);
    assert_eq!(counts.steps, counts.rollouts * 10);
    let d: u64 = search.history().iter().map(|r| r.diverged).sum();
    let t: u64 = search.history().iter().map(|r| r.terminated).sum();
    assert_eq!((d, t), (counts.diverged, counts.terminated));
    assert!(d > 50 && t > 50, "{d} {t}");
}

#[test]
fn seeding_plans_share_and_separate_scenarios_as_documented() {
    let seeds = SeedStreams::new(3);
    let common = seeds.scenario_plan(Seeding::Common, 4, 10, 5);
    assert_eq!(common.seeds_for(0), common.seeds_for(9));
    assert_ne!(
        common.seeds_for(0),
        seeds.scenario_plan(Seeding::Common, 5, 10, 5).seeds_for(0)
    );
    let independent = seeds.scenario_plan(Seeding::Independent, 4, 10, 5);
    let all: HashSet<u64> = (0..10)
        .flat_map(|p| independent.seeds_for(p).to_vec())
        .collect();
    assert_eq!(all.len(), 50);
    let fixed = seeds.scenario_plan(Seeding::Fixed, 0, 10, 5);
    assert_eq!(
        fixed.seeds_for(3),
        seeds.scenario_plan(Seeding::Fixed, 99, 2, 5).seeds_for(1)
    );
    // A plan is a pure function of (master, iteration): no running state.
    assert_eq!(
        independent,
        SeedStreams::new(3).scenario_plan(Seeding::Independent, 4, 10, 5)
    );
}

#[test]
fn held_out_seeds_are_never_search_seeds() {
    let held_out: HashSet<u64> = SeedStreams::new(0)
        .held_out_seeds(5000)
        .into_iter()
        .collect();
    assert_eq!(held_out.len(), 5000);
    assert!(held_out.iter().all(|&s| is_held_out_seed(s)));
    for master in 0..5 {
        let seeds = SeedStreams::new(master);
        for seeding in Seeding::ALL {
            for iteration in 0..20 {
                let plan = seeds.scenario_plan(seeding, iteration, 30, 8);
                for p in 0..30 {
                    for s in plan.seeds_for(p) {
                        assert!(!is_held_out_seed(*s));
                        assert!(!held_out.contains(s));
                    }
                }
            }
        }
    }
}

#[test]
// Test code is exempt from the 80-line rule: one claim, checked key by key.
#[allow(clippy::too_many_lines)]
fn config_keys_defaults_and_errors() {
    let config: SearchConfig = toml::from_str(
        r#"
        method = "lr-parameter"
        seeding = "fixed"
        iterations = 7
        episodes = 3
        eps = 0.02
        step_rule = "adam"
        step_size = 0.05
        perturbations = 6
        sigma = 0.2
        seed = 9
        adam_beta1 = 0.8
        adam_beta2 = 0.99
        adam_epsilon = 1e-6
        "#,
    )
    .unwrap();
    assert_eq!(config.method, Method::LrParameter);
    assert_eq!(config.seeding, Seeding::Fixed);
    assert_eq!(config.step_rule, StepRule::Adam);
    assert_eq!(config.perturbations(12), 6);
    config.validate_for(12).unwrap();

    for (name, method) in [
        ("forward", Method::Forward),
        ("central", Method::Central),
        ("regression", Method::Regression),
        ("lr-action", Method::LrAction),
        ("lr-parameter", Method::LrParameter),
        ("kohl-stone", Method::KohlStone),
    ] {
        let c: SearchConfig = toml::from_str(&format!("method = \"{name}\"")).unwrap();
        assert_eq!(c.method, method);
        assert_eq!(method.name(), name);
    }
    for name in ["independent", "common", "fixed"] {
        let c: SearchConfig = toml::from_str(&format!("seeding = \"{name}\"")).unwrap();
        assert_eq!(c.seeding.name(), name);
    }
    for name in ["fixed", "normalised", "adam"] {
        let c: SearchConfig = toml::from_str(&format!("step_rule = \"{name}\"")).unwrap();
        assert_eq!(c.step_rule.name(), name);
    }

    let unknown = toml::from_str::<SearchConfig>("epsilon = 0.1")
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("epsilon"), "{unknown}");
    let bad_method = toml::from_str::<SearchConfig>("method = \"reinforce\"")
        .unwrap_err()
        .to_string();
    assert!(bad_method.contains("lr-action"), "{bad_method}");

    let zero_eps = SearchConfig {
        eps: 0.0,
        ..SearchConfig::default()
    };
    assert_eq!(
        zero_eps.validate().unwrap_err().to_string(),
        "key `eps` must be > 0 (got 0)"
    );
    for fraction in [0.0, 1.5, f64::NAN] {
        let growing = SearchConfig {
            final_step_fraction: fraction,
            ..SearchConfig::default()
        };
        assert!(
            growing
                .validate()
                .unwrap_err()
                .to_string()
                .starts_with("key `final_step_fraction` must be in (0, 1]"),
            "{fraction}"
        );
    }
    for start in [-0.1, 1.0] {
        let late = SearchConfig {
            step_decay_start: start,
            ..SearchConfig::default()
        };
        assert_eq!(
            late.validate().unwrap_err().to_string(),
            format!("key `step_decay_start` must be in [0, 1) (got {start})")
        );
    }
    let few = SearchConfig {
        method: Method::Regression,
        perturbations: Some(3),
        ..SearchConfig::default()
    };
    let err = Search::new(few, ParamSpace::unit(12), vec![0.0; 12])
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("key `search.perturbations` must be at least the parameter count 12"),
        "{err}"
    );
    let beta = SearchConfig {
        adam_beta2: 1.0,
        ..SearchConfig::default()
    };
    assert!(
        beta.validate()
            .unwrap_err()
            .to_string()
            .starts_with("key `adam_beta2`")
    );
    let outside = Search::new(
        SearchConfig::default(),
        ParamSpace::unit(1)
            .with_bounds(vec![0.0], vec![1.0])
            .unwrap(),
        vec![2.0],
    )
    .unwrap_err();
    assert!(
        outside.to_string().contains("initial parameters[0]"),
        "{outside}"
    );
}
