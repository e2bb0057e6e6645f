//! Time integration of the bench: Newmark run-up with time-varying mesh stiffness, virtual sensors, tacho.
//!
//! The pieces, each with one job: [`structure`] (the matrices), [`profile`] (speed → exact shaft angle),
//! [`stiffness`] (mesh waves and how a step samples them), [`newmark`] (the integrator), [`solver`] (dense /
//! Woodbury / cached step solves), [`operator`] and [`dense`] (the per-step products),
//! [`probe`] (virtual sensors), [`decimate`] (anti-alias FIR to the output rate), [`tacho`] (the analogue
//! pulse train), [`run`] (one run, advanced in chunks) and [`bench`] (the paper bench's matrices, static start
//! and sensors).

pub mod bench;
pub mod decimate;
pub mod dense;
pub mod generic;
pub mod newmark;
pub mod operator;
pub mod probe;
pub mod profile;
pub mod run;
pub mod solver;
pub mod stiffness;
pub mod structure;
pub mod tacho;

#[cfg(test)]
mod tests;
