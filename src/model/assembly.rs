//! Assembly (docs/model.md §2, §5.4–5.5): rigid bodies of 6 DOFs, spring elements and rank-one meshes, and the
//! matrices M, K_fixed = K_b + K_sh, V and K̄ = K_fixed + V diag(k̄) Vᵀ.
//!
//! Body order per stage: carrier, ring, sun, planet1..planetN. Global DOF = 6·body + dof with dof order
//! x, y, z, θx, θy, θz, all in the carrier-fixed frame (planet x, y too, not radial/tangential).

use super::elements::{EnergyForm, Mesh, Spring};
use super::params::{ShaftParams, StageParams};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Spelling of the six DOFs in labels.
pub const DOF_NAMES: [&str; 6] = ["x", "y", "z", "rot_x", "rot_y", "rot_z"];

/// Whether DOF `d` (0..6) of a body moves in the gear plane (x, y, θz).
pub fn in_plane(d: usize) -> bool {
    matches!(d, 0 | 1 | 5)
}

/// Where one stage's bodies sit in the assembly.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StageLayout {
    /// First body (the carrier); ring, sun and planets follow.
    pub first_body: usize,
    /// Planet angles ψ_n, rad.
    pub psi: Vec<f64>,
}

pub(crate) const CARRIER: usize = 0;
pub(crate) const RING: usize = 1;
pub(crate) const SUN: usize = 2;
pub(crate) const FIRST_PLANET: usize = 3;

/// A body held by a bearing spring (a ground bearing, or a planet on its pin).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BearingSite {
    /// Index of the spring in `Assembly::springs`.
    pub spring: usize,
    /// Stage index and body kind (0 carrier, 1 ring, 2 sun, 3 planet; the order of `bearings::BEARING_BODIES`).
    pub stage: usize,
    pub kind: usize,
    /// Body name, e.g. "R.sun", "T.planet2".
    pub body: String,
}

/// An assembled lumped model: bodies, springs, meshes and the names of their groups.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Assembly {
    pub body_names: Vec<String>,
    pub body_mass: Vec<[f64; 6]>,
    pub springs: Vec<Spring>,
    pub meshes: Vec<Mesh>,
    pub mesh_names: Vec<String>,
    /// Names of the element groups that modal strain energies are summed over.
    pub groups: Vec<String>,
    pub stages: Vec<StageLayout>,
    /// The bearing springs, per stage carrier, ring, sun, then the planets.
    pub bearings: Vec<BearingSite>,
}

impl Assembly {
    pub fn new() -> Self {
        Assembly {
            body_names: vec![],
            body_mass: vec![],
            springs: vec![],
            meshes: vec![],
            mesh_names: vec![],
            groups: vec![],
            stages: vec![],
            bearings: vec![],
        }
    }

    fn group(&mut self, name: String) -> usize {
        self.groups.push(name);
        self.groups.len() - 1
    }

    /// Add one stage: its 3 + N bodies, 3 ground bearings, N planet bearings and 2N meshes (per planet: sun mesh,
    /// then ring mesh). `prefix` ("R.", "T." or "") starts every name.
    pub fn add_stage(&mut self, prefix: &str, p: &StageParams) {
        let first = self.body_names.len();
        let n = p.n_planets as usize;
        let psi = p.planet_angles();
        for (name, body) in [("carrier", &p.carrier), ("ring", &p.ring), ("sun", &p.sun)] {
            self.body_names.push(format!("{prefix}{name}"));
            self.body_mass.push(body.mass_diagonal());
        }
        for i in 0..n {
            self.body_names.push(format!("{prefix}planet{}", i + 1));
            self.body_mass.push(p.planet.mass_diagonal());
        }
        let (carrier, ring, sun) = (first + CARRIER, first + RING, first + SUN);
        let stage = self.stages.len();
        for (kind, (name, body, index)) in [
            ("carrier", &p.carrier, carrier),
            ("ring", &p.ring, ring),
            ("sun", &p.sun, sun),
        ]
        .into_iter()
        .enumerate()
        {
            let g = self.group(format!("{prefix}bearing.{name}"));
            self.bearings.push(BearingSite {
                spring: self.springs.len(),
                stage,
                kind,
                body: format!("{prefix}{name}"),
            });
            self.springs.push(Spring::to_ground(g, index, body.bearing));
        }
        let g_pin = self.group(format!("{prefix}bearing.planets"));
        let g_sun = self.group(format!("{prefix}mesh.sun"));
        let g_ring = self.group(format!("{prefix}mesh.ring"));
        let sigma = p.flank as f64;
        let radial = |angle: f64| Vector3::new(angle.cos(), angle.sin(), 0.0);
        let tangential = |angle: f64| Vector3::new(-angle.sin(), angle.cos(), 0.0);
        for (i, &psi_n) in psi.iter().enumerate() {
            let planet = first + FIRST_PLANET + i;
            let (e, t) = (radial(psi_n), tangential(psi_n));
            self.bearings.push(BearingSite {
                spring: self.springs.len(),
                stage,
                kind: FIRST_PLANET,
                body: format!("{prefix}planet{}", i + 1),
            });
            // Planet bearing: from the carrier pin at r_c e_n to the planet centre, local axes (e_n, t_n, z).
            self.springs.push(Spring {
                group: g_pin,
                a: carrier,
                a_offset: p.r_carrier * e,
                b: Some((planet, Vector3::zeros())),
                frame: Matrix3::from_columns(&[e, t, Vector3::z()]),
                k: p.planet.bearing,
            });
            // Lines of action tangent to the base circles at ψ_sn = ψ_n − σα_sp and ψ_rn = ψ_n + σα_rp, contact at
            // the base-circle tangency points (planet side −r_bp e for the external mesh, +r_bp e for the internal
            // one); the factor σ orients v so that δ > 0 compresses the flank σ (mirroring maps α → −α).
            let meshes = [
                (
                    "sun",
                    g_sun,
                    sun,
                    p.r_base_sun,
                    -1.0,
                    psi_n - sigma * p.pressure_angle_sun,
                    p.k_mesh_sun,
                ),
                (
                    "ring",
                    g_ring,
                    ring,
                    p.r_base_ring,
                    1.0,
                    psi_n + sigma * p.pressure_angle_ring,
                    p.k_mesh_ring,
                ),
            ];
            for (name, group, gear, r_gear, side, angle, k) in meshes {
                let (e, n) = (radial(angle), tangential(angle));
                self.meshes.push(Mesh::new(
                    group,
                    (gear, r_gear * e),
                    (planet, side * p.r_base_planet * e),
                    n,
                    sigma,
                    k,
                ));
                self.mesh_names.push(format!("{prefix}{name}-planet{}", i + 1));
            }
        }
        self.stages.push(StageLayout { first_body: first, psi });
    }

