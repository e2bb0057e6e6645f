//! Trust-region nonlinear least squares, min ½‖r(x)‖² (docs/calibration.md §3).
//!
//! Two methods share one iteration: each step solves the trust-region subproblem min ‖J_h p + r‖ over ‖p‖ ≤ Δ
//! exactly through the SVD of the scaled Jacobian J_h (Moré's secular equation for the Levenberg–Marquardt
//! parameter), the ratio of actual to predicted reduction accepts or rejects it, and Δ shrinks to a quarter of a
//! poor step or doubles after a good step on the boundary.
//! - `lm`: unbounded Levenberg–Marquardt as in MINPACK: variables scaled by the largest Jacobian column norms seen,
//!   Δ₀ = 100 in scaled units.
//! - `trf`: the trust-region reflective method of Branch, Coleman & Li (1999) for bounds lo < x < hi: Coleman–Li
//!   scaling v (the distance to the bound the gradient points at), the diagonal term g·∂v of their Newton system,
//!   and, when a step leaves the box, the best (by the quadratic model) of the step truncated just inside the
//!   bound, the step reflected off it, and the scaled gradient step. Iterates stay strictly inside the bounds.
//!
//! The solver only proposes points and is told the residuals there ([`TrustRegion::propose`],
//! [`TrustRegion::update`]), so the caller evaluates them as it likes (all loads of a calibration in parallel).

use crate::named::Named;
use nalgebra::{DMatrix, DVector};

/// The least-squares method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Trf,
    Lm,
}

impl Named for Method {
    const NAMES: &'static [(&'static str, Self)] = &[("trf", Method::Trf), ("lm", Method::Lm)];
}

/// Where the iteration stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Running,
    /// ‖g ⊙ v‖∞ < gtol: first-order optimal.
    Gradient,
    /// The cost fell by less than ftol (relative) in an accepted step.
    Cost,
    /// The step was below xtol·(xtol + ‖x‖).
    Step,
    /// The evaluation budget is spent.
    MaxEvaluations,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Gradient => "gtol",
            Status::Cost => "ftol",
            Status::Step => "xtol",
            Status::MaxEvaluations => "max_evaluations",
        }
    }

    pub fn converged(self) -> bool {
        matches!(self, Status::Gradient | Status::Cost | Status::Step)
    }
}

/// Tolerances and budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub ftol: f64,
    pub xtol: f64,
    pub gtol: f64,
    pub max_evaluations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            ftol: 1e-10,
            xtol: 1e-10,
            gtol: 1e-10,
            max_evaluations: 200,
        }
    }
}

/// A proposed step: the trial point, the step in scaled variables and the reduction the model predicts.
#[derive(Debug, Clone)]
struct Trial {
    x: DVector<f64>,
    step_h_norm: f64,
    predicted: f64,
}

/// The state of one minimisation.
#[derive(Debug, Clone)]
pub struct TrustRegion {
    method: Method,
    lo: DVector<f64>,
    hi: DVector<f64>,
    settings: Settings,
    pub x: DVector<f64>,
    pub r: DVector<f64>,
    pub j: DMatrix<f64>,
    pub cost: f64,
    delta: f64,
    /// `lm`: the largest column norm of J seen so far, per variable.
    column_norms: DVector<f64>,
    pending: Option<Trial>,
    pub evaluations: usize,
    pub status: Status,
}

/// ½ sᵀ(JᵀJ + diag(c))s + gᵀs: the change of the quadratic model along s.
fn model_change(j: &DMatrix<f64>, g: &DVector<f64>, c: &DVector<f64>, s: &DVector<f64>) -> f64 {
    let js = j * s;
    0.5 * (js.norm_squared() + s.component_mul(s).dot(c)) + g.dot(s)
}

