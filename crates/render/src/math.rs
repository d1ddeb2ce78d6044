//! The few vector and quaternion operations the renderer needs, on plain arrays in the
//! scene's z-up display frame (the scene's own representation: poses as x, y, z, qw, qx,
//! qy, qz).

pub type V3 = [f32; 3];

pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale(a: V3, s: f32) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn length(a: V3) -> f32 {
    dot(a, a).sqrt()
}

/// `a` scaled to unit length (a zero vector stays zero rather than becoming NaN).
pub fn normalize(a: V3) -> V3 {
    let l = length(a);
    if l > 0.0 { scale(a, 1.0 / l) } else { a }
}

/// `v` rotated by the unit quaternion `q` = (w, x, y, z).
pub fn rotate(q: [f32; 4], v: V3) -> V3 {
    let u = [q[1], q[2], q[3]];
    let t = scale(cross(u, v), 2.0);
    add(add(v, scale(t, q[0])), cross(u, t))
}

/// `v` from a frame at `pose` (x, y, z, qw, qx, qy, qz) into its parent frame.
pub fn pose_apply(pose: &[f32; 7], v: V3) -> V3 {
    add(
        rotate([pose[3], pose[4], pose[5], pose[6]], v),
        [pose[0], pose[1], pose[2]],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_about_z_takes_x_to_y() {
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let y = rotate([h, 0.0, 0.0, h], [1.0, 0.0, 0.0]);
        assert!(length(sub(y, [0.0, 1.0, 0.0])) < 1e-6, "{y:?}");
        let moved = pose_apply(&[1.0, 2.0, 3.0, h, 0.0, 0.0, h], [1.0, 0.0, 0.0]);
        assert!(length(sub(moved, [1.0, 3.0, 3.0])) < 1e-6, "{moved:?}");
    }
}
