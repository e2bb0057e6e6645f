//! The virtual sensors of the paper bench (docs/model.md §7.4), chosen by name. Each name is parsed once into
//! an [`Output`], which then builds its channels.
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
use crate::model::{Bench, Member, STAGE_NAMES};
use crate::sim::probe::{sparse, Channel, Linear, MeshForce, Probe, Source, StepView};

/// The bearing reaction components, in the order of a body's six DOF (X and Y in the fixed frame).
const BEARING_COMPONENTS: [&str; 6] = ["X", "Y", "z", "rot_x", "rot_y", "rot_z"];

/// One output, parsed from its name.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Output {
    /// `disp(<dof>)`, `vel(<dof>)`, `acc(<dof>)`: DOF `dof` of q, q̇ or q̈.
    Dof { source: Source, dof: usize },
    /// `<S>.ring.torsion` of stage `stage` (the index into `STAGE_NAMES`).
    RingTorsion { stage: usize },
    /// `<S>.ring.tangential` or `<S>.ring.radial` at `angle` rad from the fixed x axis (`None`: the run's
    /// sensor angle).
    RingSensor {
        stage: usize,
        tangential: bool,
        angle: Option<f64>,
    },
    /// `<S>.<carrier|ring|sun>.bearing.<c>`, c the index into `BEARING_COMPONENTS`.
    Bearing {
        stage: usize,
        body: Member,
        component: usize,
    },
    /// `mesh_force`: one channel per mesh.
    MeshForce,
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

/// Index of the DOF `label` of `bench`.
fn dof(bench: &Bench, label: &str) -> Result<usize> {
    bench
        .dof_index(label)
        .map_err(|_| Error::arg("outputs", format!("the bench has no DOF {label:?}")))
}

impl Output {
    /// Parse one output name; DOF labels are looked up in `bench`. Errors name the argument `outputs`.
    fn parse(bench: &Bench, name: &str) -> Result<Self> {
        if name == "mesh_force" {
            return Ok(Output::MeshForce);
        }
        if let Some((quantity, label)) = name.strip_suffix(')').and_then(|n| n.split_once('(')) {
            let source = match quantity {
                "disp" => Source::Displacement,
                "vel" => Source::Velocity,
                "acc" => Source::Acceleration,
                _ => return Err(unknown(name)),
            };
            return Ok(Output::Dof {
                source,
                dof: dof(bench, label)?,
            });
        }
        let parts: Vec<&str> = name.splitn(3, '.').collect();
        let [s, body, rest] = parts[..] else {
            return Err(unknown(name));
        };
        let stage = STAGE_NAMES.iter().position(|n| *n == s).ok_or_else(|| unknown(name))?;
        match (body, rest) {
            ("ring", "torsion") => Ok(Output::RingTorsion { stage }),
            ("ring", sensor) if sensor.starts_with("tangential") || sensor.starts_with("radial") => {
                let (kind, angle) = match sensor.split_once('@') {
                    Some((kind, deg)) => (kind, Some(degrees(name, deg)?.to_radians())),
                    None => (sensor, None),
                };
                let tangential = match kind {
                    "tangential" => true,
                    "radial" => false,
                    _ => return Err(unknown(name)),
                };
                Ok(Output::RingSensor {
                    stage,
                    tangential,
                    angle,
                })
            }
            (b @ ("carrier" | "ring" | "sun"), bearing) if bearing.starts_with("bearing.") => {
                let body = match b {
                    "carrier" => Member::Carrier,
                    "ring" => Member::Ring,
                    _ => Member::Sun,
                };
                let component = BEARING_COMPONENTS
                    .iter()
                    .position(|c| *c == &bearing["bearing.".len()..])
                    .ok_or_else(|| unknown(name))?;
                Ok(Output::Bearing { stage, body, component })
            }
            _ => Err(unknown(name)),
        }
    }

