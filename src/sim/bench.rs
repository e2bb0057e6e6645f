//! The paper bench as the integrator sees it: its matrices with Rayleigh damping, its mesh schedule as the
//! time-varying stiffness, the static start (docs/model.md §5.9), and the virtual sensors of §7.4 chosen by name
//! (`outputs`).

use crate::error::{Error, Result};
use crate::model::{Bench, Damping, Member};
use crate::sim::outputs::bench_channels;
use crate::sim::run::{Drive, RunSpec, Simulation, Start};
use crate::sim::system::{LinearSystem, Rayleigh};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::sync::Arc;

/// The outputs a run-up records when none are named.
pub const DEFAULT_OUTPUTS: &[&str] = &["T.ring.tangential", "T.ring.radial", "T.ring.torsion", "mesh_force"];

/// The bench's matrices: M, K_fixed, V, C (Rayleigh αM + βK̄ in factored form, or the modal damping matrix of
/// docs/model.md §5.10), and the load with its component along
/// the drive-line rigid modes `rigid` (mass-normalised columns) removed, F − Mφ₀(φ₀ᵀF), as in the static
/// solution (docs/model.md §5.9). The nominal kinematics carry the rigid motion: left in, the ~1e-7 share of T_L
/// that the placeholder torsion springs give the rigid mode would make the drive line creep for the whole run.
pub fn bench_system(bench: &Bench, rigid: &DMatrix<f64>) -> Result<LinearSystem> {
    let mass = bench.mass();
    let mut load = bench.load_vector();
    for phi in rigid.column_iter() {
        let share = phi.dot(&load);
        load -= &mass * phi * share;
    }
    match bench.damping_model() {
        Damping::Rayleigh => {
            let (alpha, beta) = bench.rayleigh();
            let rayleigh = Rayleigh {
                alpha,
                beta,
                k_mean: bench.mean_mesh_stiffness().as_slice().to_vec(),
            };
            LinearSystem::with_rayleigh(mass, bench.k_fixed(), bench.mesh_vectors(), load, rayleigh)
        }
        Damping::Modal(_) => {
            let c = bench.damping()?;
            LinearSystem::new(mass, c, bench.k_fixed(), bench.mesh_vectors(), load)
        }
    }
}

/// A run-up of `bench` as `spec` says, recording the outputs `names`. It starts from the static deflection at
/// rest (docs/model.md §5.9); the mesh phase follows the input shaft and the coordinates turn with the carrier.
pub fn bench_simulation(bench: &Bench, spec: RunSpec, names: &[String], sensor_angle: f64) -> Result<Simulation> {
    let kinematics = bench.kinematics();
    let drive = Drive {
        mesh_order: kinematics.mesh_cycles_per_input_rev(),
        frame_order: kinematics.revs_per_input_rev(Member::Carrier),
    };
    let channels = bench_channels(bench, names, sensor_angle)?;
    let statics = bench.static_solution()?;
    let system = bench_system(bench, &statics.rigid_modes)?;
    let q_static = statics.q.as_slice().to_vec();
    let start = Start {
        q0: q_static.clone(),
        v0: vec![0.0; bench.n_dof()],
        q_static: Some(q_static),
    };
    let waves = Arc::new(bench.mesh_schedule());
    let sim = Simulation::new(&system, waves, drive, spec, channels, start)?;
    Ok(sim.with_labels(bench.dof_labels().to_vec()))
}

/// Run-ups of several benches as `spec` says (see [`bench_simulation`]), set up in parallel: each solves its statics
/// and factors its step matrix.
pub fn bench_simulations(
    benches: &[Bench],
    spec: &RunSpec,
    names: &[String],
    sensor_angle: f64,
) -> Result<Vec<Simulation>> {
    if benches.is_empty() {
        return Err(Error::arg("benches", "give at least one bench or load"));
    }
    crate::error::check::finite("sensor_angle", sensor_angle)?;
    benches
        .par_iter()
        .map(|b| bench_simulation(b, spec.clone(), names, sensor_angle))
        .collect()
}
