//! Objectives with gradients known in closed form, for testing estimators and searches (the
//! crate's own tests, doc examples, and a task author's sanity checks).

use crate::{Differentiable, ExploredRollout, ExploringObjective, Objective, Rollout, ScenarioRng};
use std::ops::{Add, Mul, Neg, Sub};

/// A weighted quadratic whose optimum each scenario shifts at random, plus additive noise:
/// `U(theta, s) = -sum_j w_j (theta_j - opt_j - noise d_j(s))^2 + noise e(s)` with
/// `d, e ~ N(0, 1)`. Its expected return is `-sum_j w_j (theta_j - opt_j)^2 - noise^2 sum w`,
/// its gradient `-2 w (theta - opt)`.
///
/// As an [`ExploringObjective`] it is a one-step bandit: the action is `u = theta + sigma xi`
/// and the reward `U(u, s)`, whose expectation has the same gradient.
#[derive(Clone, Debug, PartialEq)]
pub struct NoisyQuadratic {
    optimum: Vec<f64>,
    weights: Vec<f64>,
    noise: f64,
}

impl NoisyQuadratic {
    /// Optimum, per-coordinate weights (> 0) and noise level.
    pub fn new(optimum: Vec<f64>, weights: Vec<f64>, noise: f64) -> Self {
        assert_eq!(optimum.len(), weights.len());
        Self {
            optimum,
            weights,
            noise,
        }
    }

    fn value(&self, x: &[f64], seed: u64) -> f64 {
        let mut rng = ScenarioRng::new(seed);
        let mut u = 0.0;
        for ((xj, w), opt) in x.iter().zip(&self.weights).zip(&self.optimum) {
            let d = rng.normal();
            u -= w * (xj - opt - self.noise * d).powi(2);
        }
        u + self.noise * rng.normal()
    }

    /// Expected return at `theta`.
    pub fn expected_return(&self, theta: &[f64]) -> f64 {
        let spread: f64 = self.weights.iter().sum::<f64>() * self.noise * self.noise;
        -(0..theta.len())
            .map(|j| self.weights[j] * (theta[j] - self.optimum[j]).powi(2))
            .sum::<f64>()
            - spread
    }

    /// Exact gradient of the expected return.
    pub fn gradient(&self, theta: &[f64]) -> Vec<f64> {
        (0..theta.len())
            .map(|j| -2.0 * self.weights[j] * (theta[j] - self.optimum[j]))
            .collect()
    }
}

impl Objective for NoisyQuadratic {
    fn dim(&self) -> usize {
        self.optimum.len()
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        Rollout::completed(self.value(params, scenario_seed), 1)
    }

    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        Some(self)
    }

    fn as_differentiable(&self) -> Option<&dyn Differentiable> {
        Some(self)
    }
}

/// Each scenario's gradient in closed form: `-2 w_j (theta_j - opt_j - noise d_j(s))`.
impl Differentiable for NoisyQuadratic {
    fn gradient(&self, params: &[f64], scenario_seed: u64, out: &mut [f64]) -> Rollout {
        let mut rng = ScenarioRng::new(scenario_seed);
        for (j, g) in out.iter_mut().enumerate() {
            let d = rng.normal();
            *g = -2.0 * self.weights[j] * (params[j] - self.optimum[j] - self.noise * d);
        }
        self.rollout(params, scenario_seed)
    }
}

impl ExploringObjective for NoisyQuadratic {
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    ) {
        let n = params.len();
        out.clear(n);
        let mut rng = ScenarioRng::new(exploration_seed);
        let mut u = Vec::with_capacity(n);
        let mut score = Vec::with_capacity(n);
        for &p in params {
            let xi = rng.normal();
            u.push(p + sigma * xi);
            score.push(xi / sigma);
        }
        out.push_step(self.value(&u, scenario_seed), &score);
    }
}

/// The numbers the linear-quadratic objective is computed in: `f64`, or a dual number
/// carrying the derivative with respect to the three parameters (forward-mode
/// differentiation, exact to rounding).
trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    fn constant(v: f64) -> Self;
}

impl Scalar for f64 {
    fn constant(v: f64) -> Self {
        v
    }
}

#[derive(Clone, Copy, Debug)]
struct Dual {
    v: f64,
    d: [f64; 3],
}

