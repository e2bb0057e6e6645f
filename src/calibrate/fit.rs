//! One calibration run: the trust-region iteration on a [`Problem`] from one start, advanced a few evaluations at a
//! time, and the uncertainty of its result (docs/calibration.md §4).
//!
//! Uncertainty: with the frequency rows' Jacobian J_d (ln units) and the prior's precision P, the posterior
//! covariance of θ is C = (J_dᵀJ_d/σ_d² + P)⁻¹, with σ_d the given relative frequency uncertainty or, if none is
//! given, the residuals' own estimate σ̂² = Σ r²/(m − n) (m observed rows, n groups). C comes from the SVD of the
//! information square root A = [J_d/σ_d; √P] = U S Vᵀ: C = V S⁻² Vᵀ, so a direction v_i is known to ±1/s_i in
//! ln units, and a near-zero s_i names a combination of factors the data do not determine.

use super::problem::{Evaluation, Problem};
use super::trust::{Method, Settings, Status, TrustRegion};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The uncertainty of a fit.
#[derive(Debug, Clone)]
pub struct Uncertainty {
    /// σ_d used, ln units; `estimated` if it came from the residuals.
    pub sigma: f64,
    pub estimated: bool,
    /// Observed data rows m and the degrees of freedom m − n.
    pub n_observed: usize,
    /// C (n × n) in ln factors; a group in an undetermined direction has an infinite variance and NaN covariances.
    pub covariance: DMatrix<f64>,
    /// Singular values s_i of A, descending, and the directions v_i (columns).
    pub singular_values: Vec<f64>,
    pub directions: DMatrix<f64>,
}

/// A calibration in progress from one start.
#[derive(Debug, Clone)]
pub struct Calibrator {
    pub problem: Problem,
    solver: TrustRegion,
    /// The model at the current iterate.
    current: Evaluation,
}

impl Calibrator {
    /// Start at θ₀ (ln factors) with `method` and bounds (ln lo, ln hi) per group.
    pub fn new(
        problem: Problem,
        theta0: Vec<f64>,
        method: Method,
        bounds: (Vec<f64>, Vec<f64>),
        settings: Settings,
    ) -> Result<Self> {
        let n = problem.n_params();
        if theta0.len() != n || bounds.0.len() != n || bounds.1.len() != n {
            return Err(Error::arg(
                "start",
                format!("{n} groups need {n} start values and bounds"),
            ));
        }
        for (g, ((&lo, &hi), &t)) in bounds.0.iter().zip(&bounds.1).zip(theta0.iter()).enumerate() {
            if method == Method::Lm && (lo.is_finite() || hi.is_finite()) {
                return Err(Error::arg("bounds", "method 'lm' is unbounded; use 'trf' for bounds"));
            }
            if !(lo < t && t < hi) || lo.is_nan() || hi.is_nan() {
                return Err(Error::arg(
                    "bounds",
                    format!(
                        "group {g}: the start factor {} must lie strictly inside ({}, {})",
                        t.exp(),
                        lo.exp(),
                        hi.exp()
                    ),
                ));
            }
        }
        let current = problem.evaluate(&theta0)?;
        let solver = TrustRegion::new(
            method,
            (DVector::from_vec(bounds.0), DVector::from_vec(bounds.1)),
            settings,
            DVector::from_vec(theta0),
            (current.residuals.clone(), current.jacobian.clone()),
        );
        Ok(Calibrator {
            problem,
            solver,
            current,
        })
    }

    /// Take up to `n` evaluations; false once the iteration has stopped.
    pub fn advance(&mut self, n: usize) -> bool {
        for _ in 0..n {
            let Some(x) = self.solver.propose() else {
                return false;
            };
            let trial = self.problem.evaluate(x.as_slice()).ok();
            let accepted_before = self.solver.cost;
            self.solver
                .update(trial.as_ref().map(|e| (e.residuals.clone(), e.jacobian.clone())));
            if let Some(e) = trial {
                if self.solver.cost < accepted_before {
                    self.current = e;
                }
            }
        }
        self.solver.status == Status::Running
    }

    pub fn theta(&self) -> &[f64] {
        self.solver.x.as_slice()
    }

    /// ½‖r‖² at the current iterate.
    pub fn cost(&self) -> f64 {
        self.solver.cost
    }

