//! The binding layer: the only place pyo3 and rust-numpy appear. Each submodule converts NumPy arrays for one
//! part of the core, releases the GIL around the work and maps [`crate::Error`] to Python exceptions.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

mod detect;
mod modal;
mod model;
mod order;
mod signal;
mod sim;
mod tacholess;

/// `crate::Error` → `ValueError` (bad argument, or a numerical failure on the given input).
pub(crate) fn to_pyerr(e: crate::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Run `f` with the GIL released. A panic (a bug, never an expected outcome) becomes a `RuntimeError`
/// instead of crossing the boundary; a core error becomes a `ValueError`.
pub(crate) fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> crate::Result<T> + Send,
{
    match py.detach(|| crate::parallel::install(|| catch_unwind(AssertUnwindSafe(f)))) {
        Ok(result) => result.map_err(to_pyerr),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in gearoma (please report): {msg}"
            )))
        }
    }
}

/// Use `n` threads for gearoma's parallel work (0: one per core, the default).
#[pyfunction]
fn set_num_threads(n: usize) -> PyResult<()> {
    crate::parallel::set_num_threads(n).map_err(to_pyerr)
}

/// Number of threads gearoma's next parallel call will use.
#[pyfunction]
fn get_num_threads() -> usize {
    crate::parallel::num_threads()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", crate::VERSION)?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    signal::register(m)?;
    model::register(m)?;
    sim::register(m)?;
    order::register(m)?;
    tacholess::register(m)?;
    detect::register(m)?;
    modal::register(m)?;
    Ok(())
}
