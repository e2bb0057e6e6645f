//! One simulated run: a structure with time-varying mesh stiffness driven along a speed profile, integrated
//! at `fs`, its probes decimated to `fs_out`, plus the tacho. The run advances in chunks (for a progress bar
//! and for running several in parallel) and keeps only the decimated outputs.
//!
//! The mesh phase is nominal: φ_m(t) = (mesh cycles per input revolution) × θ_in(t), with θ_in exact (see
//! [`SpeedProfile`]). Step n+1 uses k(t_{n+1}), point-sampled or averaged over the step-centred interval.

use crate::error::{check, Error, Result};
use crate::limits::check_alloc;
use crate::sim::decimate::{DecimationPlan, Decimator};
use crate::sim::dense::{max_abs, Factor};
use crate::sim::newmark::{Newmark, Scheme, StepFailure};
use crate::sim::probe::{check_unique, Channel, Frame, StepView};
use crate::sim::profile::SpeedProfile;
use crate::sim::solver::SolverKind;
use crate::sim::stiffness::{MeshStiffness, Sampling};
use crate::sim::system::LinearSystem;
use crate::sim::tacho::{Pulses, Tacho};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;

/// Fewest integration steps per mesh cycle at top speed: below this the step cannot resolve the mesh
/// frequency (docs/model.md §7.2: 20 × GMF is already a coarse 10 % accuracy).
pub const MIN_STEPS_PER_MESH_CYCLE: f64 = 20.0;

/// |q| beyond this many times the run's reference amplitude is a divergence.
const DIVERGENCE_FACTOR: f64 = 1e6;

/// Integration settings of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Integration rate, Hz.
    pub fs: f64,
    /// Output rate, Hz (fs / fs_out whole).
    pub fs_out: f64,
    /// Run length, s.
    pub duration: f64,
    pub solver: SolverKind,
    pub sampling: Sampling,
    pub hht_alpha: f64,
    pub tacho: Tacho,
}

/// The input-shaft speed of a run as the user gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Speed {
    /// A linear ramp from `start` to `end` rpm over the run.
    Ramp { start: f64, end: f64 },
    /// Samples rpm(t), t in s, linear in between; they must cover the run.
    Samples { t: Vec<f64>, rpm: Vec<f64> },
}

impl Speed {
    /// From the keywords `rpm = (start, end)` and `speed = (t, rpm)`: exactly one is given.
    pub fn from_options(rpm: Option<(f64, f64)>, speed: Option<(Vec<f64>, Vec<f64>)>) -> Result<Self> {
        match (rpm, speed) {
            (Some((start, end)), None) => Ok(Speed::Ramp { start, end }),
            (None, Some((t, rpm))) => Ok(Speed::Samples { t, rpm }),
            (Some(_), Some(_)) => Err(Error::arg("rpm", "give either rpm=(start, end) or speed=..., not both")),
            (None, None) => Err(Error::arg("rpm", "give a speed: rpm=(start, end) or speed=(t, rpm)")),
        }
    }
}

/// What every run of a batch shares: the speed profile and the integration settings.
#[derive(Debug, Clone)]
pub struct RunSpec {
    pub profile: SpeedProfile,
    pub settings: Settings,
}

impl RunSpec {
    /// The profile of `speed` over `settings.duration` (samples must cover it).
    pub fn new(speed: Speed, settings: Settings) -> Result<Self> {
        let profile = match speed {
            Speed::Samples { t, rpm } => {
                let p = SpeedProfile::from_samples(&t, &rpm)?;
                check::positive("duration", settings.duration)?;
                p.check_covers(settings.duration)?;
                p
            }
            Speed::Ramp { start, end } => SpeedProfile::linear(start, end, settings.duration)?,
        };
        Ok(RunSpec { profile, settings })
    }
}

