//! The two element types of the model (docs/model.md §5.1–5.2): a generic two-point 6-DOF spring (bearings, planet
//! bearings, shafts) and a rank-one mesh k·v·vᵀ. Each body has 6 DOFs (x, y, z, θx, θy, θz) starting at 6·body.

use nalgebra::{DMatrix, Matrix3, Vector3};

/// Skew matrix [a]× with [a]× b = a × b.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A diagonal spring between a point of body `a` and a point of body `b` (or ground), in the local frame `frame`.
///
/// Deflection d = (u_A + θ_A × a) − (u_B + θ_B × b) and φ = θ_A − θ_B, measured along the columns of `frame`:
/// U = ½ Σ k_i (Rᵀd)_i² + ½ Σ k_{3+i} (Rᵀφ)_i².
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spring {
    pub group: usize,
    pub a: usize,
    pub a_offset: Vector3<f64>,
    /// Second body and its attachment offset; `None` is ground.
    pub b: Option<(usize, Vector3<f64>)>,
    /// Columns e1, e2, e3 of the local frame in carrier-frame components.
    pub frame: Matrix3<f64>,
    /// (k1, k2, k3 [N/m], k4, k5, k6 [N·m/rad]) along the local axes.
    pub k: [f64; 6],
}

impl Spring {
    /// A spring from body `a` to ground along the carrier-frame axes, attached at the body reference point.
    pub fn to_ground(group: usize, a: usize, k: [f64; 6]) -> Self {
        Spring {
            group,
            a,
            a_offset: Vector3::zeros(),
            b: None,
            frame: Matrix3::identity(),
            k,
        }
    }

    /// Rows of B: the 6 local deflections as linear forms on the (up to) 12 DOFs of the two bodies,
    /// B = [[Rᵀ, −Rᵀ[a]×, −Rᵀ, Rᵀ[b]×], [0, Rᵀ, 0, −Rᵀ]] (columns for B absent when grounded).
    fn strain_rows(&self) -> [[f64; 12]; 6] {
        let rt = self.frame.transpose();
        let ra = -rt * skew(&self.a_offset);
        let rb = self.b.map(|(_, off)| rt * skew(&off)).unwrap_or_else(Matrix3::zeros);
        let mut rows = [[0.0; 12]; 6];
        for i in 0..3 {
            for j in 0..3 {
                rows[i][j] = rt[(i, j)];
                rows[i][3 + j] = ra[(i, j)];
                rows[i][6 + j] = -rt[(i, j)];
                rows[i][9 + j] = rb[(i, j)];
                rows[3 + i][3 + j] = rt[(i, j)];
                rows[3 + i][9 + j] = -rt[(i, j)];
            }
        }
        rows
    }

    /// Global DOF of each of the 12 element columns (B's columns are dropped when grounded).
    fn dofs(&self) -> Vec<usize> {
        let mut d: Vec<usize> = (0..6).map(|i| 6 * self.a + i).collect();
        if let Some((b, _)) = self.b {
            d.extend((0..6).map(|i| 6 * b + i));
        }
        d
    }

    /// K += Bᵀ diag(k) B.
    pub fn add_stiffness(&self, kg: &mut DMatrix<f64>) {
        let rows = self.strain_rows();
        let dofs = self.dofs();
        for (row, &k) in rows.iter().zip(&self.k) {
            if k == 0.0 {
                continue;
            }
            for (i, &gi) in dofs.iter().enumerate() {
                if row[i] == 0.0 {
                    continue;
                }
                for (j, &gj) in dofs.iter().enumerate() {
                    // k·(a·b), not (k·a)·b: the product a·b commutes exactly, so K stays exactly symmetric.
                    kg[(gi, gj)] += k * (row[i] * row[j]);
                }
            }
        }
    }

    /// Local force k_i (B_i q) of each of the 6 springs (N along the frame axes, then N·m about them).
    pub fn local_force(&self, q: &[f64]) -> [f64; 6] {
        let dofs = self.dofs();
        let mut f = [0.0; 6];
        for ((fi, row), k) in f.iter_mut().zip(self.strain_rows()).zip(&self.k) {
            *fi = k * dofs.iter().zip(row).map(|(&g, c)| c * q[g]).sum::<f64>();
        }
        f
    }

    /// Strain energy ½ k_i (B_i q)² of each of the 6 springs, J.
    pub fn row_energies(&self, q: &[f64]) -> [f64; 6] {
        let dofs = self.dofs();
        let mut e = [0.0; 6];
        for ((ei, row), k) in e.iter_mut().zip(self.strain_rows()).zip(&self.k) {
            let d: f64 = dofs.iter().zip(row).map(|(&g, c)| c * q[g]).sum();
            *ei = 0.5 * k * d * d;
        }
        e
    }

    /// The strain energy as forms ½ k_i (B_i q)², one per non-zero stiffness.
    pub fn energy_forms(&self) -> Vec<EnergyForm> {
        let dofs = self.dofs();
        self.strain_rows()
            .iter()
            .zip(&self.k)
            .filter(|(_, &k)| k != 0.0)
            .map(|(row, &k)| EnergyForm {
                group: self.group,
                k,
                terms: dofs
                    .iter()
                    .zip(row)
                    .filter(|(_, &c)| c != 0.0)
                    .map(|(&g, &c)| (g, c))
                    .collect(),
            })
            .collect()
    }
}

