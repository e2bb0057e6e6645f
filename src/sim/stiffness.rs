//! Time-varying mesh stiffness as the integrator sees it: a bank of per-mesh waves k_j(φ) of the nominal mesh
//! phase φ (mesh cycles), and the way each step samples them (docs/model.md §6.5). The waves themselves are
//! the model's [`MeshSchedule`].
//!
//! A point-sampled rectangular wave makes Newmark first order (the switching instants are quantised to the
//! grid); the step-centred average k_j(t) = mean of k_j over [φ(t − Δt/2), φ(t + Δt/2)] restores second order.

use crate::model::{MeshSchedule, WaveShape};
use crate::named::Named;

/// Per-mesh stiffness waves of the nominal mesh phase φ (mesh cycles), in N/m.
pub trait MeshStiffness: Send + Sync {
    /// Number of meshes (columns of the mesh-vector matrix V).
    fn n_mesh(&self) -> usize;
    /// Lower bound of each k_j over all phases, N/m (the base of the Woodbury update).
    fn k_min(&self, out: &mut [f64]);
    /// k_j(φ), N/m.
    fn k_point(&self, phi: f64, out: &mut [f64]);
    /// Mean of k_j over [phi_a, phi_b] (phi_b > phi_a), N/m.
    fn k_average(&self, phi_a: f64, phi_b: f64, out: &mut [f64]);
    /// True if every k_j is piecewise constant in φ, so point samples take finitely many values.
    fn piecewise_constant(&self) -> bool;
}

/// How a step samples the waves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// k at the step's instant t_{n+1} (first order for rectangular waves).
    Point,
    /// Mean of k over the step-centred interval [t_{n+1} − Δt/2, t_{n+1} + Δt/2] (second order; default).
    Centred,
}

impl Named for Sampling {
    const NAMES: &'static [(&'static str, Self)] = &[("centred", Sampling::Centred), ("point", Sampling::Point)];
}

/// The bench model's mesh schedule is such a bank of waves (rectangular or trapezoidal).
impl MeshStiffness for MeshSchedule {
    fn n_mesh(&self) -> usize {
        MeshSchedule::n_mesh(self)
    }

    fn k_min(&self, out: &mut [f64]) {
        out.copy_from_slice(&MeshSchedule::k_min(self));
    }

    fn k_point(&self, phi: f64, out: &mut [f64]) {
        MeshSchedule::k_point(self, phi, out)
    }

    fn k_average(&self, phi_a: f64, phi_b: f64, out: &mut [f64]) {
        MeshSchedule::k_average(self, phi_a, phi_b, out)
    }

    fn piecewise_constant(&self) -> bool {
        self.shape() == WaveShape::Rectangular
    }
}

impl std::fmt::Debug for dyn MeshStiffness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MeshStiffness({} meshes)", self.n_mesh())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::named::parse;

    #[test]
    fn sampling_names_parse_and_bad_ones_name_the_argument() {
        let parse = |s| parse::<Sampling>("stiffness_sampling", s);
        assert_eq!(parse("centred").unwrap(), Sampling::Centred);
        assert_eq!(parse(Sampling::Point.name()).unwrap(), Sampling::Point);
        assert!(parse("midpoint")
            .unwrap_err()
            .to_string()
            .starts_with("stiffness_sampling:"));
    }
}
