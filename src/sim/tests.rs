//! Whole-run tests on generic systems with known truth: solver agreement (O7), convergence order of the
//! stiffness sampling (docs/model.md §6.5), and chunked advancing.

use crate::model::{MeshSchedule, MeshWave, WaveShape};
use crate::sim::probe::{sparse, Channel, Linear, MeshForce, Source};
use crate::sim::profile::SpeedProfile;
use crate::sim::run::{Drive, Record, RunSpec, Settings, Simulation, Start};
use crate::sim::solver::tests::Lcg;
use crate::sim::solver::SolverKind;
use crate::sim::stiffness::Sampling;
use crate::sim::system::{LinearSystem, Rayleigh};
use crate::sim::tacho::Tacho;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// A random SPD structure: n DOF, m meshes with the bench's rectangular (or trapezoidal) waves, Rayleigh
/// damping, a static load; starts from the static deflection at mean stiffness.
struct Generic {
    system: LinearSystem,
    waves: Arc<MeshSchedule>,
    q0: Vec<f64>,
}

/// Scales of a generic structure: masses and spring stiffnesses (log-uniform ranges), mesh stiffness scale.
struct Scales {
    mass: (f64, f64),
    spring: (f64, f64),
    mesh: f64,
}

/// The bench's scales: 1 g to 50 kg, 1e6–1e9 N/m, meshes at 3e8 N/m; modes up to the MHz range.
const BENCH: Scales = Scales {
    mass: (1e-3, 50.0),
    spring: (1e6, 1e9),
    mesh: 3e8,
};
/// Every mode resolved by a 20 kHz step (below 1 kHz), for convergence measurements.
const RESOLVED: Scales = Scales {
    mass: (1.0, 10.0),
    spring: (1e5, 3e6),
    mesh: 1e6,
};

/// `shape` of the waves: rectangles, or trapezoids with ramps of 0.05 mesh cycles.
fn generic(n: usize, m: usize, shape: WaveShape, seed: u64, sc: &Scales) -> Generic {
    let mut g = Lcg(seed);
    let mut log_uniform = |lo: f64, hi: f64| (lo.ln() + (hi.ln() - lo.ln()) * g.uniform()).exp();
    let mass = DMatrix::from_diagonal(&DVector::from_fn(n, |_, _| log_uniform(sc.mass.0, sc.mass.1)));
    // Springs between random pairs of DOF plus one to ground on each: SPD by construction.
    let mut k0 = DMatrix::zeros(n, n);
    for i in 0..n {
        k0[(i, i)] += log_uniform(sc.spring.0, sc.spring.1);
        for _ in 0..2 {
            let j = (log_uniform(1.0, n as f64) as usize).min(n - 1);
            if j != i {
                let k = log_uniform(sc.spring.0, sc.spring.1);
                k0[(i, i)] += k;
                k0[(j, j)] += k;
                k0[(i, j)] -= k;
                k0[(j, i)] -= k;
            }
        }
    }
    let mut g2 = Lcg(seed + 1);
    let v = DMatrix::from_fn(n, m, |_, _| {
        if g2.uniform() < 0.3 {
            0.1 * (g2.uniform() - 0.5)
        } else {
            0.0
        }
    });
    // Sun-like and ring-like meshes (contact ratios 1.55 and 1.95), phased by thirds as three planets are.
    let waves: Vec<MeshWave> = (0..m)
        .map(|j| {
            let sun = j % 2 == 0;
            MeshWave {
                k_mean: sc.mesh * if sun { 1.35 } else { 1.85 },
                contact_ratio: if sun { 1.55 } else { 1.95 },
                offset: ((j / 2) % 3) as f64 / 3.0 + if sun { 0.0 } else { 0.5 },
            }
        })
        .collect();
    let waves = MeshSchedule::new(&waves, shape, 0.05, 1.75).unwrap();
    let k_mean = waves.k_mean();
    let k_bar = &k0 + &v * DMatrix::from_diagonal(&DVector::from_column_slice(&k_mean)) * v.transpose();
    let load = DVector::from_fn(n, |i, _| if i % 9 == 0 { 200.0 } else { 0.0 });
    let q0 = k_bar.clone().cholesky().unwrap().solve(&load);
    let system = LinearSystem::with_rayleigh(
        mass,
        k0,
        v,
        load,
        Rayleigh {
            alpha: 24.7,
            beta: 1.844e-5,
            k_mean,
        },
    )
    .unwrap();
    Generic {
        system,
        waves: Arc::new(waves),
        q0: q0.as_slice().to_vec(),
    }
}

