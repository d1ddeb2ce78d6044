//! Unit quaternions and 3-vectors over any [`Scalar`]: what the generic airborne step needs
//! of rotations, written out so that dual numbers flow through them.

use crate::autodiff::Scalar;

/// A 3-vector.
pub type Vec3<S> = [S; 3];

/// A rotation quaternion `w + x i + y j + z k` (kept at unit norm by its users).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat<S> {
    /// Scalar part.
    pub w: S,
    /// Vector part, x.
    pub x: S,
    /// Vector part, y.
    pub y: S,
    /// Vector part, z.
    pub z: S,
}

pub(crate) fn add<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale<S: Scalar>(a: Vec3<S>, k: f64) -> Vec3<S> {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn scale_by<S: Scalar>(a: Vec3<S>, k: S) -> Vec3<S> {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(crate) fn dot<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `m v` for a constant 3x3 matrix (row-major).
pub(crate) fn mat_vec<S: Scalar>(m: &[[f64; 3]; 3], v: Vec3<S>) -> Vec3<S> {
    std::array::from_fn(|i| v[0] * m[i][0] + v[1] * m[i][1] + v[2] * m[i][2])
}

impl<S: Scalar> Quat<S> {
    /// The identity rotation.
    pub fn identity() -> Self {
        Self {
            w: S::constant(1.0),
            x: S::constant(0.0),
            y: S::constant(0.0),
            z: S::constant(0.0),
        }
    }

    /// The vector part.
    pub fn vector(&self) -> Vec3<S> {
        [self.x, self.y, self.z]
    }

    /// The inverse of a unit quaternion.
    pub fn conjugate(&self) -> Self {
        Self {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// `v` rotated: `v + 2 w (u x v) + 2 u x (u x v)` with `u` the vector part.
    pub fn rotate(&self, v: Vec3<S>) -> Vec3<S> {
        let u = self.vector();
        let t = scale(cross(u, v), 2.0);
        add(add(v, scale_by(t, self.w)), cross(u, t))
    }

    /// The Hamilton product `self * o` (first `o`, then `self`).
    pub fn mul(&self, o: &Self) -> Self {
        Self {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    /// Scaled to unit norm.
    pub fn normalize(&self) -> Self {
        let n = (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt();
        Self {
            w: self.w / n,
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
        }
    }

    /// The rotation by the rotation vector `v` (axis times angle).
    ///
    /// Below a tiny angle the Taylor series of `sin(a/2)/a` and `cos(a/2)` in `a^2` is used:
    /// it has the exact value and derivative at `v = 0`, where `|v|` itself has none.
    pub fn from_rotation_vector(v: Vec3<S>) -> Self {
        let a2 = dot(v, v);
        let (half_sin_over_a, half_cos) = if a2.re() < 1e-12 {
            (-a2 * (1.0 / 48.0) + 0.5, -a2 * 0.125 + 1.0)
        } else {
            let a = a2.sqrt();
            let half = a * 0.5;
            (half.sin() / a, half.cos())
        };
        let [x, y, z] = scale_by(v, half_sin_over_a);
        Self {
            w: half_cos,
            x,
            y,
            z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn rotation_and_product_agree_with_nalgebra() {
        let a = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let b = UnitQuaternion::from_euler_angles(-0.5, 0.4, 0.2);
        let ours = |q: &UnitQuaternion<f64>| Quat {
            w: q.w,
            x: q.i,
            y: q.j,
            z: q.k,
        };
        let v = Vector3::new(1.0, -2.0, 0.5);
        let rotated = ours(&a).rotate([v.x, v.y, v.z]);
        let expected = a * v;
        for i in 0..3 {
            assert!((rotated[i] - expected[i]).abs() < 1e-14);
        }
        let product = ours(&a).mul(&ours(&b));
        assert!((product.w - (a * b).w).abs() < 1e-14);
        assert!((product.z - (a * b).k).abs() < 1e-14);
        let rv = Vector3::new(0.02, -0.01, 0.03);
        let exp = Quat::from_rotation_vector([rv.x, rv.y, rv.z]);
        let expected = UnitQuaternion::from_scaled_axis(rv);
        assert!((exp.w - expected.w).abs() < 1e-15 && (exp.y - expected.j).abs() < 1e-15);
        let tiny = Quat::from_rotation_vector([1e-8, 0.0, 0.0]);
        assert!((tiny.x - 0.5e-8).abs() < 1e-20 && tiny.w == 1.0);
    }
}
