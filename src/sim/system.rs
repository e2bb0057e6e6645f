//! The linear system the integrator advances: M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F.

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Rayleigh damping C = αM + βK̄ with K̄ = K₀ + V diag(k̄) Vᵀ at the mean mesh stiffness (docs/model.md §5.10).
#[derive(Debug, Clone, PartialEq)]
pub struct Rayleigh {
    /// 1/s
    pub alpha: f64,
    /// s
    pub beta: f64,
    /// k̄ per mesh, N/m.
    pub k_mean: Vec<f64>,
}

/// The linear system M q̈ + C q̇ + (K₀ + V diag(k) Vᵀ) q = F (SI units: kg, N·s/m, N/m, N, or their
/// rotational counterparts per DOF).
#[derive(Debug, Clone)]
pub struct LinearSystem {
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    /// The factors of C when it is Rayleigh damping (a step then applies C through K₀, M and V).
    pub rayleigh: Option<Rayleigh>,
    /// Constant part K₀ of the stiffness (bearings, shafts).
    pub stiffness: DMatrix<f64>,
    /// Mesh vectors v_j as columns, n × m.
    pub mesh_vectors: DMatrix<f64>,
    /// Constant external load F.
    pub load: DVector<f64>,
}

impl LinearSystem {
    /// Check shapes, finiteness and symmetry; the names in errors are the Python argument names.
    pub fn new(
        mass: DMatrix<f64>,
        damping: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        mesh_vectors: DMatrix<f64>,
        load: DVector<f64>,
    ) -> Result<Self> {
        let n = check_shapes(&mass, &stiffness, &mesh_vectors)?;
        for (name, a) in [("mass", &mass), ("damping", &damping), ("stiffness", &stiffness)] {
            if a.shape() != (n, n) {
                return Err(Error::arg(
                    name,
                    format!("expected shape ({n}, {n}), got {:?}", a.shape()),
                ));
            }
            if a.iter().any(|v| !v.is_finite()) {
                return Err(Error::arg(name, "contains non-finite values"));
            }
            let scale = a.amax().max(f64::MIN_POSITIVE);
            if (a - a.transpose()).amax() > 1e-12 * scale {
                return Err(Error::arg(name, "must be symmetric"));
            }
        }
        if mesh_vectors.iter().any(|v| !v.is_finite()) {
            return Err(Error::arg("mesh_vectors", "contains non-finite values"));
        }
        if load.len() != n {
            return Err(Error::arg("load", format!("expected {n} entries, got {}", load.len())));
        }
        if load.iter().any(|v| !v.is_finite()) {
            return Err(Error::arg("load", "contains non-finite values"));
        }
        Ok(LinearSystem {
            mass,
            damping,
            rayleigh: None,
            stiffness,
            mesh_vectors,
            load,
        })
    }

    /// A system with Rayleigh damping C = αM + β(K₀ + V diag(k̄) Vᵀ) (α in 1/s, β in s, k̄ in N/m).
    pub fn with_rayleigh(
        mass: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        mesh_vectors: DMatrix<f64>,
        load: DVector<f64>,
        rayleigh: Rayleigh,
    ) -> Result<Self> {
        let Rayleigh {
            alpha,
            beta,
            ref k_mean,
        } = rayleigh;
        for (name, v) in [("alpha", alpha), ("beta", beta)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::arg(
                    "damping",
                    format!("Rayleigh {name} must be finite and >= 0, got {v}"),
                ));
            }
        }
        check_shapes(&mass, &stiffness, &mesh_vectors)?;
        if k_mean.len() != mesh_vectors.ncols() {
            return Err(Error::arg(
                "damping",
                format!(
                    "{} mean mesh stiffnesses for {} meshes",
                    k_mean.len(),
                    mesh_vectors.ncols()
                ),
            ));
        }
        let k_bar = &stiffness
            + &mesh_vectors * DMatrix::from_diagonal(&DVector::from_column_slice(k_mean)) * mesh_vectors.transpose();
        let damping = &mass * alpha + k_bar * beta;
        let mut s = LinearSystem::new(mass, damping, stiffness, mesh_vectors, load)?;
        s.rayleigh = Some(rayleigh);
        Ok(s)
    }

    /// Number of DOF.
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of meshes.
    pub fn n_mesh(&self) -> usize {
        self.mesh_vectors.ncols()
    }

    /// K₀ + V diag(k) Vᵀ.
    pub fn stiffness_at(&self, k: &[f64]) -> DMatrix<f64> {
        let mut a = self.stiffness.clone();
        for (j, &kj) in k.iter().enumerate() {
            let col = self.mesh_vectors.column(j);
            a.ger(kj, &col, &col, 1.0);
        }
        a
    }
}

/// M and K₀ square of one size n ≥ 1 and V with n rows, checked before any product of them: returns n.
fn check_shapes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>, mesh_vectors: &DMatrix<f64>) -> Result<usize> {
    let n = mass.nrows();
    if n == 0 {
        return Err(Error::arg("mass", "is empty"));
    }
    for (name, a) in [("mass", mass), ("stiffness", stiffness)] {
        if a.shape() != (n, n) {
            return Err(Error::arg(
                name,
                format!("expected shape ({n}, {n}), got {:?}", a.shape()),
            ));
        }
    }
    if mesh_vectors.nrows() != n {
        return Err(Error::arg(
            "mesh_vectors",
            format!("expected {n} rows (one per DOF), got shape {:?}", mesh_vectors.shape()),
        ));
    }
    Ok(n)
}
