//! The scene's primitives as polygon meshes in their body's frame: the same tessellation
//! the replay page draws (src/replay/viewer.html), so both show the robot alike.

use std::f32::consts::PI;

use kestrel_tasks::scene::Primitive;

use crate::math::{V3, add, cross, length, normalize, pose_apply, scale, sub};

/// A planar polygon, its vertices in order around it.
pub type Polygon = Vec<V3>;

/// Segments around a cylinder's axis.
const CYLINDER_SEGMENTS: usize = 18;
/// Segments around a capsule's axis (its ends: rings and segments of its sphere caps).
const CAPSULE_SEGMENTS: usize = 12;
const CAP_RINGS: usize = 5;
const CAP_SEGMENTS: usize = 10;
/// Rings and segments of a sphere.
const SPHERE_RINGS: usize = 7;
const SPHERE_SEGMENTS: usize = 12;

fn box_mesh(half: [f32; 3]) -> Vec<Polygon> {
    let mut v = Vec::with_capacity(8);
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                v.push([x * half[0], y * half[1], z * half[2]]);
            }
        }
    }
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    faces
        .iter()
        .map(|f| f.iter().map(|&i| v[i]).collect())
        .collect()
}

/// `n` points on a circle of `radius` about the y axis, at height `y`.
fn ring(n: usize, radius: f32, y: f32) -> Vec<V3> {
    (0..n)
        .map(|i| {
            let a = 2.0 * PI * i as f32 / n as f32;
            [radius * a.cos(), y, radius * a.sin()]
        })
        .collect()
}

/// A cylinder along y (rapier's convention): its side, and its two caps when `caps`.
fn cylinder_mesh(radius: f32, half_height: f32, n: usize, caps: bool) -> Vec<Polygon> {
    let (top, bottom) = (ring(n, radius, half_height), ring(n, radius, -half_height));
    let mut polys = Vec::with_capacity(n + 2);
    if caps {
        polys.push(top.iter().rev().copied().collect());
        polys.push(bottom.clone());
    }
    for i in 0..n {
        let j = (i + 1) % n;
        polys.push(vec![bottom[i], bottom[j], top[j], top[i]]);
    }
    polys
}

fn sphere_mesh(radius: f32, rings: usize, segments: usize) -> Vec<Polygon> {
    let point = |i: usize, j: usize| {
        let theta = PI * i as f32 / rings as f32;
        let phi = 2.0 * PI * j as f32 / segments as f32;
        [
            radius * theta.sin() * phi.cos(),
            radius * theta.sin() * phi.sin(),
            radius * theta.cos(),
        ]
    };
    let mut polys = Vec::with_capacity(rings * segments);
    for i in 0..rings {
        for j in 0..segments {
            polys.push(vec![
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            ]);
        }
    }
    polys
}

/// A capsule from `a` to `b`: an open cylinder between two spheres.
fn capsule_mesh(a: V3, b: V3, radius: f32) -> Vec<Polygon> {
    let axis = sub(b, a);
    let y = normalize(axis);
    let helper = if y[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let x = normalize(cross(helper, y));
    let z = cross(x, y);
    let mid = scale(add(a, b), 0.5);
    let to_body = |v: V3| {
        add(
            mid,
            add(add(scale(x, v[0]), scale(y, v[1])), scale(z, v[2])),
        )
    };
    let mut polys: Vec<Polygon> =
        cylinder_mesh(radius, 0.5 * length(axis), CAPSULE_SEGMENTS, false)
            .into_iter()
            .map(|p| p.into_iter().map(to_body).collect())
            .collect();
    for end in [a, b] {
        for p in sphere_mesh(radius, CAP_RINGS, CAP_SEGMENTS) {
            polys.push(p.into_iter().map(|v| add(v, end)).collect());
        }
    }
    polys
}

/// `primitive`'s polygons in its body's frame.
pub fn mesh_of(primitive: &Primitive) -> Vec<Polygon> {
    let posed = |polys: Vec<Polygon>, pose: &[f32; 7]| -> Vec<Polygon> {
        polys
            .into_iter()
            .map(|p| p.into_iter().map(|v| pose_apply(pose, v)).collect())
            .collect()
    };
    match primitive {
        Primitive::Box { half, pose } => posed(box_mesh(*half), pose),
        Primitive::Cylinder {
            radius,
            half_height,
            pose,
        } => posed(
            cylinder_mesh(*radius, *half_height, CYLINDER_SEGMENTS, true),
            pose,
        ),
        Primitive::Sphere { radius, pose } => {
            posed(sphere_mesh(*radius, SPHERE_RINGS, SPHERE_SEGMENTS), pose)
        }
        Primitive::Capsule { a, b, radius } => capsule_mesh(*a, *b, *radius),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn farthest(polys: &[Polygon]) -> f32 {
        polys
            .iter()
            .flatten()
            .map(|&v| length(v))
            .fold(0.0, f32::max)
    }

    #[test]
    fn meshes_reach_the_primitives_extent() {
        let cube = mesh_of(&Primitive::Box {
            half: [1.0, 2.0, 3.0],
            pose: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        });
        assert_eq!(cube.len(), 6);
        assert!((farthest(&cube) - 14f32.sqrt()).abs() < 1e-5);
        let ball = mesh_of(&Primitive::Sphere {
            radius: 0.5,
            pose: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        });
        assert!((farthest(&ball) - 0.5).abs() < 1e-5);
        // A capsule along x from -1 to 1 of radius 0.25 reaches 1.25 along its axis; its
        // caps' five rings are inscribed in the sphere, so the mesh falls short of it by at
        // most 1 - cos(18 deg) of the radius.
        let capsule = mesh_of(&Primitive::Capsule {
            a: [-1.0, 0.0, 0.0],
            b: [1.0, 0.0, 0.0],
            radius: 0.25,
        });
        let reach = capsule
            .iter()
            .flatten()
            .map(|v| v[0].abs())
            .fold(0.0, f32::max);
        assert!(
            (1.0 + 0.25 * 0.95..=1.25 + 1e-6).contains(&reach),
            "{reach}"
        );
    }
}
