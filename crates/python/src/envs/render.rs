//! `render()`: an environment's robot drawn by kestrel-render at the size Python asks for,
//! its renderer (the scene's meshes) built at the first frame and kept while the size stays.

use kestrel_render::Renderer;

use super::Sim;
use crate::errors::value_error;
use pyo3::PyResult;

/// An environment's renderer, made when first needed.
#[derive(Default)]
pub struct Camera {
    renderer: Option<Renderer>,
}

impl Camera {
    /// Frame the robot afresh at the next frame (called at every reset).
    pub fn reframe(&mut self) {
        if let Some(r) = &mut self.renderer {
            r.reframe();
        }
    }

    /// `env` drawn at `width` x `height`: RGB bytes, row-major from the top-left.
    pub fn frame<E: Sim>(
        &mut self,
        env: &E,
        settings: &E::Settings,
        width: u32,
        height: u32,
    ) -> PyResult<Vec<u8>> {
        let fits = self
            .renderer
            .as_ref()
            .is_some_and(|r| (r.width(), r.height()) == (width, height));
        if !fits {
            let scene = env.scene(settings);
            self.renderer = Some(Renderer::new(&scene, width, height).map_err(value_error)?);
        }
        let renderer = self.renderer.as_mut().expect("made above");
        Ok(renderer.render(&env.poses()).map_err(value_error)?.to_vec())
    }
}
