//! Bindings of `crate::sim`: the run settings (`_core.Tacho`, `_core.RunSpec`, `_core.LinearOutput`) and
//! `_core.Simulation`, a batch of run-ups advanced in chunks (GIL released, runs in parallel with rayon) so that
//! Python can show progress between chunks, then finished into one `_core.RunRecord` per run.

use super::convert::{numpy_to_matrix, numpy_to_vec, vec_to_numpy};
use super::detached;
use super::model::PyBench;
use crate::error::Result;
use crate::model::Bench;
use crate::named::parse;
use crate::sim::{
    advance_all, bench_simulations, generic_simulation, Damping, GenericSystem, Initial, LinearOutput, Record, RunSpec,
    Settings, Simulation, Speed, Tacho,
};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// The tacho of a run: stripes per revolution, stripe fraction of a pitch, first rising edge as a fraction of a
/// pitch, edge duration [s], low and high levels [V].
#[pyclass(frozen, name = "Tacho", module = "gearoma._core")]
pub(crate) struct PyTacho {
    inner: Tacho,
}

#[pymethods]
impl PyTacho {
    #[new]
    #[pyo3(signature = (*, ppr, duty, phase, rise_time, low, high))]
    fn new(ppr: usize, duty: f64, phase: f64, rise_time: f64, low: f64, high: f64) -> PyResult<Self> {
        Ok(PyTacho {
            inner: Tacho::new(ppr, duty, phase, rise_time, low, high)?,
        })
    }
}

/// What every run of a batch shares (names as in `gearoma.simulate_runup`): the speed, a ramp `rpm` =
/// (start, end) or samples `speed` = (t [s], rpm), and the integration settings.
#[pyclass(frozen, name = "RunSpec", module = "gearoma._core")]
pub(crate) struct PyRunSpec {
    inner: RunSpec,
}

#[pymethods]
impl PyRunSpec {
    #[new]
    #[pyo3(signature = (*, rpm, speed, duration, fs, fs_out, solver, stiffness_sampling, hht_alpha, tacho))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call, one to one
    fn new(
        py: Python<'_>,
        rpm: Option<(f64, f64)>,
        speed: Option<(PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)>,
        duration: f64,
        fs: f64,
        fs_out: f64,
        solver: &str,
        stiffness_sampling: &str,
        hht_alpha: f64,
        tacho: &PyTacho,
    ) -> PyResult<Self> {
        let speed = Speed::from_options(rpm, speed.map(|(t, r)| (numpy_to_vec(&t), numpy_to_vec(&r))))?;
        let settings = Settings {
            fs,
            fs_out,
            duration,
            solver: parse("solver", solver)?,
            sampling: parse("stiffness_sampling", stiffness_sampling)?,
            hht_alpha,
            tacho: tacho.inner.clone(),
        };
        let inner = detached(py, move || RunSpec::new(speed, settings))?;
        Ok(PyRunSpec { inner })
    }
}

/// A linear output row·z of a generic system, z the `quantity` ("displacement", "velocity" or "acceleration");
/// `unit` None is m, m/s or m/s^2 after the quantity.
#[pyclass(frozen, name = "LinearOutput", module = "gearoma._core")]
pub(crate) struct PyLinearOutput {
    inner: LinearOutput,
}

#[pymethods]
impl PyLinearOutput {
    #[new]
    #[pyo3(signature = (name, quantity, row, unit=None))]
    fn new(name: String, quantity: &str, row: PyReadonlyArray1<'_, f64>, unit: Option<String>) -> PyResult<Self> {
        Ok(PyLinearOutput {
            inner: LinearOutput {
                name,
                unit,
                source: parse("outputs", quantity)?,
                row: numpy_to_vec(&row),
            },
        })
    }
}

/// C of a generic system: a matrix, or Rayleigh (α [1/s], β [s]).
#[derive(FromPyObject)]
enum DampingArg<'py> {
    Matrix(PyReadonlyArray2<'py, f64>),
    Rayleigh((f64, f64)),
}

/// One finished run at the output rate `fs` [Hz]: times `t` [s], input speed `rpm` and angle `angle` [rev], the
/// `tacho` signal [V] and its exact pulses (`pulse_times` [s], `pulse_angles` [rev]); the outputs `channels` (in
/// the order of `names`, with `units`); the integration `steps` taken and the matrices the solver `factors`.
#[pyclass(frozen, get_all, name = "RunRecord", module = "gearoma._core")]
pub(crate) struct PyRunRecord {
    fs: f64,
    t: Py<PyArray1<f64>>,
    rpm: Py<PyArray1<f64>>,
    angle: Py<PyArray1<f64>>,
    tacho: Py<PyArray1<f64>>,
    pulse_times: Py<PyArray1<f64>>,
    pulse_angles: Py<PyArray1<f64>>,
    names: Vec<String>,
    units: Vec<String>,
    channels: Vec<Py<PyArray1<f64>>>,
    steps: usize,
    factors: usize,
}

impl PyRunRecord {
    fn new(py: Python<'_>, r: Record) -> Self {
        let mut names = Vec::with_capacity(r.channels.len());
        let mut units = Vec::with_capacity(r.channels.len());
        let mut channels = Vec::with_capacity(r.channels.len());
        for (name, unit, x) in r.channels {
            names.push(name);
            units.push(unit);
            channels.push(vec_to_numpy(py, x));
        }
        PyRunRecord {
            fs: r.fs_out,
            t: vec_to_numpy(py, r.t),
            rpm: vec_to_numpy(py, r.rpm),
            angle: vec_to_numpy(py, r.angle),
            tacho: vec_to_numpy(py, r.tacho),
            pulse_times: vec_to_numpy(py, r.pulses.times),
            pulse_angles: vec_to_numpy(py, r.pulses.angles),
            names,
            units,
            channels,
            steps: r.steps,
            factors: r.factors,
        }
    }
}

