//! Bindings of the order area (see DEVELOPING.md): `ShaftAngle`, angle-domain resampling, order maps, order
//! functions and the Vold–Kalman filter, with their results as typed records.

use super::convert::{array_to_numpy, numpy_to_array2, numpy_to_vec, vec_to_numpy};
use super::detached;
use crate::named::parse;
use crate::signal::{
    order_functions, order_map_of, vold_kalman_envelopes, AnglePlan, Bandwidth, BlockOptions, Blocks, Method,
    ShaftAngle as CoreAngle, TachoOptions,
};
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use std::sync::Arc;

/// The shaft-angle model t(θ) (Rust side of `gearoma.ShaftAngle`).
#[pyclass(frozen, module = "gearoma._core")]
pub(crate) struct ShaftAngle {
    pub(crate) inner: Arc<CoreAngle>,
}

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// What the tacho cleaning did: Schmitt-trigger `levels` (low, high; their median if they follow the baseline)
/// and the `baseline_drift` of the low level, `n_edges` found, the times [s] of the edges `dropped`, the angle
/// indices of the pulses `inserted` as missing, the `max_deviation`/`rms_deviation` of the kept pulses from a
/// smooth timing (pulse periods), the `duty` cycle and the rms `edge_correction` of the edge times (samples).
#[pyclass(frozen, get_all, name = "CleaningReport", module = "gearoma._core")]
pub(crate) struct PyCleaningReport {
    levels: (f64, f64),
    baseline_drift: f64,
    n_edges: usize,
    dropped: Py<PyArray1<f64>>,
    inserted: Py<PyArray1<i64>>,
    max_deviation: f64,
    rms_deviation: f64,
    duty: f64,
    edge_correction: f64,
}

#[pymethods]
impl ShaftAngle {
    /// From a tacho pulse signal (edges, cleaning, spline).
    #[staticmethod]
    #[pyo3(signature = (tacho, fs, *, ppr, levels, edge, delay, smoothing, edge_correction))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
    fn from_tacho(
        py: Python<'_>,
        tacho: PyReadonlyArray1<'_, f64>,
        fs: f64,
        ppr: i64,
        levels: Option<(f64, f64)>,
        edge: &str,
        delay: f64,
        smoothing: Option<f64>,
        edge_correction: bool,
    ) -> PyResult<Self> {
        let tacho = numpy_to_vec(&tacho);
        let opt = TachoOptions {
            ppr,
            levels,
            edge: parse("edge", edge)?,
            delay,
            smoothing,
            edge_correction,
        };
        let inner = detached(py, move || CoreAngle::from_tacho(&tacho, fs, opt))?;
        Ok(ShaftAngle { inner: Arc::new(inner) })
    }

    /// From a known speed rpm(t).
    #[staticmethod]
    fn from_rpm(py: Python<'_>, t: PyReadonlyArray1<'_, f64>, rpm: PyReadonlyArray1<'_, f64>) -> PyResult<Self> {
        let (t, rpm) = (numpy_to_vec(&t), numpy_to_vec(&rpm));
        let inner = detached(py, move || CoreAngle::from_rpm(&t, &rpm))?;
        Ok(ShaftAngle { inner: Arc::new(inner) })
    }

    /// From known pulse times, pulse k at angle k/ppr.
    #[staticmethod]
    #[pyo3(signature = (times, ppr, *, smoothing))]
    fn from_pulse_times(
        py: Python<'_>,
        times: PyReadonlyArray1<'_, f64>,
        ppr: i64,
        smoothing: Option<f64>,
    ) -> PyResult<Self> {
        let times = numpy_to_vec(&times);
        let inner = detached(py, move || CoreAngle::from_pulse_times(&times, ppr, smoothing))?;
        Ok(ShaftAngle { inner: Arc::new(inner) })
    }