    /// Add a shaft between the reference points of bodies `a` and `b`, along the carrier-frame axes.
    pub fn add_shaft(&mut self, name: &str, a: usize, b: usize, s: &ShaftParams) {
        let g = self.group(name.to_owned());
        self.springs.push(Spring {
            group: g,
            a,
            a_offset: Vector3::zeros(),
            b: Some((b, Vector3::zeros())),
            frame: Matrix3::identity(),
            k: s.stiffness(),
        });
    }

    pub fn n_dof(&self) -> usize {
        6 * self.body_names.len()
    }

    /// "<body>.<dof>", e.g. "T.ring.rot_z", "R.planet2.x".
    pub fn dof_labels(&self) -> Vec<String> {
        self.body_names
            .iter()
            .flat_map(|b| DOF_NAMES.iter().map(move |d| format!("{b}.{d}")))
            .collect()
    }

    /// Diagonal of M: (m, m, m, I_d, I_d, I_p) per body.
    pub fn mass_diagonal(&self) -> DVector<f64> {
        DVector::from_iterator(self.n_dof(), self.body_mass.iter().flatten().copied())
    }

    /// K_fixed = K_b + K_sh (bearings, planet bearings, shafts).
    pub fn k_fixed(&self) -> DMatrix<f64> {
        let mut k = DMatrix::zeros(self.n_dof(), self.n_dof());
        for s in &self.springs {
            s.add_stiffness(&mut k);
        }
        k
    }

    /// V (n_dof × n_mesh): column j is the mesh vector v_j.
    pub fn mesh_vectors(&self) -> DMatrix<f64> {
        let mut v = DMatrix::zeros(self.n_dof(), self.meshes.len());
        for (j, m) in self.meshes.iter().enumerate() {
            for (g, x) in m.dofs().zip(&m.v) {
                v[(g, j)] += x;
            }
        }
        v
    }

    /// k̄ per mesh, N/m.
    pub fn mean_mesh_stiffness(&self) -> DVector<f64> {
        DVector::from_iterator(self.meshes.len(), self.meshes.iter().map(|m| m.k_mean))
    }

    /// K̄ = K_fixed + V diag(k̄) Vᵀ.
    pub fn k_mean(&self) -> DMatrix<f64> {
        let mut k = self.k_fixed();
        for m in &self.meshes {
            m.add_stiffness(m.k_mean, &mut k);
        }
        k
    }

    /// The strain energy of every element as forms ½ k (c·q)², meshes at k̄.
    pub fn energy_forms(&self) -> Vec<EnergyForm> {
        let mut forms: Vec<EnergyForm> = self.springs.iter().flat_map(Spring::energy_forms).collect();
        forms.extend(self.meshes.iter().map(Mesh::energy_form));
        forms
    }

    /// ½ q_bᵀ M_b q_b per body (for a velocity shape: kinetic energy per unit ω²).
    pub fn kinetic_energies(&self, q: &[f64]) -> Vec<f64> {
        self.body_mass
            .iter()
            .enumerate()
            .map(|(b, m)| (0..6).map(|d| 0.5 * m[d] * q[6 * b + d] * q[6 * b + d]).sum())
            .collect()
    }
}
