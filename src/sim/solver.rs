//! Solvers of the Newmark step's linear system (B + V diag(k) Vᵀ) x = r, where B is constant and only the
//! m mesh stiffnesses k change from step to step (docs/model.md §7.1). Three interchangeable methods:
//!
//! - **dense**: assemble and Cholesky-factor the whole matrix every step (the reference);
//! - **woodbury** (default): factor A₀ = B + V diag(k₀) Vᵀ once at the lower bounds k₀, then each step
//!   solve y = A₀⁻¹ r and correct with the small system (diag(1/d_a) + W_aa) s = V_aᵀ y over the meshes
//!   whose excess d = k − k₀ is positive, x = y − Z_a s (Z = A₀⁻¹ V, W = Vᵀ Z);
//! - **cached**: keep one inverse per distinct stiffness vector, for point-sampled rectangular waves
//!   (the bench meets 21 on/off patterns).
//!
//! Woodbury and cached apply explicit inverses (see [`Inverse`]); dense substitutes with a fresh factor.

use crate::error::{Error, Result};
use crate::named::Named;
use crate::sim::dense::{dot, sub_columns, Factor, Inverse};
use crate::sim::operator::Operator;
use nalgebra::DMatrix;
use std::collections::HashMap;

/// Most distinct stiffness vectors the cached solver keeps (12 two-level meshes give at most 4096).
const MAX_PATTERNS: usize = 4096;

/// Which method solves each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverKind {
    Dense,
    Woodbury,
    Cached,
}

impl Named for SolverKind {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("woodbury", SolverKind::Woodbury),
        ("dense", SolverKind::Dense),
        ("cached", SolverKind::Cached),
    ];
}

/// A step solver; every variant solves the same system to round-off.
#[derive(Debug)]
pub enum StepSolver {
    Dense(Dense),
    Woodbury(Woodbury),
    Cached(Cached),
}

impl StepSolver {
    /// Build a solver for B + V diag(k) Vᵀ with k ≥ `k_base` (used by Woodbury as its base).
    pub fn new(kind: SolverKind, b: &DMatrix<f64>, v: &DMatrix<f64>, k_base: &[f64]) -> Result<Self> {
        Ok(match kind {
            SolverKind::Dense => StepSolver::Dense(Dense {
                b: b.clone(),
                v: v.clone(),
            }),
            SolverKind::Woodbury => StepSolver::Woodbury(Woodbury::new(b, v, k_base)?),
            SolverKind::Cached => StepSolver::Cached(Cached {
                dense: Dense {
                    b: b.clone(),
                    v: v.clone(),
                },
                inverses: HashMap::new(),
            }),
        })
    }

    /// x = (B + V diag(k) Vᵀ)⁻¹ r. `x` holds r on entry and the solution on return.
    pub fn solve(&mut self, k: &[f64], x: &mut [f64]) -> Result<()> {
        match self {
            StepSolver::Dense(s) => {
                s.factor(k)?.solve_in_place(x);
                Ok(())
            }
            StepSolver::Woodbury(s) => s.solve(k, x),
            StepSolver::Cached(s) => s.solve(k, x),
        }
    }

    /// Number of matrices factored and kept (the cached solver's distinct patterns), for diagnostics.
    pub fn n_factors(&self) -> usize {
        match self {
            StepSolver::Dense(_) => 0,
            StepSolver::Woodbury(_) => 1,
            StepSolver::Cached(s) => s.inverses.len(),
        }
    }
}

fn not_definite(what: &str) -> Error {
    Error::numerical(format!(
        "the effective stiffness matrix ({what}) is not positive definite"
    ))
}

/// Assemble B + V diag(k) Vᵀ.
fn assemble(b: &DMatrix<f64>, v: &DMatrix<f64>, k: &[f64]) -> DMatrix<f64> {
    let mut a = b.clone();
    for (j, &kj) in k.iter().enumerate() {
        if kj != 0.0 {
            let col = v.column(j);
            a.ger(kj, &col, &col, 1.0);
        }
    }
    a
}

