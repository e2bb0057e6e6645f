//! Small dense kernels of the modal estimators, single-threaded (the callers parallelize over model orders):
//! a Cholesky factor that skips numerically dependent columns, triangular solves with it, the eigenvalues of a
//! real matrix through faer with `Par::Seq`, and null vectors of small complex matrices.

use crate::error::{Error, Result};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{c64, Mat, MatRef, Par};

/// A pivot below this fraction of its diagonal entry marks a column as dependent on the earlier ones.
const SKIP_TOL: f64 = 0.0;

/// Lower Cholesky factor L (row-major, n×n) of a symmetric positive semi-definite matrix, where a column whose
/// pivot vanishes (it lies in the span of the earlier columns, to `SKIP_TOL`) is dropped: its row of L is zero
/// and the solves below give it a zero component. Solving with it then projects onto the retained columns,
/// which is what the normal equations of an over-complete polynomial basis need (a narrow band of the unit
/// circle makes high z-powers nearly dependent). The factor of a leading block is the leading block of L.
#[derive(Debug, Clone)]
pub struct SkipCholesky {
    n: usize,
    l: Vec<f64>,
    kept: Vec<bool>,
}

impl SkipCholesky {
    /// Factor the row-major n×n matrix `a` (only its lower triangle is read).
    pub fn new(a: &[f64], n: usize) -> Self {
        let mut l = vec![0.0; n * n];
        let mut kept = vec![false; n];
        for j in 0..n {
            let ajj = a[j * n + j];
            let d = ajj - (0..j).map(|k| l[j * n + k] * l[j * n + k]).sum::<f64>();
            if !(ajj > 0.0 && d > SKIP_TOL * ajj) {
                continue;
            }
            let ljj = d.sqrt();
            l[j * n + j] = ljj;
            kept[j] = true;
            for i in j + 1..n {
                let s = a[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
                l[i * n + j] = s / ljj;
            }
        }
        SkipCholesky { n, l, kept }
    }

    /// Order of the factored matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Number of retained (independent) columns among the first `m` (for the tests).
    #[cfg(test)]
    pub fn rank(&self, m: usize) -> usize {
        self.kept[..m].iter().filter(|k| **k).count()
    }

    /// y = L⁻¹ b for the leading m×m block, in place on `b[..m]` (stride `stride` between entries).
    pub fn forward(&self, b: &mut [f64], m: usize, stride: usize) {
        let n = self.n;
        for j in 0..m {
            if !self.kept[j] {
                b[j * stride] = 0.0;
                continue;
            }
            let s = b[j * stride] - (0..j).map(|k| self.l[j * n + k] * b[k * stride]).sum::<f64>();
            b[j * stride] = s / self.l[j * n + j];
        }
    }

    /// x = L⁻ᵀ y for the leading m×m block, in place on `y[..m]` (stride `stride`).
    pub fn backward(&self, y: &mut [f64], m: usize, stride: usize) {
        let n = self.n;
        for j in (0..m).rev() {
            if !self.kept[j] {
                y[j * stride] = 0.0;
                continue;
            }
            let s = y[j * stride] - (j + 1..m).map(|k| self.l[k * n + j] * y[k * stride]).sum::<f64>();
            y[j * stride] = s / self.l[j * n + j];
        }
    }

    /// Solve A X = B for the leading m×m block; `b` is row-major m × ncols, overwritten with X (for the tests;
    /// pLSCF applies the two halves separately).
    #[cfg(test)]
    pub fn solve(&self, b: &mut [f64], m: usize, ncols: usize) {
        for c in 0..ncols {
            self.forward(&mut b[c..], m, ncols);
            self.backward(&mut b[c..], m, ncols);
        }
    }
}

/// Solve A X = B by LU with partial pivoting (faer, single-threaded): `a` row-major n×n, `b` row-major
/// n × ncols, overwritten with X. An exactly singular A gives `Error::Numerical`.
pub fn lu_solve(a: &[f64], n: usize, b: &mut [f64], ncols: usize) -> Result<()> {
    use faer::linalg::lu::partial_pivoting::{factor, solve};
    let mut lu = Mat::from_fn(n, n, |i, j| a[i * n + j]);
    let mut rhs = Mat::from_fn(n, ncols, |i, j| b[i * ncols + j]);
    let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
    let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
        .or(solve::solve_in_place_scratch::<usize, f64>(n, ncols, Par::Seq));
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    let (_, p) = factor::lu_in_place(
        lu.as_mut(),
        &mut perm,
        &mut perm_inv,
        Par::Seq,
        stack,
        Default::default(),
    );
    if (0..n).any(|i| lu[(i, i)] == 0.0 || !lu[(i, i)].is_finite()) {
        return Err(Error::numerical("singular reduced normal equations"));
    }
    solve::solve_in_place(lu.as_ref(), lu.as_ref(), p, rhs.as_mut(), Par::Seq, stack);
    for i in 0..n {
        for j in 0..ncols {
            b[i * ncols + j] = rhs[(i, j)];
        }
    }
    Ok(())
}

/// Eigenvalues of the real row-major n×n matrix `a`, faer single-threaded.
pub fn eigenvalues(a: &[f64], n: usize) -> Result<Vec<c64>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    // Row-major a is column-major aᵀ: same eigenvalues.
    let m = MatRef::from_column_major_slice(a, n, n);
    let mut re = Diag::<f64>::zeros(n);
    let mut im = Diag::<f64>::zeros(n);
    let req = evd::evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        Par::Seq,
        Default::default(),
    );
    let mut buf = MemBuffer::new(req);
    evd::evd_real(
        m,
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|e| Error::numerical(format!("companion eigenvalues did not converge ({e:?})")))?;
    Ok(re
        .column_vector()
        .iter()
        .zip(im.column_vector().iter())
        .map(|(r, i)| c64::new(*r, *i))
        .collect())
}