/// How a model follows the input shaft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Mesh cycles per input-shaft revolution (the gear-mesh order of the input shaft).
    pub mesh_order: f64,
    /// Revolutions of the coordinate frame per input revolution (the carrier's for a planetary model, 0 for
    /// coordinates in a fixed frame).
    pub frame_order: f64,
}

/// The state a run starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// q(0) and q̇(0).
    pub q0: Vec<f64>,
    pub v0: Vec<f64>,
    /// The static deflection the motion is integrated about and the scale divergence is judged against
    /// (None: [`static_deflection`] at the lowest mesh stiffness).
    pub q_static: Option<Vec<f64>>,
}

/// What a finished run returns (all at the output rate).
#[derive(Debug, Clone)]
pub struct Record {
    pub fs_out: f64,
    /// s
    pub t: Vec<f64>,
    /// Input-shaft speed, rpm.
    pub rpm: Vec<f64>,
    /// Input-shaft angle, rev.
    pub angle: Vec<f64>,
    /// Tacho signal, V.
    pub tacho: Vec<f64>,
    pub pulses: Pulses,
    /// (name, unit, samples).
    pub channels: Vec<(String, String, Vec<f64>)>,
    /// Integration steps taken (including the anti-alias look-ahead past the end).
    pub steps: usize,
    /// Matrices the solver factored and kept (the cached solver's distinct stiffness patterns).
    pub factors: usize,
}

/// A run in progress.
#[derive(Debug)]
pub struct Simulation {
    settings: Settings,
    profile: SpeedProfile,
    drive: Drive,
    waves: Arc<dyn MeshStiffness>,
    newmark: Newmark,
    channels: Vec<Channel>,
    outputs: Vec<Decimator>,
    labels: Option<Vec<String>>,
    /// The tacho signal at the output rate and its exact pulses, made up front so bad tacho settings fail
    /// before the integration.
    tacho: Vec<f64>,
    pulses: Pulses,
    n_out: usize,
    step: usize,
    n_steps: usize,
    dt: f64,
    k: Vec<f64>,
}

impl Simulation {
    /// Set up a run of `system` with mesh stiffness `waves` following the input shaft as `drive` says, from
    /// `start`, recording `channels`.
    pub fn new(
        system: &LinearSystem,
        waves: Arc<dyn MeshStiffness>,
        drive: Drive,
        spec: RunSpec,
        channels: Vec<Channel>,
        start: Start,
    ) -> Result<Self> {
        let RunSpec { profile, settings } = spec;
        check_run(&settings, &profile, drive, system, &*waves, channels.len())?;
        check_unique(&channels)?;
        let s = &settings;
        let plan = DecimationPlan::new(s.fs, s.fs_out)?;
        let n_out = output_samples(s, channels.len() + RUN_RECORDS)?;
        let n_steps = (n_out - 1)
            .checked_mul(plan.factor())
            .and_then(|n| n.checked_add(plan.lookahead()))
            .ok_or_else(|| {
                Error::arg(
                    "duration",
                    format!("{} s at fs = {} Hz is too many steps", s.duration, s.fs),
                )
            })?;
        let dt = 1.0 / s.fs;
        let scheme = Scheme::new(dt, s.hht_alpha)?;
        let mut k_min = vec![0.0; waves.n_mesh()];
        waves.k_min(&mut k_min);
        let k = first_stiffness(&*waves, &profile, s, drive, dt);
        let Start { q0, v0, q_static } = start;
        let q_static = q_static.unwrap_or_else(|| static_deflection(system, &k_min));
        let scale = max_abs(&q_static).max(max_abs(&q0)).max(max_abs(&v0) * s.duration);
        let limit = if scale > 0.0 && scale.is_finite() {
            DIVERGENCE_FACTOR * scale
        } else {
            f64::INFINITY
        };
        let newmark = Newmark::new(system, scheme, s.solver, &k_min, &q0, &v0, &k, &q_static, limit)?;
        let tacho = s.tacho.signal(&profile, s.fs_out, n_out)?;
        let pulses = s.tacho.pulses(&profile, s.duration);
        let outputs = channels.iter().map(|_| plan.channel(n_out)).collect();
        let mut sim = Simulation {
            settings,
            profile,
            drive,
            waves,
            newmark,
            channels,
            outputs,
            labels: None,
            tacho,
            pulses,
            n_out,
            step: 0,
            n_steps,
            dt,
            k,
        };
        sim.record(0);
        Ok(sim)
    }