    /// The channels of this output, named `name`; `sensor_angle` (rad) places a ring sensor without an angle.
    fn channels(self, bench: &Bench, name: &str, sensor_angle: f64) -> Result<Vec<Channel>> {
        let stage_dof = |stage: usize, body: &str, d: &str| dof(bench, &format!("{}.{body}.{d}", STAGE_NAMES[stage]));
        let params = |stage: usize| &bench.params().stages[stage];
        let channel = match self {
            Output::MeshForce => {
                return Ok(bench
                    .mesh_labels()
                    .iter()
                    .enumerate()
                    .map(|(j, label)| {
                        let terms = sparse(bench.mesh_vectors().column(j).as_slice());
                        Channel::new(format!("mesh_force[{label}]"), "N", MeshForce { mesh: j, terms })
                    })
                    .collect());
            }
            Output::Dof { source, dof } => {
                let label = &bench.dof_labels()[dof];
                let rotation = label.rsplit('.').next().is_some_and(|d| d.starts_with("rot"));
                let base = if rotation { "rad" } else { "m" };
                let unit = match source {
                    Source::Displacement => base.to_owned(),
                    Source::Velocity => format!("{base}/s"),
                    Source::Acceleration => format!("{base}/s^2"),
                };
                let probe = Linear {
                    source,
                    terms: vec![(dof, 1.0)],
                };
                Channel::new(name, unit, probe)
            }
            Output::RingTorsion { stage } => {
                let probe = Linear {
                    source: Source::Acceleration,
                    terms: vec![(stage_dof(stage, "ring", "rot_z")?, params(stage).r_base_ring)],
                };
                Channel::new(name, "m/s^2", probe)
            }
            Output::RingSensor {
                stage,
                tangential,
                angle,
            } => {
                let (sin, cos) = angle.unwrap_or(sensor_angle).sin_cos();
                let probe = RingSensor {
                    tangential,
                    cos,
                    sin,
                    radius: params(stage).r_base_ring,
                    x: stage_dof(stage, "ring", "x")?,
                    y: stage_dof(stage, "ring", "y")?,
                    rz: stage_dof(stage, "ring", "rot_z")?,
                };
                Channel::new(name, "m/s^2", probe)
            }
            Output::Bearing { stage, body, component } => {
                let p = params(stage);
                let (k, b) = match body {
                    Member::Carrier => (p.carrier.bearing, "carrier"),
                    Member::Ring => (p.ring.bearing, "ring"),
                    _ => (p.sun.bearing, "sun"),
                };
                let (x, y) = (stage_dof(stage, b, "x")?, stage_dof(stage, b, "y")?);
                match component {
                    0 | 1 => {
                        let probe = BearingForce {
                            along_x: component == 0,
                            kx: k[0],
                            ky: k[1],
                            x,
                            y,
                        };
                        Channel::new(name, "N", probe)
                    }
                    c => {
                        // z is a force, rot_x, rot_y and rot_z are moments: the bearing's k times that DOF.
                        let probe = Linear {
                            source: Source::Displacement,
                            terms: vec![(stage_dof(stage, b, BEARING_COMPONENTS[c])?, k[c])],
                        };
                        Channel::new(name, if c == 2 { "N" } else { "N·m" }, probe)
                    }
                }
            }
        };
        Ok(vec![channel])
    }
}

/// A sensor angle given after `@` in `name`, in degrees.
fn degrees(name: &str, deg: &str) -> Result<f64> {
    match deg.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Error::arg(
            "outputs",
            format!("{name:?}: the sensor angle after '@' must be a finite number of degrees"),
        )),
    }
}

