//! Bindings of the order area (see DEVELOPING.md): `ShaftAngle`, angle-domain resampling, order maps, order
//! functions and the Vold–Kalman filter. Inputs are copied before the GIL is released.

use super::detached;
use crate::signal::{
    order_functions, order_map_of, vold_kalman as vk, Amplitude, AnglePlan, Bandwidth, BlockOptions, Edge, Method,
    SampleAngles, ShaftAngle as CoreAngle, TachoOptions,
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
type Resampled<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);
type Report = (f64, f64, usize, Vec<f64>, Vec<i64>);

#[pymethods]
impl ShaftAngle {
    /// From a tacho pulse signal (edges, cleaning, spline).
    #[staticmethod]
    #[pyo3(signature = (tacho, fs, *, ppr, levels, edge, delay, smoothing))]
    #[allow(clippy::too_many_arguments)]
    fn from_tacho(
        py: Python<'_>,
        tacho: PyReadonlyArray1<'_, f64>,
        fs: f64,
        ppr: i64,
        levels: Option<(f64, f64)>,
        edge: &str,
        delay: f64,
        smoothing: Option<f64>,
    ) -> PyResult<Self> {
        let tacho = tacho.as_array().to_vec();
        let edge = edge.to_owned();
        let inner = detached(py, move || {
            let opt = TachoOptions {
                ppr,
                levels,
                edge: Edge::parse(&edge)?,
                delay,
                smoothing,
            };
            CoreAngle::from_tacho(&tacho, fs, opt)
        })?;
        Ok(ShaftAngle { inner: Arc::new(inner) })
    }

    /// From a known speed rpm(t).
    #[staticmethod]
    fn from_rpm(py: Python<'_>, t: PyReadonlyArray1<'_, f64>, rpm: PyReadonlyArray1<'_, f64>) -> PyResult<Self> {
        let (t, rpm) = (t.as_array().to_vec(), rpm.as_array().to_vec());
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
        let times = times.as_array().to_vec();
        let inner = detached(py, move || CoreAngle::from_pulse_times(&times, ppr, smoothing))?;
        Ok(ShaftAngle { inner: Arc::new(inner) })
    }

    /// θ(t) [rev] and θ′(t) [rev/s].
    fn angle<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Pair<'py>> {
        let t = t.as_array().to_vec();
        let a = self.inner.clone();
        let (th, w) = detached(py, move || a.angle_at(&t, "t"))?;
        Ok((th.into_pyarray(py), w.into_pyarray(py)))
    }

    /// t(θ) [s] and t′(θ) [s/rev].
    fn time_at<'py>(&self, py: Python<'py>, theta: PyReadonlyArray1<'py, f64>) -> PyResult<Pair<'py>> {
        let theta = theta.as_array().to_vec();
        let a = self.inner.clone();
        let (t, d) = detached(py, move || a.time_at(&theta, "theta"))?;
        Ok((t.into_pyarray(py), d.into_pyarray(py)))
    }

    /// (first, last) pulse time, s.
    #[getter]
    fn span(&self) -> (f64, f64) {
        self.inner.span()
    }

    /// (first, last) angle, rev.
    #[getter]
    fn revolutions(&self) -> (f64, f64) {
        self.inner.revolutions()
    }

    /// Knot times, s.
    #[getter]
    fn pulse_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.pulse_times().to_vec().into_pyarray(py)
    }

    /// Knot angles, rev.
    #[getter]
    fn pulse_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.pulse_angles().to_vec().into_pyarray(py)
    }

    /// Whether θ = 0 is a pulse (tacho, encoder) rather than an arbitrary start (a speed, a ridge).
    #[getter]
    fn zero_known(&self) -> bool {
        self.inner.zero_known()
    }

    /// (n_samples, fs) of the tacho record, or None.
    #[getter]
    fn record(&self) -> Option<(usize, f64)> {
        self.inner.record().map(|r| (r.n_samples, r.fs))
    }

    /// (low level, high level, edges found, dropped times, inserted angle indices), or None.
    #[getter]
    fn report(&self) -> Option<Report> {
        self.inner
            .report()
            .map(|r| (r.levels.0, r.levels.1, r.n_edges, r.dropped.clone(), r.inserted.clone()))
    }
}

/// Resample each row of `x` onto θⱼ = j/samples_per_rev: (theta [rev], y (channels, n)).
#[pyfunction]
#[pyo3(signature = (x, fs, angle, *, samples_per_rev, max_order, speed_floor))]
fn resample_to_angle<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    angle: &ShaftAngle,
    samples_per_rev: usize,
    max_order: Option<f64>,
    speed_floor: f64,
) -> PyResult<Resampled<'py>> {
    let x = x.as_array().to_owned();
    let a = angle.inner.clone();
    let (theta, y) = detached(py, move || {
        let plan = AnglePlan::new(&a, fs, x.ncols(), samples_per_rev, max_order, speed_floor)?;
        let y = plan.resample(x.view())?;
        Ok((plan.theta(), y))
    })?;
    Ok((theta.into_pyarray(py), y.into_pyarray(py)))
}

type Labels<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);
type MapOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Labels<'py>,
    Bound<'py, PyArray3<f64>>,
    usize,
    f64,
);
type FunOut<'py> = (Labels<'py>, Bound<'py, PyArray3<Complex64>>, usize, f64);

