//! A single planetary stage (6 DOFs per body, or its planar Lin–Parker reduction with x, y, θz per body).

use super::assembly::{in_plane, Assembly};
use super::modes::{self, ModalOptions, Modes};
use super::params::{self, ParamValue, StageParams};
use super::presets::{self, PaperStage};
use crate::error::Result;
use nalgebra::DMatrix;

/// One stage: validated parameters and their assembly (ground bearings, planet bearings, meshes at k̄).
#[derive(Debug, Clone)]
pub struct Stage {
    params: StageParams,
    assembly: Assembly,
}

impl Stage {
    pub fn new(params: StageParams) -> Result<Self> {
        params.validate("")?;
        let mut assembly = Assembly::new();
        assembly.add_stage("", &params);
        Ok(Stage { params, assembly })
    }

    /// Lin & Parker (1999) Table 1 with `n_planets` planets.
    pub fn lin_parker_1999(n_planets: i64) -> Result<Self> {
        Self::new(presets::lin_parker_1999(n_planets))
    }

    /// Stage R or T of the paper's bench at `load` N·m.
    pub fn paper(stage: PaperStage, load: f64, extrapolate: bool) -> Result<Self> {
        Self::new(presets::paper_single_stage(stage, load, extrapolate)?)
    }

    pub fn params(&self) -> &StageParams {
        &self.params
    }

    /// Every named parameter and its value.
    pub fn param_list(&self) -> Vec<(String, ParamValue)> {
        params::list(self.params.clone().slots(""))
    }

    /// A copy with the named parameters replaced (applied together, then validated).
    pub fn with_params(&self, overrides: &[(String, ParamValue)]) -> Result<Self> {
        let mut p = self.params.clone();
        for (name, value) in overrides {
            params::assign(p.slots(""), name, value)?;
        }
        Self::new(p)
    }

    /// DOF indices kept: all, or the in-plane ones (x, y, rot_z of each body) when `planar`.
    fn dofs(&self, planar: bool) -> Vec<usize> {
        (0..self.assembly.n_dof())
            .filter(|g| !planar || in_plane(g % 6))
            .collect()
    }

    /// "<body>.<dof>" (body carrier, ring, sun, planet1..; dof x, y, z, rot_x, rot_y, rot_z; carrier frame).
    pub fn dof_labels(&self, planar: bool) -> Vec<String> {
        let all = self.assembly.dof_labels();
        self.dofs(planar).into_iter().map(|g| all[g].clone()).collect()
    }

    fn restrict(&self, m: &DMatrix<f64>, planar: bool) -> DMatrix<f64> {
        let d = self.dofs(planar);
        DMatrix::from_fn(d.len(), d.len(), |i, j| m[(d[i], d[j])])
    }

    /// M (diagonal), kg and kg·m².
    pub fn mass(&self, planar: bool) -> DMatrix<f64> {
        self.restrict(&DMatrix::from_diagonal(&self.assembly.mass_diagonal()), planar)
    }

    /// K̄ with the meshes at their mean stiffness.
    pub fn stiffness(&self, planar: bool) -> DMatrix<f64> {
        self.restrict(&self.assembly.k_mean(), planar)
    }

    /// Eigen-analysis (in-plane only when `planar`).
    pub fn modes(&self, planar: bool, opts: &ModalOptions) -> Result<Modes> {
        modes::analyse(&self.assembly, planar, opts)
    }
}
