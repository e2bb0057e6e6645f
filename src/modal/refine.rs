//! Nonlinear least-squares refinement of selected poles on the LSFD modal model (docs/algorithms.md §3.3, §3.6).
//!
//! The model of every row of every group is the one [`crate::modal::lsfd`] fits:
//! D(ω) = Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR, with B_r = A_r* and real residuals
//! (`Conjugate::Real`) or everything independent complex (`Conjugate::Independent`, an order function of a
//! rotating force). For fixed poles the residues are linear unknowns: they are eliminated by the least squares
//! (variable projection), and the weighted residual r(θ) = P⊥(θ) y is minimised over θ = (Re λ_r, Im λ_r) of every
//! mode by Levenberg–Marquardt with Kaufman's Jacobian J = −P⊥ (∂Φ/∂θ) x̂ (Φ the basis, x̂ its least-squares
//! residues). Unlike the linearised pLSCF, whose real-coefficient numerators only approximate independent λ and λ*
//! residues, the refined model leaves no model error in the residual of noise-free data.
//!
//! Covariance: to first order δθ = (JᵀJ)⁻¹ Jᵀ e for a perturbation e of the data (the θ-block of the joint
//! Gauss–Newton step with the residues), so cov θ = (JᵀJ)⁻¹ Jᵀ Σ J (JᵀJ)⁻¹ for any noise covariance Σ. Σ is the
//! noise model of the pLSCF uncertainty (σ per row and line from the local mean |residual|², the line-to-line
//! correlation r(d) pooled over rows), estimated from the refined model's residual.

use crate::error::{Error, Result};
use crate::modal::linalg::lu_solve;
use crate::modal::lsfd::Conjugate;
use crate::modal::uncertainty::{correlation, local_sigma, NoiseOptions};
use faer::prelude::*;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// One group of rows on a common frequency grid.
#[derive(Debug, Clone, Copy)]
pub struct RefineGroup<'a> {
    /// Lines, Hz (strictly increasing, ≥ 0).
    pub freq_hz: &'a [f64],
    /// Data `[row][line]`.
    pub data: &'a [c64],
    /// Rows of `data`.
    pub n_rows: usize,
    /// Weight of each line (≥ 0; None: all 1).
    pub weights: Option<&'a [f64]>,
}

/// Settings of [`refine`].
#[derive(Debug, Clone, Copy)]
pub struct RefineOptions {
    /// How the residues of λ and λ* are related.
    pub conjugate: Conjugate,
    /// Fit the lower and upper residuals.
    pub residuals: bool,
    /// Most Levenberg–Marquardt iterations.
    pub max_iter: usize,
    /// The noise estimate of the covariance.
    pub noise: NoiseOptions,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            conjugate: Conjugate::Independent,
            residuals: true,
            max_iter: 100,
            noise: NoiseOptions::default(),
        }
    }
}

/// The refined poles and their uncertainty.
#[derive(Debug, Clone)]
pub struct Refined {
    /// Poles, rad/s: the optimum if `converged`, else the start.
    pub poles: Vec<c64>,
    /// True when Levenberg–Marquardt met its convergence test with every pole stable, inside the data's span and
    /// within [`MAX_MOVE`]·|Re λ| of its start.
    pub converged: bool,
    /// Iterations taken.
    pub iterations: usize,
    /// Weighted squared residual at the start and at `poles`.
    pub cost_start: f64,
    pub cost: f64,
    /// Standard deviation of each mode's frequency [Hz] and damping ratio at `poles`.
    pub freq_std: Vec<f64>,
    pub damping_std: Vec<f64>,
    /// Covariance of θ = (Re λ_0, Im λ_0, Re λ_1, …) [(rad/s)²], row-major 2M × 2M.
    pub cov: Vec<f64>,
}

/// Largest accepted move of a pole, in units of its start's |Re λ| (the half-power half-width, rad/s).
pub const MAX_MOVE: f64 = 0.5;
/// Relative step of every pole below which the iteration has converged.
const STEP_TOL: f64 = 1e-10;
/// Relative decrease of the cost below which an accepted step ends the iteration.
const COST_TOL: f64 = 1e-12;
/// Damping factor (relative to the largest diagonal of JᵀJ) above which no step can decrease the cost.
const MAX_DAMPING: f64 = 1e16;