/// Factor the whole matrix each step.
#[derive(Debug)]
pub struct Dense {
    b: DMatrix<f64>,
    v: DMatrix<f64>,
}

impl Dense {
    fn factor(&self, k: &[f64]) -> Result<Factor> {
        Factor::new(assemble(&self.b, &self.v, k)).ok_or_else(|| not_definite("dense solver"))
    }
}

/// One inverse per distinct stiffness vector, keyed by its exact bits.
#[derive(Debug)]
pub struct Cached {
    dense: Dense,
    inverses: HashMap<Vec<u64>, Inverse>,
}

impl Cached {
    fn solve(&mut self, k: &[f64], x: &mut [f64]) -> Result<()> {
        let key: Vec<u64> = k.iter().map(|v| v.to_bits()).collect();
        if !self.inverses.contains_key(&key) {
            if self.inverses.len() >= MAX_PATTERNS {
                return Err(Error::arg(
                    "solver",
                    format!("\"cached\" met more than {MAX_PATTERNS} distinct mesh-stiffness vectors: it needs point-sampled rectangular waves; use \"woodbury\""),
                ));
            }
            let inv = self.dense.factor(k)?.inverse();
            self.inverses.insert(key.clone(), inv);
        }
        self.inverses.get_mut(&key).expect("inserted above").apply_in_place(x);
        Ok(())
    }
}

/// Low-rank update of one inverse kept at the stiffness lower bounds.
#[derive(Debug)]
pub struct Woodbury {
    m: usize,
    base: Inverse,
    k_base: Vec<f64>,
    /// V (sparse for the bench's mesh vectors).
    v: Operator,
    /// Z = A₀⁻¹ V, column-major n × m.
    z: Vec<f64>,
    /// W = Vᵀ A₀⁻¹ V, column-major m × m.
    w: Vec<f64>,
    // Per-step work buffers (no allocation in the loop).
    active: Vec<usize>,
    small: Vec<f64>,
    s: Vec<f64>,
    vy: Vec<f64>,
}

impl Woodbury {
    fn new(b: &DMatrix<f64>, v: &DMatrix<f64>, k_base: &[f64]) -> Result<Self> {
        let (n, m) = (v.nrows(), v.ncols());
        let factor = Factor::new(assemble(b, v, k_base))
            .ok_or_else(|| not_definite("Woodbury base at the lowest mesh stiffness"))?;
        let mut z = v.as_slice().to_vec();
        z.chunks_exact_mut(n).for_each(|col| factor.solve_in_place(col));
        let mut w = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                w[i + j * m] = dot(&v.as_slice()[i * n..(i + 1) * n], &z[j * n..(j + 1) * n]);
            }
        }
        // Symmetrise W: it is Vᵀ A₀⁻¹ V in exact arithmetic, and the small Cholesky reads one triangle.
        for i in 0..m {
            for j in 0..i {
                let s = 0.5 * (w[i + j * m] + w[j + i * m]);
                w[i + j * m] = s;
                w[j + i * m] = s;
            }
        }
        Ok(Woodbury {
            m,
            base: factor.inverse(),
            k_base: k_base.to_vec(),
            v: Operator::new(v),
            z,
            w,
            active: Vec::with_capacity(m),
            small: vec![0.0; m * m],
            s: vec![0.0; m],
            vy: vec![0.0; m],
        })
    }

    fn solve(&mut self, k: &[f64], x: &mut [f64]) -> Result<()> {
        let m = self.m;
        self.base.apply_in_place(x);
        self.active.clear();
        for (j, (&kj, &base)) in k.iter().zip(&self.k_base).enumerate() {
            let d = kj - base;
            if d > 0.0 {
                self.active.push(j);
            } else if d < -1e-12 * base.abs() {
                return Err(Error::numerical(format!(
                    "mesh {j} stiffness {kj} N/m is below the solver's lower bound {base} N/m"
                )));
            }
        }
        let na = self.active.len();
        if na == 0 {
            return Ok(());
        }
        // S = diag(1/d_a) + W_aa (SPD) and the right-hand side V_aᵀ y, then S s = V_aᵀ y by a small Cholesky.
        self.v.apply_t(x, &mut self.vy);
        for (p, &i) in self.active.iter().enumerate() {
            for (q, &j) in self.active.iter().enumerate().take(p + 1) {
                self.small[p + q * na] = self.w[i + j * m];
            }
            self.small[p + p * na] += 1.0 / (k[i] - self.k_base[i]);
            self.s[p] = self.vy[i];
        }
        small_cholesky_solve(&mut self.small[..na * na], na, &mut self.s[..na])
            .ok_or_else(|| not_definite("Woodbury capacitance"))?;
        sub_columns(&self.z, &self.active, &self.s[..na], x);
        Ok(())
    }
}