/// min over t in [lo, hi] of a t² + b t (a ≥ 0): (t, value).
fn minimise_1d(a: f64, b: f64, lo: f64, hi: f64) -> (f64, f64) {
    let f = |t: f64| a * t * t + b * t;
    let mut best = if f(lo) <= f(hi) { (lo, f(lo)) } else { (hi, f(hi)) };
    if a > 0.0 {
        let t = -b / (2.0 * a);
        if t > lo && t < hi && f(t) < best.1 {
            best = (t, f(t));
        }
    }
    best
}

/// Largest t ≥ 0 with lo ≤ x + t p ≤ hi, and the indices of the bounds it reaches first.
fn to_bound(x: &DVector<f64>, p: &DVector<f64>, lo: &DVector<f64>, hi: &DVector<f64>) -> (f64, Vec<usize>) {
    let mut t = f64::INFINITY;
    let mut hits = vec![];
    for i in 0..x.len() {
        let ti = if p[i] > 0.0 {
            (hi[i] - x[i]) / p[i]
        } else if p[i] < 0.0 {
            (lo[i] - x[i]) / p[i]
        } else {
            f64::INFINITY
        };
        if ti < t {
            t = ti;
            hits.clear();
        }
        if ti == t && ti.is_finite() {
            hits.push(i);
        }
    }
    (t.max(0.0), hits)
}

/// `x` moved just inside (lo, hi) if round-off put it on or beyond a bound.
fn strictly_inside(x: f64, lo: f64, hi: f64) -> f64 {
    let margin = |b: f64| (1e-12 * (1.0 + b.abs())).min(0.5 * (hi - lo));
    if x <= lo {
        lo + margin(lo)
    } else if x >= hi {
        hi - margin(hi)
    } else {
        x
    }
}

/// The positive t with ‖s + t d‖ = Δ (s inside the trust region).
fn to_trust_boundary(s: &DVector<f64>, d: &DVector<f64>, delta: f64) -> f64 {
    let (a, b, c) = (d.norm_squared(), s.dot(d), s.norm_squared() - delta * delta);
    if a == 0.0 {
        return f64::INFINITY;
    }
    let disc = (b * b - a * c).max(0.0).sqrt();
    (-b + disc) / a
}

/// The exact solution of min ‖J p + r‖ over ‖p‖ ≤ Δ from the SVD of J: the (minimum-norm) Gauss–Newton step when
/// it is short enough, else p(α) = −V diag(s/(s² + α)) Uᵀr with ‖p(α)‖ = Δ, α found by safeguarded Newton steps
/// on φ(α) = ‖p(α)‖ − Δ.
pub(crate) fn subproblem(j: &DMatrix<f64>, r: &DVector<f64>, delta: f64) -> DVector<f64> {
    let svd = j.clone().svd(true, true);
    let (u, vt, s) = (
        svd.u.expect("U requested"),
        svd.v_t.expect("Vᵀ requested"),
        svd.singular_values,
    );
    let uf = u.transpose() * r;
    let s_max = s.iter().cloned().fold(0.0, f64::max);
    let threshold = f64::EPSILON * j.nrows().max(j.ncols()) as f64 * s_max;
    let full_rank = s.len() == j.ncols() && s.iter().all(|&x| x > threshold);
    let step = |alpha: f64| -> DVector<f64> {
        let coef = DVector::from_iterator(
            s.len(),
            s.iter().zip(uf.iter()).map(|(&si, &fi)| {
                if si <= threshold {
                    0.0
                } else {
                    si * fi / (si * si + alpha)
                }
            }),
        );
        -(vt.transpose() * coef)
    };
    let gauss_newton = step(0.0);
    if gauss_newton.norm() <= delta {
        return gauss_newton;
    }
    // φ(α) = ‖p(α)‖ − Δ is convex and decreasing; φ'(α) = −Σ s²f²/(s² + α)³ / ‖p(α)‖.
    let phi = |alpha: f64| -> (f64, f64) {
        let mut norm2 = 0.0;
        let mut d = 0.0;
        for (&si, &fi) in s.iter().zip(uf.iter()).filter(|(&si, _)| si > threshold) {
            let den = si * si + alpha;
            norm2 += (si * fi / den).powi(2);
            d -= (si * fi).powi(2) / den.powi(3);
        }
        let norm = norm2.sqrt();
        (norm - delta, d / norm)
    };
    let (phi0, dphi0) = phi(0.0);
    let mut lower = if full_rank { -phi0 / dphi0 } else { 0.0 };
    let mut upper = s
        .iter()
        .zip(uf.iter())
        .map(|(si, fi)| (si * fi).powi(2))
        .sum::<f64>()
        .sqrt()
        / delta;
    let mut alpha = (1e-3 * upper).max((lower * upper).sqrt());
    for _ in 0..20 {
        if alpha < lower || alpha > upper {
            alpha = (1e-3 * upper).max((lower * upper).sqrt());
        }
        let (f, df) = phi(alpha);
        if f < 0.0 {
            upper = alpha;
        }
        let ratio = f / df;
        lower = lower.max(alpha - ratio);
        alpha -= (f + delta) / delta * ratio;
        if f.abs() < 1e-3 * delta {
            break;
        }
    }
    let p = step(alpha.max(0.0));
    let norm = p.norm();
    if norm > 0.0 {
        p * (delta / norm)
    } else {
        p
    }
}

