//! Static deflection under a load with the rigid-body modes removed (docs/model.md §5.9).
//!
//! The drive line is held only by 1e-3 N·m/rad placeholders, so K̄ alone has cond ≈ 1e14. Solve instead
//! (K̄ + c Mφ₀φ₀ᵀM) q = F − Mφ₀(φ₀ᵀF) and project φ₀ out of q: the load component along a rigid mode is the
//! part the drive takes, and what remains is the elastic deflection. Each DOF family is solved on its own.

use super::assembly::{in_plane, Assembly};
use super::modes::Eigenpair;
use crate::error::{Error, Result};
use nalgebra::{Cholesky, DMatrix, DVector};

/// q with K̄q = F − Σ Mφ_r(φ_rᵀF) and φ_rᵀMq = 0 for each mass-normalised rigid mode φ_r.
pub(crate) fn deflection(s: &Assembly, f: &DVector<f64>, rigid: &[Eigenpair]) -> Result<DVector<f64>> {
    let k = s.k_mean();
    let m = s.mass_diagonal();
    let mut q = DVector::zeros(s.n_dof());
    for family in [true, false] {
        let dofs: Vec<usize> = (0..s.n_dof()).filter(|g| in_plane(g % 6) == family).collect();
        let modes: Vec<&Eigenpair> = rigid.iter().filter(|p| p.in_plane == family).collect();
        // Work in mass-scaled coordinates y = √M q, where the rigid modes are unit vectors ψ = √M φ.
        let sqrt_m: Vec<f64> = dofs.iter().map(|&g| m[g].sqrt()).collect();
        let mut rhs = DVector::from_iterator(dofs.len(), dofs.iter().zip(&sqrt_m).map(|(&g, sm)| f[g] / sm));
        if rhs.iter().all(|x| *x == 0.0) {
            continue;
        }
        let psi: Vec<DVector<f64>> = modes
            .iter()
            .map(|p| DVector::from_iterator(dofs.len(), dofs.iter().zip(&sqrt_m).map(|(&g, sm)| p.shape[g] * sm)))
            .collect();
        let mut a = DMatrix::from_fn(dofs.len(), dofs.len(), |i, j| {
            k[(dofs[i], dofs[j])] / (sqrt_m[i] * sqrt_m[j])
        });
        // Any c > 0 gives the same q; a typical eigenvalue (mean of the diagonal) keeps the conditioning of the
        // elastic part.
        let c = a.trace() / dofs.len() as f64;
        for p in &psi {
            a += c * p * p.transpose();
            rhs -= p * p.dot(&rhs);
        }
        let chol = Cholesky::new(a.clone()).ok_or_else(|| {
            Error::numerical("the stiffness matrix is singular beyond its rigid-body modes: some body is unsupported")
        })?;
        let mut y = chol.solve(&rhs);
        // One step of iterative refinement recovers the digits the Cholesky solve loses to cond(A).
        let r = &rhs - &a * &y;
        y += chol.solve(&r);
        for p in &psi {
            y -= p * p.dot(&y);
        }
        for ((&g, sm), yi) in dofs.iter().zip(&sqrt_m).zip(y.iter()) {
            q[g] = yi / sm;
        }
    }
    Ok(q)
}
