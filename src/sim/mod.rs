//! Time integration of the bench: Newmark run-up with time-varying mesh stiffness, virtual sensors, tacho.
//!
//! The pieces, each with one job: `system` (the matrices), `profile` (speed → exact shaft angle),
//! `stiffness` (mesh waves and how a step samples them), `newmark` (the integrator), `solver` (dense /
//! Woodbury / cached step solves), `operator` and `dense` (the per-step products), `probe` (virtual sensors),
//! `decimate` (anti-alias FIR to the output rate), `tacho` (the analogue pulse train), `run` (one run,
//! advanced in chunks), `bench` (the paper bench's matrices and static start), `outputs` (its sensors by name)
//! and `generic` (a structure given by its matrices: set-up, linear outputs, static start).

mod bench;
mod decimate;
mod dense;
mod generic;
mod newmark;
mod operator;
mod outputs;
mod probe;
mod profile;
mod run;
mod solver;
mod stiffness;
mod system;
mod tacho;

#[cfg(test)]
mod tests;

pub use bench::{bench_simulation, bench_simulations, bench_system, DEFAULT_OUTPUTS};
pub use generic::{generic_simulation, static_start, Damping, GenericSystem, Initial, LinearOutput};
pub use outputs::bench_channels;
pub use probe::{sparse, Channel, Frame, Linear, MeshForce, Probe, Source, StepView};
pub use profile::SpeedProfile;
pub use run::{
    advance_all, static_deflection, Drive, Record, RunSpec, Settings, Simulation, Speed, Start,
    MIN_STEPS_PER_MESH_CYCLE,
};
pub use solver::SolverKind;
pub use stiffness::{MeshStiffness, Sampling};
pub use system::{LinearSystem, Rayleigh};
pub use tacho::{Pulses, Tacho};
