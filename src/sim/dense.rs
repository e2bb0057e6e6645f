//! The few dense kernels the integrator runs every step, on column-major slices: a kept Cholesky factor
//! with its forward/back substitution, and matrix–vector products. At n = 72 the per-step cost is a handful
//! of these, so they avoid allocation, update four columns per pass, and keep independent partial sums.
//!
//! Each kernel is compiled twice and picked at run time: with AVX2 and fused multiply-adds when the CPU has
//! them, else for the baseline target. The variants differ only in the rounding of fused multiply-adds, so
//! a run is bitwise reproducible on one machine and agrees to round-off across machines.

#![allow(unsafe_code)] // the run-time CPU-feature dispatch below; nothing else in the crate is unsafe

use nalgebra::DMatrix;

/// Define `$name(args)` running `$body::<true>` (AVX2+FMA) or `$body::<false>` (baseline) on this CPU.
macro_rules! kernel {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $t:ty),*) $(-> $r:ty)? => $body:ident) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,fma")]
                fn fused($($a: $t),*) $(-> $r)? {
                    $body::<true>($($a),*)
                }
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                    return unsafe { fused($($a),*) };
                }
            }
            $body::<false>($($a),*)
        }
    };
}

/// `a·b + c`, with one rounding in the fused variant.
#[inline(always)]
fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Cholesky factor A = L Lᵀ of a symmetric positive definite matrix, kept for repeated solves.
#[derive(Debug, Clone)]
pub struct Factor {
    n: usize,
    /// L in column-major order; only the lower triangle is meaningful.
    l: Vec<f64>,
    /// Lᵀ in column-major order (L row by row), so the back substitution also runs down contiguous columns.
    u: Vec<f64>,
    /// 1 / L_jj, so that substitution multiplies instead of dividing.
    inv_diag: Vec<f64>,
}

impl Factor {
    /// Factor `a` (only its lower triangle is read). `None` if `a` is not numerically positive definite.
    pub fn new(a: DMatrix<f64>) -> Option<Self> {
        let n = a.nrows();
        let l = nalgebra::Cholesky::new(a)?.unpack();
        let inv_diag: Vec<f64> = (0..n).map(|j| 1.0 / l[(j, j)]).collect();
        if inv_diag.iter().any(|v| !v.is_finite() || *v <= 0.0) {
            return None;
        }
        let u = l.transpose();
        Some(Factor {
            n,
            l: l.as_slice().to_vec(),
            u: u.as_slice().to_vec(),
            inv_diag,
        })
    }

    /// Overwrite `b` with A⁻¹ b.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        solve(self, b)
    }

    /// The explicit inverse A⁻¹ (symmetrised), for repeated products.
    pub fn inverse(&self) -> Inverse {
        let n = self.n;
        let mut a = vec![0.0; n * n];
        for (j, col) in a.chunks_exact_mut(n).enumerate() {
            col[j] = 1.0;
            self.solve_in_place(col);
        }
        for j in 0..n {
            for i in 0..j {
                let s = 0.5 * (a[i + j * n] + a[j + i * n]);
                a[i + j * n] = s;
                a[j + i * n] = s;
            }
        }
        Inverse {
            n,
            a,
            scratch: vec![0.0; n],
        }
    }
}

/// An explicit inverse A⁻¹ of an SPD matrix: applying it is one matrix–vector product, which runs about
/// twice as fast as the two triangular substitutions of a kept factor. Its forward error is of the same
/// order (cond(A)·ε relative to the solution); the integrator solves for accelerations, whose errors enter
/// the displacement scaled by βΔt², so this costs no visible accuracy.
#[derive(Debug, Clone)]
pub struct Inverse {
    n: usize,
    a: Vec<f64>,
    scratch: Vec<f64>,
}

impl Inverse {
    /// Overwrite `b` with A⁻¹ b.
    pub fn apply_in_place(&mut self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        self.scratch.copy_from_slice(b);
        b.iter_mut().for_each(|v| *v = 0.0);
        matvec_add(&self.a, &self.scratch, b);
    }
}

kernel!(fn solve(f: &Factor, b: &mut [f64]) => solve_body);

