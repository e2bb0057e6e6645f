//! Bindings of model updating: the bench's sensitivities, bearing loads and damping model (functions on a
//! `_core.Bench`), and `_core.Calibrator`, one calibration run of `crate::calibrate` advanced a few evaluations at a
//! time so that Python can show progress. Results cross as typed records.

use super::convert::{matrix_to_numpy, vec_to_numpy};
use super::detached;
use super::model::PyBench;
use crate::calibrate::{Calibrator, Family, LoadTargets, Method, Pairing, Problem, Settings, TargetShapes};
use crate::model::{Damping, ModalOptions};
use crate::named::parse;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// (freq_hz, multiplet index per mode, ∂ln f_k/∂ln s_g matrix) as `bench_sensitivity` returns them.
type SensitivityArrays = (Py<PyArray1<f64>>, Vec<usize>, Py<PyArray2<f64>>);

/// ∂ln f_k/∂ln s_g for every elastic mode k and group g of parameter names: (freq_hz, multiplet, matrix).
#[pyfunction]
fn bench_sensitivity(
    py: Python<'_>,
    bench: &PyBench,
    groups: Vec<Vec<String>>,
    rigid_below_hz: f64,
    multiplicity_tol: f64,
) -> PyResult<SensitivityArrays> {
    let b = bench.inner.clone();
    let opts = ModalOptions {
        rigid_below_hz,
        multiplicity_tol,
    };
    let (modes, s) = detached(py, move || b.sensitivity(&groups, &opts))?;
    Ok((
        vec_to_numpy(py, modes.freq_hz),
        modes.multiplet,
        matrix_to_numpy(py, &s),
    ))
}

/// The bearings' static loads with the Hertz law: (body, exponent, reference force N, force N, stiffness scale).
#[pyfunction]
fn bench_bearing_loads(bench: &PyBench) -> Vec<(String, f64, f64, f64, f64)> {
    bench
        .inner
        .bearing_loads()
        .iter()
        .map(|l| (l.body.clone(), l.exponent, l.reference_force, l.force, l.scale))
        .collect()
}

/// A copy of `bench` with modal damping ζ per multiplet (`zeta` non-empty), or Rayleigh damping (`zeta` None).
#[pyfunction]
#[pyo3(signature = (bench, zeta))]
fn bench_with_damping(bench: &PyBench, zeta: Option<Vec<f64>>) -> PyResult<PyBench> {
    let model = zeta.map_or(Damping::Rayleigh, Damping::Modal);
    Ok(PyBench {
        inner: bench.inner.with_damping(model)?,
    })
}

/// ("rayleigh", []) or ("modal", ζ per multiplet).
#[pyfunction]
fn bench_damping_model(bench: &PyBench) -> (&'static str, Vec<f64>) {
    match bench.inner.damping_model() {
        Damping::Rayleigh => ("rayleigh", vec![]),
        Damping::Modal(z) => ("modal", z.clone()),
    }
}

/// ζ of each elastic mode of the bench's `modes()` under its damping model.
#[pyfunction]
fn bench_damping_ratios(py: Python<'_>, bench: &PyBench) -> PyResult<Py<PyArray1<f64>>> {
    let b = bench.inner.clone();
    let z = detached(py, move || {
        let modes = b.modes(&ModalOptions::default())?;
        Ok(b.damping_ratios(&modes))
    })?;
    Ok(vec_to_numpy(py, z))
}

/// One load's model at θ: every multiplet (Hz, in the fitted family), the model frequency paired with each target
/// (Hz), and the unused multiplets inside the band (Hz).
#[pyclass(frozen, get_all, name = "CalibrationLoad", module = "gearoma._core")]
pub(crate) struct PyCalibrationLoad {
    multiplets_hz: Py<PyArray1<f64>>,
    paired_hz: Py<PyArray1<f64>>,
    unused_hz: Py<PyArray1<f64>>,
}

/// The uncertainty of θ (ln factors): σ used (ln units) and whether it was estimated from the residuals, the
/// observed rows, the covariance, the singular values of the information square root and its directions
/// (columns).
#[pyclass(frozen, get_all, name = "CalibrationUncertainty", module = "gearoma._core")]
pub(crate) struct PyUncertainty {
    sigma: f64,
    estimated: bool,
    n_observed: usize,
    covariance: Py<PyArray2<f64>>,
    singular_values: Py<PyArray1<f64>>,
    directions: Py<PyArray2<f64>>,
}

/// One calibration run (see `gearoma.calibrate`).
#[pyclass(name = "Calibrator", module = "gearoma._core")]
pub(crate) struct PyCalibrator {
    inner: Calibrator,
}

/// Per load: (DOF indices, real part, imaginary part) of the target shapes, rows per target.
type Shapes = Option<(Vec<usize>, Vec<Vec<f64>>, Vec<Vec<f64>>)>;

