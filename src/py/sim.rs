//! Bindings of `crate::sim`: `_core.Simulation`, a batch of run-ups advanced in chunks (GIL released, runs
//! in parallel with rayon) so that Python can show progress between chunks, then finished into dicts of
//! NumPy arrays that `gearoma.sim` wraps.

use super::model::PyBench;
use super::{detached, to_pyerr};
use crate::error::{Error, Result};
use crate::model::Bench;
use crate::model::{MeshSchedule, MeshWave, WaveShape};
use crate::sim::{
    bench_simulation, sparse, Channel, Factor, Linear, LinearSystem, MeshForce, Rayleigh, Record, Sampling, Settings,
    Simulation, SolverKind, Source, SpeedProfile, Tacho,
};
use nalgebra::{DMatrix, DVector};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::Arc;

fn matrix(name: &str, a: &PyReadonlyArray2<'_, f64>) -> Result<DMatrix<f64>> {
    let a = a.as_array();
    if a.iter().any(|v| !v.is_finite()) {
        return Err(Error::arg(name, "contains non-finite values"));
    }
    Ok(DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[[i, j]]))
}

fn vector(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().to_vec()
}

/// The options every run of a batch shares, as `gearoma.sim` passes them (a dict; names as in
/// `gearoma.simulate_runup`).
#[derive(FromPyObject)]
struct RunOptions<'py> {
    #[pyo3(item)]
    rpm: Option<(f64, f64)>,
    #[pyo3(item)]
    speed: Option<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    #[pyo3(item)]
    duration: f64,
    #[pyo3(item)]
    fs: f64,
    #[pyo3(item)]
    fs_out: f64,
    #[pyo3(item)]
    solver: String,
    #[pyo3(item)]
    stiffness_sampling: String,
    #[pyo3(item)]
    hht_alpha: f64,
    /// (pulses per revolution, duty, phase, rise time [s], low [V], high [V]).
    #[pyo3(item)]
    tacho: (usize, f64, f64, f64, f64, f64),
}

/// [`RunOptions`] owned, to cross into the GIL-free work.
struct Options {
    rpm: Option<(f64, f64)>,
    speed: Option<(Vec<f64>, Vec<f64>)>,
    duration: f64,
    fs: f64,
    fs_out: f64,
    solver: String,
    sampling: String,
    hht_alpha: f64,
    tacho: (usize, f64, f64, f64, f64, f64),
}

impl RunOptions<'_> {
    fn owned(self) -> Options {
        Options {
            rpm: self.rpm,
            speed: self.speed.map(|(t, r)| (vector(&t), vector(&r))),
            duration: self.duration,
            fs: self.fs,
            fs_out: self.fs_out,
            solver: self.solver,
            sampling: self.stiffness_sampling,
            hht_alpha: self.hht_alpha,
            tacho: self.tacho,
        }
    }
}

impl Options {
    /// The speed profile: a linear ramp `rpm = (start, end)` over `duration`, or samples `speed = (t, rpm)`.
    fn profile(&self) -> Result<SpeedProfile> {
        match (&self.rpm, &self.speed) {
            (_, Some((t, r))) => {
                let p = SpeedProfile::from_samples(t, r)?;
                crate::error::check::positive("duration", self.duration)?;
                p.check_covers(self.duration)?;
                Ok(p)
            }
            (Some((a, b)), None) => SpeedProfile::linear(*a, *b, self.duration),
            (None, None) => Err(Error::arg("rpm", "give a speed: rpm=(start, end) or speed=(t, rpm)")),
        }
    }

    /// The integration settings (the mesh and frame orders are the system's, set by the caller).
    fn settings(&self, mesh_order: f64) -> Result<Settings> {
        let (ppr, duty, phase, rise, low, high) = self.tacho;
        Ok(Settings {
            fs: self.fs,
            fs_out: self.fs_out,
            duration: self.duration,
            solver: SolverKind::parse(&self.solver)?,
            sampling: Sampling::parse(&self.sampling)?,
            hht_alpha: self.hht_alpha,
            mesh_order,
            frame_order: 0.0,
            tacho: Tacho::new(ppr, duty, phase, rise, low, high)?,
        })
    }
}

