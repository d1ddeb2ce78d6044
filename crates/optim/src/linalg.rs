//! The little linear algebra the estimators need.

/// Least-squares solution of `a x ~= b` for a row-major `m x n` matrix `a` (`m >= n`), by
/// Householder QR (better conditioned than the normal equations). Components along
/// directions the data do not determine (a pivot below `1e-12` of the largest) are set to 0.
///
/// ```
/// use kestrel_optim::linalg::least_squares;
/// // y = 2 x0 - x1, exactly.
/// let a = [1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
/// let b = [2.0, -1.0, 1.0];
/// let x = least_squares(&a, 3, 2, &b);
/// assert!((x[0] - 2.0).abs() < 1e-12 && (x[1] + 1.0).abs() < 1e-12);
/// ```
///
/// # Panics
/// If `m < n` or the slices have the wrong lengths.
pub fn least_squares(a: &[f64], m: usize, n: usize, b: &[f64]) -> Vec<f64> {
    assert!(
        m >= n,
        "least squares needs at least as many rows as unknowns"
    );
    assert_eq!(a.len(), m * n);
    assert_eq!(b.len(), m);
    let mut r = a.to_vec();
    let mut y = b.to_vec();
    let mut diag = vec![0.0; n];
    for k in 0..n {
        // Householder reflection zeroing column k below the diagonal.
        let norm = (k..m).map(|i| r[i * n + k].powi(2)).sum::<f64>().sqrt();
        if norm == 0.0 {
            diag[k] = 0.0;
            continue;
        }
        let alpha = if r[k * n + k] > 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = (k..m).map(|i| r[i * n + k]).collect();
        v[0] -= alpha;
        let vnorm2: f64 = v.iter().map(|x| x * x).sum();
        if vnorm2 > 0.0 {
            for j in k..n {
                let dot: f64 = (k..m).map(|i| v[i - k] * r[i * n + j]).sum();
                let f = 2.0 * dot / vnorm2;
                for i in k..m {
                    r[i * n + j] -= f * v[i - k];
                }
            }
            let dot: f64 = (k..m).map(|i| v[i - k] * y[i]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in k..m {
                y[i] -= f * v[i - k];
            }
        }
        diag[k] = r[k * n + k];
    }
    let largest = diag.iter().fold(0.0f64, |acc, d| acc.max(d.abs()));
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        if diag[k].abs() <= 1e-12 * largest || largest == 0.0 {
            continue;
        }
        let s: f64 = (k + 1..n).map(|j| r[k * n + j] * x[j]).sum();
        x[k] = (y[k] - s) / diag[k];
    }
    x
}

/// Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Cosine of the angle between `a` and `b` (0 when either is zero).
pub fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let (na, nb) = (norm(a), norm(b));
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / (na * nb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ScenarioRng;

    #[test]
    fn least_squares_recovers_exact_solutions_of_random_overdetermined_systems() {
        let mut rng = ScenarioRng::new(1);
        for (m, n) in [(1, 1), (3, 3), (7, 3), (30, 12)] {
            let a: Vec<f64> = (0..m * n).map(|_| rng.normal()).collect();
            let x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let b: Vec<f64> = (0..m)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let got = least_squares(&a, m, n, &b);
            for j in 0..n {
                assert!((got[j] - x[j]).abs() < 1e-9, "{m}x{n}: {got:?} vs {x:?}");
            }
        }
    }

    #[test]
    fn least_squares_minimises_the_residual_and_tolerates_rank_deficiency() {
        // Fit a constant to 1, 2, 3, 6: the mean.
        let x = least_squares(&[1.0; 4], 4, 1, &[1.0, 2.0, 3.0, 6.0]);
        assert!((x[0] - 3.0).abs() < 1e-12);
        // A column of zeros: that unknown is undetermined and left at 0.
        let x = least_squares(&[1.0, 0.0, 2.0, 0.0], 2, 2, &[1.0, 2.0]);
        assert!((x[0] - 1.0).abs() < 1e-12 && x[1] == 0.0);
    }

    #[test]
    fn cosine_of_parallel_opposite_and_zero_vectors() {
        assert!((cosine(&[1.0, 2.0], &[2.0, 4.0]) - 1.0).abs() < 1e-15);
        assert!((cosine(&[1.0, 2.0], &[-1.0, -2.0]) + 1.0).abs() < 1e-15);
        assert_eq!(cosine(&[0.0, 0.0], &[1.0, 0.0]), 0.0);
    }
}
