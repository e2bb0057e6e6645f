//! Bindings of the tacholess angles (`crate::signal::{ridge, tacholess}`): the shaft angle of a speed trace or of
//! the vibration itself, with the ridge as a typed record. Inputs are copied before the GIL is released.

use super::convert::{numpy_to_array2, numpy_to_vec, vec_to_numpy};
use super::detached;
use super::order::ShaftAngle;
use crate::signal::{angle_from_speed_trace, angle_from_vibration, Family, Refinement, RidgeOptions};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use std::sync::Arc;

/// A tacholess angle and the ridge it was built from, frame by frame (Rust side of `gearoma.tacholess.Ridge`).
#[pyclass(frozen, get_all, module = "gearoma._core")]
pub(crate) struct RidgeTrack {
    /// The shaft angle.
    angle: Py<ShaftAngle>,
    /// Frame centres, s.
    time: Py<PyArray1<f64>>,
    /// Ridge speed, rpm.
    rpm: Py<PyArray1<f64>>,
    /// Energy ratio of the members' lines (0–1).
    quality: Py<PyArray1<f64>>,
    /// Comb score of the path over the frame's median score, in robust standard deviations.
    prominence: Py<PyArray1<f64>>,
    /// Frames whose speed shaped the angle.
    used: Py<PyArray1<bool>>,
    /// Frames on a bound of the speed range.
    at_bound: Py<PyArray1<bool>>,
    /// Frames where twice or half the speed, outside the range, fits better.
    octave: Py<PyArray1<bool>>,
    /// Family members, orders.
    members: Py<PyArray1<f64>>,
    /// Samples per STFT frame, and the hop.
    nperseg: usize,
    hop: usize,
    /// Block-centre times [s] and the demodulation's correction [rev] (empty without refinement).
    correction_time: Py<PyArray1<f64>>,
    correction: Py<PyArray1<f64>>,
}

/// Shaft angle from the ridge of an order family, with its ridge.
#[pyfunction]
#[pyo3(signature = (x, fs, order, harmonics, sidebands, *, rpm_range, resolution, max_freq, max_rate, refine_revs, crossover, dynamic_db))]
#[allow(clippy::too_many_arguments)]
fn vibration_angle(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    order: f64,
    harmonics: Vec<u32>,
    sidebands: Vec<f64>,
    rpm_range: (f64, f64),
    resolution: f64,
    max_freq: f64,
    max_rate: f64,
    refine_revs: Option<f64>,
    crossover: f64,
    dynamic_db: f64,
) -> PyResult<RidgeTrack> {
    let x = numpy_to_array2(&x);
    let (found, members) = detached(py, move || {
        let family = Family::new(order, &harmonics, &sidebands)?;
        let opt = RidgeOptions {
            rpm_range,
            resolution,
            max_freq,
            max_rate,
        };
        let refine = refine_revs.map(|revs| Refinement {
            revs,
            crossover,
            dynamic_db,
        });
        Ok((
            angle_from_vibration(x.view(), fs, &family, opt, refine)?,
            family.members,
        ))
    })?;
    let r = found.ridge;
    let angle = Py::new(
        py,
        ShaftAngle {
            inner: Arc::new(found.angle),
        },
    )?;
    Ok(RidgeTrack {
        angle,
        time: vec_to_numpy(py, r.time),
        rpm: vec_to_numpy(py, r.rpm),
        quality: vec_to_numpy(py, r.quality),
        prominence: vec_to_numpy(py, r.prominence),
        used: vec_to_numpy(py, found.used),
        at_bound: vec_to_numpy(py, r.at_bound),
        octave: vec_to_numpy(py, r.octave),
        members: vec_to_numpy(py, members),
        nperseg: r.nperseg,
        hop: r.hop,
        correction_time: vec_to_numpy(py, found.correction.0),
        correction: vec_to_numpy(py, found.correction.1),
    })
}

/// Shaft angle of a speed trace: trace × scale in rev/s.
#[pyfunction]
#[pyo3(signature = (trace, fs, *, scale, min_speed, knot_every))]
fn speed_trace_angle(
    py: Python<'_>,
    trace: PyReadonlyArray1<'_, f64>,
    fs: f64,
    scale: f64,
    min_speed: f64,
    knot_every: usize,
) -> PyResult<ShaftAngle> {
    let trace = numpy_to_vec(&trace);
    let angle = detached(py, move || {
        angle_from_speed_trace(&trace, fs, scale, min_speed, knot_every)
    })?;
    Ok(ShaftAngle { inner: Arc::new(angle) })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RidgeTrack>()?;
    m.add_function(wrap_pyfunction!(vibration_angle, m)?)?;
    m.add_function(wrap_pyfunction!(speed_trace_angle, m)?)?;
    Ok(())
}