    /// Name the DOF (in order) in the errors of the run.
    pub fn with_labels(mut self, labels: Vec<String>) -> Self {
        self.labels = Some(labels);
        self
    }

    /// Integration steps of the whole run.
    pub fn total_steps(&self) -> usize {
        self.n_steps
    }

    /// Steps taken so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// True once every step has been taken.
    pub fn is_done(&self) -> bool {
        self.step >= self.n_steps
    }

    /// Take up to `max_steps` steps; returns how many were taken.
    pub fn advance(&mut self, max_steps: usize) -> Result<usize> {
        let end = (self.step + max_steps).min(self.n_steps);
        let start = self.step;
        while self.step < end {
            let n1 = self.step + 1;
            let t = n1 as f64 * self.dt;
            sample(
                &*self.waves,
                &self.profile,
                &self.settings,
                self.drive,
                self.dt,
                t,
                &mut self.k,
            );
            if let Err(f) = self.newmark.step(&self.k) {
                return Err(self.failure(f, n1, t));
            }
            self.step = n1;
            self.record(n1);
        }
        Ok(end - start)
    }

    fn failure(&self, f: StepFailure, step: usize, t: f64) -> Error {
        let at = format!("simulation stopped at t = {t:.6} s (step {step} of {})", self.n_steps);
        match f {
            StepFailure::NonFinite { dof } => {
                let label = self.labels.as_ref().and_then(|l| l.get(dof).cloned()).unwrap_or_else(|| format!("q[{dof}]"));
                Error::numerical(format!("{at}: the state became non-finite (first at DOF {dof}, {label})"))
            }
            StepFailure::Diverged { max_abs, limit } => Error::numerical(format!(
                "{at}: the response diverged, max |q| = {max_abs:.3e} exceeds {limit:.3e} ({DIVERGENCE_FACTOR:.0e} × the run's static/initial amplitude): a parametric instability or an unstable model"
            )),
            StepFailure::Solver(e) => Error::numerical(format!("{at}: {e}")),
        }
    }

    /// Read every probe at integration sample `j` and feed the decimators.
    fn record(&mut self, j: usize) {
        let t = j as f64 * self.dt;
        let (angle, speed, acceleration) = (
            self.profile.angle(t),
            self.profile.rpm(t) / 60.0,
            self.profile.acceleration(t) / 60.0,
        );
        let turn = 2.0 * PI * self.drive.frame_order;
        let theta = turn * angle;
        let (sin, cos) = theta.sin_cos();
        let view = StepView {
            t,
            angle,
            speed,
            acceleration,
            frame: Frame {
                angle: theta,
                cos,
                sin,
                rate: turn * speed,
                acceleration: turn * acceleration,
            },
            q: &self.newmark.q,
            qd: &self.newmark.qd,
            qdd: &self.newmark.qdd,
            k: &self.newmark.k,
        };
        for (c, d) in self.channels.iter().zip(self.outputs.iter_mut()) {
            d.push(c.probe.read(&view));
        }
    }

    /// Finish the run (taking any remaining steps) and assemble the record.
    pub fn finish(mut self) -> Result<Record> {
        while !self.is_done() {
            self.advance(usize::MAX)?;
        }
        debug_assert!(self.outputs.iter().all(|d| d.is_complete()));
        let s = &self.settings;
        let t: Vec<f64> = (0..self.n_out).map(|m| m as f64 / s.fs_out).collect();
        let channels = self
            .channels
            .iter()
            .zip(self.outputs)
            .map(|(c, d)| (c.name.clone(), c.unit.clone(), d.into_output()))
            .collect();
        Ok(Record {
            fs_out: s.fs_out,
            rpm: t.iter().map(|&ti| self.profile.rpm(ti)).collect(),
            angle: t.iter().map(|&ti| self.profile.angle(ti)).collect(),
            t,
            tacho: self.tacho,
            pulses: self.pulses,
            channels,
            steps: self.step,
            factors: self.newmark.n_factors(),
        })
    }
}

