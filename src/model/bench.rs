//! The back-to-back bench (docs/model.md §1–§5): 12 bodies × 6 DOFs, reaction stage R then test stage T, joined by
//! the sun shaft and the carrier tube; the arm torque T_L acts on the reaction ring.

use super::assembly::{Assembly, CARRIER, RING, SUN};
use super::bearings::{self, BearingLaw, BearingLoad};
use super::damping::{self, Damping};
use super::kinematics::Kinematics;
use super::mesh_stiffness::{MeshSchedule, MeshWave};
use super::modes::{self, ModalOptions, Modes};
use super::params::{self, BenchParams, ParamValue, STAGE_NAMES};
use super::presets::{paper_bench, PaperGeometry};
use super::sensitivity;
use super::statics;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The bench model: validated parameters and their assembly. Cheap to clone; immutable.
#[derive(Debug, Clone)]
pub struct Bench {
    params: BenchParams,
    assembly: Assembly,
    labels: Vec<String>,
    /// The bearings' static loads and stiffness scales (Hertz law; empty for linear bearings).
    bearing_loads: Vec<BearingLoad>,
}

/// Static state under the arm torque with the drive-line rigid mode removed (docs/model.md §5.9, O4).
#[derive(Debug, Clone)]
pub struct StaticState {
    /// Static deflection q_s (m, rad), n_dof.
    pub q: DVector<f64>,
    /// k̄_j v_jᵀq_s per mesh (mesh order of §5.5), N; positive compresses the loaded flank.
    pub mesh_force: Vec<f64>,
    /// Torque twisting the sun shaft, k_tor(θ_z,T.sun − θ_z,R.sun), N·m.
    pub sun_shaft_torque: f64,
    /// Torque twisting the carrier tube, k_tor(θ_z,T.carrier − θ_z,R.carrier), N·m.
    pub carrier_shaft_torque: f64,
    /// Torque the test ring passes to the housing through its torsional bearing, k_θz·θ_z,T.ring, N·m.
    pub test_ring_torque: f64,
    /// θ_z of the reaction ring, rad.
    pub reaction_ring_rotation: f64,
    /// Rigid-body modes (< 1 Hz): frequencies and mass-normalised shapes (n_dof × n_rigid).
    pub rigid_freq_hz: Vec<f64>,
    pub rigid_modes: DMatrix<f64>,
}

impl Bench {
    /// The paper preset at `load_nm` (Table 4 interpolated; outside 200–800 N·m only with `extrapolate`).
    pub fn paper(load_nm: f64, extrapolate: bool) -> Result<Self> {
        Self::paper_with_geometry(load_nm, extrapolate, PaperGeometry::Table3)
    }

    /// The paper preset with the base radii of `geometry`.
    pub fn paper_with_geometry(load_nm: f64, extrapolate: bool, geometry: PaperGeometry) -> Result<Self> {
        Self::new(paper_bench(load_nm, extrapolate, geometry)?)
    }

    /// Validate `params` and assemble; with Hertzian bearings, iterate their stiffness with the statics
    /// (docs/model.md §3.6).
    pub fn new(params: BenchParams) -> Result<Self> {
        params.validate()?;
        let mut s = Assembly::new();
        for (stage, name) in params.stages.iter().zip(STAGE_NAMES) {
            s.add_stage(&format!("{name}."), stage);
        }
        let (r, t) = (s.stages[0].first_body, s.stages[1].first_body);
        s.add_shaft("shaft.sun", r + SUN, t + SUN, &params.sun_shaft);
        s.add_shaft("shaft.carrier", r + CARRIER, t + CARRIER, &params.carrier_shaft);
        let bearing_loads = match params.bearings.law {
            BearingLaw::Linear => vec![],
            BearingLaw::Hertz => bearings::apply_hertz(&mut s, &params.bearings, params.load)?,
        };
        let labels = s.dof_labels();
        Ok(Bench {
            params,
            assembly: s,
            labels,
            bearing_loads,
        })
    }

    /// A copy with another damping model.
    pub fn with_damping(&self, damping: Damping) -> Result<Self> {
        damping.validate()?;
        let mut b = self.clone();
        b.params.damping = damping;
        Ok(b)
    }

    /// The bearings' static radial loads and stiffness scales with the Hertz law (empty when linear).
    pub fn bearing_loads(&self) -> &[BearingLoad] {
        &self.bearing_loads
    }

