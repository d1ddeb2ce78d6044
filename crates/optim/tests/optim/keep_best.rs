//! A search that cannot end worse than it began: under `fixed` seeding backtracking never
//! accepts a step that makes the objective worse, the first step is scaled to the
//! objective, and a run ends with the best iterate it evaluated, chosen on the selection
//! set under `common` and `independent` seeding; all of it bit-identical on any thread
//! count and across a checkpoint and resume.

use kestrel_optim::prelude::*;
use kestrel_optim::testing::NoisyQuadratic;
use kestrel_optim::{Basis, Chosen, Keep, is_held_out_seed};

/// Steep in x (weight 2), shallow in y.
fn quadratic() -> NoisyQuadratic {
    NoisyQuadratic::new(vec![1.0, -1.0], vec![2.0, 0.5], 0.3)
}

/// Fixed steps of 0.6 times the gradient overshoot x's optimum by 1.4 times the distance
/// to it, so every step makes the objective worse: the step rule alone diverges.
fn overshooting(seeding: Seeding) -> SearchConfig {
    SearchConfig {
        method: Method::Central,
        seeding,
        iterations: 12,
        episodes: 4,
        eps: 0.01,
        step_rule: StepRule::Fixed,
        step_size: Some(0.6),
        seed: 5,
        ..SearchConfig::default()
    }
}

fn run(config: &SearchConfig, threads: usize) -> Search {
    let eval = LocalEvaluator::new(threads).unwrap();
    let mut search = Search::new(config.clone(), ParamSpace::unit(2), vec![0.0, 0.0]).unwrap();
    search
        .run(&eval, &quadratic(), |_, _| Control::Continue)
        .unwrap();
    search
}

fn chosen(search: &Search) -> Chosen {
    search
        .chosen(&LocalEvaluator::new(2).unwrap(), &quadratic())
        .unwrap()
}

fn objectives(search: &Search) -> Vec<f64> {
    search.history().iter().map(|r| r.objective).collect()
}

#[test]
fn backtracking_never_accepts_a_worse_step_under_fixed_seeding() {
    let plain = run(&overshooting(Seeding::Fixed), 1);
    let h = objectives(&plain);
    assert!(h.windows(2).all(|w| w[1] < w[0]), "diverges: {h:?}");

    let config = SearchConfig {
        backtracks: 6,
        ..overshooting(Seeding::Fixed)
    };
    let search = run(&config, 1);
    let h = objectives(&search);
    assert!(h.windows(2).all(|w| w[1] >= w[0]), "{h:?}");
    assert!(h[11] > h[0] + 1.0, "and it climbs: {h:?}");
    let halved: u32 = search.history().iter().map(|r| r.halvings).sum();
    assert!(halved >= 3, "the overshooting steps were halved: {halved}");
    // The known score of the accepted point is the next iteration's objective, so that
    // iteration did not score its center again: central differences cost 2n points per
    // iteration, plus one point per try.
    let tries: u64 = search
        .history()
        .iter()
        .map(|r| u64::from(r.halvings) + 1)
        .sum();
    let center = 4; // iteration 0 scores its center once
    assert_eq!(
        search.state().counts.rollouts,
        12 * 4 * 4 + 4 * tries + center
    );
    // The last accepted point's score is known and is what the choice reports.
    let c = chosen(&search);
    assert_eq!(c.iterate.iteration, 12);
    assert_eq!(c.counts.rollouts, 0);
    assert_eq!(Some(c.iterate.objective), search.state().objective);
}