impl Dual {
    fn variable(v: f64, j: usize) -> Self {
        let mut d = [0.0; 3];
        d[j] = 1.0;
        Self { v, d }
    }
}

impl Scalar for Dual {
    fn constant(v: f64) -> Self {
        Self { v, d: [0.0; 3] }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: std::array::from_fn(|j| self.d[j] + o.d[j]),
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: std::array::from_fn(|j| self.d[j] - o.d[j]),
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    // The product rule: (a + a' e)(b + b' e) = ab + (a' b + a b') e.
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: std::array::from_fn(|j| self.d[j] * o.v + self.v * o.d[j]),
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            d: self.d.map(|x| -x),
        }
    }
}

/// A noisy double integrator under linear feedback, with a quadratic cost: the lecture's
/// "stochastic, known dynamics" case small enough to solve exactly.
///
/// State `x = (position, velocity)`, `x_{t+1} = A x_t + B u_t + d + w_t` with
/// `A = [[1, 0.1], [0, 1]]`, `B = (0, 0.1)`, a constant drift `d = (0, 0.02)`,
/// `w_t ~ N(0, 0.05^2 I)`, `x_0 ~ N((1, 0), 0.3^2 I)`; policy
/// `u = -theta_0 x_pos - theta_1 x_vel + theta_2`; reward `-(|x_t|^2 + 0.1 u_t^2)` for
/// `t < 30`. With exploration `u = mu(x) + sigma xi` the state's mean and covariance still
/// evolve linearly, so the expected return is a closed-form recursion, differentiated here
/// exactly with dual numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearQuadratic;

const DT: f64 = 0.1;
const DRIFT: f64 = 0.02;
const NOISE: f64 = 0.05;
const X0_STD: f64 = 0.3;
const CONTROL_COST: f64 = 0.1;
const HORIZON: usize = 30;

impl LinearQuadratic {
    /// Parameter count (3).
    pub const DIM: usize = 3;

    fn expected<T: Scalar>(theta: [T; 3], sigma: f64) -> T {
        let c = T::constant;
        let (k0, k1, u0) = (theta[0], theta[1], theta[2]);
        // Closed loop: x' = F x + B u0 + d, F = A - B k^T.
        let f = [[c(1.0), c(DT)], [-(c(DT) * k0), c(1.0) - c(DT) * k1]];
        let mut mean = [c(1.0), c(0.0)];
        let mut cov = [[c(X0_STD * X0_STD), c(0.0)], [c(0.0), c(X0_STD * X0_STD)]];
        let mut total = c(0.0);
        for _ in 0..HORIZON {
            let u_mean = u0 - k0 * mean[0] - k1 * mean[1];
            let x2 = mean[0] * mean[0] + mean[1] * mean[1] + cov[0][0] + cov[1][1];
            let k_cov_k = k0 * k0 * cov[0][0] + c(2.0) * k0 * k1 * cov[0][1] + k1 * k1 * cov[1][1];
            let u2 = u_mean * u_mean + k_cov_k + c(sigma * sigma);
            total = total - x2 - c(CONTROL_COST) * u2;
            let new_mean = [
                f[0][0] * mean[0] + f[0][1] * mean[1],
                f[1][0] * mean[0] + f[1][1] * mean[1] + c(DT) * u0 + c(DRIFT),
            ];
            // F cov F^T + noise (+ exploration through B).
            let fc = [
                [
                    f[0][0] * cov[0][0] + f[0][1] * cov[1][0],
                    f[0][0] * cov[0][1] + f[0][1] * cov[1][1],
                ],
                [
                    f[1][0] * cov[0][0] + f[1][1] * cov[1][0],
                    f[1][0] * cov[0][1] + f[1][1] * cov[1][1],
                ],
            ];
            let mut nc = [[c(0.0); 2]; 2];
            for (i, row) in nc.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = fc[i][0] * f[j][0] + fc[i][1] * f[j][1];
                }
            }
            nc[0][0] = nc[0][0] + c(NOISE * NOISE);
            nc[1][1] = nc[1][1] + c(NOISE * NOISE + DT * DT * sigma * sigma);
            mean = new_mean;
            cov = nc;
        }
        total
    }

    /// One episode; `xi` supplies exploration noise (zeros for the deterministic policy).
    fn episode<T: Scalar>(
        theta: [T; 3],
        scenario_seed: u64,
        mut step: impl FnMut(usize, [T; 2]) -> f64,
    ) -> T {
        let c = T::constant;
        let mut rng = ScenarioRng::new(scenario_seed);
        let mut x = [c(1.0 + X0_STD * rng.normal()), c(X0_STD * rng.normal())];
        let mut total = c(0.0);
        for t in 0..HORIZON {
            let noise = step(t, x);
            let u = theta[2] - theta[0] * x[0] - theta[1] * x[1] + c(noise);
            total = total - (x[0] * x[0] + x[1] * x[1]) - c(CONTROL_COST) * u * u;
            let w = [NOISE * rng.normal(), NOISE * rng.normal()];
            x = [
                x[0] + c(DT) * x[1] + c(w[0]),
                x[1] + c(DT) * u + c(DRIFT + w[1]),
            ];
        }
        total
    }

    /// Exact expected return of the deterministic policy (`sigma = 0`) or of the exploring
    /// policy with action noise `sigma`.
    pub fn expected_return(&self, theta: &[f64], sigma: f64) -> f64 {
        Self::expected([theta[0], theta[1], theta[2]], sigma)
    }

    /// Exact gradient of [`expected_return`](Self::expected_return).
    pub fn gradient(&self, theta: &[f64], sigma: f64) -> Vec<f64> {
        let th = std::array::from_fn(|j| Dual::variable(theta[j], j));
        Self::expected(th, sigma).d.to_vec()
    }

    /// The exact gradient of the mean return over the given scenarios (what finite
    /// differences with these seeds fixed converge to as eps shrinks).
    pub fn pathwise_gradient(&self, theta: &[f64], seeds: &[u64]) -> Vec<f64> {
        let mut g = vec![0.0; 3];
        for &seed in seeds {
            let th = std::array::from_fn(|j| Dual::variable(theta[j], j));
            let r = Self::episode(th, seed, |_, _| 0.0);
            for (gj, dj) in g.iter_mut().zip(r.d) {
                *gj += dj / seeds.len() as f64;
            }
        }
        g
    }
}