    pub(crate) fn assembly(&self) -> &Assembly {
        &self.assembly
    }

    pub fn params(&self) -> &BenchParams {
        &self.params
    }

    /// Every named parameter and its value, in a fixed order.
    pub fn param_list(&self) -> Vec<(String, ParamValue)> {
        params::list(self.params.clone().slots())
    }

    /// A copy with one parameter replaced.
    pub fn with_param(&self, name: &str, value: ParamValue) -> Result<Self> {
        self.with_params(&[(name.to_owned(), value)])
    }

    /// A copy with the named parameters replaced (all applied, then validated together).
    pub fn with_params(&self, overrides: &[(String, ParamValue)]) -> Result<Self> {
        let mut p = self.params.clone();
        for (name, value) in overrides {
            params::assign(p.slots(), name, value)?;
        }
        Self::new(p)
    }

    pub fn n_dof(&self) -> usize {
        self.assembly.n_dof()
    }

    /// "<stage>.<body>.<dof>": stage R or T; body carrier, ring, sun, planet1..; dof x, y, z, rot_x, rot_y, rot_z
    /// (carrier-fixed frame). Index = 36·stage + 6·body + dof for 3 planets.
    pub fn dof_labels(&self) -> &[String] {
        &self.labels
    }

    /// Index of the DOF called `label`.
    pub fn dof_index(&self, label: &str) -> Result<usize> {
        self.labels.iter().position(|l| l == label).ok_or_else(|| {
            Error::arg(
                "label",
                format!("unknown DOF {label:?}; labels look like \"T.ring.rot_z\" or \"R.planet2.x\""),
            )
        })
    }

    pub fn n_mesh(&self) -> usize {
        self.assembly.meshes.len()
    }

    /// "<stage>.sun-planet<n>" and "<stage>.ring-planet<n>", in the order of the columns of V.
    pub fn mesh_labels(&self) -> &[String] {
        &self.assembly.mesh_names
    }

    /// Diagonal of M.
    pub fn mass_diagonal(&self) -> DVector<f64> {
        self.assembly.mass_diagonal()
    }