impl TrustRegion {
    /// Start at `x0` (strictly inside `lo < x < hi` for `trf`; `lm` takes no bounds) with residuals `r0` and
    /// Jacobian `j0` there.
    pub fn new(
        method: Method,
        (lo, hi): (DVector<f64>, DVector<f64>),
        settings: Settings,
        x0: DVector<f64>,
        (r0, j0): (DVector<f64>, DMatrix<f64>),
    ) -> Self {
        let n = x0.len();
        let column_norms =
            DVector::from_iterator(n, j0.column_iter().map(|c| if c.norm() > 0.0 { c.norm() } else { 1.0 }));
        let delta = match method {
            Method::Lm => 100.0 * x0.component_mul(&column_norms).norm().max(1.0),
            Method::Trf => x0.norm().max(1.0),
        };
        let mut t = TrustRegion {
            method,
            lo,
            hi,
            settings,
            cost: 0.5 * r0.norm_squared(),
            x: x0,
            r: r0,
            j: j0,
            delta,
            column_norms,
            pending: None,
            evaluations: 1,
            status: Status::Running,
        };
        t.check_gradient();
        t
    }

    /// Coleman–Li scaling: v and its derivative ∂v/∂x per variable (v = 1, ∂v = 0 for `lm`).
    fn scaling(&self, g: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let n = self.x.len();
        let (mut v, mut dv) = (DVector::from_element(n, 1.0), DVector::zeros(n));
        match self.method {
            Method::Lm => {
                for i in 0..n {
                    v[i] = 1.0 / self.column_norms[i].powi(2);
                }
            }
            Method::Trf => {
                for i in 0..n {
                    if g[i] < 0.0 && self.hi[i].is_finite() {
                        v[i] = self.hi[i] - self.x[i];
                        dv[i] = -1.0;
                    } else if g[i] > 0.0 && self.lo[i].is_finite() {
                        v[i] = self.x[i] - self.lo[i];
                        dv[i] = 1.0;
                    }
                }
            }
        }
        (v, dv)
    }

    fn check_gradient(&mut self) {
        let g = self.j.transpose() * &self.r;
        let (v, _) = self.scaling(&g);
        let scaled = match self.method {
            Method::Trf => g.component_mul(&v).amax(),
            // MINPACK's test: the largest cosine between r and a column of J.
            Method::Lm => {
                let rn = self.r.norm();
                (0..g.len())
                    .map(|i| g[i].abs() / (self.column_norms[i] * rn).max(f64::MIN_POSITIVE))
                    .fold(0.0, f64::max)
            }
        };
        if scaled < self.settings.gtol {
            self.status = Status::Gradient;
        }
    }