/// A batch of runs in progress.
#[pyclass(name = "Simulation", module = "gearoma._core")]
pub(crate) struct PySimulation {
    runs: Option<Vec<Simulation>>,
}

impl PySimulation {
    fn runs(&mut self) -> PyResult<&mut Vec<Simulation>> {
        self.runs
            .as_mut()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation was already finished"))
    }
}

#[pymethods]
impl PySimulation {
    /// One run of the generic structure M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F with the bench model's mesh waves
    /// (see `crate::sim::generic_simulation`); `mesh_forces` adds "mesh_force[j]" = k_j v_jᵀ q for every mesh.
    #[staticmethod]
    #[pyo3(signature = (mass, damping, stiffness, mesh_vectors, load, k_mean, contact_ratio, offset, *,
        stiffness_ratio, mesh_wave, ramp_width, mesh_order, outputs, mesh_forces, q0, v0, run))]
    #[allow(clippy::too_many_arguments)] // the arguments of the Python call, one to one
    fn linear(
        py: Python<'_>,
        mass: PyReadonlyArray2<'_, f64>,
        damping: DampingArg<'_>,
        stiffness: PyReadonlyArray2<'_, f64>,
        mesh_vectors: PyReadonlyArray2<'_, f64>,
        load: PyReadonlyArray1<'_, f64>,
        k_mean: PyReadonlyArray1<'_, f64>,
        contact_ratio: PyReadonlyArray1<'_, f64>,
        offset: PyReadonlyArray1<'_, f64>,
        stiffness_ratio: f64,
        mesh_wave: &str,
        ramp_width: f64,
        mesh_order: f64,
        outputs: Vec<PyRef<'_, PyLinearOutput>>,
        mesh_forces: bool,
        q0: Option<PyReadonlyArray1<'_, f64>>,
        v0: Option<PyReadonlyArray1<'_, f64>>,
        run: &PyRunSpec,
    ) -> PyResult<Self> {
        let system = GenericSystem {
            mass: numpy_to_matrix(&mass),
            damping: match damping {
                DampingArg::Matrix(c) => Damping::Matrix(numpy_to_matrix(&c)),
                DampingArg::Rayleigh((alpha, beta)) => Damping::Rayleigh { alpha, beta },
            },
            stiffness: numpy_to_matrix(&stiffness),
            mesh_vectors: numpy_to_matrix(&mesh_vectors),
            load: numpy_to_vec(&load),
            k_mean: numpy_to_vec(&k_mean),
            contact_ratio: numpy_to_vec(&contact_ratio),
            offset: numpy_to_vec(&offset),
            mesh_wave: parse("mesh_wave", mesh_wave)?,
            ramp_width,
            stiffness_ratio,
            mesh_order,
        };
        let outputs: Vec<LinearOutput> = outputs.iter().map(|o| o.inner.clone()).collect();
        let initial = Initial {
            q0: q0.map(|a| numpy_to_vec(&a)),
            v0: v0.map(|a| numpy_to_vec(&a)),
        };
        let spec = run.inner.clone();
        let run = detached(py, move || {
            generic_simulation(system, outputs, mesh_forces, initial, spec)
        })?;
        Ok(PySimulation { runs: Some(vec![run]) })
    }

    /// Run-ups of several benches (one run each, in parallel), recording the outputs `outputs` (names as in
    /// `crate::sim::bench_channels`); ring sensors named without `@<deg>` sit at `sensor_angle` rad.
    #[staticmethod]
    #[pyo3(signature = (benches, *, outputs, sensor_angle, run))]
    fn bench(
        py: Python<'_>,
        benches: Vec<PyRef<'_, PyBench>>,
        outputs: Vec<String>,
        sensor_angle: f64,
        run: &PyRunSpec,
    ) -> PyResult<Self> {
        let benches: Vec<Bench> = benches.iter().map(|b| b.inner.clone()).collect();
        let spec = run.inner.clone();
        let runs = detached(py, move || bench_simulations(&benches, &spec, &outputs, sensor_angle))?;
        Ok(PySimulation { runs: Some(runs) })
    }

    /// Integration steps of the longest run.
    #[getter]
    fn total_steps(&self) -> usize {
        self.runs
            .as_ref()
            .map_or(0, |r| r.iter().map(|s| s.total_steps()).max().unwrap_or(0))
    }

    /// Steps every run has taken so far (the slowest run's count).
    #[getter]
    fn steps_done(&self) -> usize {
        self.runs
            .as_ref()
            .map_or(0, |r| r.iter().map(|s| s.steps_done()).min().unwrap_or(0))
    }

    /// Advance every run by up to `n_steps` steps, in parallel; returns the new `steps_done`.
    fn advance(&mut self, py: Python<'_>, n_steps: usize) -> PyResult<usize> {
        let runs = self.runs()?;
        detached(py, move || advance_all(runs, n_steps))?;
        Ok(self.steps_done())
    }

    /// Take any remaining steps and return one record per run, in input order.
    fn finish(&mut self, py: Python<'_>) -> PyResult<Vec<PyRunRecord>> {
        let runs = self
            .runs
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation was already finished"))?;
        let records = detached(py, move || {
            runs.into_par_iter()
                .map(|r| r.finish())
                .collect::<Result<Vec<Record>>>()
        })?;
        Ok(records.into_iter().map(|r| PyRunRecord::new(py, r)).collect())
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTacho>()?;
    m.add_class::<PyRunSpec>()?;
    m.add_class::<PyLinearOutput>()?;
    m.add_class::<PyRunRecord>()?;
    m.add_class::<PySimulation>()?;
    Ok(())
}
