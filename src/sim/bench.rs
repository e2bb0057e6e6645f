//! The paper bench as the integrator sees it: its matrices with Rayleigh damping, its mesh schedule as the
//! time-varying stiffness, the static start (docs/model.md §5.9), and the virtual sensors of §7.4 chosen by name.
//!
//! Output names (SI units):
//! - `"<S>.ring.tangential"`, `"<S>.ring.radial"` (S = R or T): fixed-frame acceleration of the ring at the
//!   sensor angle, including the ring's translation seen from the housing, m/s². A suffix `@<deg>` places a
//!   sensor at that angle (degrees from the fixed x axis), e.g. `"T.ring.tangential@90"`.
//! - `"<S>.ring.torsion"`: ρ̈_rz = r_br·θ̈z of the ring, m/s² (the seed's ρ_rzt for S = T).
//! - `"<S>.<body>.bearing.<c>"`: the force or moment that the ground bearing of carrier, ring or sun exerts on
//!   the housing, c = X, Y (fixed frame, N), z (N), rot_x, rot_y, rot_z (N·m); e.g. `"T.ring.bearing.rot_z"`,
//!   the reaction torque of the test ring.
//! - `"disp(<dof>)"`, `"vel(<dof>)"`, `"acc(<dof>)"`: any DOF by its label (m, m/s, m/s² or rad, rad/s, rad/s²),
//!   in the carrier-fixed frame, e.g. `"acc(T.sun.rot_z)"`.
//! - `"mesh_force"`: the dynamic mesh force k_j(t)·v_jᵀq of every mesh (N), as `"mesh_force[<mesh label>]"`.

use crate::error::{Error, Result};
use crate::model::{Bench, Member};
use crate::sim::probe::{sparse, Channel, Linear, MeshForce, Probe, Source, StepView};
use crate::sim::run::{Drive, RunSpec, Simulation, Start};
use crate::sim::system::{LinearSystem, Rayleigh};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::sync::Arc;

/// The outputs a run-up records when none are named.
pub const DEFAULT_OUTPUTS: &[&str] = &["T.ring.tangential", "T.ring.radial", "T.ring.torsion", "mesh_force"];

/// The bench's matrices: M, K_fixed, V, C = αM + βK̄ in factored form, and the load with its component along
/// the drive-line rigid modes `rigid` (mass-normalised columns) removed, F − Mφ₀(φ₀ᵀF), as in the static
/// solution (docs/model.md §5.9). The nominal kinematics carry the rigid motion: left in, the ~1e-7 share of T_L
/// that the placeholder torsion springs give the rigid mode would make the drive line creep for the whole run.
pub fn bench_system(bench: &Bench, rigid: &DMatrix<f64>) -> Result<LinearSystem> {
    let (alpha, beta) = bench.rayleigh();
    let rayleigh = Rayleigh {
        alpha,
        beta,
        k_mean: bench.mean_mesh_stiffness().as_slice().to_vec(),
    };
    let mass = bench.mass();
    let mut load = bench.load_vector();
    for phi in rigid.column_iter() {
        let share = phi.dot(&load);
        load -= &mass * phi * share;
    }
    LinearSystem::with_rayleigh(mass, bench.k_fixed(), bench.mesh_vectors(), load, rayleigh)
}

/// Fixed-frame acceleration of a ring at a housing-fixed sensor angle φ_s (docs/model.md §7.4).
///
/// The ring's translation x (carrier frame) is X = R(θ_c) x in the housing, so
/// Ẍ = R(θ_c)[ẍ + 2Ω J ẋ + Ω̇ J x − Ω² x] with J the quarter turn and Ω = θ̇_c; along the housing-fixed
/// direction u(φ_s) this reads u(φ_s − θ_c)·[…]. The tangential sensor adds the ring's own rotation, r_br θ̈z.
#[derive(Debug, Clone, PartialEq)]
struct RingSensor {
    tangential: bool,
    /// cos φ_s, sin φ_s of the sensor angle.
    cos: f64,
    sin: f64,
    radius: f64,
    /// DOF of the ring's x, y and θz.
    x: usize,
    y: usize,
    rz: usize,
}

impl Probe for RingSensor {
    fn read(&self, s: &StepView) -> f64 {
        let f = s.frame;
        let (x, y) = (s.q[self.x], s.q[self.y]);
        let (vx, vy) = (s.qd[self.x], s.qd[self.y]);
        // ẍ + 2Ω J ẋ + Ω̇ J x − Ω² x, with J (a, b) = (−b, a).
        let ax = s.qdd[self.x] - 2.0 * f.rate * vy - f.acceleration * y - f.rate * f.rate * x;
        let ay = s.qdd[self.y] + 2.0 * f.rate * vx + f.acceleration * x - f.rate * f.rate * y;
        // u(φ_s − θ_c) by the angle-difference formulas.
        let (c, sn) = (self.cos * f.cos + self.sin * f.sin, self.sin * f.cos - self.cos * f.sin);
        if self.tangential {
            -sn * ax + c * ay + self.radius * s.qdd[self.rz]
        } else {
            c * ax + sn * ay
        }
    }
}

/// A ground-bearing force component in the housing frame: k ⊙ (x, y) of the body, turned by θ_c.
#[derive(Debug, Clone, PartialEq)]
struct BearingForce {
    /// true for the fixed-frame X component, false for Y.
    along_x: bool,
    kx: f64,
    ky: f64,
    x: usize,
    y: usize,
}