    /// The next trial point, or `None` once the iteration has stopped.
    pub fn propose(&mut self) -> Option<DVector<f64>> {
        if self.status != Status::Running {
            return None;
        }
        if self.evaluations >= self.settings.max_evaluations {
            self.status = Status::MaxEvaluations;
            return None;
        }
        let g = self.j.transpose() * &self.r;
        let (v, dv) = self.scaling(&g);
        let d = v.map(f64::sqrt);
        let n = self.x.len();
        let j_h = &self.j * DMatrix::from_diagonal(&d);
        let g_h = d.component_mul(&g);
        let c = g.component_mul(&dv); // ≥ 0 by construction
        let mut aug = DMatrix::zeros(j_h.nrows() + n, n);
        aug.rows_mut(0, j_h.nrows()).copy_from(&j_h);
        for i in 0..n {
            aug[(j_h.nrows() + i, i)] = c[i].sqrt();
        }
        let mut r_aug = DVector::zeros(j_h.nrows() + n);
        r_aug.rows_mut(0, self.r.len()).copy_from(&self.r);
        let p_h = subproblem(&aug, &r_aug, self.delta);
        let (step_h, _) = self.select(&j_h, &g_h, &c, &d, p_h);
        let step = d.component_mul(&step_h);
        let predicted = -model_change(&j_h, &g_h, &c, &step_h);
        let mut x = &self.x + step;
        if self.method == Method::Trf {
            // Round-off must not put the iterate on a bound.
            for i in 0..n {
                x[i] = strictly_inside(x[i], self.lo[i], self.hi[i]);
            }
        }
        self.pending = Some(Trial {
            x: x.clone(),
            step_h_norm: step_h.norm(),
            predicted,
        });
        Some(x)
    }

    /// The step in scaled variables: `p_h` if it stays inside the bounds, else the best of the truncated,
    /// reflected and scaled-gradient steps (Branch, Coleman & Li 1999), each kept strictly inside.
    fn select(
        &self,
        j_h: &DMatrix<f64>,
        g_h: &DVector<f64>,
        c: &DVector<f64>,
        d: &DVector<f64>,
        p_h: DVector<f64>,
    ) -> (DVector<f64>, f64) {
        let p = d.component_mul(&p_h);
        let (t_bound, hits) = to_bound(&self.x, &p, &self.lo, &self.hi);
        if self.method == Method::Lm || t_bound >= 1.0 {
            let value = model_change(j_h, g_h, c, &p_h);
            return (p_h, value);
        }
        let theta = (1.0 - g_h.amax()).max(0.995);
        // Along p_h up to the bound, then reflected: the hit components change sign.
        let on_bound_h = &p_h * t_bound;
        let x_on_bound = &self.x + d.component_mul(&on_bound_h);
        let mut reflected_h = p_h.clone();
        for &i in &hits {
            reflected_h[i] = -reflected_h[i];
        }
        let reflected = d.component_mul(&reflected_h);
        let to_tr = to_trust_boundary(&on_bound_h, &reflected_h, self.delta);
        let (to_box, _) = to_bound(&x_on_bound, &reflected, &self.lo, &self.hi);
        let stride = to_tr.min(to_box);
        let mut best = (&on_bound_h * theta, 0.0);
        best.1 = model_change(j_h, g_h, c, &best.0);
        if stride > 0.0 {
            let lower = (1.0 - theta) * t_bound / stride;
            let upper = if to_box <= to_tr { theta * to_box } else { to_tr };
            if lower <= upper {
                // model_change(on_bound + t·refl) = a t² + b t + const.
                let jr = j_h * &reflected_h;
                let a = 0.5 * (jr.norm_squared() + reflected_h.component_mul(&reflected_h).dot(c));
                let b = (j_h * &on_bound_h).dot(&jr)
                    + on_bound_h.component_mul(&reflected_h).dot(c)
                    + g_h.dot(&reflected_h);
                let (t, _) = minimise_1d(a, b, lower, upper);
                let candidate = &on_bound_h + &reflected_h * t;
                let value = model_change(j_h, g_h, c, &candidate);
                if value < best.1 {
                    best = (candidate, value);
                }
            }
        }
        // The scaled gradient direction, limited by the trust region and (strictly) the bounds.
        let ag_h = -g_h;
        if ag_h.norm() > 0.0 {
            let ag = d.component_mul(&ag_h);
            let to_tr = self.delta / ag_h.norm();
            let (to_box, _) = to_bound(&self.x, &ag, &self.lo, &self.hi);
            let limit = if to_box < to_tr { theta * to_box } else { to_tr };
            let jg = j_h * &ag_h;
            let a = 0.5 * (jg.norm_squared() + ag_h.component_mul(&ag_h).dot(c));
            let b = g_h.dot(&ag_h);
            let (t, value) = minimise_1d(a, b, 0.0, limit);
            if value < best.1 {
                best = (ag_h * t, value);
            }
        }
        best
    }

