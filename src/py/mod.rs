//! The binding layer: the only place pyo3 and rust-numpy appear. Each submodule converts the arguments of one part
//! of the core (with the helpers of [`convert`]), releases the GIL around the one core call, and returns typed
//! records (`#[pyclass(frozen, get_all)]`); [`convert`] also maps [`crate::Error`] to Python exceptions.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMappingProxy, PyTuple};
use std::panic::{catch_unwind, AssertUnwindSafe};

mod convert;
mod detect;
mod modal;
mod model;
mod order;
mod selection;
mod signal;
mod sim;
mod tacholess;
mod updating;

/// Run `f` with the GIL released. A panic (a bug, never an expected outcome) becomes a `RuntimeError`
/// instead of crossing the boundary; a core error becomes its Python exception (see [`convert`]).
pub(crate) fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> crate::Result<T> + Send,
{
    match py.detach(|| crate::parallel::install(|| catch_unwind(AssertUnwindSafe(f)))) {
        Ok(result) => Ok(result?),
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

/// Use `n` threads for gearoma's parallel work (0: one per core, the default; at most
/// `crate::parallel::MAX_THREADS`).
#[pyfunction]
fn set_num_threads(n: usize) -> PyResult<()> {
    Ok(crate::parallel::set_num_threads(n)?)
}

/// Number of threads gearoma's next parallel call will use.
#[pyfunction]
fn get_num_threads() -> usize {
    crate::parallel::num_threads()
}

/// Refuse any input-driven array above `bytes` (see `crate::limits`).
#[pyfunction]
fn set_memory_limit(bytes: u64) -> PyResult<()> {
    Ok(crate::limits::set_memory_limit(bytes)?)
}

/// The memory limit per array, bytes.
#[pyfunction]
fn get_memory_limit() -> u64 {
    crate::limits::memory_limit()
}

/// `n_elements` of `elem_bytes` each, checked against the memory limit (for arrays the Python layer makes from
/// an input's size); returns the count.
#[pyfunction]
fn check_alloc(name: &str, n_elements: f64, elem_bytes: usize) -> PyResult<usize> {
    Ok(crate::limits::check_alloc(name, n_elements, elem_bytes)?)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", crate::VERSION)?;
    m.add("NumericalError", py.get_type::<convert::NumericalError>())?;
    // Every string option and the names it takes, read-only.
    let options = PyDict::new(py);
    for (keyword, names) in crate::options::lists() {
        options.set_item(keyword, PyTuple::new(py, names)?)?;
    }
    m.add("OPTIONS", PyMappingProxy::new(py, options.as_mapping()))?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    m.add("MAX_THREADS", crate::parallel::MAX_THREADS)?;
    m.add_function(wrap_pyfunction!(set_memory_limit, m)?)?;
    m.add_function(wrap_pyfunction!(get_memory_limit, m)?)?;
    m.add_function(wrap_pyfunction!(check_alloc, m)?)?;
    signal::register(m)?;
    model::register(m)?;
    sim::register(m)?;
    order::register(m)?;
    tacholess::register(m)?;
    detect::register(m)?;
    modal::register(m)?;
    selection::register(m)?;
    updating::register(m)?;
    Ok(())
}