/// Refine `poles` (rad/s, Im λ > 0, one per mode) on `groups` (see the module documentation).
pub fn refine(groups: &[RefineGroup], poles: &[c64], opts: &RefineOptions) -> Result<Refined> {
    check(groups, poles, opts)?;
    let nm = poles.len();
    let problems: Vec<GroupProblem> = groups
        .iter()
        .map(|g| GroupProblem::new(g, nm, opts))
        .filter(|p| p.lines.len() * 2 > p.n_unknowns())
        .collect();
    if problems.is_empty() {
        return Err(Error::arg(
            "poles",
            format!("{nm} modes have more unknowns than any group of the data has equations"),
        ));
    }
    let span = groups
        .iter()
        .flat_map(|g| [g.freq_hz[0], g.freq_hz[g.freq_hz.len() - 1]])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| (lo.min(f), hi.max(f)));
    let theta0: Vec<f64> = poles.iter().flat_map(|p| [p.re, p.im]).collect();
    let mut theta = theta0.clone();
    let mut ev = evaluate(&problems, &theta)?;
    let cost_start = ev.cost;
    let total = problems.iter().map(|p| p.norm2).sum::<f64>();
    let np = 2 * nm;
    let mut mu = 1e-3;
    let mut converged = ev.cost <= 1e-28 * total;
    let mut iterations = 0;
    while !converged && iterations < opts.max_iter {
        iterations += 1;
        let (h, g) = normal(&ev.jac, &ev.resid, np);
        let hmax = (0..np).map(|i| h[i * np + i]).fold(0.0, f64::max);
        if hmax.is_nan() || hmax <= 0.0 {
            break;
        }
        let mut accepted = false;
        while mu < MAX_DAMPING {
            let mut a = h.clone();
            for i in 0..np {
                a[i * np + i] += mu * h[i * np + i].max(1e-12 * hmax);
            }
            let mut step: Vec<f64> = g.iter().map(|v| -v).collect();
            if lu_solve(&a, np, &mut step, 1).is_err() || step.iter().any(|v| !v.is_finite()) {
                mu *= 4.0;
                continue;
            }
            let trial: Vec<f64> = theta.iter().zip(&step).map(|(t, s)| t + s).collect();
            let small = (0..nm).all(|r| {
                let m = theta[2 * r].hypot(theta[2 * r + 1]);
                step[2 * r].hypot(step[2 * r + 1]) <= STEP_TOL * m
            });
            // The decrease the linear model predicts: below rounding of the cost, the point is stationary.
            let pred = -(0..np).map(|i| g[i] * step[i]).sum::<f64>()
                - 0.5
                    * (0..np)
                        .map(|i| step[i] * (0..np).map(|j| h[i * np + j] * step[j]).sum::<f64>())
                        .sum::<f64>();
            if pred <= COST_TOL * ev.cost && mu <= 1.0 {
                converged = true;
                accepted = true;
                break;
            }
            let next = if admissible(&trial) {
                evaluate(&problems, &trial).ok()
            } else {
                None
            };
            match next {
                Some(e) if e.cost <= ev.cost => {
                    let gain = (ev.cost - e.cost) / ev.cost.max(f64::MIN_POSITIVE);
                    theta = trial;
                    ev = e;
                    mu = (mu / 3.0).max(1e-12);
                    accepted = true;
                    converged = small || gain <= COST_TOL || ev.cost <= 1e-28 * total;
                    break;
                }
                _ if small => {
                    // The step is below resolution and does not lower the cost: the start is the optimum.
                    converged = true;
                    accepted = true;
                    break;
                }
                _ => mu *= 4.0,
            }
        }
        if !accepted {
            // No damped step lowers the cost: a stationary point to rounding.
            converged = ev.cost <= cost_start;
            break;
        }
    }
    let refined: Vec<c64> = (0..nm).map(|r| c64::new(theta[2 * r], theta[2 * r + 1])).collect();
    // A pole that travels further than half its half-power half-width is another mode's, or the model lacks a mode
    // the data hold (a missed mode pulls its neighbours): keep the start.
    let ok = converged
        && refined
            .iter()
            .zip(poles)
            .all(|(p, p0)| p.re < 0.0 && inside(*p, span) && (p - p0).norm() <= MAX_MOVE * p0.re.abs());
    let (poles_out, ev) = if ok {
        (refined, ev)
    } else {
        (poles.to_vec(), evaluate(&problems, &theta0)?)
    };
    let cov = covariance(&problems, &ev, np, opts)?;
    let (mut freq_std, mut damping_std) = (Vec::with_capacity(nm), Vec::with_capacity(nm));
    for (r, p) in poles_out.iter().enumerate() {
        let (re, im) = (p.re, p.im);
        let m2 = p.norm_sqr();
        let m = m2.sqrt();
        let gf = [re / (2.0 * PI * m), im / (2.0 * PI * m)];
        let gz = [-im * im / (m2 * m), re * im / (m2 * m)];
        let quad = |g: [f64; 2]| {
            let (i, j) = (2 * r, 2 * r + 1);
            let v = g[0] * g[0] * cov[i * np + i] + 2.0 * g[0] * g[1] * cov[i * np + j] + g[1] * g[1] * cov[j * np + j];
            v.max(0.0).sqrt()
        };
        freq_std.push(quad(gf));
        damping_std.push(quad(gz));
    }
    Ok(Refined {
        poles: poles_out,
        converged: ok,
        iterations,
        cost_start,
        cost: ev.cost,
        freq_std,
        damping_std,
        cov,
    })
}

