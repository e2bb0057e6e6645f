//! Bindings of `crate::model`: `_core.Bench` and `_core.Stage` (frozen classes holding the Rust model; another
//! binding file borrows `PyBench::inner`), with results as dicts of NumPy arrays that `gearoma.model` wraps.

use super::{detached, to_pyerr};
use crate::model::{Bench, ModalOptions, Modes, PaperGeometry, ParamValue, Reference, Stage};
use nalgebra::{DMatrix, DVector};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    ndarray::Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn vector<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_vec().into_pyarray(py)
}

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

fn modes_dict<'py>(py: Python<'py>, m: Modes) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("dof_labels", m.dof_labels)?;
    d.set_item("freq_hz", m.freq_hz.into_pyarray(py))?;
    d.set_item("shapes", matrix(py, &m.shapes))?;
    d.set_item("kind", m.kind.iter().map(|k| k.name()).collect::<Vec<_>>())?;
    d.set_item("in_plane", m.in_plane.into_pyarray(py))?;
    d.set_item("multiplicity", m.multiplicity.into_pyarray(py))?;
    d.set_item("multiplet", m.multiplet.into_pyarray(py))?;
    d.set_item("strain_energy", matrix(py, &m.strain_energy))?;
    d.set_item("strain_energy_names", m.strain_energy_names)?;
    d.set_item("kinetic_energy", matrix(py, &m.kinetic_energy))?;
    d.set_item("kinetic_energy_names", m.kinetic_energy_names)?;
    d.set_item("rigid_freq_hz", m.rigid_freq_hz.into_pyarray(py))?;
    d.set_item("rigid_shapes", matrix(py, &m.rigid_shapes))?;
    Ok(d)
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
        let geometry = PaperGeometry::parse(geometry).map_err(to_pyerr)?;
        let bench = Bench::paper_with_geometry(load, extrapolate, geometry).map_err(to_pyerr)?;
        let inner = bench.with_params(&self::overrides(overrides)?).map_err(to_pyerr)?;
        Ok(PyBench { inner })
    }

    /// A copy with the named parameters replaced.
    fn with_params(&self, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        Ok(PyBench {
            inner: self.inner.with_params(&self::overrides(overrides)?).map_err(to_pyerr)?,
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
        self.inner.dof_index(label).map_err(to_pyerr)
    }

    fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.mass())
    }

    fn k_fixed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.k_fixed())
    }

    fn k_mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.k_mean())
    }

    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let bench = self.inner.clone();
        let c = detached(py, move || bench.damping())?;
        Ok(matrix(py, &c))
    }

    fn mesh_vectors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.mesh_vectors())
    }

    fn mean_mesh_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.mean_mesh_stiffness())
    }

    fn load_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, &self.inner.load_vector())
    }

    fn rayleigh(&self) -> (f64, f64) {
        self.inner.rayleigh()
    }

    /// Eigen-analysis at mean mesh stiffness, as a dict of arrays.
    fn modes<'py>(&self, py: Python<'py>, rigid_below_hz: f64, multiplicity_tol: f64) -> PyResult<Bound<'py, PyDict>> {
        let bench = self.inner.clone();
        let m = detached(py, move || {
            bench.modes(&ModalOptions {
                rigid_below_hz,
                multiplicity_tol,
            })
        })?;
        modes_dict(py, m)
    }

    /// Static state under the arm torque, as a dict.
    fn static_solution<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let bench = self.inner.clone();
        let s = detached(py, move || bench.static_solution())?;
        let d = PyDict::new(py);
        d.set_item("q", vector(py, &s.q))?;
        d.set_item("mesh_force", s.mesh_force.into_pyarray(py))?;
        d.set_item("sun_shaft_torque", s.sun_shaft_torque)?;
        d.set_item("carrier_shaft_torque", s.carrier_shaft_torque)?;
        d.set_item("test_ring_torque", s.test_ring_torque)?;
        d.set_item("reaction_ring_rotation", s.reaction_ring_rotation)?;
        d.set_item("rigid_freq_hz", s.rigid_freq_hz.into_pyarray(py))?;
        d.set_item("rigid_modes", matrix(py, &s.rigid_modes))?;
        Ok(d)
    }

    /// Gear-mesh order referenced to "input", "sun" or "carrier".
    fn gear_mesh_order(&self, reference: &str) -> PyResult<f64> {
        let r = Reference::parse(reference).map_err(to_pyerr)?;
        Ok(self.inner.kinematics().gear_mesh_order(r))
    }

    /// Characteristic orders (name, order) referenced to "input", "sun" or "carrier".
    fn orders(&self, reference: &str) -> PyResult<Vec<(&'static str, f64)>> {
        let r = Reference::parse(reference).map_err(to_pyerr)?;
        Ok(self.inner.kinematics().orders(r))
    }

    /// Revolutions of sun, carrier, ring and planet per input revolution, and mesh cycles per input revolution.
    fn kinematics(&self) -> Vec<(&'static str, f64)> {
        use crate::model::Member;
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
    fn mesh_stiffness<'py>(
        &self,
        py: Python<'py>,
        phi: PyReadonlyArray1<'py, f64>,
        width: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let phi: Vec<f64> = phi.as_array().iter().copied().collect();
        let sched = self.inner.mesh_schedule();
        let out = detached(py, move || {
            let n = sched.n_mesh();
            let mut out = ndarray::Array2::zeros((n, phi.len()));
            let mut k = vec![0.0; n];
            for (i, &p) in phi.iter().enumerate() {
                if width == 0.0 {
                    sched.k_point(p, &mut k);
                } else {
                    sched.k_average(p - width / 2.0, p + width / 2.0, &mut k);
                }
                out.column_mut(i).iter_mut().zip(&k).for_each(|(o, v)| *o = *v);
            }
            Ok(out)
        })?;
        Ok(out.into_pyarray(py))
    }

    /// Per-mesh minimum stiffness over a cycle, N/m.
    fn mesh_stiffness_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.mesh_schedule().k_min().into_pyarray(py)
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
            inner: Stage::lin_parker_1999(n_planets).map_err(to_pyerr)?,
        })
    }

    /// Stage "R" or "T" of the paper's bench at `load` N·m.
    #[staticmethod]
    fn paper(stage: &str, load: f64, extrapolate: bool) -> PyResult<Self> {
        Ok(PyStage {
            inner: Stage::paper(stage, load, extrapolate).map_err(to_pyerr)?,
        })
    }

    fn with_params(&self, overrides: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        Ok(PyStage {
            inner: self.inner.with_params(&self::overrides(overrides)?).map_err(to_pyerr)?,
        })
    }

    fn params<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        param_list(py, self.inner.param_list())
    }

    fn dof_labels(&self, planar: bool) -> Vec<String> {
        self.inner.dof_labels(planar)
    }

    /// (M, K̄) with the meshes at mean stiffness.
    fn matrices<'py>(&self, py: Python<'py>, planar: bool) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
        (
            matrix(py, &self.inner.mass(planar)),
            matrix(py, &self.inner.stiffness(planar)),
        )
    }

    fn modes<'py>(
        &self,
        py: Python<'py>,
        planar: bool,
        rigid_below_hz: f64,
        multiplicity_tol: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let stage = self.inner.clone();
        let m = detached(py, move || {
            stage.modes(
                planar,
                &ModalOptions {
                    rigid_below_hz,
                    multiplicity_tol,
                },
            )
        })?;
        modes_dict(py, m)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBench>()?;
    m.add_class::<PyStage>()?;
    Ok(())
}