/// One term ½ k (Σ c_i q_{g_i})² of a strain energy, with the element group it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EnergyForm {
    pub group: usize,
    pub k: f64,
    pub terms: Vec<(usize, f64)>,
}

impl EnergyForm {
    /// ½ k d², J. A square, so a sum of forms keeps full relative accuracy even for a near-rigid q (no
    /// cancellation against the stiff springs, unlike ½ qᵀKq).
    pub fn value(&self, q: &[f64]) -> f64 {
        let d: f64 = self.terms.iter().map(|&(g, c)| c * q[g]).sum();
        0.5 * self.k * d * d
    }
}

/// A rank-one mesh between body `a` and body `b`: δ = vᵀq, K = k v vᵀ.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mesh {
    pub group: usize,
    pub a: usize,
    pub b: usize,
    /// v on (u_A, θ_A, u_B, θ_B): [n; a × n; −n; −(b × n)], oriented so that δ > 0 compresses the loaded flank.
    pub v: [f64; 12],
    /// Mean mesh stiffness k̄, N/m.
    pub k_mean: f64,
}

impl Mesh {
    /// Mesh along the line of action `n` between body `a` (contact offset `a_off`) and body `b` (offset `b_off`),
    /// times `sign`.
    pub fn new(
        group: usize,
        (a, a_off): (usize, Vector3<f64>),
        (b, b_off): (usize, Vector3<f64>),
        n: Vector3<f64>,
        sign: f64,
        k_mean: f64,
    ) -> Self {
        let (an, bn) = (a_off.cross(&n), b_off.cross(&n));
        let parts = [n, an, -n, -bn];
        let mut v = [0.0; 12];
        for (p, part) in parts.iter().enumerate() {
            for i in 0..3 {
                v[3 * p + i] = sign * part[i];
            }
        }
        Mesh { group, a, b, v, k_mean }
    }

    /// Global DOF of each entry of `v`.
    pub fn dofs(&self) -> impl Iterator<Item = usize> + '_ {
        (0..6).map(|i| 6 * self.a + i).chain((0..6).map(|i| 6 * self.b + i))
    }

    /// K += k v vᵀ (exactly symmetric, as in [`Spring::add_stiffness`]).
    pub fn add_stiffness(&self, k: f64, kg: &mut DMatrix<f64>) {
        for (gi, vi) in self.dofs().zip(&self.v) {
            for (gj, vj) in self.dofs().zip(&self.v) {
                kg[(gi, gj)] += k * (vi * vj);
            }
        }
    }

    /// δ = vᵀq, m.
    pub fn deflection(&self, q: &[f64]) -> f64 {
        self.dofs().zip(&self.v).map(|(g, v)| v * q[g]).sum()
    }

    /// ½ k̄ δ² as an [`EnergyForm`].
    pub fn energy_form(&self) -> EnergyForm {
        EnergyForm {
            group: self.group,
            k: self.k_mean,
            terms: self.dofs().zip(self.v).filter(|(_, c)| *c != 0.0).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_energy_equals_the_quadratic_form_of_its_stiffness() {
        let frame = Matrix3::from_columns(&[
            Vector3::new(0.6, 0.8, 0.0),
            Vector3::new(-0.8, 0.6, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ]);
        let s = Spring {
            group: 0,
            a: 0,
            a_offset: Vector3::new(0.05, 0.02, -0.01),
            b: Some((1, Vector3::new(-0.03, 0.01, 0.02))),
            frame,
            k: [1e8, 2e8, 3e8, 4e6, 5e6, 6e6],
        };
        let mut k = DMatrix::zeros(12, 12);
        s.add_stiffness(&mut k);
        let q: Vec<f64> = (0..12).map(|i| ((i * 7 + 3) % 11) as f64 * 1e-4 - 5e-4).collect();
        let qv = nalgebra::DVector::from_column_slice(&q);
        let quad = 0.5 * (qv.transpose() * &k * &qv)[(0, 0)];
        let energy: f64 = s.energy_forms().iter().map(|f| f.value(&q)).sum();
        assert!((quad - energy).abs() <= 1e-12 * quad.abs());
        assert!((&k - k.transpose()).abs().max() == 0.0);
    }

    #[test]
    fn a_rigid_motion_leaves_a_two_point_spring_unstrained() {
        // Both bodies move as one rigid body: u_i = U + Θ × p_i, θ_i = Θ, with the bodies at p_A, p_B and the
        // spring attached at the same physical point p_A + a = p_B + b.
        let (pa, pb) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.08, 0.0, 0.0));
        let point = Vector3::new(0.05, 0.03, 0.01);
        let s = Spring {
            group: 0,
            a: 0,
            a_offset: point - pa,
            b: Some((1, point - pb)),
            frame: Matrix3::identity(),
            k: [1.0; 6],
        };
        let (u, th) = (Vector3::new(1e-3, -2e-3, 5e-4), Vector3::new(0.01, -0.02, 0.03));
        let mut q = vec![0.0; 12];
        for (body, p) in [(0, pa), (1, pb)] {
            let ub = u + th.cross(&p);
            for i in 0..3 {
                q[6 * body + i] = ub[i];
                q[6 * body + 3 + i] = th[i];
            }
        }
        assert!(s.energy_forms().iter().all(|f| f.value(&q) < 1e-36));
    }
}
