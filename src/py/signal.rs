//! Bindings of `crate::signal`: the spectrogram.

use super::convert::{array_to_numpy, numpy_to_array2, vec_to_numpy};
use super::detached;
use crate::named::parse;
use crate::signal::SpectrogramPlan;
use numpy::{PyArray1, PyArray3, PyReadonlyArray2};
use pyo3::prelude::*;

/// An STFT spectrogram: line frequencies `f` [Hz], frame centre times `t` [s], power `s` (channels, f, t).
#[pyclass(frozen, get_all, name = "Spectrogram", module = "gearoma._core")]
pub(crate) struct PySpectrogram {
    f: Py<PyArray1<f64>>,
    t: Py<PyArray1<f64>>,
    s: Py<PyArray3<f64>>,
}

/// STFT spectrogram of each row of `x` (channels × samples).
#[pyfunction]
#[pyo3(signature = (x, fs, *, resolution, window, overlap, scaling, detrend))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn spectrogram(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    resolution: f64,
    window: &str,
    overlap: f64,
    scaling: &str,
    detrend: &str,
) -> PyResult<PySpectrogram> {
    let x = numpy_to_array2(&x);
    let (window, scaling, detrend) = (
        parse("window", window)?,
        parse("scaling", scaling)?,
        parse("detrend", detrend)?,
    );
    let (f, t, s) = detached(py, move || {
        let plan = SpectrogramPlan::from_resolution(fs, resolution, overlap, window, scaling, detrend)?;
        let s = plan.compute_many(x.view())?;
        Ok((plan.frequencies(), plan.times(x.ncols()), s))
    })?;
    Ok(PySpectrogram {
        f: vec_to_numpy(py, f),
        t: vec_to_numpy(py, t),
        s: array_to_numpy(py, s),
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySpectrogram>()?;
    m.add_function(wrap_pyfunction!(spectrogram, m)?)?;
    Ok(())
}