#[test]
fn a_fixed_seeding_run_ends_with_its_best_iterate() {
    // A normalised step of 0.5 overshoots the optimum and then oscillates around it: the
    // best point is some earlier iterate, not the last.
    let config = SearchConfig {
        step_rule: StepRule::Normalised,
        step_size: Some(0.5),
        ..overshooting(Seeding::Fixed)
    };
    let search = run(&config, 2);
    let c = chosen(&search);
    assert_eq!((c.keep, c.basis), (Keep::Best, Some(Basis::Search)));
    let h = objectives(&search);
    let eval = LocalEvaluator::new(1).unwrap();
    let fixed = search
        .seeds()
        .scenario_plan(Seeding::Fixed, 12, 1, 4)
        .seeds_for(0)
        .to_vec();
    let last = eval
        .evaluate(&quadratic(), &search.state().theta, &fixed)
        .unwrap()
        .mean_return;
    let best = h.iter().copied().chain([last]).fold(f64::MIN, f64::max);
    assert_eq!(c.iterate.objective, best);
    assert!(c.iterate.objective >= h[0], "never below the start");
    let at = h.iter().position(|&v| v == best).map_or(12, |i| i as u64);
    assert_eq!(c.iterate.iteration, at);
    assert!(
        at < 12,
        "the oscillation's best is not its last point: {h:?}"
    );
    // The chosen parameters score their objective on the search's scenarios.
    let rescored = eval
        .evaluate(&quadratic(), &c.iterate.theta, &fixed)
        .unwrap();
    assert_eq!(rescored.mean_return, c.iterate.objective);
}

#[test]
fn under_common_seeding_the_best_is_chosen_on_a_selection_set_the_search_never_saw() {
    let config = SearchConfig {
        step_rule: StepRule::Normalised,
        step_size: Some(0.5),
        selection_episodes: Some(6),
        ..overshooting(Seeding::Common)
    };
    let search = run(&config, 2);
    let c = chosen(&search);
    assert_eq!((c.basis, c.episodes), (Some(Basis::Selection), 6));
    let set = search.seeds().selection_seeds(6);
    assert!(
        set.iter().all(|&s| is_held_out_seed(s)),
        "not a search seed"
    );
    let held_out = search.seeds().held_out_seeds(1000);
    assert!(set.iter().all(|s| !held_out.contains(s)));
    let eval = LocalEvaluator::new(1).unwrap();
    let score = |theta: &[f64]| {
        eval.evaluate(&quadratic(), theta, &set)
            .unwrap()
            .mean_return
    };
    assert_eq!(c.iterate.objective, score(&c.iterate.theta));
    assert!(c.iterate.objective >= score(&search.state().theta));
    assert!(c.iterate.objective >= score(&[0.0, 0.0]));
    // Scoring every iterate on the selection set costs its episodes per iteration.
    let plain = run(
        &SearchConfig {
            keep: Keep::Last,
            ..config.clone()
        },
        2,
    );
    let extra = search.state().counts.rollouts - plain.state().counts.rollouts;
    assert_eq!(extra, 12 * 6);
    assert_eq!(plain.state().theta, search.state().theta, "same path");
    let last = chosen(&plain);
    assert_eq!((last.keep, last.basis), (Keep::Last, None));
    assert_eq!(last.iterate.theta, plain.state().theta);
    assert!(last.iterate.objective.is_nan() && last.counts.rollouts == 0);
}

#[test]
fn the_first_step_is_scaled_to_the_objective() {
    // From 30 away the fixed rule's first step promises about 4 times the whole cost.
    let far = NoisyQuadratic::new(vec![30.0, -30.0], vec![2.0, 0.5], 0.0);
    let eval = LocalEvaluator::new(1).unwrap();
    let first = |gain: Option<f64>| {
        let config = SearchConfig {
            iterations: 2,
            step_size: Some(0.5),
            first_step_gain: gain,
            ..overshooting(Seeding::Fixed)
        };
        let mut search = Search::new(config, ParamSpace::unit(2), vec![0.0, 0.0]).unwrap();
        search.run(&eval, &far, |_, _| Control::Continue).unwrap();
        search.history().to_vec()
    };
    let plain = first(None);
    let scaled = first(Some(0.5));
    assert_eq!(plain[0].step_scale, 1.0);
    let s = scaled[0].step_scale;
    assert!(s > 0.05 && s < 0.5, "{s}");
    // The step's predicted gain g . dx = 0.5 |g|^2 s is half the cost of -(2 + 0.5) 900.
    let g = plain[0].gradient_norm;
    let predicted = 0.5 * g * g * s;
    assert!(
        (predicted / (0.5 * 2250.0) - 1.0).abs() < 1e-6,
        "{predicted}"
    );
    assert!((scaled[0].step_norm / plain[0].step_norm - s).abs() < 1e-9);
    // Every later step keeps the factor; a near objective is not scaled at all.
    assert_eq!(scaled[1].step_scale, s);
    let near = SearchConfig {
        first_step_gain: Some(0.5),
        step_rule: StepRule::Normalised,
        step_size: Some(0.01),
        ..overshooting(Seeding::Fixed)
    };
    assert_eq!(run(&near, 1).history()[0].step_scale, 1.0);
}