/// The default start of a generic run (docs/model.md §5.9): the static deflection under F at the cycle-mean
/// mesh stiffness.
fn static_start(system: &LinearSystem, k_mean: &[f64]) -> Result<Vec<f64>> {
    let mut q = system.load.as_slice().to_vec();
    let f = Factor::new(system.stiffness_at(k_mean)).ok_or_else(|| {
        Error::arg(
            "q0",
            "the mean stiffness is not positive definite, so there is no static start: give q0",
        )
    })?;
    f.solve_in_place(&mut q);
    Ok(q)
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

fn record_dict<'py>(py: Python<'py>, r: Record) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("fs", r.fs_out)?;
    d.set_item("t", r.t.into_pyarray(py))?;
    d.set_item("rpm", r.rpm.into_pyarray(py))?;
    d.set_item("angle", r.angle.into_pyarray(py))?;
    d.set_item("tacho", r.tacho.into_pyarray(py))?;
    d.set_item("pulse_times", r.pulses.times.into_pyarray(py))?;
    d.set_item("pulse_angles", r.pulses.angles.into_pyarray(py))?;
    let names: Vec<String> = r.channels.iter().map(|c| c.0.clone()).collect();
    let units: Vec<String> = r.channels.iter().map(|c| c.1.clone()).collect();
    let data = PyDict::new(py);
    for (name, _, x) in r.channels {
        data.set_item(name, x.into_pyarray(py))?;
    }
    d.set_item("names", names)?;
    d.set_item("units", units)?;
    d.set_item("channels", data)?;
    d.set_item("steps", r.steps)?;
    d.set_item("factors", r.factors)?;
    Ok(d)
}

