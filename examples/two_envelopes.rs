//! The lecture's opening puzzle, as a worked example of a stochastic policy.
//!
//! Two envelopes hold different unknown amounts. You may open one, see its amount `x`, and
//! then keep it or switch. Without any assumption on how the amounts were chosen, can you do
//! better in expectation than picking at random?
//!
//! Yes, with a *randomised* threshold: draw `T` from any distribution with positive density
//! everywhere, switch when `x < T`. For amounts `a < b` the expected payoff is
//! `(a + b) / 2 + (b - a) / 2 * P(a < T < b)`, strictly above random choice's `(a + b) / 2`
//! for every pair, because `P(a < T < b) > 0`. A fixed threshold only helps pairs that
//! straddle it; the randomness is what makes the guarantee hold for all.
//!
//! Part 1 shows the formula on several pairs. Part 2 lets kestrel-optim's action-space
//! likelihood-ratio search (`lr-action`) tune the threshold distribution (log T ~ N(mu, s^2),
//! mu searched) for one particular way of choosing the amounts, and checks the result against
//! the exact optimum. Run with `cargo run --release --example two_envelopes`.

use kestrel_optim::prelude::*;

/// Standard normal CDF via the complementary error function (Numerical Recipes' `erfcc`,
/// fractional error below 1.2e-7 everywhere).
fn normal_cdf(z: f64) -> f64 {
    let x = -z / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * x.abs());
    let poly = -x * x - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    0.5 * if x >= 0.0 { erfc } else { 2.0 - erfc }
}

/// P(a < T < b) for log T ~ N(mu, s^2). Above the median it is taken as a difference of
/// upper tails, which keeps its precision when both are tiny (1 - cdf would cancel).
fn straddle(a: f64, b: f64, mu: f64, s: f64) -> f64 {
    let (za, zb) = ((a.ln() - mu) / s, (b.ln() - mu) / s);
    if za > 0.0 {
        normal_cdf(-za) - normal_cdf(-zb)
    } else {
        normal_cdf(zb) - normal_cdf(za)
    }
}

/// Exact expected payoff of the randomised-threshold policy on amounts `a < b`.
fn payoff(a: f64, b: f64, mu: f64, s: f64) -> f64 {
    0.5 * (a + b) + 0.5 * (b - a) * straddle(a, b, mu, s)
}

/// The amounts of part 2: the smaller one log-uniform on [1, 1000], the other twice it.
const LOG_MAX: f64 = 6.907_755_278_982_137; // ln 1000

/// Exact expected payoff over that amount distribution (midpoint rule in log x).
fn expected_payoff(mu: f64, s: f64) -> f64 {
    let n = 20_000;
    (0..n)
        .map(|i| {
            let x = (LOG_MAX * (i as f64 + 0.5) / n as f64).exp();
            payoff(x, 2.0 * x, mu, s)
        })
        .sum::<f64>()
        / n as f64
}

/// Expected payoff of picking at random: 1.5 E[x].
fn random_choice_payoff() -> f64 {
    1.5 * (1000.0 - 1.0) / LOG_MAX
}

/// One game per scenario: the amounts and which envelope is opened come from the scenario
/// seed; the policy's parameter is `mu`, the location of log T. Returns are scaled to
/// thousands so that the search's numbers read easily.
struct Envelopes;

impl Envelopes {
    fn game(seed: u64) -> (f64, f64) {
        let mut rng = ScenarioRng::new(seed);
        let small = (LOG_MAX * rng.uniform()).exp();
        let pair = (small, 2.0 * small);
        if rng.uniform() < 0.5 {
            pair
        } else {
            (pair.1, pair.0)
        }
    }

    fn play(seen: f64, other: f64, log_threshold: f64) -> f64 {
        let kept = if seen.ln() < log_threshold {
            other
        } else {
            seen
        };
        kept / 1000.0
    }
}

impl Objective for Envelopes {
    fn dim(&self) -> usize {
        1
    }

    /// The deterministic policy: threshold exactly exp(mu).
    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        let (seen, other) = Self::game(scenario_seed);
        Rollout::completed(Self::play(seen, other, params[0]), 1)
    }

    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        Some(self)
    }
}

