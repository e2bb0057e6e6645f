//! Bindings of the selection side of `crate::modal`: stability labels, automatic and manual selection with the
//! poles' uncertainty, and the linear assignment that tracks modes.

use super::convert::{array_to_numpy, numpy_to_array2, numpy_to_vec, vec_to_numpy};
use super::detached;
use super::modal::PyDiagram;
use crate::modal::{
    labels as core_labels, linear_assignment as core_assignment, mode_std, select, LabelOptions, NoiseOptions,
    SelectOptions,
};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// The stability letter (b"o", b"f", b"d", b"v", b"s") of every pole of the diagram, concatenated by order.
#[pyfunction]
#[pyo3(signature = (diagram, *, tol_freq, tol_damping, tol_mac, levels))]
fn stability_labels(
    py: Python<'_>,
    diagram: PyRef<'_, PyDiagram>,
    tol_freq: f64,
    tol_damping: f64,
    tol_mac: f64,
    levels: usize,
) -> PyResult<Py<PyArray1<u8>>> {
    let opts = LabelOptions {
        tol_freq,
        tol_damping,
        tol_mac,
        levels,
    };
    let d = &diagram.inner;
    let labels = detached(py, || core_labels(d, &opts))?;
    Ok(vec_to_numpy(py, labels.iter().flatten().map(|l| l.letter()).collect()))
}

/// Selected modes, by ascending frequency: median `freq_hz` [Hz] and `damping` (ratio), their spreads over the
/// cluster, `cluster_size`, the noise standard deviations `freq_std` [Hz] and `damping_std` at the mode's
/// highest-order member (NaN for a diagram without a fit, LSCE), the representative pole as (order index, pole index) rows of
/// `representative` (n_modes, 2), and every member as (mode, order index, pole index) rows of `members`.
#[pyclass(frozen, get_all, name = "Selection", module = "gearoma._core")]
pub(crate) struct PySelection {
    freq_hz: Py<PyArray1<f64>>,
    damping: Py<PyArray1<f64>>,
    spread_freq_hz: Py<PyArray1<f64>>,
    spread_damping: Py<PyArray1<f64>>,
    cluster_size: Py<PyArray1<i64>>,
    freq_std: Py<PyArray1<f64>>,
    damping_std: Py<PyArray1<f64>>,
    representative: Py<PyArray2<i64>>,
    members: Py<PyArray2<i64>>,
}

/// Modes of the diagram: automatic clustering, or the poles nearest `freqs` [Hz]; with `uncertainty`, the
/// first-order noise standard deviations of each mode (its highest-order member).
#[pyfunction]
#[pyo3(signature = (diagram, *, tol_freq, tol_damping, tol_mac, levels, min_fraction, pick_tol, freqs, uncertainty, noise_half_width, noise_max_lag))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn select_modes(
    py: Python<'_>,
    diagram: PyRef<'_, PyDiagram>,
    tol_freq: f64,
    tol_damping: f64,
    tol_mac: f64,
    levels: usize,
    min_fraction: f64,
    pick_tol: f64,
    freqs: Option<PyReadonlyArray1<'_, f64>>,
    uncertainty: bool,
    noise_half_width: usize,
    noise_max_lag: usize,
) -> PyResult<PySelection> {
    let opts = SelectOptions {
        labels: LabelOptions {
            tol_freq,
            tol_damping,
            tol_mac,
            levels,
        },
        min_fraction,
        pick_tol,
    };
    let noise = NoiseOptions {
        half_width: noise_half_width,
        max_lag: noise_max_lag,
    };
    let freqs = freqs.map(|f| numpy_to_vec(&f));
    let d = &diagram.inner;
    let (modes, std) = detached(py, || {
        let modes = select(d, &opts, freqs.as_deref())?;
        let std = if uncertainty {
            mode_std(d, &modes, &noise)?
        } else {
            vec![None; modes.len()]
        };
        Ok((modes, std))
    })?;
    let col = |f: &dyn Fn(usize) -> f64| vec_to_numpy(py, (0..modes.len()).map(f).collect());
    let members: Vec<i64> = modes
        .iter()
        .enumerate()
        .flat_map(|(m, s)| s.members.iter().flat_map(move |&(k, i)| [m as i64, k as i64, i as i64]))
        .collect();
    let n_members = members.len() / 3;
    let reps: Vec<i64> = modes
        .iter()
        .flat_map(|m| [m.representative.0 as i64, m.representative.1 as i64])
        .collect();
    Ok(PySelection {
        freq_hz: col(&|i| modes[i].freq_hz),
        damping: col(&|i| modes[i].damping),
        spread_freq_hz: col(&|i| modes[i].spread_freq_hz),
        spread_damping: col(&|i| modes[i].spread_damping),
        cluster_size: vec_to_numpy(py, modes.iter().map(|m| m.members.len() as i64).collect()),
        freq_std: col(&|i| std[i].map_or(f64::NAN, |s| s.0)),
        damping_std: col(&|i| std[i].map_or(f64::NAN, |s| s.1)),
        representative: array_to_numpy(
            py,
            ndarray::Array2::from_shape_vec((modes.len(), 2), reps).expect("two per mode"),
        ),
        members: array_to_numpy(
            py,
            ndarray::Array2::from_shape_vec((n_members, 3), members).expect("three per member"),
        ),
    })
}

/// The column of each row of `cost` (n_rows, n_cols) in a least-cost assignment, −1 where a row is unpaired
/// (inf forbids a pair; the most allowed pairs first, then the least total cost).
#[pyfunction]
fn linear_assignment(py: Python<'_>, cost: PyReadonlyArray2<'_, f64>) -> PyResult<Py<PyArray1<i64>>> {
    let c = numpy_to_array2(&cost);
    let (n, m) = c.dim();
    let flat = c.into_raw_vec_and_offset().0;
    let cols = detached(py, move || core_assignment(&flat, n, m))?;
    Ok(vec_to_numpy(
        py,
        cols.into_iter().map(|j| j.map_or(-1, |j| j as i64)).collect(),
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySelection>()?;
    m.add_function(wrap_pyfunction!(stability_labels, m)?)?;
    m.add_function(wrap_pyfunction!(select_modes, m)?)?;
    m.add_function(wrap_pyfunction!(linear_assignment, m)?)?;
    Ok(())
}
