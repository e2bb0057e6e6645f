//! Bindings of `crate::modal`: pLSCF and LSCE stabilization diagrams, LSFD residues.

use super::convert::{array_to_numpy, numpy_to_array2, numpy_to_array3, numpy_to_vec, vec_to_numpy};
use super::detached;
use crate::modal::{
    lsce as core_lsce, lsfd as core_lsfd, plscf as core_plscf, refine as core_refine,
    refine_bands as core_refine_bands, Diagram, FrfSet, GroupData, NoiseOptions, PlscfOptions, RefineGroup,
    RefineOptions,
};
use crate::named::parse;
use numpy::{Complex64, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;

/// Outputs measured on one frequency grid: `freq_hz` (n,), `frf` (n_out, n_ref, n) complex, `weights` (n_out, n)
/// or None (checked when an estimator uses the group).
#[pyclass(frozen, name = "FrfGroup", module = "gearoma._core")]
pub(crate) struct PyFrfGroup {
    inner: GroupData,
}

#[pymethods]
impl PyFrfGroup {
    #[new]
    #[pyo3(signature = (freq_hz, frf, weights=None))]
    fn new(
        freq_hz: PyReadonlyArray1<'_, f64>,
        frf: PyReadonlyArray3<'_, Complex64>,
        weights: Option<PyReadonlyArray2<'_, f64>>,
    ) -> Self {
        let frf = numpy_to_array3(&frf);
        let (n_out, n_ref, _) = frf.dim();
        PyFrfGroup {
            inner: GroupData {
                freq_hz: numpy_to_vec(&freq_hz),
                frf: frf.into_raw_vec_and_offset().0,
                n_out,
                n_ref,
                weights: weights.map(|w| numpy_to_array2(&w).into_raw_vec_and_offset().0),
            },
        }
    }
}

/// A stabilization diagram: `dt` [s] of the z-map (T of the bilinear map, Δt of the sampled one), the model `orders`, the pole
/// `counts` per order, and per pole (concatenated by order) λ [rad/s] in `poles`, its shape in `shapes`
/// (n_out, n_poles) and its participation vector in `participation` (n_ref, n_poles). It keeps the core's diagram
/// (and, for pLSCF, its fit) for `select_modes` and `stability_labels`.
#[pyclass(frozen, name = "Diagram", module = "gearoma._core")]
pub(crate) struct PyDiagram {
    #[pyo3(get)]
    dt: f64,
    #[pyo3(get)]
    orders: Py<PyArray1<i64>>,
    #[pyo3(get)]
    counts: Py<PyArray1<i64>>,
    #[pyo3(get)]
    poles: Py<PyArray1<Complex64>>,
    #[pyo3(get)]
    shapes: Py<PyArray2<Complex64>>,
    #[pyo3(get)]
    participation: Py<PyArray2<Complex64>>,
    pub(crate) inner: Diagram,
}

impl PyDiagram {
    fn new(py: Python<'_>, diagram: Diagram) -> Self {
        let total: usize = diagram.orders.iter().map(|o| o.poles.len()).sum();
        let (no, ni) = (diagram.n_out, diagram.n_ref);
        let flat = |part: fn(&crate::modal::OrderPoles) -> &Vec<Complex64>| -> Vec<Complex64> {
            diagram.orders.iter().flat_map(|o| part(o).iter().copied()).collect()
        };
        // Stored [pole][output]: the (n_poles, n_out) array transposed is the documented (n_out, n_poles).
        let by_pole = |values: Vec<Complex64>, width: usize| {
            ndarray::Array2::from_shape_vec((total, width), values)
                .expect("one row per pole")
                .reversed_axes()
                .as_standard_layout()
                .into_owned()
        };
        PyDiagram {
            dt: diagram.dt,
            orders: vec_to_numpy(py, diagram.orders.iter().map(|o| o.order as i64).collect()),
            counts: vec_to_numpy(py, diagram.orders.iter().map(|o| o.poles.len() as i64).collect()),
            poles: vec_to_numpy(py, flat(|o| &o.poles)),
            shapes: array_to_numpy(py, by_pole(flat(|o| &o.shapes), no)),
            participation: array_to_numpy(py, by_pole(flat(|o| &o.participation), ni)),
            inner: diagram,
        }
    }
}

#[pymethods]
impl PyDiagram {
    /// The diagram with only its orders ≤ `max_order`.
    fn truncated(&self, py: Python<'_>, max_order: usize) -> PyDiagram {
        PyDiagram::new(py, self.inner.truncated(max_order))
    }
}

/// LSCE diagram of the FRFs (n_out, n_ref, n_freq) on a uniform grid (no shapes).
#[pyfunction]
#[pyo3(signature = (freq_hz, frf, *, max_order, min_order, skip, n_samples))]
fn lsce(
    py: Python<'_>,
    freq_hz: PyReadonlyArray1<'_, f64>,
    frf: PyReadonlyArray3<'_, Complex64>,
    max_order: usize,
    min_order: usize,
    skip: usize,
    n_samples: usize,
) -> PyResult<PyDiagram> {
    let group = PyFrfGroup::new(freq_hz, frf, None).inner;
    let diagram = detached(py, move || {
        core_lsce(
            &FrfSet::from_groups(&[group], None)?,
            max_order,
            min_order,
            skip,
            n_samples,
        )
    })?;
    Ok(PyDiagram::new(py, diagram))
}

/// LSFD residues of the rows of the data: `a` and `b` (n_rows, n_modes) of λ and λ*, the `lower` and `upper`
/// residuals (n_rows,).
#[pyclass(frozen, get_all, name = "Residues", module = "gearoma._core")]
pub(crate) struct PyResidues {
    a: Py<PyArray2<Complex64>>,
    b: Py<PyArray2<Complex64>>,
    lower: Py<PyArray1<Complex64>>,
    upper: Py<PyArray1<Complex64>>,
}

/// LSFD residues of `data` (n_rows, n_freq) for `poles` [rad/s].
#[pyfunction]
#[pyo3(signature = (freq_hz, data, poles, *, conjugate, residuals, weights))]
fn lsfd(
    py: Python<'_>,
    freq_hz: PyReadonlyArray1<'_, f64>,
    data: PyReadonlyArray2<'_, Complex64>,
    poles: PyReadonlyArray1<'_, Complex64>,
    conjugate: &str,
    residuals: bool,
    weights: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<PyResidues> {
    let f = numpy_to_vec(&freq_hz);
    let data = numpy_to_array2(&data);
    let n_rows = data.nrows();
    let d = data.into_raw_vec_and_offset().0;
    let p = numpy_to_vec(&poles);
    let w = weights.map(|w| numpy_to_vec(&w));
    let conjugate = parse("conjugate", conjugate)?;
    let nm = p.len();
    let r = detached(py, move || {
        core_lsfd(&f, &d, n_rows, &p, conjugate, residuals, w.as_deref())
    })?;
    let by_mode = |v| ndarray::Array2::from_shape_vec((n_rows, nm), v).expect("n_rows × n_modes");
    Ok(PyResidues {
        a: array_to_numpy(py, by_mode(r.a)),
        b: array_to_numpy(py, by_mode(r.b)),
        lower: vec_to_numpy(py, r.lower),
        upper: vec_to_numpy(py, r.upper),
    })
}

/// pLSCF diagram of groups of outputs on the map `mapping`.
#[pyfunction]
#[pyo3(signature = (groups, *, max_order, min_order, constraint, extra_numerator, mapping, band))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn plscf(
    py: Python<'_>,
    groups: Vec<PyRef<'_, PyFrfGroup>>,
    max_order: usize,
    min_order: usize,
    constraint: &str,
    extra_numerator: usize,
    mapping: &str,
    band: Option<(f64, f64)>,
) -> PyResult<PyDiagram> {
    let groups: Vec<GroupData> = groups.iter().map(|g| g.inner.clone()).collect();
    let opts = PlscfOptions {
        max_order,
        min_order,
        constraint: parse("constraint", constraint)?,
        extra_numerator,
        mapping: parse("mapping", mapping)?,
    };
    let diagram = detached(py, move || core_plscf(&FrfSet::from_groups(&groups, band)?, &opts))?;
    Ok(PyDiagram::new(py, diagram))
}

/// Refined poles: `poles` [rad/s] (the start when not `converged`), `iterations`, the weighted squared residual
/// `cost_start` and `cost`, `freq_std` [Hz] and `damping_std` per mode, `cov` (2M, 2M) of (Re λ, Im λ) pairs
/// [(rad/s)²].
#[pyclass(frozen, get_all, name = "Refinement", module = "gearoma._core")]
pub(crate) struct PyRefinement {
    poles: Py<PyArray1<Complex64>>,
    converged: bool,
    iterations: usize,
    cost_start: f64,
    cost: f64,
    freq_std: Py<PyArray1<f64>>,
    damping_std: Py<PyArray1<f64>>,
    cov: Py<PyArray2<f64>>,
}

/// The groups of the refinements as Python gives them: (freq_hz (n,), data (n_rows, n), weights (n,) or None).
type PyRefineGroups<'py> = Vec<(
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray2<'py, Complex64>,
    Option<PyReadonlyArray1<'py, f64>>,
)>;

