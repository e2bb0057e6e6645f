//! Bindings of `crate::model`: `_core.Bench` and `_core.Stage` (frozen classes holding the Rust model; another
//! binding file borrows `PyBench::inner`), with their modes and static state as typed records.

use super::convert::{array_to_numpy, matrix_to_numpy, numpy_to_vec, vec_to_numpy, vector_to_numpy};
use super::detached;
use crate::model::{Bench, Member, ModalOptions, Modes, ParamValue, Reference, Stage};
use crate::named::{parse, Named};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

/// (name, value) pairs from Python: int, float or str values (bool is refused, it is no parameter's type).
fn overrides(items: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Vec<(String, ParamValue)>> {
    items
        .into_iter()
        .map(|(name, v)| {
            let value = if v.is_instance_of::<PyBool>() {
                return Err(PyTypeError::new_err(format!(
                    "{name}: expected a number or a string, got a bool"
                )));
            } else if v.is_instance_of::<PyString>() {
                ParamValue::Text(v.extract()?)
            } else if let Ok(i) = v.extract::<i64>() {
                ParamValue::Int(i)
            } else if let Ok(x) = v.extract::<f64>() {
                ParamValue::Real(x)
            } else {
                return Err(PyTypeError::new_err(format!(
                    "{name}: expected a number or a string, got {}",
                    v.get_type().name()?
                )));
            };
            Ok((name, value))
        })
        .collect()
}

fn param_list<'py>(py: Python<'py>, list: Vec<(String, ParamValue)>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    list.into_iter()
        .map(|(name, v)| {
            let obj = match v {
                ParamValue::Real(x) => x.into_pyobject(py)?.into_any(),
                ParamValue::Int(i) => i.into_pyobject(py)?.into_any(),
                ParamValue::Text(s) => s.into_pyobject(py)?.into_any(),
            };
            Ok((name, obj))
        })
        .collect()
}

/// Natural modes (see `crate::model::Modes`): the `dof_labels` of the rows of `shapes` (n_dof, n_modes), and per
/// mode `freq_hz`, `kind`, `in_plane`, `multiplicity`, `multiplet`; energy shares `strain_energy` (groups × modes)
/// and `kinetic_energy` (bodies × modes) with their row names; the rigid modes `rigid_freq_hz`, `rigid_shapes`.
#[pyclass(frozen, get_all, name = "Modes", module = "gearoma._core")]
pub(crate) struct PyModes {
    dof_labels: Vec<String>,
    freq_hz: Py<PyArray1<f64>>,
    shapes: Py<PyArray2<f64>>,
    kind: Vec<&'static str>,
    in_plane: Py<PyArray1<bool>>,
    multiplicity: Py<PyArray1<i64>>,
    multiplet: Py<PyArray1<i64>>,
    strain_energy: Py<PyArray2<f64>>,
    strain_energy_names: Vec<String>,
    kinetic_energy: Py<PyArray2<f64>>,
    kinetic_energy_names: Vec<String>,
    rigid_freq_hz: Py<PyArray1<f64>>,
    rigid_shapes: Py<PyArray2<f64>>,
}

impl PyModes {
    fn new(py: Python<'_>, m: Modes) -> Self {
        let ints = |v: Vec<usize>| vec_to_numpy(py, v.into_iter().map(|i| i as i64).collect());
        PyModes {
            dof_labels: m.dof_labels,
            freq_hz: vec_to_numpy(py, m.freq_hz),
            shapes: matrix_to_numpy(py, &m.shapes),
            kind: m.kind.iter().map(|k| k.name()).collect(),
            in_plane: vec_to_numpy(py, m.in_plane),
            multiplicity: ints(m.multiplicity),
            multiplet: ints(m.multiplet),
            strain_energy: matrix_to_numpy(py, &m.strain_energy),
            strain_energy_names: m.strain_energy_names,
            kinetic_energy: matrix_to_numpy(py, &m.kinetic_energy),
            kinetic_energy_names: m.kinetic_energy_names,
            rigid_freq_hz: vec_to_numpy(py, m.rigid_freq_hz),
            rigid_shapes: matrix_to_numpy(py, &m.rigid_shapes),
        }
    }
}