/// Advance every run of a batch by up to `max_steps` steps, in parallel. The first failure is returned, prefixed
/// with the run's index when there are several.
pub fn advance_all(runs: &mut [Simulation], max_steps: usize) -> Result<()> {
    let several = runs.len() > 1;
    let results: Vec<Result<usize>> = runs.par_iter_mut().map(|r| r.advance(max_steps)).collect();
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
}

/// Records a run keeps besides its output channels: time, speed, angle and tacho.
const RUN_RECORDS: usize = 4;
/// Fewest output samples of a run (the tacho's default ramp spans two).
const MIN_OUTPUT_SAMPLES: usize = 3;

/// Samples of each output (and of the time, speed, angle and tacho records): duration × fs_out + 1, at least
/// [`MIN_OUTPUT_SAMPLES`], checked against the memory limit (docs/api.md, "Limits") before anything is made,
/// and so is the block of all `rows` records, which `RunUp.to_recording` stacks into one array.
fn output_samples(s: &Settings, rows: usize) -> Result<usize> {
    let n = (s.duration * s.fs_out * (1.0 + 1e-12)).floor() + 1.0;
    // The error says what the size comes from: fs (through fs_out) as much as duration drives it.
    let sized = |e: Error, what: String| match e {
        Error::InvalidArgument { name, reason } => Error::arg(
            name,
            format!(
                "{reason}: {what} (duration {} s × fs_out {} Hz; fs_out defaults to fs = {} Hz)",
                s.duration, s.fs_out, s.fs
            ),
        ),
        other => other,
    };
    let n_out = check_alloc("duration", n, 8).map_err(|e| sized(e, format!("{n:.4e} samples per record")))?;
    check_alloc("duration", n * rows as f64, 8).map_err(|e| sized(e, format!("{rows} records of {n:.4e} samples")))?;
    if n_out < MIN_OUTPUT_SAMPLES {
        return Err(Error::arg(
            "duration",
            format!(
                "{} s at fs_out = {} Hz gives {n_out} output sample(s); a run needs at least {MIN_OUTPUT_SAMPLES} \
                 (fs_out defaults to fs = {} Hz)",
                s.duration, s.fs_out, s.fs
            ),
        ));
    }
    Ok(n_out)
}

