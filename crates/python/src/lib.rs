//! kestrel_rl's native module, `kestrel_rl._native`: kestrel's environments, tasks and
//! searches for Python. The pure-Python package around it (`python/kestrel_rl`) adds the
//! Gymnasium classes, `search()`'s return value and the Ray evaluator.
//!
//! Bad arguments raise `ValueError` (or numpy's `TypeError` for a wrong dtype) with the Rust
//! error's text; nothing panics across the boundary.

mod arrays;
mod convert;
mod envs;
mod errors;
mod joints;
mod policies;
mod pools;
mod remote;
mod search;
mod tasks;
mod wire;

use pyo3::prelude::*;

#[pymodule]
mod _native {
    use numpy::PyArray1;
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::envs::{PyHoverEnv, PyHoverVecEnv, PyQuadrupedEnv, PyQuadrupedVecEnv};
    #[pymodule_export]
    use super::policies::PyHoverController;
    #[pymodule_export]
    use super::search::search;
    #[pymodule_export]
    use super::tasks::{PyGaitTask, PyHoverTask};

    /// Worker threads a `threads=None` argument means here: one per core.
    #[pyfunction]
    fn default_threads() -> usize {
        super::pools::default_threads()
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // Slots of a rollout's metrics in the batches Ray actors return.
        m.add("ROLLOUT_METRICS", kestrel_optim::Rollout::METRICS)?;
        m.add(
            "WEAK_BASELINE",
            PyArray1::from_slice(m.py(), &super::policies::weak_baseline()),
        )?;
        Ok(())
    }
}
