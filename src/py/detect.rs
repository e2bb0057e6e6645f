//! Bindings of the order detection (`crate::signal::detect`): significant orders of an order map and their
//! grouping into families, as typed records.

use super::convert::{numpy_to_array3, numpy_to_vec, vec_to_numpy};
use super::detached;
use crate::signal::{detect_orders as detect, group_orders as group, speed_span, DetectOptions};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray3};
use pyo3::prelude::*;

/// The orders found in a map (Rust side of `gearoma.detect_orders`), by order.
#[pyclass(frozen, get_all, module = "gearoma._core")]
pub(crate) struct MapOrders {
    /// Orders, cycles per reference revolution.
    order: Py<PyArray1<f64>>,
    /// Highest band reading over blocks and channels (peak amplitude, unit of the map).
    level: Py<PyArray1<f64>>,
    /// Largest fraction of blocks each peaks in, over the channels.
    persistence: Py<PyArray1<f64>>,
    /// The channel of that fraction.
    channel: Py<PyArray1<u64>>,
}

/// A family l·f₀ + s·c of grouped orders.
#[pyclass(frozen, get_all, module = "gearoma._core")]
pub(crate) struct OrderFamilyFit {
    /// Fundamental f₀, orders.
    fundamental: f64,
    /// Sideband spacing c, orders, or None.
    sideband: Option<f64>,
    /// Index of each member in the grouped orders, its harmonic l and its sideband s (−1, 0, +1).
    index: Py<PyArray1<u64>>,
    harmonic: Py<PyArray1<u64>>,
    side: Py<PyArray1<i64>>,
}

/// Significant orders of an order map (lines `orders`, peak `values` (channels, lines, blocks), block `rpm`).
#[pyfunction]
#[pyo3(signature = (orders, values, rpm, *, snr_db, background, persistence, level_db))]
#[allow(clippy::too_many_arguments)]
fn detect_orders(
    py: Python<'_>,
    orders: PyReadonlyArray1<'_, f64>,
    values: PyReadonlyArray3<'_, f64>,
    rpm: PyReadonlyArray1<'_, f64>,
    snr_db: f64,
    background: usize,
    persistence: f64,
    level_db: f64,
) -> PyResult<MapOrders> {
    let (orders, rpm) = (numpy_to_vec(&orders), numpy_to_vec(&rpm));
    let values = numpy_to_array3(&values);
    let opt = DetectOptions {
        snr_db,
        background,
        persistence,
        level_db,
    };
    let found = detached(py, move || detect(&orders, values.view(), &rpm, opt))?;
    Ok(MapOrders {
        order: vec_to_numpy(py, found.iter().map(|d| d.order).collect()),
        level: vec_to_numpy(py, found.iter().map(|d| d.level).collect()),
        persistence: vec_to_numpy(py, found.iter().map(|d| d.persistence).collect()),
        channel: vec_to_numpy(py, found.iter().map(|d| d.channel as u64).collect()),
    })
}

/// The 10 % speed change an order analysis needs (`crate::signal::speed_span`): `rpm` sampled over `over`.
#[pyfunction]
fn check_speed_span(rpm: PyReadonlyArray1<'_, f64>, over: &str) -> PyResult<()> {
    Ok(speed_span(&numpy_to_vec(&rpm), over)?)
}

/// Families l·f₀ + s·c among `orders`, within `tol` orders.
#[pyfunction]
fn group_orders(py: Python<'_>, orders: Vec<f64>, tol: f64) -> PyResult<Vec<OrderFamilyFit>> {
    let fams = detached(py, move || group(&orders, tol))?;
    Ok(fams
        .into_iter()
        .map(|f| OrderFamilyFit {
            fundamental: f.fundamental,
            sideband: f.sideband,
            index: vec_to_numpy(py, f.members.iter().map(|m| m.0 as u64).collect()),
            harmonic: vec_to_numpy(py, f.members.iter().map(|m| u64::from(m.1)).collect()),
            side: vec_to_numpy(py, f.members.iter().map(|m| i64::from(m.2)).collect()),
        })
        .collect())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MapOrders>()?;
    m.add_class::<OrderFamilyFit>()?;
    m.add_function(wrap_pyfunction!(detect_orders, m)?)?;
    m.add_function(wrap_pyfunction!(group_orders, m)?)?;
    m.add_function(wrap_pyfunction!(check_speed_span, m)?)?;
    Ok(())
}