    /// θ(t) [rev] and θ′(t) [rev/s].
    fn angle<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Pair<'py>> {
        let t = numpy_to_vec(&t);
        let a = self.inner.clone();
        let (th, w) = detached(py, move || a.angle_at(&t, "t"))?;
        Ok((th.into_pyarray(py), w.into_pyarray(py)))
    }

    /// t(θ) [s] and t′(θ) [s/rev].
    fn time_at<'py>(&self, py: Python<'py>, theta: PyReadonlyArray1<'py, f64>) -> PyResult<Pair<'py>> {
        let theta = numpy_to_vec(&theta);
        let a = self.inner.clone();
        let (t, d) = detached(py, move || a.time_at(&theta, "theta"))?;
        Ok((t.into_pyarray(py), d.into_pyarray(py)))
    }

    /// (first, last) pulse time, s.
    #[getter]
    fn span(&self) -> (f64, f64) {
        self.inner.span()
    }

    /// The highest speed over the span, rpm (exact for the spline).
    #[getter]
    fn top_rpm(&self) -> f64 {
        60.0 * self.inner.top_speed()
    }

    /// (first, last) angle, rev.
    #[getter]
    fn revolutions(&self) -> (f64, f64) {
        self.inner.revolutions()
    }

    /// Knot times, s.
    #[getter]
    fn pulse_times(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vec_to_numpy(py, self.inner.pulse_times().to_vec())
    }

    /// Knot angles, rev.
    #[getter]
    fn pulse_angles(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vec_to_numpy(py, self.inner.pulse_angles().to_vec())
    }

    /// Whether θ = 0 is a pulse (tacho, encoder) rather than an arbitrary start (a speed, a ridge).
    #[getter]
    fn zero_known(&self) -> bool {
        self.inner.zero_known()
    }

    /// Length of the record the angle was derived from (tacho, speed trace, vibration), or None.
    #[getter]
    fn n_samples(&self) -> Option<usize> {
        self.inner.record().map(|r| r.n_samples)
    }

    /// Sampling rate of that record, Hz, or None.
    #[getter]
    fn fs(&self) -> Option<f64> {
        self.inner.record().map(|r| r.fs)
    }

    /// The cleaning report of a model built from a tacho, or None.
    #[getter]
    fn report(&self, py: Python<'_>) -> Option<PyCleaningReport> {
        self.inner.report().map(|r| PyCleaningReport {
            levels: r.levels,
            baseline_drift: r.baseline_drift,
            n_edges: r.n_edges,
            dropped: vec_to_numpy(py, r.dropped.clone()),
            inserted: vec_to_numpy(py, r.inserted.clone()),
            max_deviation: r.max_deviation,
            rms_deviation: r.rms_deviation,
            duty: r.duty,
            edge_correction: r.edge_correction,
        })
    }
}

/// Signals on an angle grid: the angles `theta` [rev] and the samples `y` (channels, n) at them.
#[pyclass(frozen, get_all, name = "Resampled", module = "gearoma._core")]
pub(crate) struct PyResampled {
    theta: Py<PyArray1<f64>>,
    y: Py<PyArray2<f64>>,
}

/// Resample each row of `x` onto θⱼ = j/samples_per_rev.
#[pyfunction]
#[pyo3(signature = (x, fs, angle, *, samples_per_rev, max_order, speed_floor))]
fn resample_to_angle(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    angle: &ShaftAngle,
    samples_per_rev: usize,
    max_order: Option<f64>,
    speed_floor: f64,
) -> PyResult<PyResampled> {
    let x = numpy_to_array2(&x);
    let a = angle.inner.clone();
    let (theta, y) = detached(py, move || {
        let plan = AnglePlan::new(&a, fs, x.ncols(), samples_per_rev, max_order, speed_floor)?;
        let y = plan.resample(x.view())?;
        Ok((plan.theta(), y))
    })?;
    Ok(PyResampled {
        theta: vec_to_numpy(py, theta),
        y: array_to_numpy(py, y),
    })
}

/// Where the blocks of an order map or of order functions lie: the `time` [s] at each block's centre angle and
/// the window-weighted mean `rpm`, with its `rpm_min` and `rpm_max` over the block.
#[pyclass(frozen, get_all, name = "Blocks", module = "gearoma._core")]
pub(crate) struct PyBlocks {
    time: Py<PyArray1<f64>>,
    rpm: Py<PyArray1<f64>>,
    rpm_min: Py<PyArray1<f64>>,
    rpm_max: Py<PyArray1<f64>>,
}

impl PyBlocks {
    fn new(py: Python<'_>, b: Blocks) -> Self {
        PyBlocks {
            time: vec_to_numpy(py, b.time),
            rpm: vec_to_numpy(py, b.rpm),
            rpm_min: vec_to_numpy(py, b.rpm_min),
            rpm_max: vec_to_numpy(py, b.rpm_max),
        }
    }
}

/// An rpm–order map: `orders`, the `blocks`, `values` (channels, orders, blocks) in the amplitude convention,
/// and the grid used: `samples_per_rev` and the realised `revs_per_block`.
#[pyclass(frozen, get_all, name = "OrderMap", module = "gearoma._core")]
pub(crate) struct PyOrderMap {
    orders: Py<PyArray1<f64>>,
    blocks: Py<PyBlocks>,
    values: Py<PyArray3<f64>>,
    samples_per_rev: usize,
    revs_per_block: f64,
}