fn inside(p: c64, span: (f64, f64)) -> bool {
    let f = p.norm() / (2.0 * PI);
    f >= span.0 && f <= span.1
}

/// Every pole finite with Im λ > 0 and the poles distinct (LSFD's own conditions).
fn admissible(theta: &[f64]) -> bool {
    let p: Vec<c64> = theta.chunks(2).map(|c| c64::new(c[0], c[1])).collect();
    p.iter().all(|v| v.re.is_finite() && v.im.is_finite() && v.im > 0.0)
        && p.iter()
            .enumerate()
            .all(|(i, a)| p[..i].iter().all(|b| (a - b).norm() > 1e-9 * a.norm()))
}

/// Refuse inputs [`refine`] (and [`crate::modal::refine_bands`]) cannot take, naming the argument.
pub(super) fn check(groups: &[RefineGroup], poles: &[c64], opts: &RefineOptions) -> Result<()> {
    if groups.is_empty() {
        return Err(Error::arg("data", "must hold at least one (freq_hz, frf) group"));
    }
    if poles.is_empty() {
        return Err(Error::arg("poles", "must hold at least one pole"));
    }
    if opts.max_iter == 0 {
        return Err(Error::arg("max_iter", "must be >= 1"));
    }
    if let Some(p) = poles
        .iter()
        .find(|p| !(p.re.is_finite() && p.im.is_finite()) || p.im <= 0.0)
    {
        return Err(Error::arg("poles", format!("must be finite with Im λ > 0, got {p}")));
    }
    if let Some(p) = poles.iter().find(|p| p.re > 0.0) {
        return Err(Error::arg(
            "poles",
            format!("{p} has Re λ > 0, a growing (unstable) mode: the poles of a stable structure have Re λ < 0"),
        ));
    }
    if !admissible(&poles.iter().flat_map(|p| [p.re, p.im]).collect::<Vec<_>>()) {
        return Err(Error::arg("poles", "give each mode once (two poles coincide)"));
    }
    for (i, g) in groups.iter().enumerate() {
        let nf = g.freq_hz.len();
        if nf < 2 {
            return Err(Error::arg("data", format!("group {i} has {nf} lines, needs 2 or more")));
        }
        if g.n_rows == 0 || g.data.len() != g.n_rows * nf {
            return Err(Error::arg(
                "data",
                format!("group {i}: data must have n_rows × {nf} values, got {}", g.data.len()),
            ));
        }
        if g.freq_hz[0] < 0.0
            || g.freq_hz
                .windows(2)
                .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            || !g.freq_hz[nf - 1].is_finite()
        {
            return Err(Error::arg(
                "data",
                format!("group {i}: freq_hz must be finite, >= 0 and strictly increasing"),
            ));
        }
        if g.data.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return Err(Error::arg(
                "data",
                format!("group {i}: data contain a non-finite value"),
            ));
        }
        if let Some(w) = g.weights {
            if w.len() != nf || w.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(Error::arg(
                    "weights",
                    format!("group {i}: must be {nf} finite values >= 0"),
                ));
            }
        }
    }
    Ok(())
}

/// One group's lines (those of non-zero weight, and not 0 Hz when the lower residual is fitted) and data.
struct GroupProblem {
    omega: Vec<f64>,
    w: Vec<f64>,
    /// Indices into the group's grid.
    lines: Vec<usize>,
    /// Weighted data, real-ified: `[row][2·line + {re, im}]`.
    y: Vec<Vec<f64>>,
    norm2: f64,
    nm: usize,
    conjugate: Conjugate,
    residuals: bool,
}

/// The residual and Jacobian of all groups at θ.
struct Eval {
    cost: f64,
    /// Per group, per row: the real-ified weighted residual.
    resid: Vec<Vec<Vec<f64>>>,
    /// Per group, per row, per parameter: the real-ified Jacobian column.
    jac: Vec<Vec<Vec<Vec<f64>>>>,
}