/// Owned copies of the groups (freq_hz, data row-major, n_rows, weights), to leave the GIL with.
struct OwnedGroups(Vec<OwnedGroup>);

/// freq_hz, data row-major, n_rows, weights.
type OwnedGroup = (Vec<f64>, Vec<Complex64>, usize, Option<Vec<f64>>);

impl OwnedGroups {
    fn new(groups: &PyRefineGroups<'_>) -> Self {
        OwnedGroups(
            groups
                .iter()
                .map(|(f, d, w)| {
                    let d = numpy_to_array2(d);
                    let rows = d.nrows();
                    (
                        numpy_to_vec(f),
                        d.into_raw_vec_and_offset().0,
                        rows,
                        w.as_ref().map(numpy_to_vec),
                    )
                })
                .collect(),
        )
    }

    fn groups(&self) -> Vec<RefineGroup<'_>> {
        self.0
            .iter()
            .map(|(f, d, rows, w)| RefineGroup {
                freq_hz: f,
                data: d,
                n_rows: *rows,
                weights: w.as_deref(),
            })
            .collect()
    }
}

/// The inputs of both refinements, converted: the groups, the poles and the options.
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python calls, one to one
fn refinement_inputs(
    groups: &PyRefineGroups<'_>,
    poles: &PyReadonlyArray1<'_, Complex64>,
    conjugate: &str,
    residuals: bool,
    max_iter: usize,
    noise_half_width: usize,
    noise_max_lag: usize,
) -> PyResult<(OwnedGroups, Vec<Complex64>, RefineOptions)> {
    let opts = RefineOptions {
        conjugate: parse("conjugate", conjugate)?,
        residuals,
        max_iter,
        noise: NoiseOptions {
            half_width: noise_half_width,
            max_lag: noise_max_lag,
        },
    };
    Ok((OwnedGroups::new(groups), numpy_to_vec(poles), opts))
}

