//! The damping models of the bench (docs/model.md §5.10): Rayleigh C = αM + βK̄, or modal damping with a chosen ζ
//! per mode, C = MΦ diag(2ζ_kω_k) ΦᵀM over the mass-normalised elastic modes Φ at mean mesh stiffness.
//!
//! Modal damping is classical: the undamped modes diagonalise C, so each mode decays with exactly its ζ_k. The
//! ratios are given per multiplet (a translational pair shares one ζ, which keeps C independent of the basis chosen
//! inside a degenerate multiplet); the rigid drive-line mode is undamped (the nominal kinematics carry it).

use super::modes::Modes;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// How the bench is damped.
#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    /// C = αM + βK̄ with the parameters `rayleigh_alpha`, `rayleigh_beta`.
    Rayleigh,
    /// ζ of each multiplet of `Bench::modes()` in ascending order (rigid modes excluded); multiplets beyond the
    /// list take its last value, so one value damps every mode alike.
    Modal(Vec<f64>),
}

impl Damping {
    pub(crate) fn validate(&self) -> Result<()> {
        if let Damping::Modal(zeta) = self {
            if zeta.is_empty() {
                return Err(Error::arg("zeta", "give at least one damping ratio"));
            }
            if let Some((i, z)) = zeta
                .iter()
                .enumerate()
                .find(|(_, z)| !(z.is_finite() && (0.0..1.0).contains(*z)))
            {
                return Err(Error::arg(
                    "zeta",
                    format!("each damping ratio must be in [0, 1), got {z} at index {i}"),
                ));
            }
        }
        Ok(())
    }
}

/// ζ of each elastic mode of `modes`: modal ratios by multiplet, or Rayleigh's α/(2ω) + βω/2.
pub(crate) fn ratios(damping: &Damping, (alpha, beta): (f64, f64), modes: &Modes) -> Vec<f64> {
    match damping {
        Damping::Rayleigh => modes
            .freq_hz
            .iter()
            .map(|f| {
                let w = 2.0 * PI * f;
                alpha / (2.0 * w) + beta * w / 2.0
            })
            .collect(),
        Damping::Modal(zeta) => modes.multiplet.iter().map(|&j| zeta[j.min(zeta.len() - 1)]).collect(),
    }
}

/// C = MΦ diag(2ζ_kω_k) ΦᵀM for the elastic modes of `modes` (full-length shapes) with ratios `zeta`.
pub(crate) fn modal_matrix(mass: &DVector<f64>, modes: &Modes, zeta: &[f64]) -> DMatrix<f64> {
    // MΦ: row i of Φ scaled by m_i; then C = (MΦ) diag(2ζω) (MΦ)ᵀ.
    let mut m_phi = modes.shapes.clone();
    for (mut row, m) in m_phi.row_iter_mut().zip(mass.iter()) {
        row *= *m;
    }
    let weights = DVector::from_iterator(
        zeta.len(),
        zeta.iter().zip(&modes.freq_hz).map(|(z, f)| 2.0 * z * 2.0 * PI * f),
    );
    let scaled = &m_phi * DMatrix::from_diagonal(&weights);
    let c = scaled * m_phi.transpose();
    // Symmetric to round-off; make it exactly so (the integrator checks symmetry).
    (&c + c.transpose()) * 0.5
}