/// The checks of [`Simulation::new`] before any work: rates, run length, the drive, the waves against the
/// system, the solver against the sampling, the size of the records (`n_channels` outputs), and a step short
/// enough for the mesh frequency at top speed.
fn check_run(
    s: &Settings,
    profile: &SpeedProfile,
    drive: Drive,
    system: &LinearSystem,
    waves: &dyn MeshStiffness,
    n_channels: usize,
) -> Result<()> {
    if !(s.fs.is_finite() && s.fs > 0.0) {
        return Err(Error::arg("fs", format!("must be finite and > 0 Hz, got {}", s.fs)));
    }
    if !(s.duration.is_finite() && s.duration > 0.0) {
        return Err(Error::arg(
            "duration",
            format!("must be finite and > 0 s, got {}", s.duration),
        ));
    }
    if !drive.frame_order.is_finite() {
        return Err(Error::arg(
            "frame_order",
            format!("must be finite, got {}", drive.frame_order),
        ));
    }
    if !(drive.mesh_order.is_finite() && drive.mesh_order >= 0.0) {
        return Err(Error::arg(
            "mesh_order",
            format!(
                "must be finite and >= 0 mesh cycles per revolution, got {}",
                drive.mesh_order
            ),
        ));
    }
    if waves.n_mesh() != system.n_mesh() {
        return Err(Error::arg(
            "mesh_vectors",
            format!(
                "{} mesh vectors but {} mesh stiffness waves",
                system.n_mesh(),
                waves.n_mesh()
            ),
        ));
    }
    if s.solver == SolverKind::Cached && !(s.sampling == Sampling::Point && waves.piecewise_constant()) {
        return Err(Error::arg(
            "solver",
            "\"cached\" needs point-sampled rectangular waves (stiffness_sampling=\"point\" and no ramps); use \"woodbury\"",
        ));
    }
    output_samples(s, n_channels + RUN_RECORDS)?;
    // The tacho's edges, two per stripe (time and angle each), are listed up front.
    let name = if s.tacho.ppr > 1 { "tacho_ppr" } else { "rpm" };
    check_alloc(name, 2.0 * (profile.angle(s.duration) + 1.0) * s.tacho.ppr as f64, 16)?;
    let top = profile.max_rpm(s.duration);
    let f_mesh = drive.mesh_order * top / 60.0;
    let fs_min = MIN_STEPS_PER_MESH_CYCLE * f_mesh;
    if s.fs < fs_min {
        return Err(Error::arg(
            "fs",
            format!(
                "{} Hz cannot resolve the mesh frequency {f_mesh:.1} Hz at the top speed {top} rpm: the minimum is fs = {fs_min:.0} Hz ({MIN_STEPS_PER_MESH_CYCLE} steps per mesh cycle)",
                s.fs
            ),
        ));
    }
    Ok(())
}

/// k of the first step. The run starts at t = 0: with centred sampling the first step's trapezoid weighs k(0)
/// over [0, Δt/2] only, so the one-sided mean keeps Σ weights × k = ∫ k dt exact (else a switch at t = 0 costs
/// first order).
fn first_stiffness(waves: &dyn MeshStiffness, profile: &SpeedProfile, s: &Settings, drive: Drive, dt: f64) -> Vec<f64> {
    let mut k = vec![0.0; waves.n_mesh()];
    sample(waves, profile, s, drive, dt, 0.0, &mut k);
    if s.sampling == Sampling::Centred {
        let (a, b) = (
            drive.mesh_order * profile.angle(0.0),
            drive.mesh_order * profile.angle(0.5 * dt),
        );
        if b > a {
            waves.k_average(a, b, &mut k);
        }
    }
    k
}

/// k(t) for the step ending at `t`: point-sampled, or averaged over the step-centred phase interval.
fn sample(
    waves: &dyn MeshStiffness,
    profile: &SpeedProfile,
    s: &Settings,
    drive: Drive,
    dt: f64,
    t: f64,
    out: &mut [f64],
) {
    match s.sampling {
        Sampling::Point => waves.k_point(drive.mesh_order * profile.angle(t), out),
        Sampling::Centred => {
            let (a, b) = (
                drive.mesh_order * profile.angle(t - 0.5 * dt),
                drive.mesh_order * profile.angle(t + 0.5 * dt),
            );
            if b > a {
                waves.k_average(a, b, out)
            } else {
                waves.k_point(a, out)
            }
        }
    }
}

/// The static deflection at the lowest mesh stiffness, (K₀ + V diag(k_min) Vᵀ)⁻¹ F, or zeros if that
/// matrix is not positive definite (a structure with free rigid-body modes needs its own static solution).
pub fn static_deflection(system: &LinearSystem, k_min: &[f64]) -> Vec<f64> {
    let mut x = system.load.as_slice().to_vec();
    match Factor::new(system.stiffness_at(k_min)) {
        Some(f) => {
            f.solve_in_place(&mut x);
            if x.iter().all(|v| v.is_finite()) {
                return x;
            }
            vec![0.0; x.len()]
        }
        None => vec![0.0; x.len()],
    }
}