/// Nonlinear least-squares refinement of `poles` [rad/s] on the LSFD model of `groups` ((freq_hz (n,), data
/// (n_rows, n), weights (n,) or None) per group), with the covariance of the refined poles.
#[pyfunction]
#[pyo3(signature = (groups, poles, *, conjugate, residuals, max_iter, noise_half_width, noise_max_lag))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn refine_poles(
    py: Python<'_>,
    groups: PyRefineGroups<'_>,
    poles: PyReadonlyArray1<'_, Complex64>,
    conjugate: &str,
    residuals: bool,
    max_iter: usize,
    noise_half_width: usize,
    noise_max_lag: usize,
) -> PyResult<PyRefinement> {
    let (owned, p, opts) = refinement_inputs(
        &groups,
        &poles,
        conjugate,
        residuals,
        max_iter,
        noise_half_width,
        noise_max_lag,
    )?;
    let r = detached(py, move || core_refine(&owned.groups(), &p, &opts))?;
    let np = 2 * r.poles.len();
    Ok(PyRefinement {
        poles: vec_to_numpy(py, r.poles),
        converged: r.converged,
        iterations: r.iterations,
        cost_start: r.cost_start,
        cost: r.cost,
        freq_std: vec_to_numpy(py, r.freq_std),
        damping_std: vec_to_numpy(py, r.damping_std),
        cov: array_to_numpy(
            py,
            ndarray::Array2::from_shape_vec((np, np), r.cov).expect("2M × 2M covariance"),
        ),
    })
}

/// Poles refined band by band: `poles` [rad/s] (the start where not `refined`), `refined` per mode, `freq_std`
/// [Hz] and `damping_std` (NaN where not refined).
#[pyclass(frozen, get_all, name = "BandRefinement", module = "gearoma._core")]
pub(crate) struct PyBandRefinement {
    poles: Py<PyArray1<Complex64>>,
    refined: Py<PyArray1<bool>>,
    freq_std: Py<PyArray1<f64>>,
    damping_std: Py<PyArray1<f64>>,
}

/// Band-by-band refinement of `poles` [rad/s] on the LSFD model of `groups` (as `refine_poles`), the fallback
/// where the joint refinement is rejected.
#[pyfunction]
#[pyo3(signature = (groups, poles, *, conjugate, residuals, max_iter, noise_half_width, noise_max_lag))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
fn refine_bands(
    py: Python<'_>,
    groups: PyRefineGroups<'_>,
    poles: PyReadonlyArray1<'_, Complex64>,
    conjugate: &str,
    residuals: bool,
    max_iter: usize,
    noise_half_width: usize,
    noise_max_lag: usize,
) -> PyResult<PyBandRefinement> {
    let (owned, p, opts) = refinement_inputs(
        &groups,
        &poles,
        conjugate,
        residuals,
        max_iter,
        noise_half_width,
        noise_max_lag,
    )?;
    let r = detached(py, move || core_refine_bands(&owned.groups(), &p, &opts))?;
    Ok(PyBandRefinement {
        poles: vec_to_numpy(py, r.poles),
        refined: vec_to_numpy(py, r.refined),
        freq_std: vec_to_numpy(py, r.freq_std),
        damping_std: vec_to_numpy(py, r.damping_std),
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRefinement>()?;
    m.add_function(wrap_pyfunction!(refine_poles, m)?)?;
    m.add_class::<PyBandRefinement>()?;
    m.add_function(wrap_pyfunction!(refine_bands, m)?)?;
    m.add_class::<PyFrfGroup>()?;
    m.add_class::<PyDiagram>()?;
    m.add_class::<PyResidues>()?;
    m.add_function(wrap_pyfunction!(plscf, m)?)?;
    m.add_function(wrap_pyfunction!(lsce, m)?)?;
    m.add_function(wrap_pyfunction!(lsfd, m)?)?;
    Ok(())
}
