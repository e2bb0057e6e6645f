//! A structure given by its matrices (`gearoma.simulate_system`) as the integrator sees it: the bench model's
//! mesh waves, a damping matrix or Rayleigh damping, linear outputs, and the static start (docs/model.md §5.9).

use crate::error::{Error, Result};
use crate::model::{MeshSchedule, MeshWave, WaveShape};
use crate::sim::dense::Factor;
use crate::sim::probe::{sparse, Channel, Linear, MeshForce, Source};
use crate::sim::run::{Drive, RunSpec, Simulation, Start};
use crate::sim::system::{LinearSystem, Rayleigh};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

/// C of a generic structure.
#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    /// A symmetric matrix, N·s/m (or its rotational counterpart per DOF).
    Matrix(DMatrix<f64>),
    /// C = αM + β(K₀ + V diag(k̄) Vᵀ) at the cycle-mean mesh stiffness k̄: α in 1/s, β in s.
    Rayleigh { alpha: f64, beta: f64 },
}

/// M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F with the mesh waves of the bench model.
#[derive(Debug, Clone, PartialEq)]
pub struct GenericSystem {
    pub mass: DMatrix<f64>,
    pub damping: Damping,
    /// K₀.
    pub stiffness: DMatrix<f64>,
    /// V, one column per mesh.
    pub mesh_vectors: DMatrix<f64>,
    /// F.
    pub load: Vec<f64>,
    /// Per mesh: mean stiffness k̄ [N/m], contact ratio ε ≥ 1, phase offset [mesh cycles] (docs/model.md §6.3–6.4).
    pub k_mean: Vec<f64>,
    pub contact_ratio: Vec<f64>,
    pub offset: Vec<f64>,
    pub mesh_wave: WaveShape,
    /// Ramp width of the trapezoid, mesh cycles.
    pub ramp_width: f64,
    /// k_hi/k_lo.
    pub stiffness_ratio: f64,
    /// Mesh cycles per input-shaft revolution.
    pub mesh_order: f64,
}

/// A linear output row·z, z the displacement, velocity or acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearOutput {
    pub name: String,
    /// None: m, m/s or m/s^2 after the quantity.
    pub unit: Option<String>,
    pub source: Source,
    pub row: Vec<f64>,
}

/// q0 and v0 of a generic run; None is the static start (q) or rest (v).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Initial {
    pub q0: Option<Vec<f64>>,
    pub v0: Option<Vec<f64>>,
}

/// The default start of a generic run (docs/model.md §5.9): the static deflection under F at the cycle-mean
/// mesh stiffness `k_mean`.
pub fn static_start(linear: &LinearSystem, k_mean: &[f64]) -> Result<Vec<f64>> {
    let mut q = linear.load.as_slice().to_vec();
    let f = Factor::new(linear.stiffness_at(k_mean)).ok_or_else(|| {
        Error::arg(
            "q0",
            "the mean stiffness is not positive definite, so there is no static start: give q0",
        )
    })?;
    f.solve_in_place(&mut q);
    Ok(q)
}

impl GenericSystem {
    /// The mesh waves, checked.
    fn schedule(&self) -> Result<MeshSchedule> {
        let m = self.k_mean.len();
        if self.contact_ratio.len() != m || self.offset.len() != m {
            return Err(Error::arg(
                "contact_ratio",
                format!(
                    "k_mean, contact_ratio and offset need one entry per mesh, got {m}, {} and {}",
                    self.contact_ratio.len(),
                    self.offset.len()
                ),
            ));
        }
        let waves: Vec<MeshWave> = (0..m)
            .map(|j| MeshWave {
                k_mean: self.k_mean[j],
                contact_ratio: self.contact_ratio[j],
                offset: self.offset[j],
            })
            .collect();
        MeshSchedule::new(&waves, self.mesh_wave, self.ramp_width, self.stiffness_ratio)
    }

    /// The linear system, with Rayleigh damping at the waves' mean stiffness `k_mean`.
    fn linear_system(self, k_mean: Vec<f64>) -> Result<LinearSystem> {
        let given = [
            ("mass", &self.mass),
            ("stiffness", &self.stiffness),
            ("mesh_vectors", &self.mesh_vectors),
        ];
        for (name, a) in given {
            if a.iter().any(|v| !v.is_finite()) {
                return Err(Error::arg(name, "contains non-finite values"));
            }
        }
        let load = DVector::from_vec(self.load);
        match self.damping {
            Damping::Matrix(c) => LinearSystem::new(self.mass, c, self.stiffness, self.mesh_vectors, load),
            Damping::Rayleigh { alpha, beta } => {
                let rayleigh = Rayleigh { alpha, beta, k_mean };
                LinearSystem::with_rayleigh(self.mass, self.stiffness, self.mesh_vectors, load, rayleigh)
            }
        }
    }
}

/// The channels of `outputs` (rows of length n), then "mesh_force[j]" = k_j v_jᵀq of every mesh if `mesh_forces`.
fn channels(linear: &LinearSystem, outputs: Vec<LinearOutput>, mesh_forces: bool) -> Result<Vec<Channel>> {
    let n = linear.n_dof();
    let mut channels = Vec::with_capacity(outputs.len());
    for out in outputs {
        if out.row.len() != n {
            return Err(Error::arg(
                "outputs",
                format!("the row of {:?} has {} entries, expected {n}", out.name, out.row.len()),
            ));
        }
        let unit = out.unit.unwrap_or_else(|| out.source.metre_unit().to_owned());
        let probe = Linear {
            source: out.source,
            terms: sparse(&out.row),
        };
        channels.push(Channel::new(out.name, unit, probe));
    }
    if mesh_forces {
        for j in 0..linear.n_mesh() {
            let terms = sparse(linear.mesh_vectors.column(j).as_slice());
            channels.push(Channel::new(
                format!("mesh_force[{j}]"),
                "N",
                MeshForce { mesh: j, terms },
            ));
        }
    }
    Ok(channels)
}

