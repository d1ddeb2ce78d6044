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