/// The bench's static state (see `crate::model::StaticState`): deflection `q` [m, rad], `mesh_force` [N], the
/// shaft and ring torques [N·m], the reaction ring's rotation [rad], and the removed rigid mode(s).
#[pyclass(frozen, get_all, name = "StaticSolution", module = "gearoma._core")]
pub(crate) struct PyStaticSolution {
    q: Py<PyArray1<f64>>,
    mesh_force: Py<PyArray1<f64>>,
    sun_shaft_torque: f64,
    carrier_shaft_torque: f64,
    test_ring_torque: f64,
    reaction_ring_rotation: f64,
    rigid_freq_hz: Py<PyArray1<f64>>,
    rigid_modes: Py<PyArray2<f64>>,
}

/// The two-stage back-to-back bench (Rust `crate::model::Bench`).
#[pyclass(name = "Bench", module = "gearoma._core", frozen)]
pub(crate) struct PyBench {
    pub(crate) inner: Bench,
}

#[pymethods]
impl PyBench {
    /// The paper preset at `load` N·m with base radii `geometry` ("table3" or "iso"), then `overrides`.
    #[staticmethod]
    #[pyo3(signature = (load, extrapolate, geometry, overrides))]
    fn paper(
        load: f64,
        extrapolate: bool,
        geometry: &str,
        overrides: Vec<(String, Bound<'_, PyAny>)>,
    ) -> PyResult<Self> {
        let bench = Bench::paper_with_geometry(load, extrapolate, parse("geometry", geometry)?)?;
        let inner = bench.with_params(&self::overrides(overrides)?)?;
        Ok(PyBench { inner })
    }

    /// A copy with the named parameters replaced.
    fn with_params(&self, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        Ok(PyBench {
            inner: self.inner.with_params(&self::overrides(overrides)?)?,
        })
    }

    /// Every named parameter and its value.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        param_list(py, self.inner.param_list())
    }

    #[getter]
    fn n_dof(&self) -> usize {
        self.inner.n_dof()
    }

    #[getter]
    fn dof_labels(&self) -> Vec<String> {
        self.inner.dof_labels().to_vec()
    }

    #[getter]
    fn mesh_labels(&self) -> Vec<String> {
        self.inner.mesh_labels().to_vec()
    }

    fn dof_index(&self, label: &str) -> PyResult<usize> {
        Ok(self.inner.dof_index(label)?)
    }

    fn mass(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        matrix_to_numpy(py, &self.inner.mass())
    }

    fn k_fixed(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        matrix_to_numpy(py, &self.inner.k_fixed())
    }

    fn k_mean(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        matrix_to_numpy(py, &self.inner.k_mean())
    }

    fn damping(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let bench = self.inner.clone();
        let c = detached(py, move || bench.damping())?;
        Ok(matrix_to_numpy(py, &c))
    }

    fn mesh_vectors(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        matrix_to_numpy(py, &self.inner.mesh_vectors())
    }

    fn mean_mesh_stiffness(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vector_to_numpy(py, &self.inner.mean_mesh_stiffness())
    }

    fn load_vector(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vector_to_numpy(py, &self.inner.load_vector())
    }

    fn rayleigh(&self) -> (f64, f64) {
        self.inner.rayleigh()
    }

    /// Eigen-analysis at mean mesh stiffness.
    fn modes(&self, py: Python<'_>, rigid_below_hz: f64, multiplicity_tol: f64) -> PyResult<PyModes> {
        let bench = self.inner.clone();
        let options = ModalOptions {
            rigid_below_hz,
            multiplicity_tol,
        };
        let m = detached(py, move || bench.modes(&options))?;
        Ok(PyModes::new(py, m))
    }

    /// Static state under the arm torque.
    fn static_solution(&self, py: Python<'_>) -> PyResult<PyStaticSolution> {
        let bench = self.inner.clone();
        let s = detached(py, move || bench.static_solution())?;
        Ok(PyStaticSolution {
            q: vector_to_numpy(py, &s.q),
            mesh_force: vec_to_numpy(py, s.mesh_force),
            sun_shaft_torque: s.sun_shaft_torque,
            carrier_shaft_torque: s.carrier_shaft_torque,
            test_ring_torque: s.test_ring_torque,
            reaction_ring_rotation: s.reaction_ring_rotation,
            rigid_freq_hz: vec_to_numpy(py, s.rigid_freq_hz),
            rigid_modes: matrix_to_numpy(py, &s.rigid_modes),
        })
    }

