//! kestrel-render: a replay [`Scene`]'s collision shapes, ground grid and a camera that
//! follows the first body, drawn on the CPU into an RGB image (no GPU, no display).
//!
//! It draws what `kestrel replay`'s page draws, from the same scene description and the same
//! tessellation: every polygon of every body posed in the world, sorted far to near
//! (the painter's algorithm) and filled with flat Lambert shading of the body's colour, over
//! a grid on the ground that stays put in the world while the robot moves over it. The
//! rasterising is tiny-skia's (anti-aliased paths).
//!
//! ```
//! use kestrel_render::Renderer;
//! use kestrel_tasks::scene::{Primitive, Scene, SceneBody};
//!
//! let scene = Scene {
//!     title: "a box".into(),
//!     ground_z: 0.0,
//!     ground_half_width: 2.0,
//!     grid_m: 0.5,
//!     bodies: vec![SceneBody {
//!         name: "box".into(),
//!         shapes: vec![Primitive::Box {
//!             half: [0.2, 0.1, 0.1],
//!             pose: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
//!         }],
//!         color: "#d9822b".into(),
//!     }],
//!     frames: vec![],
//! };
//! let mut renderer = Renderer::new(&scene, 64, 48).unwrap();
//! let rgb = renderer.render(&[[0.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0]]).unwrap();
//! assert_eq!(rgb.len(), 64 * 48 * 3);
//! ```

mod camera;
mod draw;
mod math;
mod mesh;

pub use camera::Camera;
pub use draw::Renderer;

/// Why a scene cannot be drawn as asked.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    /// The image size is zero or too large to allocate.
    #[error("cannot render a {width}x{height} image: width and height must be positive")]
    Size {
        /// Pixels across.
        width: u32,
        /// Pixels down.
        height: u32,
    },
    /// A body's colour is not `#rrggbb`.
    #[error("body `{body}`: colour `{color}` is not #rrggbb")]
    Color {
        /// The body's name.
        body: String,
        /// Its colour as given.
        color: String,
    },
    /// The poses given are not one per body.
    #[error("{given} poses given for a scene of {bodies} bodies")]
    Poses {
        /// Bodies in the scene.
        bodies: usize,
        /// Poses given.
        given: usize,
    },
}