/// A run of `system` as `spec` says, recording `outputs` (and the mesh forces if `mesh_forces`), from `initial`.
/// The mesh phase is `system.mesh_order` × the input angle; the coordinates are in a fixed frame.
pub fn generic_simulation(
    system: GenericSystem,
    outputs: Vec<LinearOutput>,
    mesh_forces: bool,
    initial: Initial,
    spec: RunSpec,
) -> Result<Simulation> {
    let waves = system.schedule()?;
    let k_mean = waves.k_mean();
    let drive = Drive {
        mesh_order: system.mesh_order,
        frame_order: 0.0,
    };
    let linear = system.linear_system(k_mean.clone())?;
    let channels = channels(&linear, outputs, mesh_forces)?;
    let q0 = match initial.q0 {
        Some(q) => q,
        None => static_start(&linear, &k_mean)?,
    };
    let start = Start {
        v0: initial.v0.unwrap_or_else(|| vec![0.0; linear.n_dof()]),
        q0,
        q_static: None,
    };
    Simulation::new(&linear, Arc::new(waves), drive, spec, channels, start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::run::{Settings, Speed};
    use crate::sim::solver::SolverKind;
    use crate::sim::stiffness::Sampling;
    use crate::sim::tacho::Tacho;

    /// Two masses on springs with one mesh between them, Rayleigh damped.
    fn two_dof(k_ground: f64) -> GenericSystem {
        GenericSystem {
            mass: DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 3.0])),
            damping: Damping::Rayleigh { alpha: 1.0, beta: 1e-5 },
            stiffness: DMatrix::from_row_slice(2, 2, &[k_ground, 0.0, 0.0, 2.0 * k_ground]),
            mesh_vectors: DMatrix::from_column_slice(2, 1, &[1.0, -1.0]),
            load: vec![100.0, 0.0],
            k_mean: vec![1e6],
            contact_ratio: vec![1.6],
            offset: vec![0.0],
            mesh_wave: WaveShape::Rectangular,
            ramp_width: 0.05,
            stiffness_ratio: 1.75,
            mesh_order: 10.0,
        }
    }

    fn spec() -> RunSpec {
        let settings = Settings {
            fs: 20_000.0,
            fs_out: 5_000.0,
            duration: 0.01,
            solver: SolverKind::Woodbury,
            sampling: Sampling::Centred,
            hht_alpha: 0.0,
            tacho: Tacho::new(1, 0.5, 0.25, 0.0, 0.0, 5.0).unwrap(),
        };
        RunSpec::new(Speed::Ramp { start: 0.0, end: 600.0 }, settings).unwrap()
    }

    #[test]
    fn the_static_start_balances_the_load_at_the_mean_stiffness() {
        let system = two_dof(1e5);
        let k_mean = system.schedule().unwrap().k_mean();
        let linear = system.clone().linear_system(k_mean.clone()).unwrap();
        let q = static_start(&linear, &k_mean).unwrap();
        let residual = linear.stiffness_at(&k_mean) * DVector::from_vec(q) - &linear.load;
        assert!(residual.amax() < 1e-9 * 100.0, "{residual}");
        // The first output sample is q0 (to the decimation filter's 1e-7): the static start, not rest.
        let out = LinearOutput {
            name: "q0".into(),
            unit: None,
            source: Source::Displacement,
            row: vec![1.0, 0.0],
        };
        let record = generic_simulation(system, vec![out], false, Initial::default(), spec())
            .unwrap()
            .finish()
            .unwrap();
        let (name, unit, x) = &record.channels[0];
        assert_eq!((name.as_str(), unit.as_str()), ("q0", "m"));
        let q0 = static_start(&linear, &k_mean).unwrap()[0];
        assert!((x[0] - q0).abs() < 1e-6 * q0.abs(), "{} vs {q0}", x[0]);
    }

    #[test]
    fn a_free_structure_has_no_static_start_and_says_give_q0() {
        // No ground springs: the pair can translate freely, so K̄ is singular.
        let system = two_dof(0.0);
        let e = generic_simulation(system, vec![], true, Initial::default(), spec()).unwrap_err();
        assert!(e.to_string().starts_with("q0:"), "{e}");
    }

    #[test]
    fn waves_need_one_entry_per_mesh_and_rows_one_per_dof() {
        let mut system = two_dof(1e5);
        system.offset = vec![0.0, 0.5];
        let e = generic_simulation(system, vec![], true, Initial::default(), spec()).unwrap_err();
        assert!(e.to_string().starts_with("contact_ratio:"), "{e}");
        let bad = LinearOutput {
            name: "x".into(),
            unit: None,
            source: Source::Velocity,
            row: vec![1.0],
        };
        let e = generic_simulation(two_dof(1e5), vec![bad], true, Initial::default(), spec()).unwrap_err();
        assert!(e.to_string().starts_with("outputs:"), "{e}");
    }
}
