//! Conversions at the boundary, named by direction. NumPy → Rust (`numpy_to_*`) copies: the work runs with the
//! GIL released, when another thread could change a NumPy buffer. Rust → NumPy (`*_to_numpy`) moves where it
//! can. And the one mapping of core errors to Python exceptions.

use crate::error::Error;
use nalgebra::{DMatrix, DVector};
use ndarray::{Array2, Array3, Dimension};
use numpy::{
    Element, IntoPyArray, PyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, ToPyArray,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    gearoma,
    NumericalError,
    PyValueError,
    "A numerical stage failed on valid input: a run that diverged, a singular system, no convergence. A subclass \
     of ValueError, so `except ValueError` still catches it.

Examples
--------
One mass (1 kg) on a mesh of 1e6 N/m mean stiffness and a negative spring of -2e6 N/m, started 1 µm off:
the run diverges within milliseconds, and the error says when and why:

>>> import gearoma
>>> mesh = dict(k_mean=[1e6], contact_ratio=[1.5], offset=[0.0], mesh_order=10.0)
>>> try:
...     gearoma.simulate_system([[1.0]], (0.0, 0.0), [[-2e6]], [[1.0]], [0.0], q0=[1e-6], rpm=600.0,
...                             duration=1.0, fs=20_000.0, progress=False, **mesh)
... except gearoma.NumericalError as exc:
...     print(exc)  # doctest: +ELLIPSIS
simulation stopped at t = ... s (step ... of 20065): the response diverged, ...
>>> issubclass(gearoma.NumericalError, ValueError)
True"
);

/// Each kind of core error is its own Python exception: a bad argument is a `ValueError` (the message starts with
/// the argument's name), a numerical failure a [`NumericalError`].
impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e {
            Error::InvalidArgument { .. } => PyValueError::new_err(e.to_string()),
            Error::Numerical(msg) => NumericalError::new_err(msg),
        }
    }
}

/// A 1-D array as a `Vec`.
pub(crate) fn numpy_to_vec<T: Element + Copy>(a: &PyReadonlyArray1<'_, T>) -> Vec<T> {
    a.as_array().to_vec()
}

/// A 2-D array as an owned, C-ordered `Array2`.
pub(crate) fn numpy_to_array2<T: Element + Copy>(a: &PyReadonlyArray2<'_, T>) -> Array2<T> {
    a.as_array().as_standard_layout().into_owned()
}

/// A 3-D array as an owned, C-ordered `Array3`.
pub(crate) fn numpy_to_array3<T: Element + Copy>(a: &PyReadonlyArray3<'_, T>) -> Array3<T> {
    a.as_array().as_standard_layout().into_owned()
}

/// A 2-D array as a nalgebra matrix (same rows and columns).
pub(crate) fn numpy_to_matrix(a: &PyReadonlyArray2<'_, f64>) -> DMatrix<f64> {
    let a = a.as_array();
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[[i, j]])
}

/// Any ndarray (1-D to 3-D results) as a NumPy array, moved.
pub(crate) fn array_to_numpy<T: Element, D: Dimension>(py: Python<'_>, a: ndarray::Array<T, D>) -> Py<PyArray<T, D>> {
    a.into_pyarray(py).unbind()
}

/// A `Vec` as a 1-D NumPy array, moved.
pub(crate) fn vec_to_numpy<T: Element>(py: Python<'_>, v: Vec<T>) -> Py<PyArray1<T>> {
    v.into_pyarray(py).unbind()
}

/// A nalgebra matrix as a 2-D NumPy array (same rows and columns).
pub(crate) fn matrix_to_numpy(py: Python<'_>, m: &DMatrix<f64>) -> Py<PyArray2<f64>> {
    Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)])
        .into_pyarray(py)
        .unbind()
}

/// A nalgebra vector as a 1-D NumPy array.
pub(crate) fn vector_to_numpy(py: Python<'_>, v: &DVector<f64>) -> Py<PyArray1<f64>> {
    v.as_slice().to_pyarray(py).unbind()
}
