//! Leg inverse kinematics from whatever leg chain the URDF gives.
//!
//! Damped least squares on the chain's own joint origins and axes ([`LegChain`]), within the
//! joint limits, warm-started from the previous solution (a gait's targets move a little each
//! step, so one or two iterations usually suffice), with restarts from a few fixed postures
//! when the warm start stalls. It needs nothing robot-specific: no link lengths, no knee
//! direction.

use kestrel_sim::urdf::LegChain;
use rapier3d::math::{Real, Vector};

/// Settings of the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    /// Stop once the foot is this close to the target, m.
    pub tolerance_m: Real,
    /// Iterations per start.
    pub max_iterations: usize,
    /// Damping of the least-squares step, m (larger: steadier near singularities).
    pub damping_m: Real,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            tolerance_m: 1e-4,
            max_iterations: 60,
            damping_m: 0.005,
        }
    }
}

/// A solution: joint angles and how far the foot ends from the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// Joint angles, rad, within the limits.
    pub q: [Real; 3],
    /// Remaining foot position error, m.
    pub error_m: Real,
}

/// The inverse kinematics of one leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegIk {
    chain: LegChain,
    settings: IkSettings,
}

fn solve3(a: [[Real; 3]; 3], b: Vector) -> Option<Vector> {
    // Cramer's rule on a symmetric positive definite 3x3: cheap and allocation-free.
    let m = rapier3d::math::Matrix::from_cols(
        Vector::new(a[0][0], a[1][0], a[2][0]),
        Vector::new(a[0][1], a[1][1], a[2][1]),
        Vector::new(a[0][2], a[1][2], a[2][2]),
    );
    let det = m.determinant();
    if det.abs() < 1e-18 || !det.is_finite() {
        return None;
    }
    Some(m.inverse() * b)
}

impl LegIk {
    /// IK for `chain` with default settings.
    pub fn new(chain: LegChain) -> Self {
        Self::with_settings(chain, IkSettings::default())
    }

    /// IK for `chain` with the given settings.
    pub fn with_settings(chain: LegChain, settings: IkSettings) -> Self {
        Self { chain, settings }
    }

    /// The chain.
    pub fn chain(&self) -> &LegChain {
        &self.chain
    }

    /// Iterate from `start`; returns the best configuration reached.
    fn descend(&self, target: Vector, start: [Real; 3]) -> IkSolution {
        let mut q = self.chain.clamp(start);
        let lambda2 = self.settings.damping_m * self.settings.damping_m;
        let mut best = IkSolution {
            q,
            error_m: Real::INFINITY,
        };
        for _ in 0..self.settings.max_iterations {
            let (foot, mut cols) = self.chain.foot_jacobian(q);
            // A locked joint (an absent abduction) takes no share of the step: the others
            // then solve exactly in the plane they move the foot in.
            for (k, col) in cols.iter_mut().enumerate() {
                if self.chain.is_locked(k) {
                    *col = Vector::ZERO;
                }
            }
            let e = target - foot;
            let err = e.length();
            if err < best.error_m {
                best = IkSolution { q, error_m: err };
            }
            if err < self.settings.tolerance_m || !err.is_finite() {
                break;
            }
            // dq = J^T (J J^T + lambda^2 I)^-1 e
            let mut jjt = [[0.0; 3]; 3];
            for (r, row) in jjt.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = (0..3).map(|k| cols[k][r] * cols[k][c]).sum::<Real>();
                }
                row[r] += lambda2;
            }
            let Some(y) = solve3(jjt, e) else { break };
            let mut next = q;
            for k in 0..3 {
                next[k] += cols[k].dot(y);
            }
            q = self.chain.clamp(next);
        }
        best
    }

    /// Joint angles putting the foot at `target` (base frame), starting from `warm`.
    pub fn solve(&self, target: Vector, warm: [Real; 3]) -> IkSolution {
        let first = self.descend(target, warm);
        if first.error_m < self.settings.tolerance_m * 10.0 {
            return first;
        }
        // Restarts: the limits' midpoints, and the warm start with each joint re-centred.
        let mid = |k: usize| 0.5 * (self.chain.limits[k][0] + self.chain.limits[k][1]);
        let starts = [
            [mid(0), mid(1), mid(2)],
            [0.0, 0.0, mid(2)],
            [warm[0], warm[1], mid(2)],
            [0.0, 0.0, 0.0],
        ];
        let mut best = first;
        for s in starts {
            let sol = self.descend(target, s);
            if sol.error_m < best.error_m {
                best = sol;
            }
            if best.error_m < self.settings.tolerance_m * 10.0 {
                break;
            }
        }
        best
    }
}
