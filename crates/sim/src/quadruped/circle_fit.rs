//! A least-squares circle through points in the plane (Kåsa's method), from running sums:
//! how tightly a turning gait's torso path curves, measured over a whole episode without
//! storing the path.
//!
//! Kåsa's fit minimises sum (x^2 + y^2 + D x + E y + F)^2 over D, E, F, a linear problem
//! (three normal equations in nine sums), instead of the geometric distance: on points
//! spread round an arc, as a trot's path is, the two agree to the noise, and the sums make
//! it O(1) in memory per episode. Points are taken relative to the first, so the sums stay
//! of the path's size whatever the world position.

/// A circle in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre, m.
    pub centre: [f64; 2],
    /// Radius, m.
    pub radius: f64,
}

/// Running sums for a least-squares circle fit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CircleFit {
    origin: Option<[f64; 2]>,
    n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
    sxz: f64,
    syz: f64,
    sz: f64,
}

impl CircleFit {
    /// Adds the point (`x`, `y`).
    pub fn add(&mut self, x: f64, y: f64) {
        let [x0, y0] = *self.origin.get_or_insert([x, y]);
        let (x, y) = (x - x0, y - y0);
        let z = x * x + y * y;
        self.n += 1.0;
        self.sx += x;
        self.sy += y;
        self.sxx += x * x;
        self.syy += y * y;
        self.sxy += x * y;
        self.sxz += x * z;
        self.syz += y * z;
        self.sz += z;
    }

    /// The least-squares circle, or `None` when the points do not fix one (fewer than
    /// three, or all on a line to rounding: a straight path).
    pub fn circle(&self) -> Option<Circle> {
        let [x0, y0] = self.origin?;
        let a = [
            [self.sxx, self.sxy, self.sx],
            [self.sxy, self.syy, self.sy],
            [self.sx, self.sy, self.n],
        ];
        let b = [-self.sxz, -self.syz, -self.sz];
        let det = det3(&a);
        // Relative to the diagonal's product: collinear points leave the matrix singular up
        // to rounding, which no absolute threshold catches at every path size.
        let scale = (self.sxx * self.syy * self.n).abs();
        if self.n < 3.0 || det.is_nan() || det.abs() <= 1e-12 * scale {
            return None;
        }
        let solve = |column: usize| {
            let mut m = a;
            for (row, value) in m.iter_mut().zip(b) {
                row[column] = value;
            }
            det3(&m) / det
        };
        let (d, e, f) = (solve(0), solve(1), solve(2));
        let (cx, cy) = (-d / 2.0, -e / 2.0);
        let r2 = cx * cx + cy * cy - f;
        (r2 > 0.0 && r2.is_finite()).then(|| Circle {
            centre: [cx + x0, cy + y0],
            radius: r2.sqrt(),
        })
    }

    /// The fitted circle's curvature, 1 / radius, 1/m; 0 when no circle is fixed.
    pub fn curvature_per_m(&self) -> f64 {
        self.circle().map_or(0.0, |c| 1.0 / c.radius)
    }
}

/// The determinant of a 3 x 3 matrix.
fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points on an arc of `sweep` rad of the circle about (`cx`, `cy`) of radius `r`,
    /// each moved radially by `wobble` times a fixed alternating pattern.
    fn arc(cx: f64, cy: f64, r: f64, sweep: f64, n: usize, wobble: f64) -> CircleFit {
        let mut fit = CircleFit::default();
        for k in 0..n {
            let a = 0.3 + sweep * k as f64 / (n - 1) as f64;
            let rr = r + wobble * if k % 2 == 0 { 1.0 } else { -1.0 };
            fit.add(cx + rr * a.cos(), cy + rr * a.sin());
        }
        fit
    }

    #[test]
    fn points_on_a_known_circle_give_its_centre_and_radius() {
        let c = arc(12.0, -7.5, 0.4, std::f64::consts::TAU, 200, 0.0)
            .circle()
            .unwrap();
        assert!((c.radius - 0.4).abs() < 1e-9, "{c:?}");
        assert!((c.centre[0] - 12.0).abs() < 1e-9 && (c.centre[1] + 7.5).abs() < 1e-9);
    }

    #[test]
    fn a_short_wobbling_arc_still_gives_the_radius() {
        // 1.5 rad of a 0.4 m circle (a 3 s search episode at 0.5 rad/s) with 5 mm of sway.
        let fit = arc(0.0, 0.4, 0.4, 1.5, 300, 0.005);
        let c = fit.circle().unwrap();
        assert!((c.radius - 0.4).abs() < 0.01, "{c:?}");
        assert!((fit.curvature_per_m() - 2.5).abs() < 0.07);
    }

    #[test]
    fn a_straight_path_or_too_few_points_fix_no_circle() {
        let mut line = CircleFit::default();
        for k in 0..100 {
            line.add(1.0 + 0.03 * f64::from(k), 2.0 + 0.01 * f64::from(k));
        }
        assert_eq!(line.circle(), None);
        assert_eq!(line.curvature_per_m(), 0.0);
        let mut two = CircleFit::default();
        two.add(0.0, 0.0);
        two.add(1.0, 0.5);
        assert_eq!(two.circle(), None);
        assert_eq!(CircleFit::default().circle(), None);
    }

    #[test]
    fn a_gentle_curve_gives_a_large_radius() {
        let c = arc(0.0, 50.0, 50.0, 0.05, 100, 0.0).circle().unwrap();
        assert!((c.radius - 50.0).abs() < 1e-3, "{c:?}");
    }
}
