//! Bindings of `crate::signal`.

use super::detached;
use crate::signal::{Detrend, Scaling, SpectrogramPlan, Window};
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray2};
use pyo3::prelude::*;

type SpectrogramOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray3<f64>>,
);

/// STFT spectrogram of each row of `x` (channels × samples). Returns (f [Hz], t [s], S (channels, f, t)).
#[pyfunction]
#[pyo3(signature = (x, fs, *, resolution, window, overlap, scaling, detrend))]
#[allow(clippy::too_many_arguments)]
fn spectrogram<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    resolution: f64,
    window: &str,
    overlap: f64,
    scaling: &str,
    detrend: &str,
) -> PyResult<SpectrogramOut<'py>> {
    // Own the samples before releasing the GIL: another thread could mutate the NumPy buffer meanwhile.
    let x = x.as_array().to_owned();
    let (window, scaling, detrend) = (window.to_owned(), scaling.to_owned(), detrend.to_owned());
    let (f, t, s) = detached(py, move || {
        let plan = SpectrogramPlan::from_resolution(
            fs,
            resolution,
            overlap,
            Window::parse(&window)?,
            Scaling::parse(&scaling)?,
            Detrend::parse(&detrend)?,
        )?;
        let s = plan.compute_many(x.view())?;
        Ok((plan.frequencies(), plan.times(x.ncols()), s))
    })?;
    Ok((f.into_pyarray(py), t.into_pyarray(py), s.into_pyarray(py)))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spectrogram, m)?)?;
    Ok(())
}