/// Order map of every row of `x`.
#[pyfunction]
#[pyo3(signature = (x, fs, angle, *, max_order, samples_per_rev, revs_per_block, overlap, amplitude, speed_floor))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn order_map(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    angle: &ShaftAngle,
    max_order: f64,
    samples_per_rev: Option<usize>,
    revs_per_block: f64,
    overlap: f64,
    amplitude: &str,
    speed_floor: f64,
) -> PyResult<PyOrderMap> {
    let x = numpy_to_array2(&x);
    let a = angle.inner.clone();
    let amplitude = parse("amplitude", amplitude)?;
    let opt = BlockOptions {
        spr: samples_per_rev,
        max_order: None,
        revs_per_block,
        overlap,
        speed_floor,
    };
    let m = detached(py, move || order_map_of(&a, x.view(), fs, max_order, opt, amplitude))?;
    Ok(PyOrderMap {
        orders: vec_to_numpy(py, m.orders),
        blocks: Py::new(py, PyBlocks::new(py, m.blocks))?,
        values: array_to_numpy(py, m.values),
        samples_per_rev: m.spr,
        revs_per_block: m.revs_per_block,
    })
}

/// Complex order functions: the `blocks`, `values` (channels, orders, blocks) in the peak convention, and the grid
/// used: `samples_per_rev` and the alias-free `max_order`.
#[pyclass(frozen, get_all, name = "OrderFunctions", module = "gearoma._core")]
pub(crate) struct PyOrderFunctions {
    blocks: Py<PyBlocks>,
    values: Py<PyArray3<Complex64>>,
    samples_per_rev: usize,
    max_order: f64,
}

/// Complex order functions (peak) of every row of `x`.
#[pyfunction]
#[pyo3(signature = (x, fs, angle, orders, *, method, samples_per_rev, max_order, revs_per_block, overlap, compensate, bandwidth_hz, bandwidth_orders, decimation, speed_floor))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn order_function(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    angle: &ShaftAngle,
    orders: Vec<f64>,
    method: &str,
    samples_per_rev: Option<usize>,
    max_order: Option<f64>,
    revs_per_block: f64,
    overlap: f64,
    compensate: bool,
    bandwidth_hz: Option<f64>,
    bandwidth_orders: Option<f64>,
    decimation: Option<usize>,
    speed_floor: f64,
) -> PyResult<PyOrderFunctions> {
    let x = numpy_to_array2(&x);
    let a = angle.inner.clone();
    let method = Method::new(
        parse("method", method)?,
        compensate,
        bandwidth_hz,
        bandwidth_orders,
        decimation,
    )?;
    let opt = BlockOptions {
        spr: samples_per_rev,
        max_order,
        revs_per_block,
        overlap,
        speed_floor,
    };
    let f = detached(py, move || order_functions(&a, x.view(), fs, &orders, opt, method))?;
    Ok(PyOrderFunctions {
        blocks: Py::new(py, PyBlocks::new(py, f.blocks))?,
        values: array_to_numpy(py, f.values),
        samples_per_rev: f.spr,
        max_order: f.max_order,
    })
}

/// Joint Vold–Kalman envelopes (peak), (channels, orders, samples), NaN outside the angle span.
#[pyfunction]
#[pyo3(signature = (x, fs, angle, orders, *, bandwidth_hz, bandwidth_orders, decimation))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn vold_kalman(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    fs: f64,
    angle: &ShaftAngle,
    orders: Vec<f64>,
    bandwidth_hz: Option<f64>,
    bandwidth_orders: Option<f64>,
    decimation: Option<usize>,
) -> PyResult<Py<PyArray3<Complex64>>> {
    let x = numpy_to_array2(&x);
    let a = angle.inner.clone();
    let bandwidth = Bandwidth::from_options(bandwidth_hz, bandwidth_orders)?;
    let env = detached(py, move || {
        vold_kalman_envelopes(&a, x.view(), fs, &orders, bandwidth, decimation)
    })?;
    Ok(array_to_numpy(py, env))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ShaftAngle>()?;
    m.add_class::<PyCleaningReport>()?;
    m.add_class::<PyResampled>()?;
    m.add_class::<PyBlocks>()?;
    m.add_class::<PyOrderMap>()?;
    m.add_class::<PyOrderFunctions>()?;
    m.add_function(wrap_pyfunction!(resample_to_angle, m)?)?;
    m.add_function(wrap_pyfunction!(order_map, m)?)?;
    m.add_function(wrap_pyfunction!(order_function, m)?)?;
    m.add_function(wrap_pyfunction!(vold_kalman, m)?)?;
    Ok(())
}