/// In-place Cholesky of the lower triangle of the column-major `n × n` matrix `a`, then solve `b` with it.
/// `None` if `a` is not positive definite.
fn small_cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> Option<()> {
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in j + 1..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i + k * n] * b[k];
        }
        b[i] = s / a[i + i * n];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k + i * n] * b[k];
        }
        b[i] = s / a[i + i * n];
    }
    Some(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::named::parse;

    /// A deterministic pseudo-random generator for test matrices (no rand crate in the core).
    pub(crate) struct Lcg(pub u64);

    impl Lcg {
        pub(crate) fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn system(n: usize, m: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut g = Lcg(seed);
        let r = DMatrix::from_fn(n, n, |_, _| g.uniform() - 0.5);
        let b = &r * r.transpose() + DMatrix::identity(n, n) * (n as f64);
        let v = DMatrix::from_fn(n, m, |_, _| g.uniform() - 0.5);
        (b, v)
    }

    #[test]
    fn the_three_solvers_agree_to_round_off() {
        let (n, m) = (72, 12);
        let (b, v) = system(n, m, 7);
        let k_base = vec![2.0; m];
        let mut solvers: Vec<StepSolver> = [SolverKind::Dense, SolverKind::Woodbury, SolverKind::Cached]
            .iter()
            .map(|&s| StepSolver::new(s, &b, &v, &k_base).unwrap())
            .collect();
        let mut g = Lcg(11);
        for trial in 0..20 {
            // Mixed patterns: some meshes at the base, some above, one barely above.
            let k: Vec<f64> = (0..m)
                .map(|j| {
                    if (trial + j) % 3 == 0 {
                        2.0
                    } else {
                        2.0 + 3.0 * g.uniform() + 1e-9
                    }
                })
                .collect();
            let r: Vec<f64> = (0..n).map(|_| g.uniform() - 0.5).collect();
            let xs: Vec<Vec<f64>> = solvers
                .iter_mut()
                .map(|s| {
                    let mut x = r.clone();
                    s.solve(&k, &mut x).unwrap();
                    x
                })
                .collect();
            let scale = xs[0].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for x in &xs[1..] {
                let err = x.iter().zip(&xs[0]).fold(0.0_f64, |a, (u, w)| a.max((u - w).abs()));
                assert!(err <= 1e-13 * scale, "trial {trial}: {err:e}");
            }
        }
        assert_eq!(solvers[2].n_factors(), 20);
    }

    #[test]
    fn woodbury_refuses_stiffness_below_its_base() {
        let (b, v) = system(6, 2, 1);
        let mut s = StepSolver::new(SolverKind::Woodbury, &b, &v, &[1.0, 1.0]).unwrap();
        let mut x = vec![1.0; 6];
        let e = s.solve(&[1.0, 0.5], &mut x).unwrap_err().to_string();
        assert!(e.contains("below"), "{e}");
        assert!(parse::<SolverKind>("solver", "lu")
            .unwrap_err()
            .to_string()
            .starts_with("solver:"));
    }
}
