//! The parameter space: per-parameter scales and optional bounds.

use crate::OptimError;
use serde::{Deserialize, Serialize};

/// Per-parameter scales and bounds supplied by the task, and the parameters it holds fixed.
///
/// Perturbation sizes (`eps`, `sigma` of `lr-parameter`) and step sizes act in units of the
/// scale: parameter `j` is perturbed by `eps * scale[j]`. Tasks whose parameters span orders
/// of magnitude (hover gains from 0.02 to 0.4; gait lengths in metres next to periods in
/// seconds) need this, or one `eps` is too big for some parameters and too small for others.
///
/// ```
/// use kestrel_optim::ParamSpace;
/// let space = ParamSpace::new(vec![0.1, 2.0])
///     .unwrap()
///     .with_bounds(vec![0.0, f64::NEG_INFINITY], vec![1.0, f64::INFINITY])
///     .unwrap();
/// let mut theta = vec![1.5, -3.0];
/// space.clamp(&mut theta);
/// assert_eq!(theta, vec![1.0, -3.0]);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamSpace {
    scale: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl ParamSpace {
    /// Unit scales, no bounds.
    pub fn unit(dim: usize) -> Self {
        Self {
            scale: vec![1.0; dim],
            lower: vec![f64::NEG_INFINITY; dim],
            upper: vec![f64::INFINITY; dim],
        }
    }

    /// The given scales (each finite and > 0), no bounds.
    pub fn new(scale: Vec<f64>) -> Result<Self, OptimError> {
        if let Some(j) = scale.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(OptimError::invalid(
                format!("scale[{j}]"),
                format!("must be finite and > 0 (got {})", scale[j]),
            ));
        }
        let dim = scale.len();
        Ok(Self {
            scale,
            lower: vec![f64::NEG_INFINITY; dim],
            upper: vec![f64::INFINITY; dim],
        })
    }

    /// Add bounds (use infinities for unbounded sides); `lower[j] < upper[j]` is required.
    pub fn with_bounds(mut self, lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, OptimError> {
        for (what, v) in [("lower bounds", &lower), ("upper bounds", &upper)] {
            if v.len() != self.dim() {
                return Err(OptimError::Dimension {
                    what: what.into(),
                    got: v.len(),
                    dim: self.dim(),
                });
            }
        }
        for j in 0..self.dim() {
            if lower[j].is_nan() || upper[j].is_nan() || lower[j] >= upper[j] {
                return Err(OptimError::invalid(
                    format!("bounds[{j}]"),
                    format!(
                        "must have lower < upper (got {} and {})",
                        lower[j], upper[j]
                    ),
                ));
            }
        }
        self.lower = lower;
        self.upper = upper;
        Ok(self)
    }

    /// Hold parameter `j` at `value` (within its bounds): it is never perturbed and never
    /// stepped, and the estimators spend no rollouts on it. For a parameter that has no
    /// effect on the task at hand (a two-joint leg's lateral locus offset), so that the search
    /// does not estimate a gradient of noise for it.
    pub fn with_fixed(mut self, j: usize, value: f64) -> Result<Self, OptimError> {
        if j >= self.dim() {
            return Err(OptimError::Dimension {
                what: "the fixed parameter's index".into(),
                got: j,
                dim: self.dim(),
            });
        }
        if !value.is_finite() || value < self.lower[j] || value > self.upper[j] {
            return Err(OptimError::invalid(
                format!("fixed[{j}]"),
                format!(
                    "must be finite and within [{}, {}] (got {value})",
                    self.lower[j], self.upper[j]
                ),
            ));
        }
        self.lower[j] = value;
        self.upper[j] = value;
        Ok(self)
    }

    /// Whether parameter `j` is held fixed ([`with_fixed`](Self::with_fixed)).
    pub fn is_fixed(&self, j: usize) -> bool {
        self.lower[j] == self.upper[j]
    }

    /// Parameter count.
    pub fn dim(&self) -> usize {
        self.scale.len()
    }

    /// Per-parameter scales.
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// Lower bounds (`-inf` where unbounded).
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds (`+inf` where unbounded).
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// Parameter `j` clamped into its bounds.
    pub fn clamp_coord(&self, j: usize, value: f64) -> f64 {
        value.clamp(self.lower[j], self.upper[j])
    }

    /// Clamp every parameter into its bounds.
    pub fn clamp(&self, theta: &mut [f64]) {
        for (j, v) in theta.iter_mut().enumerate() {
            *v = self.clamp_coord(j, *v);
        }
    }

    /// Check that `theta` has the right length and lies within the bounds.
    pub fn check(&self, what: &str, theta: &[f64]) -> Result<(), OptimError> {
        if theta.len() != self.dim() {
            return Err(OptimError::Dimension {
                what: what.into(),
                got: theta.len(),
                dim: self.dim(),
            });
        }
        for (j, v) in theta.iter().enumerate() {
            if !v.is_finite() || *v < self.lower[j] || *v > self.upper[j] {
                return Err(OptimError::invalid(
                    format!("{what}[{j}]"),
                    format!(
                        "must be finite and within [{}, {}] (got {v})",
                        self.lower[j], self.upper[j]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Gradient in natural units to gradient in scale units (`g[j] * scale[j]`).
    pub fn to_scaled(&self, gradient: &[f64]) -> Vec<f64> {
        gradient
            .iter()
            .zip(&self.scale)
            .map(|(g, s)| g * s)
            .collect()
    }
}
