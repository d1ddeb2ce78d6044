//! Scalars for code that is written once and evaluated either as plain `f64` or as
//! forward-mode dual numbers (value plus one derivative lane per parameter).
//!
//! The hover's airborne step and its controllers are written over [`Scalar`]; evaluated in
//! [`Dual`] they carry `d(value)/d(theta_j)` alongside every value, which is the lecture's
//! RTRL recursion (`ds_t/dtheta` from `ds_{t-1}/dtheta`) done by the chain rule at each
//! arithmetic operation.
//!
//! Where a function is not differentiable (a clip, a branch), the dual takes the derivative
//! of the branch the value is on: a clipped value has derivative 0, an unclipped one passes
//! its derivative through.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A number the generic code can compute with: `f64` itself, or a [`Dual`].
pub trait Scalar:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign<f64>
{
    /// A value with zero derivative.
    fn constant(value: f64) -> Self;
    /// The value (the real part).
    fn re(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// Clamped into `[lo, hi]`; where the value is clamped the derivative is 0.
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// At least `lo`; where the value is raised to it the derivative is 0.
    fn max_of(self, lo: f64) -> Self;
}

impl Scalar for f64 {
    fn constant(value: f64) -> Self {
        value
    }
    fn re(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    fn max_of(self, lo: f64) -> Self {
        f64::max(self, lo)
    }
}

/// A value and its derivatives with respect to `N` parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub re: f64,
    /// `d re / d theta_j`, one lane per parameter.
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The parameter with index `lane`: value `value`, derivative 1 in its own lane.
    pub fn variable(value: f64, lane: usize) -> Self {
        let mut eps = [0.0; N];
        eps[lane] = 1.0;
        Self { re: value, eps }
    }

    /// `self` scaled in value and derivatives: the chain rule's common step.
    fn chain(re: f64, slope: f64, of: &Self) -> Self {
        Self {
            re,
            eps: of.eps.map(|d| d * slope),
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            re: self.re + o.re,
            eps: std::array::from_fn(|j| self.eps[j] + o.eps[j]),
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            re: self.re - o.re,
            eps: std::array::from_fn(|j| self.eps[j] - o.eps[j]),
        }
    }
}

// The product and quotient rules mix operations by design.
#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            re: self.re * o.re,
            eps: std::array::from_fn(|j| self.eps[j] * o.re + o.eps[j] * self.re),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        // The value exactly as f64 division gives it.
        let re = self.re / o.re;
        Self {
            re,
            eps: std::array::from_fn(|j| (self.eps[j] - re * o.eps[j]) / o.re),
        }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            re: -self.re,
            eps: self.eps.map(|d| -d),
        }
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    fn add(self, o: f64) -> Self {
        Self {
            re: self.re + o,
            eps: self.eps,
        }
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    fn sub(self, o: f64) -> Self {
        Self {
            re: self.re - o,
            eps: self.eps,
        }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    fn mul(self, o: f64) -> Self {
        Self::chain(self.re * o, o, &self)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    fn div(self, o: f64) -> Self {
        Self {
            re: self.re / o,
            eps: self.eps.map(|d| d / o),
        }
    }
}

impl<const N: usize> AddAssign for Dual<N> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const N: usize> SubAssign for Dual<N> {
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<const N: usize> MulAssign<f64> for Dual<N> {
    fn mul_assign(&mut self, o: f64) {
        *self = *self * o;
    }
}

impl<const N: usize> Scalar for Dual<N> {
    fn constant(value: f64) -> Self {
        Self {
            re: value,
            eps: [0.0; N],
        }
    }
    fn re(self) -> f64 {
        self.re
    }
    fn sqrt(self) -> Self {
        let re = self.re.sqrt();
        Self::chain(re, 0.5 / re, &self)
    }
    fn sin(self) -> Self {
        Self::chain(self.re.sin(), self.re.cos(), &self)
    }
    fn cos(self) -> Self {
        Self::chain(self.re.cos(), -self.re.sin(), &self)
    }
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        let r2 = self.re * self.re + x.re * x.re;
        Self {
            re: self.re.atan2(x.re),
            eps: std::array::from_fn(|j| (x.re * self.eps[j] - self.re * x.eps[j]) / r2),
        }
    }
    fn clamp(self, lo: f64, hi: f64) -> Self {
        if self.re < lo {
            Self::constant(lo)
        } else if self.re > hi {
            Self::constant(hi)
        } else {
            self
        }
    }
    fn max_of(self, lo: f64) -> Self {
        if self.re < lo {
            Self::constant(lo)
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function written once over `Scalar`: `sin(x y) / sqrt(1 + x^2) + atan2(y, x)`.
    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sin() / (x * x + 1.0).sqrt() + y.atan2(x)
    }

    #[test]
    fn dual_derivatives_match_the_closed_form() {
        let (x0, y0) = (0.7, -1.3);
        let value = f(Dual::<2>::variable(x0, 0), Dual::<2>::variable(y0, 1));
        assert_eq!(
            value.re,
            f(x0, y0),
            "the value is the f64 evaluation, bit for bit"
        );
        let s = (1.0 + x0 * x0).sqrt();
        let r2 = x0 * x0 + y0 * y0;
        let dx = y0 * (x0 * y0).cos() / s - (x0 * y0).sin() * x0 / (s * s * s) - y0 / r2;
        let dy = x0 * (x0 * y0).cos() / s + x0 / r2;
        assert!(
            (value.eps[0] - dx).abs() < 1e-14,
            "{} vs {dx}",
            value.eps[0]
        );
        assert!(
            (value.eps[1] - dy).abs() < 1e-14,
            "{} vs {dy}",
            value.eps[1]
        );
    }

    #[test]
    fn a_clamped_value_has_no_derivative_and_an_unclamped_one_keeps_it() {
        let x = Dual::<1>::variable(2.0, 0) * 3.0;
        assert_eq!(x.clamp(-1.0, 1.0), Dual::constant(1.0));
        assert_eq!(x.clamp(-10.0, 10.0).eps, [3.0]);
        assert_eq!((-x).max_of(0.0), Dual::constant(0.0));
    }
}