impl Probe for BearingForce {
    fn read(&self, s: &StepView) -> f64 {
        let (fx, fy) = (self.kx * s.q[self.x], self.ky * s.q[self.y]);
        if self.along_x {
            s.frame.cos * fx - s.frame.sin * fy
        } else {
            s.frame.sin * fx + s.frame.cos * fy
        }
    }
}

fn unknown(name: &str) -> Error {
    Error::arg(
        "outputs",
        format!(
            "unknown output {name:?}; expected \"<S>.ring.tangential\", \"<S>.ring.radial\" (optionally \"@<deg>\"), \"<S>.ring.torsion\", \
             \"<S>.<carrier|ring|sun>.bearing.<X|Y|z|rot_x|rot_y|rot_z>\", \"disp(<dof>)\", \"vel(<dof>)\", \"acc(<dof>)\" or \"mesh_force\" (S = R or T)"
        ),
    )
}

/// The channels for the output `names`; `sensor_angle` (rad) places ring sensors named without `@<deg>`.
pub fn bench_channels(bench: &Bench, names: &[String], sensor_angle: f64) -> Result<Vec<Channel>> {
    let dof = |label: String| {
        bench
            .dof_index(&label)
            .map_err(|_| Error::arg("outputs", format!("the bench has no DOF {label:?}")))
    };
    let stage = |s: &str| match s {
        "R" => Ok(0),
        "T" => Ok(1),
        _ => Err(unknown(s)),
    };
    let mut out = Vec::new();
    for name in names {
        if name == "mesh_force" {
            for (j, label) in bench.mesh_labels().iter().enumerate() {
                let terms = sparse(bench.mesh_vectors().column(j).as_slice());
                out.push(Channel::new(
                    format!("mesh_force[{label}]"),
                    "N",
                    MeshForce { mesh: j, terms },
                ));
            }
            continue;
        }
        if let Some((quantity, label)) = name.strip_suffix(')').and_then(|n| n.split_once('(')) {
            let source = match quantity {
                "disp" => Source::Displacement,
                "vel" => Source::Velocity,
                "acc" => Source::Acceleration,
                _ => return Err(unknown(name)),
            };
            let i = dof(label.to_owned())?;
            let rotation = label.rsplit('.').next().is_some_and(|d| d.starts_with("rot"));
            let base = if rotation { "rad" } else { "m" };
            let unit = match source {
                Source::Displacement => base.to_owned(),
                Source::Velocity => format!("{base}/s"),
                Source::Acceleration => format!("{base}/s^2"),
            };
            out.push(Channel::new(
                name.clone(),
                unit,
                Linear {
                    source,
                    terms: vec![(i, 1.0)],
                },
            ));
            continue;
        }
        let parts: Vec<&str> = name.splitn(3, '.').collect();
        let [s, body, rest] = parts[..] else {
            return Err(unknown(name));
        };
        let si = stage(s).map_err(|_| unknown(name))?;
        let params = &bench.params().stages[si];
        let ring_dof = |d: &str| dof(format!("{s}.ring.{d}"));
        match (body, rest) {
            ("ring", "torsion") => {
                out.push(Channel::new(
                    name.clone(),
                    "m/s^2",
                    Linear {
                        source: Source::Acceleration,
                        terms: vec![(ring_dof("rot_z")?, params.r_base_ring)],
                    },
                ));
            }
            ("ring", sensor) if sensor.starts_with("tangential") || sensor.starts_with("radial") => {
                let (kind, angle) = match sensor.split_once('@') {
                    Some((kind, deg)) => {
                        let deg: f64 = deg.parse().map_err(|_| {
                            Error::arg(
                                "outputs",
                                format!("{name:?}: the sensor angle after '@' must be a number of degrees"),
                            )
                        })?;
                        (kind, deg.to_radians())
                    }
                    None => (sensor, sensor_angle),
                };
                let tangential = match kind {
                    "tangential" => true,
                    "radial" => false,
                    _ => return Err(unknown(name)),
                };
                let (sin, cos) = angle.sin_cos();
                let probe = RingSensor {
                    tangential,
                    cos,
                    sin,
                    radius: params.r_base_ring,
                    x: ring_dof("x")?,
                    y: ring_dof("y")?,
                    rz: ring_dof("rot_z")?,
                };
                out.push(Channel::new(name.clone(), "m/s^2", probe));
            }
            (b @ ("carrier" | "ring" | "sun"), bearing) if bearing.starts_with("bearing.") => {
                let k = match b {
                    "carrier" => params.carrier.bearing,
                    "ring" => params.ring.bearing,
                    _ => params.sun.bearing,
                };
                let d = |c: &str| dof(format!("{s}.{b}.{c}"));
                let component = &bearing["bearing.".len()..];
                let (x, y) = (d("x")?, d("y")?);
                match component {
                    "X" | "Y" => {
                        let probe = BearingForce {
                            along_x: component == "X",
                            kx: k[0],
                            ky: k[1],
                            x,
                            y,
                        };
                        out.push(Channel::new(name.clone(), "N", probe));
                    }
                    "z" | "rot_x" | "rot_y" | "rot_z" => {
                        let c = ["z", "rot_x", "rot_y", "rot_z"]
                            .iter()
                            .position(|c| *c == component)
                            .expect("matched above")
                            + 2;
                        let unit = if c == 2 { "N" } else { "N·m" };
                        out.push(Channel::new(
                            name.clone(),
                            unit,
                            Linear {
                                source: Source::Displacement,
                                terms: vec![(d(component)?, k[c])],
                            },
                        ));
                    }
                    _ => return Err(unknown(name)),
                }
            }
            _ => return Err(unknown(name)),
        }
    }
    Ok(out)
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