impl GroupProblem {
    fn new(g: &RefineGroup, nm: usize, opts: &RefineOptions) -> Self {
        let nf = g.freq_hz.len();
        let lines: Vec<usize> = (0..nf)
            .filter(|&k| g.weights.map_or(true, |w| w[k] > 0.0) && !(opts.residuals && g.freq_hz[k] == 0.0))
            .collect();
        let omega: Vec<f64> = lines.iter().map(|&k| 2.0 * PI * g.freq_hz[k]).collect();
        let w: Vec<f64> = lines.iter().map(|&k| g.weights.map_or(1.0, |w| w[k])).collect();
        let y: Vec<Vec<f64>> = (0..g.n_rows)
            .map(|row| {
                lines
                    .iter()
                    .zip(&w)
                    .flat_map(|(&k, wk)| {
                        let v = g.data[row * nf + k] * *wk;
                        [v.re, v.im]
                    })
                    .collect()
            })
            .collect();
        let norm2 = y.iter().flatten().map(|v| v * v).sum();
        GroupProblem {
            omega,
            w,
            lines,
            y,
            norm2,
            nm,
            conjugate: opts.conjugate,
            residuals: opts.residuals,
        }
    }

    /// Real unknowns per row.
    fn n_unknowns(&self) -> usize {
        let res = if self.residuals { 2 } else { 0 };
        match self.conjugate {
            Conjugate::Real => 2 * self.nm + res,
            Conjugate::Independent => 2 * (2 * self.nm + res),
        }
    }

    /// The complex basis φ_u of each real unknown u at line q, and its derivatives (∂/∂Re λ_r, ∂/∂Im λ_r) for the
    /// unknowns of mode r (zero for the residuals). Unknown order: mode unknowns (2 per mode for `Real`, 4 for
    /// `Independent`), then the residuals.
    fn basis(&self, q: usize, poles: &[c64]) -> (Vec<c64>, Vec<[c64; 2]>) {
        let jw = c64::new(0.0, self.omega[q]);
        let j = c64::new(0.0, 1.0);
        let zero = c64::new(0.0, 0.0);
        let mut phi = Vec::with_capacity(self.n_unknowns());
        let mut d = Vec::with_capacity(self.n_unknowns());
        for p in poles {
            let b1 = (jw - p).inv();
            let b2 = (jw - p.conj()).inv();
            let (s1, s2) = (b1 * b1, b2 * b2);
            // ∂b1/∂Re λ = b1², ∂b1/∂Im λ = j b1²; ∂b2/∂Re λ = b2², ∂b2/∂Im λ = −j b2².
            match self.conjugate {
                Conjugate::Real => {
                    phi.push(b1 + b2);
                    d.push([s1 + s2, j * (s1 - s2)]);
                    phi.push(j * (b1 - b2));
                    d.push([j * (s1 - s2), -(s1 + s2)]);
                }
                Conjugate::Independent => {
                    phi.push(b1);
                    d.push([s1, j * s1]);
                    phi.push(j * b1);
                    d.push([j * s1, -s1]);
                    phi.push(b2);
                    d.push([s2, -j * s2]);
                    phi.push(j * b2);
                    d.push([j * s2, s2]);
                }
            }
        }
        if self.residuals {
            let lr = (jw * jw).inv();
            let one = c64::new(1.0, 0.0);
            match self.conjugate {
                Conjugate::Real => {
                    phi.extend([lr, one]);
                    d.extend([[zero; 2], [zero; 2]]);
                }
                Conjugate::Independent => {
                    phi.extend([lr, j * lr, one, j]);
                    d.extend([[zero; 2]; 4]);
                }
            }
        }
        (phi, d)
    }

    /// Unknowns per mode.
    fn per_mode(&self) -> usize {
        match self.conjugate {
            Conjugate::Real => 2,
            Conjugate::Independent => 4,
        }
    }