fn settings(fs: f64, fs_out: f64, duration: f64, solver: SolverKind, sampling: Sampling) -> Settings {
    Settings {
        fs,
        fs_out,
        duration,
        solver,
        sampling,
        hht_alpha: 0.0,
        tacho: Tacho::new(1, 0.5, 0.25, 0.0, 0.0, 5.0).unwrap(),
    }
}

fn channels(s: &LinearSystem) -> Vec<Channel> {
    let n = s.n_dof();
    let mut out = Vec::new();
    for (i, dof) in [0, n / 3, n - 1].into_iter().enumerate() {
        let mut row = vec![0.0; n];
        row[dof] = 1.0;
        out.push(Channel::new(
            format!("q{i}"),
            "m",
            Linear {
                source: Source::Displacement,
                terms: sparse(&row),
            },
        ));
        out.push(Channel::new(
            format!("a{i}"),
            "m/s²",
            Linear {
                source: Source::Acceleration,
                terms: sparse(&row),
            },
        ));
    }
    for j in 0..s.n_mesh() {
        let terms = sparse(s.mesh_vectors.column(j).as_slice());
        out.push(Channel::new(format!("mesh{j}"), "N", MeshForce { mesh: j, terms }));
    }
    out
}

/// The test structures' mesh order (the bench's), in a fixed frame.
const DRIVE: Drive = Drive {
    mesh_order: 12.84,
    frame_order: 0.0,
};

/// A run of `g` from its static start at rest, recording `channels`.
fn start(g: &Generic, profile: &SpeedProfile, set: Settings, channels: Vec<Channel>) -> crate::Result<Simulation> {
    let spec = RunSpec {
        profile: profile.clone(),
        settings: set,
    };
    let start = Start {
        q0: g.q0.clone(),
        v0: vec![0.0; g.system.n_dof()],
        q_static: None,
    };
    Simulation::new(&g.system, g.waves.clone(), DRIVE, spec, channels, start)
}

fn run(g: &Generic, profile: &SpeedProfile, set: Settings) -> Record {
    start(g, profile, set, channels(&g.system)).unwrap().finish().unwrap()
}

/// max over channels of max|a − b| / max|b|.
fn relative_difference(a: &Record, b: &Record) -> f64 {
    let mut worst = 0.0_f64;
    for ((_, _, x), (_, _, y)) in a.channels.iter().zip(&b.channels) {
        let scale = y.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        let diff = x.iter().zip(y).fold(0.0_f64, |s, (u, v)| s.max((u - v).abs()));
        worst = worst.max(diff / scale);
    }
    worst
}

#[test]
fn o7_dense_woodbury_and_cached_agree_to_1e_12() {
    // 72 DOF, 12 rectangular point-sampled meshes, 0.2 s at 40 kHz during a run-up through 600 rpm.
    let g = generic(72, 12, WaveShape::Rectangular, 42, &BENCH);
    let profile = SpeedProfile::from_samples(&[0.0, 0.2], &[600.0, 612.0]).unwrap();
    let records: Vec<Record> = [SolverKind::Dense, SolverKind::Woodbury, SolverKind::Cached]
        .iter()
        .map(|&s| run(&g, &profile, settings(40_000.0, 40_000.0, 0.2, s, Sampling::Point)))
        .collect();
    for (name, r) in ["woodbury", "cached"].iter().zip(&records[1..]) {
        let d = relative_difference(r, &records[0]);
        assert!(d < 1e-12, "{name} vs dense: {d:e}");
    }
    // The waves did switch: the cached solver met several on/off patterns.
    assert!(records[2].factors > 5, "{} patterns", records[2].factors);
}

/// max over the channels whose name starts with `prefix` of rms(a − b) / rms(b − mean b), with b taken at every
/// `stride`-th sample: the error measure of convergence studies, which a single switching instant cannot sway.
fn rms_difference(a: &Record, b: &Record, stride: usize, prefix: &str) -> f64 {
    let mut worst = 0.0_f64;
    for ((_, _, x), (_, _, y)) in a
        .channels
        .iter()
        .zip(&b.channels)
        .filter(|(c, _)| c.0.starts_with(prefix))
    {
        let y: Vec<f64> = y.iter().step_by(stride).copied().collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let spread = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        let diff = x.iter().zip(&y).map(|(u, v)| (u - v).powi(2)).sum::<f64>();
        worst = worst.max((diff / spread).sqrt());
    }
    worst
}