impl ExploringObjective for Envelopes {
    /// The stochastic policy: log T = mu + sigma xi. Its score for mu is xi / sigma.
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    ) {
        out.clear(1);
        let (seen, other) = Self::game(scenario_seed);
        let xi = ScenarioRng::new(exploration_seed).normal();
        let reward = Self::play(seen, other, params[0] + sigma * xi);
        out.push_step(reward, &[xi / sigma]);
    }
}

fn main() -> Result<(), OptimError> {
    randomised_threshold_beats_random_choice();
    tune_the_threshold()
}

/// Part 1: on every pair of amounts, the randomised threshold's exact gain is positive.
fn randomised_threshold_beats_random_choice() {
    println!("Part 1: a randomised threshold beats random choice on every pair");
    println!("(log T ~ N(0, 2^2): switch when the amount seen is below T)\n");
    println!(
        "{:>10} {:>10} {:>16} {:>18} {:>12} {:>14}",
        "a", "b", "random choice", "random threshold", "gain", "fixed T = 1"
    );
    let (mu, s) = (0.0, 2.0);
    for (a, b) in [
        (1.0, 2.0),
        (0.5, 0.6),
        (10.0, 20.0),
        (100.0, 100.01),
        (0.001, 1000.0),
        (1e6, 2e6),
    ] {
        let random = 0.5 * (a + b);
        let randomised = payoff(a, b, mu, s);
        // A fixed threshold at 1 only helps pairs with a < 1 < b.
        let fixed = if a < 1.0 && b > 1.0 { b } else { random };
        let gain = 0.5 * (b - a) * straddle(a, b, mu, s);
        println!("{a:>10} {b:>10} {random:>16.6} {randomised:>18.6} {gain:>12.3e} {fixed:>14.6}");
        assert!(
            gain > 0.0,
            "the randomised threshold must win on ({a}, {b})"
        );
    }
    println!("\nThe gain, (b - a)/2 * P(a < T < b), is positive for every a < b: no assumption");
    println!("on the amounts is needed. It can be tiny for pairs far from T's mass.\n");
}

/// Part 2: the threshold distribution's mean tuned by likelihood-ratio search, against the
/// exact optimum.
fn tune_the_threshold() -> Result<(), OptimError> {
    println!("Part 2: tuning the threshold distribution by likelihood-ratio search");
    println!("(amounts: x log-uniform on [1, 1000] and 2x; log T ~ N(mu, 1))\n");
    let sigma = 1.0;
    let config = SearchConfig {
        method: Method::LrAction,
        // Each scenario (a pair of amounts) is explored several times, and the baseline of
        // each exploration is the others' payoff on the same pair: that removes the huge
        // spread of the amounts themselves from the estimate.
        seeding: Seeding::Common,
        iterations: 200,
        episodes: 400,
        perturbations: Some(4),
        sigma,
        step_rule: StepRule::Adam,
        step_size: Some(0.05),
        seed: 2009,
        ..SearchConfig::default()
    };
    let initial = 0.0;
    let mut search = Search::new(config, ParamSpace::unit(1), vec![initial])?;
    let eval = LocalEvaluator::new(2)?;
    search.run(&eval, &Envelopes, |record, state| {
        if record.iteration % 40 == 39 {
            println!(
                "  iteration {:>3}: mu = {:.3}, exact expected payoff {:.2}",
                record.iteration + 1,
                state.theta[0],
                expected_payoff(state.theta[0], sigma)
            );
        }
        Control::Continue
    })?;
    let tuned = search.state().theta[0];

    // The exact optimum over mu, by a fine grid on the exact formula.
    let (best_mu, best) = (0..=1000)
        .map(|i| {
            let mu = 10.0 * i as f64 / 1000.0;
            (mu, expected_payoff(mu, sigma))
        })
        .fold(
            (0.0, f64::NEG_INFINITY),
            |acc, x| if x.1 > acc.1 { x } else { acc },
        );
    let random = random_choice_payoff();
    let start = expected_payoff(initial, sigma);
    let end = expected_payoff(tuned, sigma);
    println!();
    println!("  random choice:            {random:.2}");
    println!("  threshold, mu = {initial:.2}:      {start:.2}");
    println!("  threshold, tuned mu = {tuned:.2}: {end:.2}");
    println!("  exact optimum, mu = {best_mu:.2}:  {best:.2}");
    println!("  rollouts used: {}", search.state().counts.rollouts);
    assert!(start > random && end > start);
    assert!(
        best - end < 0.02 * (best - random),
        "the search should reach the optimum"
    );
    Ok(())
}