#[pymethods]
impl PySimulation {
    /// One run of the generic structure M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F, with the mesh waves of the
    /// model (mean stiffness, contact ratio, phase offset per mesh; `mesh_wave` "rectangular" or "trapezoid");
    /// C is a matrix (`damping`) or Rayleigh damping (`rayleigh` = (α, β), at the cycle-mean mesh stiffness).
    /// `outputs` are (name, unit, quantity, row) with quantity "displacement", "velocity" or "acceleration";
    /// `mesh_forces` adds "mesh_force[j]" = k_j v_jᵀ q for every mesh.
    #[staticmethod]
    #[pyo3(signature = (mass, damping, rayleigh, stiffness, mesh_vectors, load, k_mean, contact_ratio, offset, *,
        stiffness_ratio, mesh_wave, ramp_width, mesh_order, outputs, mesh_forces, q0, v0, run))]
    #[allow(clippy::too_many_arguments)]
    fn linear(
        py: Python<'_>,
        mass: PyReadonlyArray2<'_, f64>,
        damping: Option<PyReadonlyArray2<'_, f64>>,
        rayleigh: Option<(f64, f64)>,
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
        outputs: Vec<(String, String, String, PyReadonlyArray1<'_, f64>)>,
        mesh_forces: bool,
        q0: Option<PyReadonlyArray1<'_, f64>>,
        v0: Option<PyReadonlyArray1<'_, f64>>,
        run: RunOptions<'_>,
    ) -> PyResult<Self> {
        // Own every input before releasing the GIL.
        let mats = [
            ("mass", &mass),
            ("stiffness", &stiffness),
            ("mesh_vectors", &mesh_vectors),
        ]
        .map(|(name, a)| matrix(name, a));
        let damping = damping.map(|c| matrix("damping", &c));
        let load = vector(&load);
        let waves = (vector(&k_mean), vector(&contact_ratio), vector(&offset));
        let shape = match mesh_wave {
            "rectangular" => WaveShape::Rectangular,
            "trapezoid" => WaveShape::Trapezoid,
            _ => {
                return Err(to_pyerr(Error::arg(
                    "mesh_wave",
                    format!("unknown wave {mesh_wave:?}; expected \"rectangular\" or \"trapezoid\""),
                )))
            }
        };
        let outputs: Vec<(String, String, String, Vec<f64>)> =
            outputs.into_iter().map(|(n, u, q, r)| (n, u, q, vector(&r))).collect();
        let (q0, v0) = (q0.map(|a| vector(&a)), v0.map(|a| vector(&a)));
        let opts = run.owned();
        let run = detached(py, move || {
            let [mass, k, v] = mats;
            let (k_mean, contact_ratio, offset) = waves;
            let m = k_mean.len();
            if contact_ratio.len() != m || offset.len() != m {
                return Err(Error::arg(
                    "contact_ratio",
                    format!(
                        "k_mean, contact_ratio and offset need one entry per mesh, got {m}, {} and {}",
                        contact_ratio.len(),
                        offset.len()
                    ),
                ));
            }
            let waves: Vec<MeshWave> = (0..m)
                .map(|j| MeshWave {
                    k_mean: k_mean[j],
                    contact_ratio: contact_ratio[j],
                    offset: offset[j],
                })
                .collect();
            let waves = Arc::new(MeshSchedule::new(&waves, shape, ramp_width, stiffness_ratio)?);
            let system = match (damping, rayleigh) {
                (Some(c), None) => LinearSystem::new(mass?, c?, k?, v?, DVector::from_vec(load))?,
                (None, Some((alpha, beta))) => LinearSystem::with_rayleigh(
                    mass?,
                    k?,
                    v?,
                    DVector::from_vec(load),
                    Rayleigh {
                        alpha,
                        beta,
                        k_mean: waves.k_mean(),
                    },
                )?,
                _ => {
                    return Err(Error::arg(
                        "damping",
                        "give a damping matrix or Rayleigh (alpha, beta), one of the two",
                    ))
                }
            };
            let n = system.n_dof();
            let mut channels = Vec::with_capacity(outputs.len());
            for (name, unit, quantity, row) in outputs {
                if row.len() != n {
                    return Err(Error::arg(
                        "outputs",
                        format!("the row of {name:?} has {} entries, expected {n}", row.len()),
                    ));
                }
                channels.push(Channel::new(
                    name,
                    unit,
                    Linear {
                        source: Source::parse(&quantity)?,
                        terms: sparse(&row),
                    },
                ));
            }
            if mesh_forces {
                for j in 0..system.n_mesh() {
                    let terms = sparse(system.mesh_vectors.column(j).as_slice());
                    channels.push(Channel::new(
                        format!("mesh_force[{j}]"),
                        "N",
                        MeshForce { mesh: j, terms },
                    ));
                }
            }
            let (set, profile) = (opts.settings(mesh_order)?, opts.profile()?);
            let q0 = match q0 {
                Some(q) => q,
                None => static_start(&system, &waves.k_mean())?,
            };
            let v0 = v0.unwrap_or_else(|| vec![0.0; n]);
            Simulation::new(&system, waves, profile, set, channels, &q0, &v0, None, None)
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
        run: RunOptions<'_>,
    ) -> PyResult<Self> {
        let benches: Vec<Bench> = benches.iter().map(|b| b.inner.clone()).collect();
        let opts = run.owned();
        let runs = detached(py, move || {
            if benches.is_empty() {
                return Err(Error::arg("benches", "give at least one bench or load"));
            }
            crate::error::check::finite("sensor_angle", sensor_angle)?;
            let (set, profile) = (opts.settings(0.0)?, opts.profile()?);
            // Each set-up solves the statics and factors the step matrix: in parallel too.
            benches
                .par_iter()
                .map(|b| bench_simulation(b, profile.clone(), set.clone(), &outputs, sensor_angle))
                .collect::<Result<Vec<_>>>()
        })?;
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
        detached(py, move || {
            let several = runs.len() > 1;
            let results: Vec<Result<usize>> = runs.par_iter_mut().map(|r| r.advance(n_steps)).collect();
            for (i, res) in results.into_iter().enumerate() {
                if let Err(e) = res {
                    return Err(if several {
                        Error::numerical(format!("run {i}: {e}"))
                    } else {
                        e
                    });
                }
            }
            Ok(())
        })?;
        Ok(self.steps_done())
    }

    /// Take any remaining steps and return one dict per run, in input order.
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let runs = self
            .runs
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation was already finished"))?;
        let records = detached(py, move || {
            runs.into_par_iter()
                .map(|r| r.finish())
                .collect::<Result<Vec<Record>>>()
        })?;
        records.into_iter().map(|r| record_dict(py, r)).collect()
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    Ok(())
}