#[pymethods]
impl PyCalibrator {
    /// `benches[i]` is the bench at load i before scaling, `targets[i]` its frequencies (Hz, NaN unobserved) in
    /// `bands[i]` (Hz); `groups` the parameter names of each group; `prior` per group (ln μ, σ) or None; bounds and
    /// start in ln factors.
    #[new]
    #[pyo3(signature = (benches, targets, bands, shapes, groups, *, pairing, family, sigma, prior, method, lower,
        upper, start, max_evaluations, ftol, xtol, gtol))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        benches: Vec<PyRef<'_, PyBench>>,
        targets: Vec<Vec<f64>>,
        bands: Vec<(f64, f64)>,
        shapes: Vec<Shapes>,
        groups: Vec<Vec<String>>,
        pairing: &str,
        family: &str,
        sigma: f64,
        prior: Vec<Option<(f64, f64)>>,
        method: &str,
        lower: Vec<f64>,
        upper: Vec<f64>,
        start: Vec<f64>,
        max_evaluations: usize,
        ftol: f64,
        xtol: f64,
        gtol: f64,
    ) -> PyResult<Self> {
        let (pairing, family, method): (Pairing, Family, Method) = (
            parse("pairing", pairing)?,
            parse("family", family)?,
            parse("method", method)?,
        );
        if targets.len() != benches.len() || bands.len() != benches.len() || shapes.len() != benches.len() {
            return Err(PyValueError::new_err(
                "targets: one target list, band and shape set per load",
            ));
        }
        let loads: Vec<LoadTargets> = benches
            .iter()
            .zip(targets)
            .zip(bands)
            .zip(shapes)
            .map(|(((b, freq_hz), band), s)| LoadTargets {
                base: b.inner.clone(),
                freq_hz,
                band,
                shapes: s.map(|(dofs, re, im)| TargetShapes { dofs, re, im }),
            })
            .collect();
        let settings = Settings {
            ftol,
            xtol,
            gtol,
            max_evaluations,
        };
        let inner = detached(py, move || {
            let problem = Problem::new(loads, groups, pairing, family, sigma, prior)?;
            Calibrator::new(problem, start, method, (lower, upper), settings)
        })?;
        Ok(PyCalibrator { inner })
    }

    /// Take up to `n` evaluations (GIL released); false once the run has stopped.
    fn advance(&mut self, py: Python<'_>, n: usize) -> PyResult<bool> {
        let c = &mut self.inner;
        detached(py, move || Ok(c.advance(n)))
    }

    /// The current ln factors.
    #[getter]
    fn theta(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vec_to_numpy(py, self.inner.theta().to_vec())
    }

    /// ½‖r‖² at the current factors (rows weighted by 1/σ).
    #[getter]
    fn cost(&self) -> f64 {
        self.inner.cost()
    }

    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }

    /// "running", "gtol", "ftol", "xtol" or "max_evaluations".
    #[getter]
    fn status(&self) -> &'static str {
        self.inner.status().name()
    }

    /// The residual rows (ln units × 1/σ) at the current factors.
    #[getter]
    fn residuals(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vec_to_numpy(py, self.inner.evaluation().residuals.as_slice().to_vec())
    }

    /// Each load's model at ln factors `theta` (the current ones if None).
    #[pyo3(signature = (theta=None))]
    fn loads(&self, py: Python<'_>, theta: Option<Vec<f64>>) -> PyResult<Vec<PyCalibrationLoad>> {
        let e = match theta {
            None => self.inner.evaluation().clone(),
            Some(t) => {
                if t.len() != self.inner.problem.n_params() {
                    return Err(PyValueError::new_err("theta: one value per group"));
                }
                let problem = &self.inner.problem;
                detached(py, move || problem.evaluate(&t))?
            }
        };
        Ok(e.loads
            .into_iter()
            .map(|l| PyCalibrationLoad {
                multiplets_hz: vec_to_numpy(py, l.multiplets_hz),
                paired_hz: vec_to_numpy(py, l.paired_hz),
                unused_hz: vec_to_numpy(py, l.unused_hz),
            })
            .collect())
    }

    /// The posterior uncertainty with relative frequency uncertainty `sigma` (estimated from the residuals if
    /// None).
    #[pyo3(signature = (sigma=None))]
    fn uncertainty(&self, py: Python<'_>, sigma: Option<f64>) -> PyUncertainty {
        let u = self.inner.uncertainty(sigma);
        PyUncertainty {
            sigma: u.sigma,
            estimated: u.estimated,
            n_observed: u.n_observed,
            covariance: matrix_to_numpy(py, &u.covariance),
            singular_values: vec_to_numpy(py, u.singular_values),
            directions: matrix_to_numpy(py, &u.directions),
        }
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCalibrator>()?;
    m.add_class::<PyCalibrationLoad>()?;
    m.add_class::<PyUncertainty>()?;
    m.add_function(wrap_pyfunction!(bench_sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(bench_bearing_loads, m)?)?;
    m.add_function(wrap_pyfunction!(bench_with_damping, m)?)?;
    m.add_function(wrap_pyfunction!(bench_damping_model, m)?)?;
    m.add_function(wrap_pyfunction!(bench_damping_ratios, m)?)?;
    Ok(())
}