/// The channels for the output `names`, each parsed once; `sensor_angle` (rad) places ring sensors named
/// without `@<deg>`.
pub fn bench_channels(bench: &Bench, names: &[String], sensor_angle: f64) -> Result<Vec<Channel>> {
    let outputs = names
        .iter()
        .map(|name| Output::parse(bench, name))
        .collect::<Result<Vec<_>>>()?;
    let mut channels = Vec::with_capacity(outputs.len());
    for (output, name) in outputs.into_iter().zip(names) {
        channels.extend(output.channels(bench, name, sensor_angle)?);
    }
    Ok(channels)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::probe::Frame;
    use std::f64::consts::PI;

    fn bench() -> Bench {
        Bench::paper(200.0, false).unwrap()
    }

    #[test]
    fn every_kind_of_name_parses_once_into_its_output() {
        let b = bench();
        let at = |l: &str| b.dof_index(l).unwrap();
        let cases = [
            ("mesh_force", Output::MeshForce),
            (
                "acc(T.sun.rot_z)",
                Output::Dof {
                    source: Source::Acceleration,
                    dof: at("T.sun.rot_z"),
                },
            ),
            (
                "disp(R.planet2.x)",
                Output::Dof {
                    source: Source::Displacement,
                    dof: at("R.planet2.x"),
                },
            ),
            ("R.ring.torsion", Output::RingTorsion { stage: 0 }),
            (
                "T.ring.radial",
                Output::RingSensor {
                    stage: 1,
                    tangential: false,
                    angle: None,
                },
            ),
            (
                "T.ring.tangential@90",
                Output::RingSensor {
                    stage: 1,
                    tangential: true,
                    angle: Some(PI / 2.0),
                },
            ),
            (
                "T.ring.bearing.rot_z",
                Output::Bearing {
                    stage: 1,
                    body: Member::Ring,
                    component: 5,
                },
            ),
            (
                "R.carrier.bearing.X",
                Output::Bearing {
                    stage: 0,
                    body: Member::Carrier,
                    component: 0,
                },
            ),
        ];
        for (name, want) in cases {
            assert_eq!(Output::parse(&b, name).unwrap(), want, "{name}");
        }
    }

    #[test]
    fn bad_names_are_refused_naming_outputs() {
        let b = bench();
        for (name, says) in [
            ("T.ring.tangental", "unknown output"),
            ("X.ring.radial", "unknown output"),
            ("T.ring", "unknown output"),
            ("jerk(T.ring.x)", "unknown output"),
            ("T.sun.bearing.W", "unknown output"),
            ("T.planet1.bearing.X", "unknown output"),
            ("acc(T.moon.x)", "the bench has no DOF"),
            ("T.ring.tangential@north", "the sensor angle"),
            ("T.ring.radial@inf", "the sensor angle"),
            ("T.ring.radial@NaN", "the sensor angle"),
        ] {
            let e = Output::parse(&b, name).unwrap_err().to_string();
            assert!(e.starts_with("outputs: ") && e.contains(says), "{name}: {e}");
        }
        let names = ["T.ring.radial".to_owned(), "T.ring.radial@x".to_owned()];
        assert!(bench_channels(&b, &names, 0.0).is_err());
    }

    #[test]
    fn channels_carry_the_bench_constants_and_units() {
        let b = bench();
        let names: Vec<String> = [
            "mesh_force",
            "T.ring.torsion",
            "T.ring.bearing.rot_z",
            "T.sun.bearing.z",
            "vel(R.sun.rot_z)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let ch = bench_channels(&b, &names, 0.0).unwrap();
        let n_mesh = b.n_mesh();
        assert_eq!(ch.len(), n_mesh + 4);
        for (c, label) in ch.iter().zip(b.mesh_labels()) {
            assert_eq!(c.name, format!("mesh_force[{label}]"));
            assert_eq!(c.unit, "N");
        }
        let rest: Vec<(&str, &str)> = ch[n_mesh..]
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str()))
            .collect();
        assert_eq!(
            rest,
            [
                ("T.ring.torsion", "m/s^2"),
                ("T.ring.bearing.rot_z", "N·m"),
                ("T.sun.bearing.z", "N"),
                ("vel(R.sun.rot_z)", "rad/s")
            ]
        );
        // Read each through a state with one unit entry: the weight is the bench's constant.
        let t = &b.params().stages[1];
        let n = b.n_dof();
        let read = |c: &Channel, dof: &str| {
            let mut unit = vec![0.0; n];
            unit[b.dof_index(dof).unwrap()] = 1.0;
            let frame = Frame {
                angle: 0.0,
                cos: 1.0,
                sin: 0.0,
                rate: 0.0,
                acceleration: 0.0,
            };
            let k = vec![0.0; n_mesh];
            let s = StepView {
                t: 0.0,
                angle: 0.0,
                speed: 0.0,
                acceleration: 0.0,
                frame,
                q: &unit,
                qd: &unit,
                qdd: &unit,
                k: &k,
            };
            c.probe.read(&s)
        };
        assert_eq!(read(&ch[n_mesh], "T.ring.rot_z"), t.r_base_ring);
        assert_eq!(read(&ch[n_mesh + 1], "T.ring.rot_z"), t.ring.bearing[5]);
        assert_eq!(read(&ch[n_mesh + 2], "T.sun.z"), t.sun.bearing[2]);
        assert_eq!(read(&ch[n_mesh + 3], "R.sun.rot_z"), 1.0);
        assert_eq!(read(&ch[n_mesh + 3], "T.sun.rot_z"), 0.0);
    }

    /// A ring moving in the housing as X(t) = X₀ + V t + ½ A t² while the carrier frame turns with θ(t) =
    /// θ₀ + Ω₀ t + ½ Ω̇ t²: its carrier-frame coordinates x = R(−θ) X and their derivatives by central
    /// differences, independent of the sensor's rotating-frame formula.
    fn moving_ring(sensor: &RingSensor, t: f64, x0: [f64; 2], v: [f64; 2], acc: [f64; 2]) -> f64 {
        let (th0, om0, alpha) = (0.4, 30.0, 200.0);
        let theta = |t: f64| th0 + om0 * t + 0.5 * alpha * t * t;
        let local = |t: f64| {
            let big = [0, 1].map(|i| x0[i] + v[i] * t + 0.5 * acc[i] * t * t);
            let (s, c) = theta(t).sin_cos();
            [c * big[0] + s * big[1], -s * big[0] + c * big[1]]
        };
        let h = 1e-5;
        let (xm, x, xp) = (local(t - h), local(t), local(t + h));
        let mut q = vec![0.0; 3];
        let mut qd = vec![0.0; 3];
        let mut qdd = vec![0.0; 3];
        for i in 0..2 {
            q[i] = x[i];
            qd[i] = (xp[i] - xm[i]) / (2.0 * h);
            qdd[i] = (xp[i] - 2.0 * x[i] + xm[i]) / (h * h);
        }
        let (sin, cos) = theta(t).sin_cos();
        let frame = Frame {
            angle: theta(t),
            cos,
            sin,
            rate: om0 + alpha * t,
            acceleration: alpha,
        };
        let s = StepView {
            t,
            angle: 0.0,
            speed: 0.0,
            acceleration: 0.0,
            frame,
            q: &q,
            qd: &qd,
            qdd: &qdd,
            k: &[],
        };
        sensor.read(&s)
    }

    #[test]
    fn ring_sensors_read_the_housing_frame_acceleration() {
        let (x0, v, acc) = ([1e-3, -2e-3], [0.05, 0.02], [3.0, -1.5]);
        for deg in [0.0_f64, 30.0, 135.0] {
            let (sin, cos) = deg.to_radians().sin_cos();
            for tangential in [false, true] {
                let sensor = RingSensor {
                    tangential,
                    cos,
                    sin,
                    radius: 0.2,
                    x: 0,
                    y: 1,
                    rz: 2,
                };
                // Radial u = (cos φ, sin φ), tangential (−sin φ, cos φ); θz stays 0.
                let want = if tangential {
                    -sin * acc[0] + cos * acc[1]
                } else {
                    cos * acc[0] + sin * acc[1]
                };
                for t in [0.0, 0.05, 0.13] {
                    let got = moving_ring(&sensor, t, x0, v, acc);
                    assert!(
                        (got - want).abs() < 1e-4 * acc[0].abs(),
                        "{deg}° {tangential} at {t}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