/// Blocked substitution: each 4×4 diagonal block is solved, then its four columns update the rest of `b`
/// in one pass (a quarter of the loads and stores of column-by-column updates).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the index ranges are the algorithm's
fn solve_body<const FUSED: bool>(f: &Factor, b: &mut [f64]) {
    let n = f.n;
    // L y = b, top to bottom.
    let mut j = 0;
    while j < n {
        let w = (n - j).min(4);
        for jj in j..j + w {
            let yj = b[jj] * f.inv_diag[jj];
            b[jj] = yj;
            for i in jj + 1..j + w {
                b[i] = madd::<FUSED>(-f.l[jj * n + i], yj, b[i]);
            }
        }
        if w == 4 {
            let y = [-b[j], -b[j + 1], -b[j + 2], -b[j + 3]];
            let col = |c: usize| &f.l[(j + c) * n + j + 4..(j + c + 1) * n];
            add4::<FUSED>(&mut b[j + 4..], [col(0), col(1), col(2), col(3)], y);
        }
        j += w;
    }
    // Lᵀ x = y, bottom to top, on U = Lᵀ by columns.
    let mut j = n;
    while j > 0 {
        let w = j.min(4);
        let j0 = j - w;
        for jj in (j0..j).rev() {
            let xj = b[jj] * f.inv_diag[jj];
            b[jj] = xj;
            for i in j0..jj {
                b[i] = madd::<FUSED>(-f.u[jj * n + i], xj, b[i]);
            }
        }
        if w == 4 {
            let x = [-b[j0], -b[j0 + 1], -b[j0 + 2], -b[j0 + 3]];
            let col = |c: usize| &f.u[(j0 + c) * n..(j0 + c) * n + j0];
            add4::<FUSED>(&mut b[..j0], [col(0), col(1), col(2), col(3)], x);
        }
        j = j0;
    }
}

/// b += Σ_c cols[c]·x[c] over four equal-length columns, in one pass over b.
#[inline(always)]
fn add4<const FUSED: bool>(b: &mut [f64], cols: [&[f64]; 4], x: [f64; 4]) {
    let [c0, c1, c2, c3] = cols;
    for ((((bi, a0), a1), a2), a3) in b.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
        *bi = madd::<FUSED>(
            *a3,
            x[3],
            madd::<FUSED>(*a2, x[2], madd::<FUSED>(*a1, x[1], madd::<FUSED>(*a0, x[0], *bi))),
        );
    }
}

kernel!(
    /// y += A x for a column-major `y.len() × x.len()` matrix `a`.
    pub fn matvec_add(a: &[f64], x: &[f64], y: &mut [f64]) => matvec_add_body
);

#[inline(always)]
fn matvec_add_body<const FUSED: bool>(a: &[f64], x: &[f64], y: &mut [f64]) {
    let rows = y.len();
    let mut j = 0;
    while j + 4 <= x.len() {
        let col = |c: usize| &a[(j + c) * rows..(j + c + 1) * rows];
        add4::<FUSED>(
            y,
            [col(0), col(1), col(2), col(3)],
            [x[j], x[j + 1], x[j + 2], x[j + 3]],
        );
        j += 4;
    }
    for (col, &xj) in a[j * rows..].chunks_exact(rows).zip(&x[j..]) {
        for (yi, aij) in y.iter_mut().zip(col) {
            *yi = madd::<FUSED>(*aij, xj, *yi);
        }
    }
}

kernel!(
    /// y_j = a_jᵀ x for every column a_j of the column-major `x.len() × y.len()` matrix `a` (y = Aᵀx).
    pub fn matvec_t(a: &[f64], x: &[f64], y: &mut [f64]) => matvec_t_body
);

/// Four columns at a time, each with four partial sums over rows (one SIMD accumulator per column), so x is
/// loaded once per four columns and no sum is one serial chain.
#[inline(always)]
fn matvec_t_body<const FUSED: bool>(a: &[f64], x: &[f64], y: &mut [f64]) {
    let rows = x.len();
    let body = rows - rows % 4;
    let mut j = 0;
    while j + 4 <= y.len() {
        let cols = [0, 1, 2, 3].map(|c| &a[(j + c) * rows..(j + c + 1) * rows]);
        let mut acc = [[0.0; 4]; 4];
        for i in (0..body).step_by(4) {
            for (c, col) in cols.iter().enumerate() {
                for l in 0..4 {
                    acc[c][l] = madd::<FUSED>(col[i + l], x[i + l], acc[c][l]);
                }
            }
        }
        for (c, col) in cols.iter().enumerate() {
            let tail = (body..rows).fold(0.0, |s, i| madd::<FUSED>(col[i], x[i], s));
            y[j + c] = (acc[c][0] + acc[c][2]) + (acc[c][1] + acc[c][3]) + tail;
        }
        j += 4;
    }
    for (yj, col) in y[j..].iter_mut().zip(a[j * rows..].chunks_exact(rows)) {
        *yj = dot_body::<FUSED>(col, x);
    }
}

