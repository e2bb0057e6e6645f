//! Bindings of `crate::modal`: pLSCF stabilization diagrams, LSCE, LSFD.

use super::detached;
use crate::modal::{
    lsce as core_lsce, lsfd as core_lsfd, plscf as core_plscf, Conjugate, Constraint, Diagram, FrfSet, Mapping,
    PlscfOptions,
};
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;

/// One group of outputs on a shared grid: (freq_hz (n,), frf (n_out, n_ref, n) complex, weights (n_out, n) or None).
type GroupIn<'py> = (
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray3<'py, Complex64>,
    Option<PyReadonlyArray2<'py, f64>>,
);

type OwnedGroup = (Vec<f64>, Vec<Complex64>, usize, Option<Vec<f64>>);

fn own_groups(groups: Vec<GroupIn<'_>>) -> PyResult<(usize, Vec<OwnedGroup>)> {
    let mut n_ref = None;
    let mut out = Vec::with_capacity(groups.len());
    for (f, h, w) in groups {
        let (no, ni, _) = h.as_array().dim();
        if *n_ref.get_or_insert(ni) != ni {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "frf: every group must have the same number of references",
            ));
        }
        let h = h.as_array().as_standard_layout().iter().copied().collect();
        let w = w.map(|w| w.as_array().iter().copied().collect());
        out.push((f.as_array().to_vec(), h, no, w));
    }
    Ok((n_ref.unwrap_or(0), out))
}

fn build(n_ref: usize, groups: &[OwnedGroup], band: Option<(f64, f64)>) -> crate::Result<FrfSet> {
    let mut set = FrfSet::new(n_ref)?;
    for (f, h, no, w) in groups {
        set.push(f, h, *no, w.as_deref())?;
    }
    match band {
        Some(b) => set.restrict(b),
        None => Ok(set),
    }
}

type DiagramOut<'py> = (
    f64,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray2<Complex64>>,
    Bound<'py, PyArray2<Complex64>>,
);

fn diagram_out<'py>(py: Python<'py>, diagram: &Diagram) -> DiagramOut<'py> {
    let total: usize = diagram.orders.iter().map(|o| o.poles.len()).sum();
    let (no, ni) = (diagram.n_out, diagram.n_ref);
    let orders: Vec<i64> = diagram.orders.iter().map(|o| o.order as i64).collect();
    let counts: Vec<i64> = diagram.orders.iter().map(|o| o.poles.len() as i64).collect();
    let poles: Vec<Complex64> = diagram.orders.iter().flat_map(|o| o.poles.iter().copied()).collect();
    let shapes: Vec<Complex64> = diagram.orders.iter().flat_map(|o| o.shapes.iter().copied()).collect();
    let part: Vec<Complex64> = diagram
        .orders
        .iter()
        .flat_map(|o| o.participation.iter().copied())
        .collect();
    // Stored [pole][output]: the (n_poles, n_out) array transposed is the documented (n_out, n_poles).
    let shapes = ndarray::Array2::from_shape_vec((total, no), shapes)
        .expect("one shape per pole")
        .reversed_axes();
    let part = ndarray::Array2::from_shape_vec((total, ni), part)
        .expect("one vector per pole")
        .reversed_axes();
    (
        diagram.dt,
        orders.into_pyarray(py),
        counts.into_pyarray(py),
        poles.into_pyarray(py),
        shapes.as_standard_layout().to_owned().into_pyarray(py),
        part.as_standard_layout().to_owned().into_pyarray(py),
    )
}

