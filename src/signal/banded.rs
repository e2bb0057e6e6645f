//! Symmetric positive-definite banded systems: Cholesky LLᵀ in band storage, O(n·b²) time and O(n·b) memory,
//! with iterative refinement against the original matrix (the Vold–Kalman normal equations have a condition
//! number that grows like the square of the structural weight, so one or two refinement steps matter).

use crate::error::{Error, Result};

/// A symmetric n × n matrix with half-bandwidth `b`, lower band stored row by row: row i holds columns
/// i−b ..= i (entries left of column 0 are zero padding).
#[derive(Debug, Clone)]
pub struct SymBand {
    n: usize,
    b: usize,
    data: Vec<f64>,
}

impl SymBand {
    /// The zero matrix.
    pub fn zeros(n: usize, b: usize) -> Self {
        SymBand {
            n,
            b,
            data: vec![0.0; n * (b + 1)],
        }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.b);
        i * (self.b + 1) + self.b - (i - j)
    }

    /// Add `v` to entry (i, j) (and so to (j, i)); requires |i − j| ≤ b.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let k = self.idx(i, j);
        self.data[k] += v;
    }

    /// y = A x.
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for i in 0..self.n {
            let j0 = i.saturating_sub(self.b);
            let row = &self.data[self.idx(i, j0)..=self.idx(i, i)];
            let mut s = 0.0;
            for (a, xj) in row.iter().zip(&x[j0..=i]) {
                s += a * xj;
            }
            y[i] += s;
            // The strictly lower part also acts as the upper part.
            for (a, j) in row[..row.len() - 1].iter().zip(j0..i) {
                y[j] += a * x[i];
            }
        }
        y
    }

    /// Cholesky factor L (same band); `what` names the system in the error if it is not positive definite.
    pub fn cholesky(&self, what: &str) -> Result<BandCholesky> {
        let (n, b) = (self.n, self.b);
        let mut l = self.data.clone();
        let w = b + 1;
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            for j in j0..=i {
                // s = A[i][j] − Σ_k L[i][k] L[j][k] over the columns both rows hold (k ≥ max(i−b, j−b) = j0).
                let (ri, rj) = (i * w + b - (i - j0), j * w + b - (j - j0));
                let mut s = l[i * w + b - (i - j)];
                for k in 0..(j - j0) {
                    s -= l[ri + k] * l[rj + k];
                }
                if i == j {
                    if !(s.is_finite() && s > 0.0) {
                        return Err(Error::numerical(format!(
                            "{what}: the system is not positive definite (pivot {i} = {s:e})"
                        )));
                    }
                    l[i * w + b] = s.sqrt();
                } else {
                    l[i * w + b - (i - j)] = s / l[j * w + b];
                }
            }
        }
        Ok(BandCholesky { n, b, l })
    }
}

/// The factor L of a [`SymBand`] matrix.
#[derive(Debug, Clone)]
pub struct BandCholesky {
    n: usize,
    b: usize,
    l: Vec<f64>,
}

impl BandCholesky {
    /// Solve L Lᵀ x = rhs in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, b, w) = (self.n, self.b, self.b + 1);
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            let row = &self.l[i * w + b - (i - j0)..i * w + b];
            let s: f64 = row.iter().zip(&x[j0..i]).map(|(a, v)| a * v).sum();
            x[i] = (x[i] - s) / self.l[i * w + b];
        }
        for i in (0..n).rev() {
            x[i] /= self.l[i * w + b];
            let xi = x[i];
            let j0 = i.saturating_sub(b);
            let row = &self.l[i * w + b - (i - j0)..i * w + b];
            for (a, v) in row.iter().zip(&mut x[j0..i]) {
                *v -= a * xi;
            }
        }
    }
}

/// Solve A x = rhs with Cholesky and `refinements` steps of iterative refinement (x += A⁻¹(rhs − A x)).
pub fn solve_refined(a: &SymBand, rhs: &[f64], refinements: usize, what: &str) -> Result<Vec<f64>> {
    let chol = a.cholesky(what)?;
    let mut x = rhs.to_vec();
    chol.solve_in_place(&mut x);
    for _ in 0..refinements {
        let ax = a.mul(&x);
        let mut r: Vec<f64> = rhs.iter().zip(&ax).map(|(b, v)| b - v).collect();
        chol.solve_in_place(&mut r);
        x.iter_mut().zip(&r).for_each(|(v, d)| *v += d);
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense_mul(a: &SymBand, x: &[f64]) -> Vec<f64> {
        let n = a.n;
        (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| i.abs_diff(j) <= a.b)
                    .map(|j| a.data[a.idx(i.max(j), i.min(j))] * x[j])
                    .sum()
            })
            .collect()
    }

    #[test]
    fn solves_a_random_spd_band_system() {
        let (n, b) = (50, 4);
        let mut a = SymBand::zeros(n, b);
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(b)..i {
                a.add(i, j, rnd());
            }
            a.add(i, i, 2.0 * b as f64 + 1.0);
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        assert_eq!(a.mul(&x), dense_mul(&a, &x));
        let rhs = a.mul(&x);
        let got = solve_refined(&a, &rhs, 1, "test").unwrap();
        for (g, e) in got.iter().zip(&x) {
            assert!((g - e).abs() < 1e-12, "{g} vs {e}");
        }
    }

    #[test]
    fn an_indefinite_matrix_is_a_numerical_error() {
        let mut a = SymBand::zeros(3, 1);
        a.add(0, 0, 1.0);
        a.add(1, 0, 2.0);
        a.add(1, 1, 1.0);
        a.add(2, 2, 1.0);
        assert!(matches!(a.cholesky("demo"), Err(Error::Numerical(_))));
    }
}