kernel!(
    /// Dot product of two equal-length slices.
    pub fn dot(a: &[f64], b: &[f64]) -> f64 => dot_body
);

/// Eight partial sums: a left-to-right sum is one serial chain of dependent additions, which costs more
/// than the multiplications at these lengths.
#[inline(always)]
fn dot_body<const FUSED: bool>(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .fold(0.0, |s, (x, y)| madd::<FUSED>(*x, *y, s));
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] = madd::<FUSED>(x[i], y[i], acc[i]);
        }
    }
    (acc[0] + acc[4]) + (acc[1] + acc[5]) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

kernel!(
    /// y −= Σ_p a[:, cols[p]]·s[p]: subtract the chosen columns of the column-major matrix `a` (rows = y.len()).
    pub fn sub_columns(a: &[f64], cols: &[usize], s: &[f64], y: &mut [f64]) => sub_columns_body
);

#[inline(always)]
fn sub_columns_body<const FUSED: bool>(a: &[f64], cols: &[usize], s: &[f64], y: &mut [f64]) {
    let rows = y.len();
    let col = |j: usize| &a[j * rows..(j + 1) * rows];
    let mut p = 0;
    while p + 4 <= cols.len() {
        add4::<FUSED>(
            y,
            [col(cols[p]), col(cols[p + 1]), col(cols[p + 2]), col(cols[p + 3])],
            [-s[p], -s[p + 1], -s[p + 2], -s[p + 3]],
        );
        p += 4;
    }
    for q in p..cols.len() {
        for (yi, aij) in y.iter_mut().zip(col(cols[q])) {
            *yi = madd::<FUSED>(-*aij, s[q], *yi);
        }
    }
}

/// Largest absolute entry (∞-norm of a vector); NaN if any entry is NaN.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let b = DMatrix::from_fn(n, n, |_, _| next());
        &b * b.transpose() + DMatrix::identity(n, n) * n as f64
    }

    #[test]
    fn factor_solves_to_round_off() {
        for n in [1, 5, 72, 75] {
            let a = spd(n, 3);
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut b = vec![0.0; n];
            matvec_add(a.as_slice(), &x, &mut b);
            Factor::new(a).unwrap().solve_in_place(&mut b);
            for (u, v) in b.iter().zip(&x) {
                assert!((u - v).abs() < 1e-13, "n = {n}: {u} vs {v}");
            }
        }
    }

    #[test]
    fn products_match_nalgebra() {
        let a = DMatrix::from_fn(13, 7, |i, j| ((i * 7 + j) as f64 * 0.71).cos());
        let x = nalgebra::DVector::from_fn(7, |i, _| i as f64 - 2.5);
        let z = nalgebra::DVector::from_fn(13, |i, _| (i as f64).sqrt());
        let mut y = vec![1.0; 13];
        matvec_add(a.as_slice(), x.as_slice(), &mut y);
        let want = &a * &x;
        assert!(y.iter().zip(want.iter()).all(|(u, v)| (u - 1.0 - v).abs() < 1e-13));
        let mut yt = vec![0.0; 7];
        matvec_t(a.as_slice(), z.as_slice(), &mut yt);
        let want = a.transpose() * &z;
        assert!(yt.iter().zip(want.iter()).all(|(u, v)| (u - v).abs() < 1e-12));
        let mut ys = z.as_slice().to_vec();
        let cols = [6, 0, 3, 4, 1];
        let s = [1.0, -2.0, 0.5, 3.0, 0.25];
        sub_columns(a.as_slice(), &cols, &s, &mut ys);
        for i in 0..13 {
            let want = z[i] - cols.iter().zip(&s).map(|(&c, s)| a[(i, c)] * s).sum::<f64>();
            assert!((ys[i] - want).abs() < 1e-13);
        }
    }

    #[test]
    fn indefinite_matrix_has_no_factor() {
        let mut a = spd(5, 1);
        a[(2, 2)] = -100.0;
        assert!(Factor::new(a).is_none());
    }

    #[test]
    fn max_abs_propagates_nan() {
        assert_eq!(max_abs(&[1.0, -3.0, 2.0]), 3.0);
        assert!(max_abs(&[1.0, f64::NAN, 2.0]).is_nan());
    }
}