    /// The residual and Kaufman's Jacobian of every row at θ.
    fn evaluate(&self, theta: &[f64]) -> Result<RowEval> {
        let poles: Vec<c64> = theta.chunks(2).map(|c| c64::new(c[0], c[1])).collect();
        let (nl, nu, nm, rows) = (self.lines.len(), self.n_unknowns(), self.nm, self.y.len());
        let ne = 2 * nl;
        let np = 2 * nm;
        let mut a = Mat::<f64>::zeros(ne, nu);
        let mut da: Vec<Vec<[c64; 2]>> = Vec::with_capacity(nl);
        for q in 0..nl {
            let (phi, d) = self.basis(q, &poles);
            for (u, v) in phi.iter().enumerate() {
                a[(2 * q, u)] = self.w[q] * v.re;
                a[(2 * q + 1, u)] = self.w[q] * v.im;
            }
            da.push(d.iter().map(|x| [x[0] * self.w[q], x[1] * self.w[q]]).collect());
        }
        let qr = a.col_piv_qr();
        let rhs = Mat::<f64>::from_fn(ne, rows, |i, r| self.y[r][i]);
        let x = qr.solve_lstsq(&rhs);
        let pm = self.per_mode();
        // (∂Φ/∂θ_k) x̂ for every row and parameter, then projected: J = −P⊥ (∂Φ x̂), P⊥ v = v − Φ Φ⁺ v.
        let mut v = Mat::<f64>::zeros(ne, rows * np);
        for q in 0..nl {
            for r in 0..rows {
                for m in 0..nm {
                    for (t, _) in [0, 1].iter().enumerate() {
                        let s: c64 = (0..pm).map(|i| da[q][m * pm + i][t] * x[(m * pm + i, r)]).sum();
                        v[(2 * q, r * np + 2 * m + t)] = s.re;
                        v[(2 * q + 1, r * np + 2 * m + t)] = s.im;
                    }
                }
            }
        }
        let xv = qr.solve_lstsq(&v);
        let fit = &a * &x;
        let proj = &a * &xv;
        let mut cost = 0.0;
        let mut resid = Vec::with_capacity(rows);
        let mut jac = Vec::with_capacity(rows);
        for r in 0..rows {
            let e: Vec<f64> = (0..ne).map(|i| self.y[r][i] - fit[(i, r)]).collect();
            cost += e.iter().map(|v| v * v).sum::<f64>();
            resid.push(e);
            jac.push(
                (0..np)
                    .map(|k| (0..ne).map(|i| proj[(i, r * np + k)] - v[(i, r * np + k)]).collect())
                    .collect(),
            );
        }
        if !cost.is_finite() {
            return Err(Error::numerical("non-finite residual of the modal model"));
        }
        Ok((cost, resid, jac))
    }
}

/// One group's evaluation at θ: its cost ‖r‖², its residual per row, and Kaufman's Jacobian per row (parameter ×
/// equation).
type RowEval = (f64, Vec<Vec<f64>>, Vec<Vec<Vec<f64>>>);

/// Every group's residual and Jacobian at θ, and their summed cost.
fn evaluate(problems: &[GroupProblem], theta: &[f64]) -> Result<Eval> {
    let mut ev = Eval {
        cost: 0.0,
        resid: Vec::with_capacity(problems.len()),
        jac: Vec::with_capacity(problems.len()),
    };
    for p in problems {
        let (c, r, j) = p.evaluate(theta)?;
        ev.cost += c;
        ev.resid.push(r);
        ev.jac.push(j);
    }
    Ok(ev)
}