/// A unit null vector x of the nearly singular complex n×n matrix `a` (row-major): a x ≈ 0. Gaussian elimination
/// with complete pivoting; the last pivot is the (near) zero one, and back substitution with x_last = 1.
pub fn null_vector(a: &[c64], n: usize) -> Vec<c64> {
    if n == 1 {
        return vec![c64::new(1.0, 0.0)];
    }
    let mut m = a.to_vec();
    let mut col: Vec<usize> = (0..n).collect();
    for k in 0..n - 1 {
        let (mut pi, mut pj, mut best) = (k, k, -1.0);
        for i in k..n {
            for j in k..n {
                let v = m[i * n + j].norm();
                if v > best {
                    (pi, pj, best) = (i, j, v);
                }
            }
        }
        if best <= 0.0 {
            break;
        }
        for j in 0..n {
            m.swap(k * n + j, pi * n + j);
        }
        for i in 0..n {
            m.swap(i * n + k, i * n + pj);
        }
        col.swap(k, pj);
        let p = m[k * n + k];
        for i in k + 1..n {
            let f = m[i * n + k] / p;
            for j in k..n {
                let v = m[k * n + j];
                m[i * n + j] -= f * v;
            }
        }
    }
    // Upper-triangular system with a zero last pivot: y_{n−1} = 1, solve the rest.
    let mut y = vec![c64::new(0.0, 0.0); n];
    y[n - 1] = c64::new(1.0, 0.0);
    for k in (0..n - 1).rev() {
        let p = m[k * n + k];
        let s: c64 = (k + 1..n).map(|j| m[k * n + j] * y[j]).sum();
        y[k] = if p.norm() > 0.0 { -s / p } else { c64::new(0.0, 0.0) };
    }
    let mut x = vec![c64::new(0.0, 0.0); n];
    for (k, &c) in col.iter().enumerate() {
        x[c] = y[k];
    }
    let norm = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
    x.iter_mut().for_each(|v| *v /= norm);
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skip_cholesky_solves_a_definite_system_and_projects_a_dependent_one() {
        // SPD 3×3: solve and compare with the known solution.
        let a = [4.0, 2.0, 0.6, 2.0, 3.0, 0.4, 0.6, 0.4, 2.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum()).collect();
        SkipCholesky::new(&a, 3).solve(&mut b, 3, 1);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-12);
        }
        // Gram matrix of columns (c0, c1, c0 + c1): the third column is dropped, the fit stays exact.
        let c = [[1.0, 0.0], [0.5, 2.0]];
        let cols = [
            [c[0][0], c[1][0]],
            [c[0][1], c[1][1]],
            [c[0][0] + c[0][1], c[1][0] + c[1][1]],
        ];
        let g: Vec<f64> = (0..9)
            .map(|k| cols[k / 3][0] * cols[k % 3][0] + cols[k / 3][1] * cols[k % 3][1])
            .collect();
        let ch = SkipCholesky::new(&g, 3);
        assert_eq!(ch.rank(3), 2);
        let target = [3.0, -1.0];
        let mut rhs: Vec<f64> = cols.iter().map(|cc| cc[0] * target[0] + cc[1] * target[1]).collect();
        ch.solve(&mut rhs, 3, 1);
        let fit: Vec<f64> = (0..2).map(|r| (0..3).map(|k| cols[k][r] * rhs[k]).sum()).collect();
        assert!((fit[0] - target[0]).abs() < 1e-12 && (fit[1] - target[1]).abs() < 1e-12);
    }

    #[test]
    fn eigenvalues_of_a_rotation_and_a_null_vector() {
        let ev = eigenvalues(&[0.0, -2.0, 2.0, 0.0], 2).unwrap();
        assert!(ev.iter().all(|v| (v.norm() - 2.0).abs() < 1e-14 && v.re.abs() < 1e-14));
        let a = [
            c64::new(1.0, 1.0),
            c64::new(2.0, 2.0),
            c64::new(-0.5, 0.0),
            c64::new(-1.0, 0.0),
        ];
        let x = null_vector(&a, 2);
        let r0 = a[0] * x[0] + a[1] * x[1];
        let r1 = a[2] * x[0] + a[3] * x[1];
        assert!(r0.norm() < 1e-14 && r1.norm() < 1e-14);
    }
}