    /// Gear-mesh order referenced to "input", "sun" or "carrier".
    fn gear_mesh_order(&self, reference: &str) -> PyResult<f64> {
        let r: Reference = parse("reference", reference)?;
        Ok(self.inner.kinematics().gear_mesh_order(r))
    }

    /// Characteristic orders (name, order) referenced to "input", "sun" or "carrier".
    fn orders(&self, reference: &str) -> PyResult<Vec<(&'static str, f64)>> {
        let r: Reference = parse("reference", reference)?;
        Ok(self.inner.kinematics().orders(r))
    }

    /// Revolutions of sun, carrier, ring and planet per input revolution, and mesh cycles per input revolution.
    fn kinematics(&self) -> Vec<(&'static str, f64)> {
        let k = self.inner.kinematics();
        vec![
            ("sun", k.revs_per_input_rev(Member::Sun)),
            ("carrier", k.revs_per_input_rev(Member::Carrier)),
            ("ring", k.revs_per_input_rev(Member::Ring)),
            ("planet", k.revs_per_input_rev(Member::Planet)),
            ("mesh", k.mesh_cycles_per_input_rev()),
        ]
    }

    /// k_j at mesh phases `phi` [mesh cycles], averaged over [φ − width/2, φ + width/2] (width 0: point values);
    /// shape (n_mesh, len(phi)), N/m.
    fn mesh_stiffness(
        &self,
        py: Python<'_>,
        phi: PyReadonlyArray1<'_, f64>,
        width: f64,
    ) -> PyResult<Py<PyArray2<f64>>> {
        let phi = numpy_to_vec(&phi);
        let sched = self.inner.mesh_schedule();
        let out = detached(py, move || sched.k_table(&phi, width))?;
        Ok(array_to_numpy(py, out))
    }

    /// Per-mesh minimum stiffness over a cycle, N/m.
    fn mesh_stiffness_min(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        vec_to_numpy(py, self.inner.mesh_schedule().k_min())
    }
}

/// One planetary stage (Rust `crate::model::Stage`).
#[pyclass(name = "Stage", module = "gearoma._core", frozen)]
pub(crate) struct PyStage {
    inner: Stage,
}

#[pymethods]
impl PyStage {
    /// Lin & Parker (1999) Table 1 with `n_planets` planets.
    #[staticmethod]
    fn lin_parker_1999(n_planets: i64) -> PyResult<Self> {
        Ok(PyStage {
            inner: Stage::lin_parker_1999(n_planets)?,
        })
    }

    /// Stage "R" or "T" of the paper's bench at `load` N·m.
    #[staticmethod]
    fn paper(stage: &str, load: f64, extrapolate: bool) -> PyResult<Self> {
        Ok(PyStage {
            inner: Stage::paper(parse("stage", stage)?, load, extrapolate)?,
        })
    }

    fn with_params(&self, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        Ok(PyStage {
            inner: self.inner.with_params(&self::overrides(overrides)?)?,
        })
    }

    fn params<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        param_list(py, self.inner.param_list())
    }

    fn dof_labels(&self, planar: bool) -> Vec<String> {
        self.inner.dof_labels(planar)
    }

    /// (M, K̄) with the meshes at mean stiffness.
    fn matrices(&self, py: Python<'_>, planar: bool) -> (Py<PyArray2<f64>>, Py<PyArray2<f64>>) {
        (
            matrix_to_numpy(py, &self.inner.mass(planar)),
            matrix_to_numpy(py, &self.inner.stiffness(planar)),
        )
    }

    fn modes(&self, py: Python<'_>, planar: bool, rigid_below_hz: f64, multiplicity_tol: f64) -> PyResult<PyModes> {
        let stage = self.inner.clone();
        let options = ModalOptions {
            rigid_below_hz,
            multiplicity_tol,
        };
        let m = detached(py, move || stage.modes(planar, &options))?;
        Ok(PyModes::new(py, m))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBench>()?;
    m.add_class::<PyStage>()?;
    m.add_class::<PyModes>()?;
    m.add_class::<PyStaticSolution>()?;
    Ok(())
}
