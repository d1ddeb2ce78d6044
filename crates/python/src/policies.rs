//! `HoverController`: the lecture's 12-parameter controller, to fly `HelicopterHover-v0`
//! from Python exactly as the hover task flies it.

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;

use kestrel_policies::{HoverController, HoverControllerConfig, WEAK_BASELINE};
use kestrel_sim::helicopter::HoverObservation;

use crate::arrays;

/// The hover controller with parameters `params` (12 values, the task's order) and the
/// published trims and saturations.
#[pyclass(frozen, module = "kestrel_rl._native", name = "HoverController")]
pub struct PyHoverController(HoverController);

#[pymethods]
impl PyHoverController {
    #[new]
    fn new(params: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Self> {
        let params = arrays::vector("params", &params, Some(12))?;
        let mut theta = [0.0; 12];
        theta.copy_from_slice(&params);
        Ok(Self(HoverController::new(
            theta,
            HoverControllerConfig::default(),
        )))
    }

    /// The four controls (aileron, elevator, rudder, collective), each clipped to [-1, 1],
    /// for a `HelicopterHover-v0` observation.
    fn act<'py>(
        &self,
        py: Python<'py>,
        observation: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let o = arrays::vector("observation", &observation, Some(12))?;
        let three = |i: usize| [o[i], o[i + 1], o[i + 2]];
        let observation = HoverObservation {
            body_velocity: three(0),
            body_position_error: three(3),
            body_rate: three(6),
            quaternion_xyz: three(9),
        };
        Ok(PyArray1::from_slice(py, &self.0.action(&observation)))
    }
}

/// The published weak baseline's parameters.
pub fn weak_baseline() -> [f64; 12] {
    WEAK_BASELINE
}