fn labels<'py>(py: Python<'py>, b: crate::signal::Blocks) -> Labels<'py> {
    (
        b.time.into_pyarray(py),
        b.rpm.into_pyarray(py),
        b.rpm_min.into_pyarray(py),
        b.rpm_max.into_pyarray(py),
    )
}

/// Order map: (orders, (time, rpm, rpm_min, rpm_max), values (channels, orders, blocks), spr, revs_per_block).
#[pyfunction]
#[pyo3(signature = (x, fs, angle, *, max_order, samples_per_rev, revs_per_block, overlap, amplitude, speed_floor))]
#[allow(clippy::too_many_arguments)]
fn order_map<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    angle: &ShaftAngle,
    max_order: f64,
    samples_per_rev: Option<usize>,
    revs_per_block: f64,
    overlap: f64,
    amplitude: &str,
    speed_floor: f64,
) -> PyResult<MapOut<'py>> {
    let x = x.as_array().to_owned();
    let a = angle.inner.clone();
    let amplitude = amplitude.to_owned();
    let m = detached(py, move || {
        let opt = BlockOptions {
            spr: samples_per_rev,
            max_order: None,
            revs_per_block,
            overlap,
            speed_floor,
        };
        order_map_of(&a, x.view(), fs, max_order, opt, Amplitude::parse(&amplitude)?)
    })?;
    Ok((
        m.orders.into_pyarray(py),
        labels(py, m.blocks),
        m.values.into_pyarray(py),
        m.spr,
        m.revs_per_block,
    ))
}

/// Complex order functions (peak): ((time, rpm, rpm_min, rpm_max), values (channels, orders, blocks), spr,
/// max_order).
#[pyfunction]
#[pyo3(signature = (x, fs, angle, orders, *, method, samples_per_rev, max_order, revs_per_block, overlap, compensate, bandwidth_hz, bandwidth_orders, decimation, speed_floor))]
#[allow(clippy::too_many_arguments)]
fn order_function<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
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
) -> PyResult<FunOut<'py>> {
    let x = x.as_array().to_owned();
    let a = angle.inner.clone();
    let method = method.to_owned();
    let f = detached(py, move || {
        let method = match method.as_str() {
            "cot" => Method::Cot,
            "tvdft" => Method::Tvdft { compensate },
            "vold_kalman" => Method::VoldKalman {
                bandwidth: Bandwidth::from_options(bandwidth_hz, bandwidth_orders)?,
                decimation,
            },
            other => {
                return Err(crate::Error::arg(
                    "method",
                    format!("unknown method {other:?}; expected \"cot\", \"tvdft\" or \"vold_kalman\""),
                ))
            }
        };
        let opt = BlockOptions {
            spr: samples_per_rev,
            max_order,
            revs_per_block,
            overlap,
            speed_floor,
        };
        order_functions(&a, x.view(), fs, &orders, opt, method)
    })?;
    Ok((labels(py, f.blocks), f.values.into_pyarray(py), f.spr, f.max_order))
}

/// Joint Vold–Kalman envelopes (peak), (channels, orders, samples), NaN outside the angle span.
#[pyfunction]
#[pyo3(signature = (x, fs, angle, orders, *, bandwidth_hz, bandwidth_orders, decimation))]
#[allow(clippy::too_many_arguments)]
fn vold_kalman<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    angle: &ShaftAngle,
    orders: Vec<f64>,
    bandwidth_hz: Option<f64>,
    bandwidth_orders: Option<f64>,
    decimation: Option<usize>,
) -> PyResult<Bound<'py, PyArray3<Complex64>>> {
    let x = x.as_array().to_owned();
    let a = angle.inner.clone();
    let env = detached(py, move || {
        crate::error::check::positive("fs", fs)?;
        if orders.is_empty() {
            return Err(crate::Error::arg("orders", "no order given"));
        }
        for &o in &orders {
            crate::error::check::positive("orders", o)?;
        }
        let bw = Bandwidth::from_options(bandwidth_hz, bandwidth_orders)?;
        crate::error::check::all_finite("x", x.as_slice().expect("owned arrays are contiguous"))?;
        let s = SampleAngles::new(&a, fs, x.ncols())?;
        let top = s.speed.iter().copied().fold(0.0, f64::max);
        if let Some(&o) = orders.iter().find(|&&o| o * top > 0.5 * fs) {
            return Err(crate::Error::arg(
                "orders",
                format!(
                    "order {o} reaches {:.1} Hz at the top speed, above fs/2 = {} Hz",
                    o * top,
                    0.5 * fs
                ),
            ));
        }
        Ok(vk(&s, x.view(), fs, &orders, bw, decimation)?.at_samples(x.ncols()))
    })?;
    Ok(env.into_pyarray(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ShaftAngle>()?;
    m.add_function(wrap_pyfunction!(resample_to_angle, m)?)?;
    m.add_function(wrap_pyfunction!(order_map, m)?)?;
    m.add_function(wrap_pyfunction!(order_function, m)?)?;
    m.add_function(wrap_pyfunction!(vold_kalman, m)?)?;
    Ok(())
}