    /// M (n_dof × n_dof, diagonal), kg and kg·m².
    pub fn mass(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&self.mass_diagonal())
    }

    /// K_fixed = K_b + K_sh: bearings, planet bearings and shafts.
    pub fn k_fixed(&self) -> DMatrix<f64> {
        self.assembly.k_fixed()
    }

    /// V (n_dof × n_mesh), so that K(t) = K_fixed + V diag(k(t)) Vᵀ.
    pub fn mesh_vectors(&self) -> DMatrix<f64> {
        self.assembly.mesh_vectors()
    }

    /// k̄ per mesh, N/m.
    pub fn mean_mesh_stiffness(&self) -> DVector<f64> {
        self.assembly.mean_mesh_stiffness()
    }

    /// K̄ = K_fixed + V diag(k̄) Vᵀ.
    pub fn k_mean(&self) -> DMatrix<f64> {
        self.assembly.k_mean()
    }

    /// (α [1/s], β [s]) of C = αM + βK̄.
    pub fn rayleigh(&self) -> (f64, f64) {
        (self.params.rayleigh_alpha, self.params.rayleigh_beta)
    }

    /// The damping model.
    pub fn damping_model(&self) -> &Damping {
        &self.params.damping
    }

    /// C: αM + βK̄, or MΦ diag(2ζω) ΦᵀM with modal damping (docs/model.md §5.10).
    pub fn damping(&self) -> Result<DMatrix<f64>> {
        match &self.params.damping {
            Damping::Rayleigh => {
                let (a, b) = self.rayleigh();
                Ok(self.mass() * a + self.k_mean() * b)
            }
            Damping::Modal(_) => {
                let modes = self.modes(&ModalOptions::default())?;
                let zeta = self.damping_ratios(&modes);
                Ok(damping::modal_matrix(&self.mass_diagonal(), &modes, &zeta))
            }
        }
    }

    /// ζ of each elastic mode of `modes` (this bench's modes) under its damping model.
    pub fn damping_ratios(&self, modes: &Modes) -> Vec<f64> {
        damping::ratios(&self.params.damping, self.rayleigh(), modes)
    }

    /// F = T_L on θz of the reaction ring (docs/model.md §5.8), N and N·m.
    pub fn load_vector(&self) -> DVector<f64> {
        let mut f = DVector::zeros(self.n_dof());
        f[6 * (self.assembly.stages[0].first_body + RING) + 5] = self.params.load;
        f
    }

    /// Nominal kinematics for the configured input member.
    pub fn kinematics(&self) -> Kinematics {
        let s = &self.params.stages[0];
        Kinematics {
            input: self.params.input_member,
            z_sun: s.z_sun as f64,
            z_planet: s.z_planet as f64,
            z_ring: s.z_ring as f64,
            n_planets: s.n_planets as f64,
        }
    }

    /// The mesh waves with Parker–Lin phasing (docs/model.md §6.4): mesh j at local phase φ_m − γ_j + ξ_P,j + c_S,
    /// γ_sn = Z_s·λ_n for the sun meshes and γ_rn = −Z_r·λ_n + γ_rs for the ring meshes, λ_n = (n−1)/N plus, for
    /// planet 1, its position error in revolutions ([`StageParams::planet_lag`]).
    pub fn mesh_schedule(&self) -> MeshSchedule {
        let p = &self.params;
        let mut waves = Vec::with_capacity(self.n_mesh());
        for (stage, wave) in p.stages.iter().zip(&p.waves) {
            for i in 0..stage.n_planets as usize {
                let lag = stage.planet_lag(i);
                waves.push(MeshWave {
                    k_mean: stage.k_mesh_sun,
                    contact_ratio: wave.contact_ratio_sun,
                    offset: -(stage.z_sun as f64 * lag) + wave.pitch_offset_sun + wave.mesh_clocking,
                });
                waves.push(MeshWave {
                    k_mean: stage.k_mesh_ring,
                    contact_ratio: wave.contact_ratio_ring,
                    offset: -(-(stage.z_ring as f64) * lag + p.gamma_rs) + wave.pitch_offset_ring + wave.mesh_clocking,
                });
            }
        }
        MeshSchedule::new(&waves, p.mesh_wave, p.ramp_width, p.stiffness_ratio).expect("parameters validated")
    }

    /// Eigen-analysis at mean mesh stiffness.
    pub fn modes(&self, opts: &ModalOptions) -> Result<Modes> {
        modes::analyse(&self.assembly, false, opts)
    }

    /// The modes and ∂ln f_k/∂ln s_g (modes × groups) for groups of named parameters, each group scaled by one
    /// factor s_g (docs/model.md §9.4).
    pub fn sensitivity(&self, groups: &[Vec<String>], opts: &ModalOptions) -> Result<(Modes, DMatrix<f64>)> {
        let patterns = groups
            .iter()
            .map(|g| {
                g.iter()
                    .map(|name| sensitivity::pattern(self, name))
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let modes = self.modes(opts)?;
        let values = sensitivity::sensitivities(&self.assembly, &modes, &patterns);
        Ok((modes, values))
    }

    /// Static state under F with the rigid modes removed.
    pub fn static_solution(&self) -> Result<StaticState> {
        let rigid = modes::rigid_modes(&self.assembly, ModalOptions::default().rigid_below_hz)?;
        let q = statics::deflection(&self.assembly, &self.load_vector(), &rigid)?;
        let s = &self.assembly;
        let mesh_force = s.meshes.iter().map(|m| m.k_mean * m.deflection(q.as_slice())).collect();
        let (r, t) = (s.stages[0].first_body, s.stages[1].first_body);
        let rot = |body: usize| q[6 * body + 5];
        let test_ring = &self.params.stages[1].ring;
        Ok(StaticState {
            sun_shaft_torque: self.params.sun_shaft.k_torsion * (rot(t + SUN) - rot(r + SUN)),
            carrier_shaft_torque: self.params.carrier_shaft.k_torsion * (rot(t + CARRIER) - rot(r + CARRIER)),
            test_ring_torque: test_ring.bearing[5] * rot(t + RING),
            reaction_ring_rotation: rot(r + RING),
            mesh_force,
            rigid_freq_hz: rigid.iter().map(|p| p.freq_hz).collect(),
            rigid_modes: DMatrix::from_fn(self.n_dof(), rigid.len(), |i, j| rigid[j].shape[i]),
            q,
        })
    }
}
