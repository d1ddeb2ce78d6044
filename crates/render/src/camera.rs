//! The camera: it orbits a target it follows (the scene's first body: the torso, the
//! airframe) at a fixed azimuth and elevation, backed off to frame the robot, as the replay
//! page's camera starts.

use crate::math::{V3, add, cross, dot, normalize, scale, sub};

/// The replay page's starting view: from behind and to the right of a robot facing +x,
/// a little above it.
const AZIMUTH_RAD: f32 = -2.2;
const ELEVATION_RAD: f32 = 0.22;
/// The distance as a multiple of the robot's radius about its first body.
const DISTANCE_PER_RADIUS: f32 = 3.2;
const MIN_DISTANCE_M: f32 = 0.3;
/// Focal length as a fraction of the image's smaller side.
const FOCAL_FRACTION: f32 = 0.9;
/// Points nearer the camera than this (m, along its axis) are not drawn.
pub const NEAR_M: f32 = 0.05;

/// An orbiting camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Its distance from the target, m.
    pub distance_m: f32,
}

impl Camera {
    /// The camera that frames a robot whose farthest point is `radius_m` from its target.
    pub fn framing(radius_m: f32) -> Self {
        Self {
            distance_m: (DISTANCE_PER_RADIUS * radius_m).max(MIN_DISTANCE_M),
        }
    }

    /// The view of `target` on an image of `width` x `height` pixels.
    pub fn view(&self, target: V3, width: f32, height: f32) -> View {
        let offset = [
            ELEVATION_RAD.cos() * AZIMUTH_RAD.cos(),
            ELEVATION_RAD.cos() * AZIMUTH_RAD.sin(),
            ELEVATION_RAD.sin(),
        ];
        let eye = add(target, scale(offset, self.distance_m));
        let forward = normalize(sub(target, eye));
        let right = normalize(cross(forward, [0.0, 0.0, 1.0]));
        View {
            eye,
            forward,
            right,
            up: cross(right, forward),
            centre: [0.5 * width, 0.5 * height],
            focal_px: FOCAL_FRACTION * width.min(height),
        }
    }
}

/// A camera placed for one image: a pinhole projection.
#[derive(Clone, Copy, Debug)]
pub struct View {
    eye: V3,
    forward: V3,
    right: V3,
    up: V3,
    centre: [f32; 2],
    focal_px: f32,
}

impl View {
    /// `p` on the image (x right, y down, pixels) and its depth along the camera's axis, m.
    pub fn project(&self, p: V3) -> [f32; 3] {
        let d = sub(p, self.eye);
        let z = dot(d, self.forward);
        [
            self.centre[0] + self.focal_px * dot(d, self.right) / z,
            self.centre[1] - self.focal_px * dot(d, self.up) / z,
            z,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_is_at_the_image_centre_and_up_is_up() {
        let view = Camera::framing(1.0).view([1.0, 2.0, 3.0], 200.0, 100.0);
        let [x, y, z] = view.project([1.0, 2.0, 3.0]);
        assert!(
            (x - 100.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3,
            "{x} {y}"
        );
        assert!((z - 3.2).abs() < 1e-5, "{z}");
        let [_, above, _] = view.project([1.0, 2.0, 3.5]);
        assert!(above < y, "a point above the target is higher on the image");
    }
}