/// LSCE diagram of the FRFs (n_out, n_ref, n_freq) on a uniform grid; same outputs as `plscf` (no shapes).
#[pyfunction]
#[pyo3(signature = (freq_hz, frf, *, max_order, min_order, skip, n_samples))]
fn lsce<'py>(
    py: Python<'py>,
    freq_hz: PyReadonlyArray1<'py, f64>,
    frf: PyReadonlyArray3<'py, Complex64>,
    max_order: usize,
    min_order: usize,
    skip: usize,
    n_samples: usize,
) -> PyResult<DiagramOut<'py>> {
    let (n_ref, groups) = own_groups(vec![(freq_hz, frf, None)])?;
    let diagram = detached(py, move || {
        core_lsce(&build(n_ref, &groups, None)?, max_order, min_order, skip, n_samples)
    })?;
    Ok(diagram_out(py, &diagram))
}

type LsfdOut<'py> = (
    Bound<'py, PyArray2<Complex64>>,
    Bound<'py, PyArray2<Complex64>>,
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray1<Complex64>>,
);

/// LSFD residues of `data` (n_rows, n_freq) for `poles` [rad/s]: (A (n_rows, n_modes), B (n_rows, n_modes),
/// lower residual (n_rows,), upper residual (n_rows,)).
#[pyfunction]
#[pyo3(signature = (freq_hz, data, poles, *, conjugate, residuals, weights))]
fn lsfd<'py>(
    py: Python<'py>,
    freq_hz: PyReadonlyArray1<'py, f64>,
    data: PyReadonlyArray2<'py, Complex64>,
    poles: PyReadonlyArray1<'py, Complex64>,
    conjugate: &str,
    residuals: bool,
    weights: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<LsfdOut<'py>> {
    let f = freq_hz.as_array().to_vec();
    let n_rows = data.as_array().nrows();
    let d: Vec<Complex64> = data.as_array().iter().copied().collect();
    let p = poles.as_array().to_vec();
    let w = weights.map(|w| w.as_array().to_vec());
    let conjugate = conjugate.to_owned();
    let nm = p.len();
    let r = detached(py, move || {
        let conj = match conjugate.as_str() {
            "real" => Conjugate::Real,
            "independent" => Conjugate::Independent,
            other => {
                return Err(crate::Error::arg(
                    "conjugate",
                    format!("unknown {other:?}; expected \"real\" or \"independent\""),
                ))
            }
        };
        core_lsfd(&f, &d, n_rows, &p, conj, residuals, w.as_deref())
    })?;
    let a = ndarray::Array2::from_shape_vec((n_rows, nm), r.a).expect("n_rows × n_modes");
    let b = ndarray::Array2::from_shape_vec((n_rows, nm), r.b).expect("n_rows × n_modes");
    Ok((
        a.into_pyarray(py),
        b.into_pyarray(py),
        r.lower.into_pyarray(py),
        r.upper.into_pyarray(py),
    ))
}

/// pLSCF diagram of groups of outputs on the map `mapping` ("bilinear" or "sampled"). Returns (dt [s], orders,
/// pole count per order, poles λ [rad/s] concatenated by order, shapes (n_out, n_poles), participation
/// (n_ref, n_poles)).
#[pyfunction]
#[pyo3(signature = (groups, *, max_order, min_order, constraint, extra_numerator, mapping, band))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn plscf<'py>(
    py: Python<'py>,
    groups: Vec<GroupIn<'py>>,
    max_order: usize,
    min_order: usize,
    constraint: &str,
    extra_numerator: usize,
    mapping: &str,
    band: Option<(f64, f64)>,
) -> PyResult<DiagramOut<'py>> {
    let (n_ref, groups) = own_groups(groups)?;
    let constraint = constraint.to_owned();
    let mapping = mapping.to_owned();
    let diagram = detached(py, move || {
        let set = build(n_ref, &groups, band)?;
        let opts = PlscfOptions {
            max_order,
            min_order,
            constraint: Constraint::parse(&constraint)?,
            extra_numerator,
            mapping: Mapping::parse(&mapping)?,
        };
        core_plscf(&set, &opts)
    })?;
    Ok(diagram_out(py, &diagram))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plscf, m)?)?;
    m.add_function(wrap_pyfunction!(lsce, m)?)?;
    m.add_function(wrap_pyfunction!(lsfd, m)?)?;
    Ok(())
}
