//! Cyclic-symmetry coordinates of a structure of planetary stages (Lin & Parker 1999; docs/model.md §8 O3).
//!
//! With N equally spaced, identical planets every mode belongs to a harmonic h of the planet index. In-plane:
//! h = 0 is a rotational mode (central members only rotate), h = ±1 a translational pair (central members only
//! translate), other h a planet mode (central members still). Out of plane likewise: h = 0 axial, h = ±1 tilting.
//! [`ClassBasis`] is an orthogonal change of the mass-weighted coordinates √M q into coordinates that each belong
//! to one (plane, harmonic, stage) class, so the kinetic energy of a mode splits exactly into class shares.

use super::assembly::{in_plane, Assembly, FIRST_PLANET};
use nalgebra::{DVector, Matrix3, Vector3};

/// Harmonic class of a coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Harmonic {
    /// h = 0: central z and θz, planets moving alike in their local frames.
    Zero,
    /// h = ±1: central x, y, θx, θy and the planet patterns that couple to them.
    One,
    /// Any other h: planets only.
    Other,
}

/// The class of one symmetry coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Class {
    pub in_plane: bool,
    pub harmonic: Harmonic,
    pub stage: usize,
}

/// Orthogonal symmetry coordinates c = H √M q (H kept as sparse rows: at most 3N non-zeros each).
#[derive(Debug, Clone)]
pub(crate) struct ClassBasis {
    rows: Vec<Vec<(usize, f64)>>,
    sqrt_m: DVector<f64>,
    classes: Vec<Class>,
}

/// Orthonormal basis of R^N in planet-index space, each vector tagged with its harmonic: the constant, then
/// cos ψ_n and sin ψ_n (Gram–Schmidt, so N = 1, 2 need no special case), then the rest of R^N.
fn planet_harmonics(psi: &[f64]) -> Vec<(Harmonic, DVector<f64>)> {
    let n = psi.len();
    let mut candidates: Vec<(Harmonic, DVector<f64>)> = vec![(Harmonic::Zero, DVector::from_element(n, 1.0))];
    candidates.push((Harmonic::One, DVector::from_iterator(n, psi.iter().map(|p| p.cos()))));
    candidates.push((Harmonic::One, DVector::from_iterator(n, psi.iter().map(|p| p.sin()))));
    for i in 0..n {
        let mut e = DVector::zeros(n);
        e[i] = 1.0;
        candidates.push((Harmonic::Other, e));
    }
    let mut basis: Vec<(Harmonic, DVector<f64>)> = Vec::with_capacity(n);
    for (h, mut v) in candidates {
        let norm0 = v.norm();
        for (_, b) in &basis {
            let proj = b.dot(&v);
            v -= b * proj;
        }
        // Twice: classical Gram–Schmidt loses orthogonality once; the second pass restores it to round-off.
        for (_, b) in &basis {
            let proj = b.dot(&v);
            v -= b * proj;
        }
        let norm = v.norm();
        if norm > 1e-8 * norm0 && basis.len() < n {
            basis.push((h, v / norm));
        }
    }
    basis
}

impl ClassBasis {
    pub fn new(s: &Assembly) -> Self {
        let n = s.n_dof();
        let mut rows: Vec<Vec<(usize, f64)>> = Vec::with_capacity(n);
        let mut classes = Vec::with_capacity(n);
        for (stage, layout) in s.stages.iter().enumerate() {
            for body in layout.first_body..layout.first_body + FIRST_PLANET {
                for d in 0..6 {
                    rows.push(vec![(6 * body + d, 1.0)]);
                    let harmonic = if d == 2 || d == 5 {
                        Harmonic::Zero
                    } else {
                        Harmonic::One
                    };
                    classes.push(Class {
                        in_plane: in_plane(d),
                        harmonic,
                        stage,
                    });
                }
            }
            // Planet n's local components (radial, tangential, z, rot_radial, rot_tangential, rot_z) are the rows of
            // blockdiag(R_nᵀ, R_nᵀ), R_n = [e_n, t_n, z]; the masses are isotropic, so this commutes with √M.
            let local: Vec<Matrix3<f64>> = layout
                .psi
                .iter()
                .map(|p| {
                    let (e, t) = (
                        Vector3::new(p.cos(), p.sin(), 0.0),
                        Vector3::new(-p.sin(), p.cos(), 0.0),
                    );
                    Matrix3::from_columns(&[e, t, Vector3::z()]).transpose()
                })
                .collect();
            for (harmonic, b) in planet_harmonics(&layout.psi) {
                for j in 0..6 {
                    let (block, jj) = (if j < 3 { 0 } else { 3 }, j % 3);
                    let mut r = vec![];
                    for (i, rt) in local.iter().enumerate() {
                        let body = layout.first_body + FIRST_PLANET + i;
                        for k in 0..3 {
                            let c = b[i] * rt[(jj, k)];
                            if c != 0.0 {
                                r.push((6 * body + block + k, c));
                            }
                        }
                    }
                    rows.push(r);
                    classes.push(Class {
                        in_plane: in_plane(j),
                        harmonic,
                        stage,
                    });
                }
            }
        }
        debug_assert_eq!(rows.len(), n, "every body belongs to a stage");
        let sqrt_m = s.mass_diagonal().map(f64::sqrt);
        ClassBasis { rows, sqrt_m, classes }
    }

    /// Symmetry coordinates of the displacement `q`: their squares sum to qᵀMq.
    pub fn coordinates(&self, q: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.rows.len(),
            self.rows
                .iter()
                .map(|r| r.iter().map(|&(g, c)| c * self.sqrt_m[g] * q[g]).sum()),
        )
    }

    pub fn classes(&self) -> &[Class] {
        &self.classes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planet_harmonics_are_orthonormal_with_the_expected_counts() {
        for n in 1..=7 {
            let psi: Vec<f64> = (0..n)
                .map(|i| 0.3 + 2.0 * std::f64::consts::PI * i as f64 / n as f64)
                .collect();
            let b = planet_harmonics(&psi);
            assert_eq!(b.len(), n);
            for (i, (_, u)) in b.iter().enumerate() {
                for (j, (_, v)) in b.iter().enumerate() {
                    let expect = if i == j { 1.0 } else { 0.0 };
                    assert!((u.dot(v) - expect).abs() < 1e-12);
                }
            }
            let count = |h| b.iter().filter(|(c, _)| *c == h).count();
            // h = ±1 spans 2 dimensions for N ≥ 3, 1 for N = 2 (cos π = −1 pattern), none for N = 1.
            assert_eq!(count(Harmonic::One), n.min(3) - 1);
            assert_eq!(count(Harmonic::Zero), 1);
        }
    }
}