/// Errors against a 4× finer step at three step sizes over a 1 s run-up 300 → 1500 rpm (some 250 switches per
/// mesh, so that the point-sampled error, set by where switches fall between steps, averages out); returns
/// the two observed orders.
fn observed_orders(shape: WaveShape, sampling: Sampling) -> (f64, f64, Vec<f64>) {
    let g = generic(12, 12, shape, 7, &RESOLVED);
    let profile = SpeedProfile::from_samples(&[0.0, 1.0], &[300.0, 1500.0]).unwrap();
    let fs_list = [20_000.0, 40_000.0, 80_000.0];
    let errs: Vec<f64> = fs_list
        .iter()
        .map(|&fs| {
            let coarse = run(&g, &profile, settings(fs, fs, 1.0, SolverKind::Woodbury, sampling));
            let fine = run(
                &g,
                &profile,
                settings(4.0 * fs, 4.0 * fs, 1.0, SolverKind::Woodbury, sampling),
            );
            rms_difference(&coarse, &fine, 4, "q")
        })
        .collect();
    ((errs[0] / errs[1]).log2(), (errs[1] / errs[2]).log2(), errs)
}

#[test]
fn step_centred_and_trapezoid_converge_at_second_order_point_sampling_at_first() {
    let cases = [
        (WaveShape::Rectangular, Sampling::Centred, "step-centred rectangle"),
        (WaveShape::Trapezoid, Sampling::Point, "trapezoid"),
    ];
    for (shape, sampling, name) in cases {
        let (p1, p2, errs) = observed_orders(shape, sampling);
        assert!(
            p1 >= 1.8 && p2 >= 1.8,
            "{name}: orders {p1:.2}, {p2:.2} (errors {errs:?})"
        );
    }
    let (p1, p2, errs) = observed_orders(WaveShape::Rectangular, Sampling::Point);
    assert!(
        (0.6..1.4).contains(&p1) && (0.6..1.4).contains(&p2),
        "point-sampled rectangle: orders {p1:.2}, {p2:.2} (errors {errs:?})"
    );
}

#[test]
fn chunked_advance_equals_one_pass() {
    let g = generic(12, 4, WaveShape::Rectangular, 3, &RESOLVED);
    let profile = SpeedProfile::linear(0.0, 1000.0, 0.05).unwrap();
    let set = settings(40_000.0, 10_000.0, 0.05, SolverKind::Woodbury, Sampling::Centred);
    let one = run(&g, &profile, set.clone());
    let mut sim = start(&g, &profile, set, channels(&g.system)).unwrap();
    while !sim.is_done() {
        sim.advance(333).unwrap();
    }
    let chunked = sim.finish().unwrap();
    assert_eq!(one.t.len(), 501);
    for (a, b) in one.channels.iter().zip(&chunked.channels) {
        assert_eq!(a.2, b.2);
    }
}

#[test]
fn a_step_too_coarse_for_the_mesh_frequency_is_refused_with_the_minimum() {
    let g = generic(12, 4, WaveShape::Rectangular, 3, &RESOLVED);
    let profile = SpeedProfile::linear(0.0, 1000.0, 1.0).unwrap();
    // 12.84 mesh cycles/rev at 1000 rpm = 214 Hz: 20 steps per cycle need 4280 Hz.
    let set = settings(4000.0, 1000.0, 1.0, SolverKind::Woodbury, Sampling::Centred);
    let e = start(&g, &profile, set, vec![]).unwrap_err().to_string();
    assert!(e.starts_with("fs:") && e.contains("4280"), "{e}");
}

#[test]
fn cached_solver_needs_point_sampled_rectangles() {
    let g = generic(12, 4, WaveShape::Rectangular, 3, &RESOLVED);
    let profile = SpeedProfile::constant(100.0).unwrap();
    let set = settings(40_000.0, 10_000.0, 0.01, SolverKind::Cached, Sampling::Centred);
    let e = start(&g, &profile, set, vec![]).unwrap_err().to_string();
    assert!(e.starts_with("solver:"), "{e}");
}

#[test]
fn rayleigh_damping_in_factored_form_equals_the_matrix() {
    let g = generic(72, 12, WaveShape::Rectangular, 5, &BENCH);
    let s = &g.system;
    let matrix = Generic {
        system: LinearSystem::new(
            s.mass.clone(),
            s.damping.clone(),
            s.stiffness.clone(),
            s.mesh_vectors.clone(),
            s.load.clone(),
        )
        .unwrap(),
        waves: g.waves.clone(),
        q0: g.q0.clone(),
    };
    let profile = SpeedProfile::from_samples(&[0.0, 0.05], &[600.0, 603.0]).unwrap();
    let set = settings(40_000.0, 40_000.0, 0.05, SolverKind::Woodbury, Sampling::Centred);
    let d = relative_difference(&run(&g, &profile, set.clone()), &run(&matrix, &profile, set));
    assert!(d < 1e-12, "{d:e}");
}