/// JᵀJ (row-major np × np) and Jᵀr.
fn normal(jac: &[Vec<Vec<Vec<f64>>>], resid: &[Vec<Vec<f64>>], np: usize) -> (Vec<f64>, Vec<f64>) {
    let mut h = vec![0.0; np * np];
    let mut g = vec![0.0; np];
    for (jg, rg) in jac.iter().zip(resid) {
        for (jr, rr) in jg.iter().zip(rg) {
            for a in 0..np {
                g[a] += dot(&jr[a], rr);
                for b in 0..=a {
                    let v = dot(&jr[a], &jr[b]);
                    h[a * np + b] += v;
                    if a != b {
                        h[b * np + a] += v;
                    }
                }
            }
        }
    }
    (h, g)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// (JᵀJ)⁻¹ Jᵀ Σ J (JᵀJ)⁻¹ with Σ the noise model estimated from the residual.
fn covariance(problems: &[GroupProblem], ev: &Eval, np: usize, opts: &RefineOptions) -> Result<Vec<f64>> {
    let total_rows: usize = problems.iter().map(|p| p.y.len()).sum();
    // The complex residual of each row over its lines, [row][line][1], with unit weights on the used lines.
    let mut eps: Vec<Vec<Vec<c64>>> = Vec::with_capacity(total_rows);
    let mut sigma: Vec<Vec<f64>> = Vec::with_capacity(total_rows);
    let mut ones: Vec<Vec<f64>> = Vec::with_capacity(total_rows);
    for (p, rg) in problems.iter().zip(&ev.resid) {
        let absorbed = p.n_unknowns() + np.div_ceil(total_rows);
        for e in rg {
            let c: Vec<Vec<c64>> = e.chunks(2).map(|v| vec![c64::new(v[0], v[1])]).collect();
            let w = vec![1.0; c.len()];
            sigma.push(local_sigma(&c, &w, absorbed, opts.noise.half_width));
            eps.push(c);
            ones.push(w);
        }
    }
    let weights: Vec<&[f64]> = ones.iter().map(|w| w.as_slice()).collect();
    let mut rho = correlation(&eps, &sigma, &weights, opts.noise.max_lag);
    // The residual is the noise minus its projection on the model's smooth basis, which leaves a small tail of the
    // opposite sign at long lags that the noise itself does not have: keep the lags of the first lag's sign.
    if let Some(first) = rho.first().map(|r| r.re.signum()) {
        let keep = rho.iter().take_while(|r| r.re.signum() == first).count();
        rho.truncate(keep);
    }
    // M = Jᵀ Σ J: for each row, with c_k the complex Jacobian column, M_kl = ½ Re Σ_a conj(c_k(a)) (C c_l)(a).
    let mut m = vec![0.0; np * np];
    let mut row = 0;
    for jg in &ev.jac {
        for jr in jg {
            let s = &sigma[row];
            row += 1;
            let c: Vec<Vec<c64>> = jr
                .iter()
                .map(|col| col.chunks(2).map(|v| c64::new(v[0], v[1])).collect())
                .collect();
            let nl = s.len();
            for l in 0..np {
                let cl = &c[l];
                let vl: Vec<c64> = (0..nl)
                    .map(|a| {
                        let mut acc = cl[a] * s[a];
                        for (d, r) in rho.iter().enumerate() {
                            let d = d + 1;
                            if a + d < nl {
                                acc += *r * s[a + d] * cl[a + d];
                            }
                            if a >= d {
                                acc += r.conj() * s[a - d] * cl[a - d];
                            }
                        }
                        acc * s[a]
                    })
                    .collect();
                for k in 0..np {
                    let v: c64 = c[k].iter().zip(&vl).map(|(x, y)| x.conj() * y).sum();
                    m[k * np + l] += 0.5 * v.re;
                }
            }
        }
    }
    let (h, _) = normal(&ev.jac, &ev.resid, np);
    // cov = H⁻¹ M H⁻¹ (H and M symmetric): X = H⁻¹ M, then cov = H⁻¹ Xᵀ.
    let mut x = m;
    lu_solve(&h, np, &mut x, np)?;
    let mut xt: Vec<f64> = (0..np * np).map(|q| x[(q % np) * np + q / np]).collect();
    lu_solve(&h, np, &mut xt, np)?;
    for i in 0..np {
        for j in 0..i {
            let v = 0.5 * (xt[i * np + j] + xt[j * np + i]);
            xt[i * np + j] = v;
            xt[j * np + i] = v;
        }
    }
    Ok(xt)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// Three heavily damped, overlapping modes (810/895/933 Hz, ζ 9–10 %) with independent λ and λ* residues
    /// and complex residuals at four rows on 600…1200 Hz.
    fn truth() -> (Vec<f64>, Vec<c64>, Vec<c64>) {
        let modes = [(810.0, 0.09), (895.0, 0.10), (933.0, 0.095)];
        let poles: Vec<c64> = modes
            .iter()
            .map(|&(f, z)| {
                let wn = 2.0 * PI * f;
                c64::new(-z * wn, wn * (1.0 - z * z).sqrt())
            })
            .collect();
        let f: Vec<f64> = (0..=600).map(|k| 600.0 + k as f64).collect();
        let data = model_data(
            &f,
            &poles,
            4,
            |rf| (c64::new(1e-3 * (1.0 + rf), -2e-3), c64::new(-3e2, 1e2 * rf)),
            |rf, rr| {
                (
                    c64::new(1.0 + 0.3 * rf - 0.2 * rr, 0.5 - 0.4 * rr + 0.1 * rf) * 100.0,
                    c64::new(-0.3 + 0.2 * rr, 0.8 - 0.3 * rf) * 100.0,
                )
            },
        );
        (f, data, poles)
    }

    /// Rows `[row][line]` of Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR on `f` [Hz]:
    /// `residuals(row)` = (UR, LR), `residues(row, mode)` = (A, B), row and mode as f64.
    pub(crate) fn model_data(
        f: &[f64],
        poles: &[c64],
        rows: usize,
        residuals: impl Fn(f64) -> (c64, c64),
        residues: impl Fn(f64, f64) -> (c64, c64),
    ) -> Vec<c64> {
        let mut data = Vec::with_capacity(rows * f.len());
        for row in 0..rows {
            let rf = row as f64;
            let (ur, lr) = residuals(rf);
            for fk in f {
                let jw = c64::new(0.0, 2.0 * PI * fk);
                let mut v = ur + lr / (jw * jw);
                for (r, p) in poles.iter().enumerate() {
                    let (a, b) = residues(rf, r as f64);
                    v += a / (jw - p) + b / (jw - p.conj());
                }
                data.push(v);
            }
        }
        data
    }

    pub(super) fn truth_pub() -> (Vec<f64>, Vec<c64>, Vec<c64>) {
        truth()
    }

    fn perturbed(poles: &[c64]) -> Vec<c64> {
        poles
            .iter()
            .enumerate()
            .map(|(r, p)| {
                let s = if r % 2 == 0 { 1.0 } else { -1.0 };
                c64::new(p.re * (1.0 - s * 0.12), p.im * (1.0 + s * 0.008))
            })
            .collect()
    }

    /// Standard normal numbers from a fixed seed (xorshift and Box–Muller).
    pub(crate) struct Normal(pub(crate) u64);

    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        pub(crate) fn next(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
        }
    }

    fn fz(p: c64) -> (f64, f64) {
        (p.norm() / (2.0 * PI), -p.re / p.norm())
    }

    #[test]
    fn recovers_the_true_poles_of_exact_data_from_a_perturbed_start() {
        let (f, data, poles) = truth();
        let g = [RefineGroup {
            freq_hz: &f,
            data: &data,
            n_rows: 4,
            weights: None,
        }];
        let out = refine(&g, &perturbed(&poles), &RefineOptions::default()).unwrap();
        assert!(out.converged, "{out:?}");
        assert!(out.cost < 1e-16 * out.cost_start, "{} vs {}", out.cost, out.cost_start);
        for (got, want) in out.poles.iter().zip(&poles) {
            let ((fg, zg), (fw, zw)) = (fz(*got), fz(*want));
            assert!(
                (fg - fw).abs() < 1e-8 * fw && (zg - zw).abs() < 1e-7 * zw,
                "{got} vs {want}"
            );
        }
        // The same with the real model on data whose λ* residues are the conjugates and whose residuals are real.
        let real: Vec<c64> = {
            let mut d = Vec::new();
            for row in 0..2 {
                for fk in &f {
                    let jw = c64::new(0.0, 2.0 * PI * fk);
                    let mut v = c64::new(1e-3 * (1.0 + row as f64), 0.0);
                    for (r, p) in poles.iter().enumerate() {
                        let a = c64::new(1.0 + r as f64, 0.5 - row as f64) * 100.0;
                        v += a / (jw - p) + a.conj() / (jw - p.conj());
                    }
                    d.push(v);
                }
            }
            d
        };
        let g = [RefineGroup {
            freq_hz: &f,
            data: &real,
            n_rows: 2,
            weights: None,
        }];
        let opts = RefineOptions {
            conjugate: Conjugate::Real,
            ..Default::default()
        };
        let out = refine(&g, &perturbed(&poles), &opts).unwrap();
        assert!(out.converged);
        for (got, want) in out.poles.iter().zip(&poles) {
            assert!((got - want).norm() < 1e-8 * want.norm(), "{got} vs {want}");
        }
    }

    /// Over 200 noise draws the scatter of the refined frequencies and dampings matches the reported σ (the
    /// standard deviation of a 200-draw scatter estimate is about 5 %; bound ±20 %), with white noise in one run
    /// and noise correlated between neighbouring lines (a moving average over 3 lines) in another. The noise is
    /// 0.02 % of the peak: these overlapping modes at ζ ≈ 10 % are ill-determined (σ_f ≈ 0.1 % here), and ten times
    /// more noise leaves the first-order regime (the scatter then exceeds the linear σ by 20–35 %).
    #[test]
    fn covariance_matches_the_scatter_of_noisy_refinements() {
        let (f, clean, poles) = truth();
        let nf = f.len();
        for smooth in [false, true] {
            let level = 2e-4 * clean.iter().map(|v| v.norm()).fold(0.0, f64::max);
            let mut rng = Normal(0x9e37_79b9_7f4a_7c15);
            let draws = 200;
            let mut est = vec![Vec::new(); 6];
            let mut reported = [0.0; 6];
            for _ in 0..draws {
                let raw: Vec<c64> = (0..clean.len()).map(|_| c64::new(rng.next(), rng.next())).collect();
                let noisy: Vec<c64> = (0..clean.len())
                    .map(|i| {
                        let n = if smooth {
                            let k = i % nf;
                            let lo = k.saturating_sub(1);
                            let hi = (k + 1).min(nf - 1);
                            (lo..=hi).map(|q| raw[i - k + q]).sum::<c64>() / 3f64.sqrt()
                        } else {
                            raw[i]
                        };
                        clean[i] + n * level
                    })
                    .collect();
                let g = [RefineGroup {
                    freq_hz: &f,
                    data: &noisy,
                    n_rows: 4,
                    weights: None,
                }];
                let out = refine(&g, &poles, &RefineOptions::default()).unwrap();
                assert!(out.converged);
                for r in 0..3 {
                    let (fr, zr) = fz(out.poles[r]);
                    est[2 * r].push(fr);
                    est[2 * r + 1].push(zr);
                    reported[2 * r] += out.freq_std[r] / draws as f64;
                    reported[2 * r + 1] += out.damping_std[r] / draws as f64;
                }
            }
            for (q, xs) in est.iter().enumerate() {
                let mean = xs.iter().sum::<f64>() / xs.len() as f64;
                let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt();
                let ratio = reported[q] / sd;
                assert!(
                    (0.8..1.25).contains(&ratio),
                    "smooth={smooth} quantity {q}: σ/scatter {ratio}"
                );
            }
        }
    }

    #[test]
    fn bad_input_is_refused_naming_the_argument() {
        let (f, data, poles) = truth();
        let ok = RefineGroup {
            freq_hz: &f,
            data: &data,
            n_rows: 4,
            weights: None,
        };
        let msg = |r: Result<Refined>| r.unwrap_err().to_string();
        let opts = RefineOptions::default();
        assert!(msg(refine(&[], &poles, &opts)).starts_with("data: "));
        assert!(msg(refine(&[ok], &[], &opts)).starts_with("poles: "));
        assert!(msg(refine(&[ok], &[poles[0], poles[0]], &opts)).starts_with("poles: "));
        assert!(msg(refine(&[ok], &[c64::new(-1.0, -5.0)], &opts)).starts_with("poles: "));
        let short = RefineGroup { n_rows: 3, ..ok };
        assert!(msg(refine(&[short], &poles, &opts)).starts_with("data: "));
        let w = vec![-1.0; f.len()];
        let neg = RefineGroup {
            weights: Some(&w),
            ..ok
        };
        assert!(msg(refine(&[neg], &poles, &opts)).starts_with("weights: "));
        assert!(msg(refine(&[ok], &[c64::new(1.0, 5.0)], &opts)).contains("Re λ > 0"));
        let few = RefineGroup {
            freq_hz: &f[..5],
            data: &data[..5],
            n_rows: 1,
            weights: None,
        };
        assert!(msg(refine(&[few], &poles, &opts)).starts_with("poles: "));
        let zero = RefineOptions { max_iter: 0, ..opts };
        assert!(msg(refine(&[ok], &poles, &zero)).starts_with("max_iter: "));
    }
}

