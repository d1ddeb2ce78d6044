//! The renderer: a scene's meshes built once, drawn for each set of body poses.

use kestrel_tasks::scene::Scene;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::RenderError;
use crate::camera::{Camera, NEAR_M, View};
use crate::math::{V3, add, cross, dot, length, normalize, pose_apply, scale, sub};
use crate::mesh::{Polygon, mesh_of};

const BACKGROUND: [u8; 3] = [0xee, 0xf1, 0xf5];
const GRID: [u8; 3] = [0xc5, 0xcc, 0xd6];
/// Polygon outlines: a dark line at 35 % opacity, as the replay page draws them.
const OUTLINE: [u8; 4] = [30, 35, 45, 89];
/// Light from above, a little from the front and the left.
const LIGHT: V3 = [0.4, 0.3, 1.0];
/// Shade of a face turned away from the light, as a fraction of its colour.
const AMBIENT: f32 = 0.35;

struct BodyMesh {
    polygons: Vec<Polygon>,
    rgb: [u8; 3],
}

/// One polygon ready to fill: where its points are in [`Renderer::points`], its depth and
/// shade.
struct Face {
    start: usize,
    len: usize,
    depth: f32,
    rgb: [u8; 3],
}

/// Draws one scene's bodies at given poses into a `width` x `height` RGB image.
pub struct Renderer {
    bodies: Vec<BodyMesh>,
    ground_z: f32,
    ground_half_width: f32,
    grid_m: f32,
    /// Fitted to the robot at the first frame after construction or [`Self::reframe`].
    camera: Option<Camera>,
    pixmap: Pixmap,
    rgb: Vec<u8>,
    faces: Vec<Face>,
    points: Vec<[f32; 2]>,
}

fn parse_color(body: &str, color: &str) -> Result<[u8; 3], RenderError> {
    let bad = || RenderError::Color {
        body: body.to_owned(),
        color: color.to_owned(),
    };
    let hex = color
        .strip_prefix('#')
        .filter(|h| h.len() == 6)
        .ok_or_else(bad)?;
    let channel = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    Ok([channel(0)?, channel(2)?, channel(4)?])
}

impl Renderer {
    /// A renderer of `scene`'s bodies and ground (its frames are not used).
    pub fn new(scene: &Scene, width: u32, height: u32) -> Result<Self, RenderError> {
        let pixmap = Pixmap::new(width, height).ok_or(RenderError::Size { width, height })?;
        let bodies = scene
            .bodies
            .iter()
            .map(|b| {
                Ok(BodyMesh {
                    polygons: b.shapes.iter().flat_map(mesh_of).collect(),
                    rgb: parse_color(&b.name, &b.color)?,
                })
            })
            .collect::<Result<_, RenderError>>()?;
        Ok(Self {
            bodies,
            ground_z: scene.ground_z,
            ground_half_width: scene.ground_half_width,
            grid_m: if scene.grid_m > 0.0 {
                scene.grid_m
            } else {
                1.0
            },
            camera: None,
            rgb: vec![0; 3 * width as usize * height as usize],
            pixmap,
            faces: Vec::new(),
            points: Vec::new(),
        })
    }

    /// Pixels across.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Pixels down.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Frame the robot afresh at the next frame (after a reset: a new robot pose).
    pub fn reframe(&mut self) {
        self.camera = None;
    }

    /// The camera's current framing, if a frame was drawn since the last reframe.
    pub fn camera(&self) -> Option<Camera> {
        self.camera
    }

    /// The image of the bodies at `poses` (one per body, x, y, z, qw, qx, qy, qz): RGB,
    /// row-major from the top-left, `3 * width * height` bytes.
    pub fn render(&mut self, poses: &[[f32; 7]]) -> Result<&[u8], RenderError> {
        if poses.len() != self.bodies.len() {
            return Err(RenderError::Poses {
                bodies: self.bodies.len(),
                given: poses.len(),
            });
        }
        let target = poses.first().map_or([0.0; 3], |p| [p[0], p[1], p[2]]);
        let camera = *self
            .camera
            .get_or_insert_with(|| Camera::framing(robot_radius(&self.bodies, poses, target)));
        let view = camera.view(target, self.width() as f32, self.height() as f32);
        let [r, g, b] = BACKGROUND;
        self.pixmap.fill(Color::from_rgba8(r, g, b, 255));
        self.draw_grid(&view, target);
        self.collect_faces(&view, poses);
        self.fill_faces();
        for (rgb, rgba) in self
            .rgb
            .chunks_exact_mut(3)
            .zip(self.pixmap.data().chunks_exact(4))
        {
            // Opaque everywhere (an opaque background under everything), so premultiplied
            // and straight colours agree.
            rgb.copy_from_slice(&rgba[..3]);
        }
        Ok(&self.rgb)
    }