impl Objective for LinearQuadratic {
    fn dim(&self) -> usize {
        Self::DIM
    }

    fn rollout(&self, params: &[f64], scenario_seed: u64) -> Rollout {
        let th = [params[0], params[1], params[2]];
        Rollout::completed(Self::episode(th, scenario_seed, |_, _| 0.0), HORIZON as u64)
    }

    fn as_exploring(&self) -> Option<&dyn ExploringObjective> {
        Some(self)
    }

    fn as_differentiable(&self) -> Option<&dyn Differentiable> {
        Some(self)
    }
}

/// The episode in dual numbers: its exact pathwise gradient.
impl Differentiable for LinearQuadratic {
    fn gradient(&self, params: &[f64], scenario_seed: u64, out: &mut [f64]) -> Rollout {
        let th = std::array::from_fn(|j| Dual::variable(params[j], j));
        let r = Self::episode(th, scenario_seed, |_, _| 0.0);
        out.copy_from_slice(&r.d);
        Rollout::completed(r.v, HORIZON as u64)
    }
}

impl ExploringObjective for LinearQuadratic {
    fn explore(
        &self,
        params: &[f64],
        scenario_seed: u64,
        exploration_seed: u64,
        sigma: f64,
        out: &mut ExploredRollout,
    ) {
        out.clear(Self::DIM);
        let th = [params[0], params[1], params[2]];
        let mut xi_rng = ScenarioRng::new(exploration_seed);
        let mut scores = [[0.0; 3]; HORIZON];
        let mut states = [[0.0; 2]; HORIZON];
        let mut noises = [0.0; HORIZON];
        Self::episode(th, scenario_seed, |t, x| {
            let xi = xi_rng.normal();
            // grad log N(u; mu(x), sigma^2) = (u - mu) / sigma^2 * dmu/dtheta.
            scores[t] = [-x[0] * xi / sigma, -x[1] * xi / sigma, xi / sigma];
            states[t] = x;
            noises[t] = sigma * xi;
            sigma * xi
        });
        for t in 0..HORIZON {
            let x = states[t];
            let u = th[2] - th[0] * x[0] - th[1] * x[1] + noises[t];
            let reward = -(x[0] * x[0] + x[1] * x[1]) - CONTROL_COST * u * u;
            out.push_step(reward, &scores[t]);
        }
    }
}