    /// The residuals and Jacobian at the proposed point, or `None` if they could not be evaluated there (the
    /// step is then rejected like a poor one).
    pub fn update(&mut self, at_trial: Option<(DVector<f64>, DMatrix<f64>)>) {
        let Some(trial) = self.pending.take() else {
            return;
        };
        self.evaluations += 1;
        let new_cost = at_trial
            .as_ref()
            .map(|(r, _)| 0.5 * r.norm_squared())
            .filter(|c| c.is_finite());
        let actual = new_cost.map_or(f64::NEG_INFINITY, |c| self.cost - c);
        let ratio = if trial.predicted > 0.0 {
            actual / trial.predicted
        } else {
            0.0
        };
        if ratio < 0.25 {
            self.delta = 0.25 * trial.step_h_norm;
        } else if ratio > 0.75 && trial.step_h_norm > 0.95 * self.delta {
            self.delta *= 2.0;
        }
        let step_norm = (&trial.x - &self.x).norm();
        if actual > 0.0 {
            let (r, j) = at_trial.expect("a finite cost has residuals");
            let small_reduction = actual < self.settings.ftol * self.cost && ratio > 0.25;
            self.cost = new_cost.expect("accepted");
            self.r = r;
            self.j = j;
            self.x = trial.x;
            for (norm, col) in self.column_norms.iter_mut().zip(self.j.column_iter()) {
                *norm = norm.max(col.norm());
            }
            if small_reduction {
                self.status = Status::Cost;
                return;
            }
            self.check_gradient();
        }
        if self.status == Status::Running && step_norm < self.settings.xtol * (self.settings.xtol + self.x.norm()) {
            self.status = Status::Step;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimise `f` (residuals and Jacobian) from `x0` to the end.
    fn solve(
        method: Method,
        bounds: (Vec<f64>, Vec<f64>),
        x0: &[f64],
        f: impl Fn(&DVector<f64>) -> (DVector<f64>, DMatrix<f64>),
    ) -> TrustRegion {
        let x0 = DVector::from_column_slice(x0);
        let bounds = (DVector::from_vec(bounds.0), DVector::from_vec(bounds.1));
        let settings = Settings {
            max_evaluations: 500,
            ..Settings::default()
        };
        let mut t = TrustRegion::new(method, bounds, settings, x0.clone(), f(&x0));
        while let Some(x) = t.propose() {
            t.update(Some(f(&x)));
        }
        t
    }

    /// Rosenbrock as least squares: r = (10(x₁ − x₀²), 1 − x₀).
    fn rosenbrock(x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let r = DVector::from_vec(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let j = DMatrix::from_row_slice(2, 2, &[-20.0 * x[0], 10.0, -1.0, 0.0]);
        (r, j)
    }

    const FREE: f64 = f64::INFINITY;

    #[test]
    fn both_methods_find_the_rosenbrock_minimum() {
        for method in [Method::Lm, Method::Trf] {
            let t = solve(method, (vec![-FREE; 2], vec![FREE; 2]), &[-1.2, 1.0], rosenbrock);
            assert!(t.status.converged(), "{method:?}: {:?}", t.status);
            assert!(
                (t.x[0] - 1.0).abs() < 1e-8 && (t.x[1] - 1.0).abs() < 1e-8,
                "{method:?}: {}",
                t.x
            );
        }
    }

    #[test]
    fn trf_stops_on_an_active_bound_with_the_kkt_point() {
        // With x₀ ≤ 0.5 the minimum lies on the bound: x₀ = 0.5, x₁ = 0.25 (r₀ = 0 there, only r₁ remains), and
        // the gradient points out of the box.
        let t = solve(
            Method::Trf,
            (vec![-2.0, -2.0], vec![0.5, 2.0]),
            &[-1.2, 1.0],
            rosenbrock,
        );
        assert!((t.x[0] - 0.5).abs() < 1e-6 && (t.x[1] - 0.25).abs() < 1e-6, "{}", t.x);
        assert!(t.x[0] < 0.5, "strictly inside");
        let g = t.j.transpose() * &t.r;
        assert!(g[0] < 0.0 && g[1].abs() < 1e-6, "{g}");
    }

    #[test]
    fn a_rank_deficient_problem_converges_to_a_minimiser() {
        // r = (x₀ + x₁ − 2, 2(x₀ + x₁ − 2)): only the sum is determined.
        let f = |x: &DVector<f64>| {
            let s = x[0] + x[1] - 2.0;
            (
                DVector::from_vec(vec![s, 2.0 * s]),
                DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 2.0, 2.0]),
            )
        };
        for method in [Method::Lm, Method::Trf] {
            let t = solve(method, (vec![-FREE; 2], vec![FREE; 2]), &[0.0, 0.0], f);
            assert!(t.cost < 1e-20, "{method:?}: {}", t.cost);
            assert!(
                (t.x[0] - t.x[1]).abs() < 1e-9,
                "the minimum-norm step keeps the symmetric start symmetric"
            );
        }
    }

    #[test]
    fn failed_evaluations_shrink_the_trust_region() {
        // Residuals undefined beyond x = 1.5 (like a pairing that becomes impossible): the solver backs off.
        let x0 = DVector::from_vec(vec![0.0]);
        let f = |x: &DVector<f64>| (DVector::from_vec(vec![x[0] - 1.0]), DMatrix::from_element(1, 1, 1.0));
        let mut t = TrustRegion::new(
            Method::Lm,
            (DVector::from_vec(vec![-FREE]), DVector::from_vec(vec![FREE])),
            Settings::default(),
            x0.clone(),
            f(&x0),
        );
        let mut failures = 0;
        while let Some(x) = t.propose() {
            if x[0] > 1.5 {
                failures += 1;
                t.update(None);
            } else {
                t.update(Some(f(&x)));
            }
        }
        assert!(
            t.status.converged() && (t.x[0] - 1.0).abs() < 1e-12,
            "{:?} {}",
            t.status,
            t.x
        );
        assert!(failures <= 3, "{failures}");
    }

    #[test]
    fn the_subproblem_step_has_the_trust_radius_and_beats_the_scaled_gradient() {
        let j = DMatrix::from_row_slice(3, 2, &[3.0, 1.0, 1.0, 2.0, 0.5, -1.0]);
        let r = DVector::from_vec(vec![4.0, -2.0, 1.0]);
        for delta in [0.01, 0.1, 0.5] {
            let p = subproblem(&j, &r, delta);
            assert!((p.norm() - delta).abs() < 1e-3 * delta, "{delta}: {}", p.norm());
            let g = j.transpose() * &r;
            let cauchy = -&g * (delta / g.norm());
            assert!((&j * &p + &r).norm() <= (&j * cauchy + &r).norm() + 1e-12);
        }
        // Inside the region the Gauss–Newton step solves the normal equations.
        let p = subproblem(&j, &r, 100.0);
        assert!((j.transpose() * (&j * &p + &r)).amax() < 1e-12);
    }
}