#[cfg(test)]
mod jacobian {
    use super::*;

    /// On exact data (zero residual) Kaufman's Jacobian is the exact one: it matches central differences of the
    /// projected residual.
    #[test]
    fn kaufman_jacobian_matches_finite_differences_on_exact_data() {
        let (f, data, poles) = super::tests::truth_pub();
        let g = RefineGroup {
            freq_hz: &f,
            data: &data,
            n_rows: 4,
            weights: None,
        };
        {
            let opts = RefineOptions::default();
            let p = GroupProblem::new(&g, 3, &opts);
            let theta: Vec<f64> = poles.iter().flat_map(|p| [p.re, p.im]).collect();
            let (_, r0, j) = p.evaluate(&theta).unwrap();
            let r0n = r0.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
            for k in 0..6 {
                let h = 1e-6 * theta[k].abs();
                let (mut tp, mut tm) = (theta.clone(), theta.clone());
                tp[k] += h;
                tm[k] -= h;
                let (_, rp, _) = p.evaluate(&tp).unwrap();
                let (_, rm, _) = p.evaluate(&tm).unwrap();
                let (mut num, mut den) = (0.0, 0.0);
                for row in 0..4 {
                    for i in 0..rp[row].len() {
                        let fd = (rp[row][i] - rm[row][i]) / (2.0 * h);
                        num += (fd - j[row][k][i]).powi(2);
                        den += fd * fd;
                    }
                }
                let rel = (num / den).sqrt();
                assert!(r0n < 1e-9 && rel < 1e-5, "parameter {k}: {rel} (residual {r0n})");
            }
        }
    }
}
