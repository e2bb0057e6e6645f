//! A constant matrix as the integrator applies it every step: dense (column-major, SIMD kernels) or, when
//! mostly zeros, by its nonzero columns. The bench's bearing/shaft stiffness and its mesh vectors are a
//! fifth to a tenth full, so the sparse form does a fraction of the work.

use crate::sim::dense::{matvec_add, matvec_t};
use nalgebra::DMatrix;

/// Matrices with at most this fraction of nonzeros are applied in sparse form.
const SPARSE_BELOW: f64 = 0.25;

/// y += A x and y = Aᵀ x for a fixed matrix.
#[derive(Debug, Clone)]
pub enum Operator {
    /// Column-major entries.
    Dense(Vec<f64>),
    /// Compressed columns: column j holds (index[k], value[k]) for k in start[j]..start[j + 1].
    Sparse {
        start: Vec<usize>,
        index: Vec<usize>,
        value: Vec<f64>,
    },
}

impl Operator {
    /// The sparse form if `a` is sparse enough, else the dense one.
    pub fn new(a: &DMatrix<f64>) -> Self {
        let nnz = a.iter().filter(|v| **v != 0.0).count();
        let (rows, cols) = a.shape();
        if (nnz as f64) > SPARSE_BELOW * (rows * cols) as f64 {
            return Operator::Dense(a.as_slice().to_vec());
        }
        let (mut start, mut index, mut value) = (vec![0], Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        for col in a.column_iter() {
            for (i, v) in col.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                index.push(i);
                value.push(*v);
            }
            start.push(index.len());
        }
        Operator::Sparse { start, index, value }
    }

    /// True for the sparse form (for the tests).
    #[cfg(test)]
    pub fn is_sparse(&self) -> bool {
        matches!(self, Operator::Sparse { .. })
    }

    /// y += A x.
    pub fn apply_add(&self, x: &[f64], y: &mut [f64]) {
        match self {
            Operator::Dense(a) => matvec_add(a, x, y),
            Operator::Sparse {
                start, index, value, ..
            } => {
                for (j, &xj) in x.iter().enumerate() {
                    if xj != 0.0 {
                        for k in start[j]..start[j + 1] {
                            y[index[k]] += value[k] * xj;
                        }
                    }
                }
            }
        }
    }

    /// y = Aᵀ x.
    pub fn apply_t(&self, x: &[f64], y: &mut [f64]) {
        match self {
            Operator::Dense(a) => matvec_t(a, x, y),
            Operator::Sparse {
                start, index, value, ..
            } => {
                for (j, yj) in y.iter_mut().enumerate() {
                    *yj = (start[j]..start[j + 1]).map(|k| value[k] * x[index[k]]).sum();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_and_dense_forms_agree() {
        let a = DMatrix::from_fn(9, 5, |i, j| {
            if (i * 5 + j) % 7 == 0 {
                (i + 2 * j) as f64 - 3.5
            } else {
                0.0
            }
        });
        let s = Operator::new(&a);
        assert!(s.is_sparse());
        let d = Operator::new(&DMatrix::from_element(9, 5, 1.0));
        assert!(!d.is_sparse());
        let x = [1.0, -2.0, 0.5, 0.0, 3.0];
        let mut y = vec![0.25; 9];
        s.apply_add(&x, &mut y);
        let want = &a * nalgebra::DVector::from_column_slice(&x);
        assert!(y.iter().zip(want.iter()).all(|(u, v)| (u - 0.25 - v).abs() < 1e-14));
        let z: Vec<f64> = (0..9).map(|i| i as f64 * 0.3).collect();
        let mut yt = vec![0.0; 5];
        s.apply_t(&z, &mut yt);
        let want = a.transpose() * nalgebra::DVector::from_column_slice(&z);
        assert!(yt.iter().zip(want.iter()).all(|(u, v)| (u - v).abs() < 1e-14));
    }
}