    /// Grid lines on multiples of the spacing around the target, so they stay put in the
    /// world while a followed robot moves over them. A line reaching behind the camera is
    /// cut at the near plane, not dropped: a close camera would lose the nearest lines.
    fn draw_grid(&mut self, view: &View, target: V3) {
        let step = self.grid_m;
        let n = (self.ground_half_width / step).round().max(1.0) as i32;
        let half = n as f32 * step;
        let (cx, cy) = (
            (target[0] / step).round() * step,
            (target[1] / step).round() * step,
        );
        let z = self.ground_z;
        let mut path = PathBuilder::new();
        for i in -n..=n {
            let o = i as f32 * step;
            let lines = [
                ([cx + o, cy - half, z], [cx + o, cy + half, z]),
                ([cx - half, cy + o, z], [cx + half, cy + o, z]),
            ];
            for (a, b) in lines {
                if let Some([pa, pb]) = clipped_segment(view, a, b) {
                    path.move_to(pa[0], pa[1]);
                    path.line_to(pb[0], pb[1]);
                }
            }
        }
        let Some(path) = path.finish() else { return };
        let mut paint = Paint::default();
        paint.set_color_rgba8(GRID[0], GRID[1], GRID[2], 255);
        paint.anti_alias = true;
        let stroke = Stroke {
            width: 1.0,
            ..Stroke::default()
        };
        self.pixmap
            .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }

    /// Every polygon of every body in the world, projected and shaded, sorted far to near.
    fn collect_faces(&mut self, view: &View, poses: &[[f32; 7]]) {
        self.faces.clear();
        self.points.clear();
        let light = normalize(LIGHT);
        for (body, pose) in self.bodies.iter().zip(poses) {
            for polygon in &body.polygons {
                let start = self.points.len();
                let mut depth = 0.0;
                let mut visible = true;
                let mut normal = [0.0; 3];
                let world: Vec<V3> = polygon.iter().map(|&v| pose_apply(pose, v)).collect();
                for (i, &p) in world.iter().enumerate() {
                    normal = add(normal, cross(p, world[(i + 1) % world.len()]));
                    let [x, y, z] = view.project(p);
                    // Behind the camera, or not finite (a diverged pose): not drawn.
                    visible &= z >= NEAR_M && x.is_finite() && y.is_finite();
                    depth += z;
                    self.points.push([x, y]);
                }
                if !visible {
                    self.points.truncate(start);
                    continue;
                }
                let lit = dot(normalize(normal), light).abs();
                let k = AMBIENT + (1.0 - AMBIENT) * lit;
                self.faces.push(Face {
                    start,
                    len: world.len(),
                    depth: depth / world.len() as f32,
                    rgb: body.rgb.map(|c| (f32::from(c) * k).round() as u8),
                });
            }
        }
        self.faces.sort_by(|a, b| b.depth.total_cmp(&a.depth));
    }

    fn fill_faces(&mut self) {
        let mut fill = Paint {
            anti_alias: true,
            ..Paint::default()
        };
        let mut outline = Paint {
            anti_alias: true,
            ..Paint::default()
        };
        outline.set_color_rgba8(OUTLINE[0], OUTLINE[1], OUTLINE[2], OUTLINE[3]);
        let hairline = Stroke {
            width: 0.6,
            ..Stroke::default()
        };
        for face in &self.faces {
            let points = &self.points[face.start..face.start + face.len];
            let mut path = PathBuilder::with_capacity(face.len + 1, face.len + 1);
            path.move_to(points[0][0], points[0][1]);
            for p in &points[1..] {
                path.line_to(p[0], p[1]);
            }
            path.close();
            // A polygon seen edge-on has no area: nothing to fill.
            let Some(path) = path.finish() else { continue };
            let [r, g, b] = face.rgb;
            fill.set_color_rgba8(r, g, b, 255);
            let identity = Transform::identity();
            self.pixmap
                .fill_path(&path, &fill, FillRule::Winding, identity, None);
            self.pixmap
                .stroke_path(&path, &outline, &hairline, identity, None);
        }
    }
}

/// The farthest any body's point is from `target` at `poses`: what the camera frames.
fn robot_radius(bodies: &[BodyMesh], poses: &[[f32; 7]], target: V3) -> f32 {
    let mut radius: f32 = 0.0;
    for (body, pose) in bodies.iter().zip(poses) {
        for v in body.polygons.iter().flatten() {
            let d = length(sub(pose_apply(pose, *v), target));
            if d.is_finite() {
                radius = radius.max(d);
            }
        }
    }
    radius
}

/// The segment from `a` to `b` on the image, cut where it passes behind the near plane;
/// `None` when it is wholly behind it.
fn clipped_segment(view: &View, a: V3, b: V3) -> Option<[[f32; 2]; 2]> {
    let (mut pa, mut pb) = (view.project(a), view.project(b));
    if pa[2] < NEAR_M && pb[2] < NEAR_M {
        return None;
    }
    if pa[2] < NEAR_M || pb[2] < NEAR_M {
        // Depth is linear along the segment in the world.
        let cut = view.project(add(a, scale(sub(b, a), (NEAR_M - pa[2]) / (pb[2] - pa[2]))));
        if pa[2] < NEAR_M {
            pa = cut;
        } else {
            pb = cut;
        }
    }
    Some([[pa[0], pa[1]], [pb[0], pb[1]]])
}