/// Everything the new mechanisms decide, with every bit.
fn fingerprint(search: &Search) -> String {
    let c = chosen(search);
    let history: Vec<_> = search
        .history()
        .iter()
        .map(|r| (r.objective.to_bits(), r.step_norm.to_bits(), r.halvings))
        .collect();
    format!(
        "{}\n{history:?}\n{:?} {} {:?}",
        serde_json::to_string(search.state()).unwrap(),
        c.iterate
            .theta
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>(),
        c.iterate.iteration,
        c.iterate.objective.to_bits()
    )
}

fn guarded(method: Method, seeding: Seeding) -> SearchConfig {
    SearchConfig {
        method,
        backtracks: 3,
        first_step_gain: Some(0.5),
        step_rule: StepRule::Adam,
        step_size: Some(0.3),
        sigma: if method == Method::LrAction { 0.3 } else { 0.1 },
        perturbations: (method == Method::LrAction).then_some(4),
        iterations: 6,
        ..overshooting(seeding)
    }
}

#[test]
fn backtracking_and_selection_are_bit_identical_on_any_thread_count() {
    for method in Method::ALL {
        for seeding in Seeding::ALL {
            let config = guarded(method, seeding);
            let one = fingerprint(&run(&config, 1));
            assert_eq!(one, fingerprint(&run(&config, 3)), "{method}/{seeding}");
        }
    }
}

#[test]
fn the_best_iterate_and_step_scale_survive_a_checkpoint_and_resume() {
    let eval = LocalEvaluator::new(2).unwrap();
    for method in [Method::Central, Method::KohlStone, Method::LrAction] {
        for seeding in Seeding::ALL {
            let config = guarded(method, seeding);
            let straight = run(&config, 2);
            let mut first =
                Search::new(config.clone(), ParamSpace::unit(2), vec![0.0, 0.0]).unwrap();
            first
                .run(&eval, &quadratic(), |record, _| {
                    if record.iteration == 2 {
                        Control::Stop
                    } else {
                        Control::Continue
                    }
                })
                .unwrap();
            assert!(first.state().best.is_some(), "{method}/{seeding}");
            let json = serde_json::to_string(first.state()).unwrap();
            let state: SearchState = serde_json::from_str(&json).unwrap();
            let mut resumed = Search::resume(config, ParamSpace::unit(2), state).unwrap();
            resumed
                .run(&eval, &quadratic(), |_, _| Control::Continue)
                .unwrap();
            // The resumed search's own history starts at iteration 3: compare the state and
            // the choice, which depend on the whole run.
            let tail = |s: &Search| {
                let c = chosen(s);
                (serde_json::to_string(s.state()).unwrap(), c.iterate)
            };
            assert_eq!(tail(&straight), tail(&resumed), "{method}/{seeding}");
        }
    }
}

#[test]
fn the_new_keys_parse_and_bad_values_name_their_key() {
    let config: SearchConfig = toml::from_str(
        r#"
        keep = "last"
        selection_episodes = 6
        backtracks = 4
        first_step_gain = 0.5
        "#,
    )
    .unwrap();
    assert_eq!(config.keep, Keep::Last);
    assert_eq!(config.selection_episodes(), 6);
    config.validate().unwrap();
    let defaults = SearchConfig::default();
    assert_eq!(defaults.keep, Keep::Best);
    assert_eq!(defaults.selection_episodes(), defaults.episodes);
    assert_eq!((defaults.backtracks, defaults.first_step_gain), (0, None));
    for (bad, key) in [
        ("selection_episodes = 0", "selection_episodes"),
        ("backtracks = 31", "backtracks"),
        ("first_step_gain = 0.0", "first_step_gain"),
        ("first_step_gain = -1.0", "first_step_gain"),
    ] {
        let c: SearchConfig = toml::from_str(bad).unwrap();
        let e = c.validate().unwrap_err();
        assert_eq!(e.key, key, "{bad}");
    }
    assert!(toml::from_str::<SearchConfig>("keep = \"first\"").is_err());
}