    pub fn evaluations(&self) -> usize {
        self.solver.evaluations
    }

    pub fn status(&self) -> Status {
        self.solver.status
    }

    pub fn evaluation(&self) -> &Evaluation {
        &self.current
    }

    /// The posterior covariance at the current iterate, `sigma` (ln units) or the residuals' estimate if none.
    pub fn uncertainty(&self, sigma: Option<f64>) -> Uncertainty {
        let p = &self.problem;
        let (n, m_data) = (p.n_params(), p.n_data_rows());
        let e = &self.current;
        // Back to ln units: the solver's rows are divided by the weighting σ.
        let j_d = e.jacobian.rows(0, m_data) * p.sigma;
        let r_d = e.residuals.rows(0, m_data) * p.sigma;
        let observed: Vec<usize> = (0..m_data).filter(|&i| j_d.row(i).iter().any(|v| *v != 0.0)).collect();
        let m = observed.len();
        let (sigma_d, estimated) = match sigma {
            Some(s) => (s, false),
            None if m > n => (
                (observed.iter().map(|&i| r_d[i].powi(2)).sum::<f64>() / (m - n) as f64).sqrt(),
                true,
            ),
            None => (f64::NAN, true),
        };
        let prior_rows: Vec<(usize, f64)> = p
            .prior
            .iter()
            .enumerate()
            .filter_map(|(g, q)| q.map(|(_, s)| (g, 1.0 / s)))
            .collect();
        let mut a = DMatrix::zeros(m + prior_rows.len(), n);
        for (row, &i) in observed.iter().enumerate() {
            a.set_row(row, &(j_d.row(i) / sigma_d));
        }
        for (k, &(g, w)) in prior_rows.iter().enumerate() {
            a[(m + k, g)] = w;
        }
        let (singular_values, directions) = if a.iter().all(|x| x.is_finite()) && a.nrows() > 0 {
            let svd = a.svd(false, true);
            let vt = svd.v_t.expect("Vᵀ requested");
            let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
            order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
            let mut s: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
            let mut v = DMatrix::from_fn(n, order.len(), |r, c| vt[(order[c], r)]);
            // Fewer rows than groups: the missing directions have no information at all.
            if s.len() < n {
                let q = v.clone().insert_columns(order.len(), n - order.len(), 0.0);
                let full = complete_basis(&q, order.len());
                s.resize(n, 0.0);
                v = full;
            }
            (s, v)
        } else {
            (vec![f64::NAN; n], DMatrix::from_element(n, n, f64::NAN))
        };
        let s_max = singular_values.iter().cloned().fold(0.0, f64::max);
        let mut covariance = DMatrix::zeros(n, n);
        let mut undetermined = vec![false; n];
        for (i, &s) in singular_values.iter().enumerate() {
            let v = directions.column(i);
            if s > 1e-12 * s_max && s > 0.0 {
                covariance += v * v.transpose() / (s * s);
            } else {
                for (r, flag) in undetermined.iter_mut().enumerate() {
                    *flag |= v[r].is_nan() || v[r].abs() >= 1e-9;
                }
            }
        }
        // A group in an undetermined direction has infinite variance and no meaningful covariance.
        for r in (0..n).filter(|&r| undetermined[r]) {
            for c in 0..n {
                covariance[(r, c)] = f64::NAN;
                covariance[(c, r)] = f64::NAN;
            }
            covariance[(r, r)] = f64::INFINITY;
        }
        Uncertainty {
            sigma: sigma_d,
            estimated,
            n_observed: m,
            covariance,
            singular_values,
            directions,
        }
    }
}

/// `q` (n × n) whose first `k` columns are orthonormal, with the remaining columns filled by an orthonormal
/// complement (Gram–Schmidt on the unit vectors).
fn complete_basis(q: &DMatrix<f64>, k: usize) -> DMatrix<f64> {
    let n = q.nrows();
    let mut out = q.clone();
    let mut col = k;
    for e in 0..n {
        if col == n {
            break;
        }
        let mut v = DVector::zeros(n);
        v[e] = 1.0;
        for _ in 0..2 {
            for c in 0..col {
                let proj = out.column(c).dot(&v);
                v -= out.column(c) * proj;
            }
        }
        let norm = v.norm();
        if norm > 1e-8 {
            out.set_column(col, &(v / norm));
            col += 1;
        }
    }
    out
}
