//! Your own objective, searched by kestrel-optim.
//!
//! kestrel-optim searches anything that maps parameters and a scenario seed to a return.
//! Here: the two gains of a PD controller for a noisy mass-spring system written in a few
//! lines, tuned with fixed-seed (PEGASUS) central differences and checked on held-out
//! scenarios.
//!
//!     cargo run --release --example own_objective

use kestrel::optim::prelude::*;

/// A unit mass on a spring, pushed by random forces; the controller must hold it at 0.
struct MassSpring;

impl Objective for MassSpring {
    fn dim(&self) -> usize {
        2
    }

    fn rollout(&self, gains: &[f64], seed: u64) -> Rollout {
        let (kp, kd) = (gains[0], gains[1]);
        let mut rng = ScenarioRng::new(seed);
        let (mut x, mut v, dt) = (1.0, 0.0, 0.01);
        let mut cost = 0.0;
        for _ in 0..500 {
            let u = (-kp * x - kd * v).clamp(-20.0, 20.0);
            let push = 2.0 * rng.normal();
            v += (-4.0 * x + u + push) * dt;
            x += v * dt;
            cost += (x * x + 0.001 * u * u) * dt;
        }
        Rollout::completed(-cost, 500)
    }
}

fn main() -> Result<(), OptimError> {
    let config = SearchConfig {
        method: Method::Central,
        seeding: Seeding::Fixed,
        iterations: 60,
        episodes: 8,
        step_rule: StepRule::Adam,
        step_size: Some(0.3),
        ..SearchConfig::default()
    };
    let space = ParamSpace::new(vec![5.0, 1.0])?.with_bounds(vec![0.0, 0.0], vec![100.0, 20.0])?;
    let mut search = Search::new(config, space, vec![1.0, 0.1])?;
    let evaluator = LocalEvaluator::new(2)?;
    search.run(&evaluator, &MassSpring, |record, state| {
        if record.iteration % 10 == 9 {
            println!(
                "iteration {:>3}: return {:8.4}  kp {:6.2}  kd {:5.2}",
                record.iteration + 1,
                record.objective,
                state.theta[0],
                state.theta[1]
            );
        }
        Control::Continue
    })?;
    let held_out = search.seeds().held_out_seeds(50);
    let before = evaluator.evaluate(&MassSpring, &[1.0, 0.1], &held_out)?;
    let after = evaluator.evaluate(&MassSpring, &search.state().theta, &held_out)?;
    println!(
        "held-out mean return: {:.4} -> {:.4}",
        before.mean_return, after.mean_return
    );
    Ok(())
}
