//! First-order uncertainty of pLSCF poles (docs/algorithms.md §3.6): how noise on the data moves a pole, with the
//! noise level and its correlation between neighbouring lines estimated from the fit's own residuals.
//!
//! With the linearised error e_o(ω_k) = w_k (B_o(z_k) − H_o(ω_k) A(z_k)) and the numerators eliminated, the free
//! denominator coefficients solve M_ff α_f = −M_fc; to first order a perturbation δH moves them by
//! δα_f = −M_ff⁻¹ Σ_o Ψ_oᵀ δe_o, Ψ_o the residual-space Jacobian (the equations minus their projection on the
//! numerator powers) and δe_o(k) = −w_k δH_o(ω_k) A(z_k). A simple root z_r of det A with right and left null
//! vectors u, v moves by δz = −vᵀ δA(z_r) u / (vᵀ A′(z_r) u), and λ = map(z). Chaining the three, each of Re λ and
//! Im λ is a real linear functional of the data, δx = Re Σ_{o,k,i} γ_{oki} δH_{oki}, with
//! γ_{oki} = w_k Σ_c conj(q_{okc}) A(z_k)_{ic} and q_{okc} = −w_k (H_o(ω_k)·p_c(z_k) + b_{oc}(z_k)): p_c the
//! polynomial of y_c = M_ff⁻¹ ∂x/∂α_{f,c} and b_{oc} its projection on the numerator powers (R_o⁻¹S_o y_c, through
//! the Cholesky factors the diagram kept). For circular complex noise with E[δH_k δH*_{k+d}] = σ_k σ_{k+d} r(d),
//! var x = ½ Re Σ_{k,k′} γ_k γ*_{k′} E[δH_k δH*_{k′}]. The frequency |λ|/2π and the damping −Re λ/|λ| are linear in
//! (Re λ, Im λ) to first order.
//!
//! The noise: the output-error residual ε = H − B A⁻¹ of the fitted order whose residual power is least (see
//! [`pole_std`]), |ε|² averaged over ±`half_width` lines of each output (noise may change with frequency, as that
//! of an order function with the block length) and scaled by N/(N − p) for the p coefficients each output's fit
//! absorbs; r(d) pooled over outputs from the normalised residuals, kept while above its own noise floor
//! 2/√(pairs) (overlapping order-tracking blocks correlate neighbouring lines). Model error shows as residual and
//! inflates σ: the estimate is conservative when no order represents the data (order functions of a rotating
//! force, whose independent λ and λ* residues a real-coefficient numerator only approximates).

use crate::error::Result;
use crate::modal::data::Group;
use crate::modal::linalg::{lu_solve, null_vector};
use crate::modal::plscf::{free_and_fixed, Diagram, Fit, Fitted};
use crate::modal::select::{median, PoleRef, Selected};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;
use std::f64::consts::PI;

/// How the noise is estimated from the residuals.
#[derive(Debug, Clone, Copy)]
pub struct NoiseOptions {
    /// Lines on each side over which |ε|² is averaged.
    pub half_width: usize,
    /// Highest lag of the line-to-line correlation.
    pub max_lag: usize,
}

impl Default for NoiseOptions {
    fn default() -> Self {
        NoiseOptions {
            half_width: 20,
            max_lag: 16,
        }
    }
}

/// Standard deviation of the frequency [Hz] and of the damping ratio of each pole in `poles`; None when the
/// diagram keeps no fit (LSCE) or the pole's order has none.
pub fn pole_std(d: &Diagram, poles: &[PoleRef], opts: &NoiseOptions) -> Result<Vec<Option<(f64, f64)>>> {
    let Some(state) = d.state.as_deref() else {
        return Ok(vec![None; poles.len()]);
    };
    // The noise from the fitted order (kept beyond a truncation) whose output-error residual, corrected for the
    // coefficients it absorbs, is least: the model that explains the data best. Not simply the highest order: one
    // well above what the data hold places spurious poles beside the lines, its output error B A⁻¹ − H peaks
    // there, and σ came out up to 10³ times the Monte Carlo scatter (docs/algorithms.md §3.6).
    let fitted: Vec<(usize, &Fit)> = state
        .orders
        .iter()
        .enumerate()
        .filter_map(|(k, o)| o.fit.as_ref().map(|f| (k, f)))
        .collect();
    // Every fitted order would cost ten times the rest of σ: a grid of about NOISE_CANDIDATES orders and the top.
    let step = fitted.len().div_ceil(NOISE_CANDIDATES).max(1);
    let mut candidates: Vec<(usize, &Fit)> = fitted.iter().copied().step_by(step).collect();
    if let Some(&last) = fitted.last() {
        if candidates.last().map(|c| c.0) != Some(last.0) {
            candidates.push(last);
        }
    }
    let noises: Vec<Noise> = candidates
        .par_iter()
        .map(|&(k, f)| Noise::of(state, k, f, opts))
        .collect();
    let Some(noise) = noises.into_iter().min_by(|a, b| a.power().total_cmp(&b.power())) else {
        return Ok(vec![None; poles.len()]);
    };
    let top = fitted.last().map_or(0, |&(k, _)| k);
    let width = state.orders[top].n + state.extra + 1;
    let lines: Vec<Mat<c64>> = groups(state).map(|(_, g)| line_powers(state, g, width)).collect();
    poles
        .par_iter()
        .map(|&(k, i)| {
            let Some(fit) = state.orders[k].fit.as_ref() else {
                return Ok(None);
            };
            let lam = d.orders[k].poles[i];
            let g = Sensitivity::of(state, k, fit, lam, &lines)?;
            Ok(Some((noise.std(&g.freq).sqrt(), noise.std(&g.damping).sqrt())))
        })
        .collect()
}

/// Standard deviations (frequency [Hz], damping ratio) of selected modes: for each, the medians over up to
/// [`STD_MEMBERS`] members spread evenly over the cluster's model orders (the mode's estimate is the cluster's
/// median). One member's first-order σ can be far off where its root is ill-conditioned: at the highest orders
/// spurious roots crowd the physical one (docs/algorithms.md §3.6).
pub fn mode_std(d: &Diagram, modes: &[Selected], opts: &NoiseOptions) -> Result<Vec<Option<(f64, f64)>>> {
    let picks: Vec<Vec<PoleRef>> = modes
        .iter()
        .map(|m| {
            let n = m.members.len();
            if n == 0 {
                return vec![m.representative];
            }
            let k = n.min(STD_MEMBERS);
            let mut idx: Vec<usize> = (0..k)
                .map(|i| if k == 1 { n / 2 } else { i * (n - 1) / (k - 1) })
                .collect();
            idx.dedup();
            idx.into_iter().map(|i| m.members[i]).collect()
        })
        .collect();
    let flat: Vec<PoleRef> = picks.iter().flatten().copied().collect();
    let stds = pole_std(d, &flat, opts)?;
    let mut at = 0;
    Ok(picks
        .iter()
        .map(|p| {
            let some: Vec<(f64, f64)> = stds[at..at + p.len()].iter().flatten().copied().collect();
            at += p.len();
            (!some.is_empty()).then(|| {
                (
                    median(&some.iter().map(|v| v.0).collect::<Vec<_>>()),
                    median(&some.iter().map(|v| v.1).collect::<Vec<_>>()),
                )
            })
        })
        .collect())
}

/// About how many fitted orders the noise is estimated at, to take the one of least output error.
const NOISE_CANDIDATES: usize = 8;

/// Most cluster members whose σ a mode's σ is the median of.
const STD_MEMBERS: usize = 5;

/// z_k^j of every line k of the group `g` (rows) for j < `width` (columns).
fn line_powers(state: &Fitted, g: &Group, width: usize) -> Mat<c64> {
    let mut zp = vec![c64::new(0.0, 0.0); width];
    let mut z = Mat::<c64>::zeros(g.n_freq(), width);
    for (line, w) in g.omega.iter().enumerate() {
        powers(state.map.root(c64::new(0.0, *w)).unit_circle(), &mut zp);
        for (j, v) in zp.iter().enumerate() {
            z[(line, j)] = *v;
        }
    }
    z
}

/// z^j for j = 0…m by recurrence (re-anchored every 32 powers), into `out`.
fn powers(z: c64, out: &mut [c64]) {
    out[0] = c64::new(1.0, 0.0);
    for j in 1..out.len() {
        out[j] = if j % 32 == 0 { z.powi(j as i32) } else { out[j - 1] * z };
    }
}

/// A(z) = Σ_j z^j α_j (n_ref × n_ref, row-major) from the powers `zp` (at least n + 1 of them).
fn denominator(alpha: &[f64], n: usize, ni: usize, zp: &[c64]) -> Vec<c64> {
    let mut a = vec![c64::new(0.0, 0.0); ni * ni];
    for (j, zj) in zp.iter().enumerate().take(n + 1) {
        for (q, v) in a.iter_mut().enumerate() {
            *v += zj * alpha[j * ni * ni + q];
        }
    }
    a
}

/// The numerator B_o(z) = Σ_j z^j β_o[j] (1 × n_ref) of one output.
fn numerator(beta: &[f64], rows: usize, ni: usize, zp: &[c64]) -> Vec<c64> {
    let mut b = vec![c64::new(0.0, 0.0); ni];
    for (j, zj) in zp.iter().enumerate().take(rows) {
        for (c, v) in b.iter_mut().enumerate() {
            *v += zj * beta[j * ni + c];
        }
    }
    b
}

/// x with x·A = b for the row vector b and the small complex matrix A (row-major), by Gaussian elimination on Aᵀ.
fn solve_row(a: &[c64], b: &[c64], ni: usize) -> Vec<c64> {
    if ni == 1 {
        return vec![b[0] / a[0]];
    }
    let mut m: Vec<c64> = (0..ni * ni).map(|q| a[(q % ni) * ni + q / ni]).collect();
    let mut x = b.to_vec();
    for k in 0..ni {
        let p = (k..ni)
            .max_by(|&i, &j| m[i * ni + k].norm().total_cmp(&m[j * ni + k].norm()))
            .unwrap_or(k);
        for j in 0..ni {
            m.swap(k * ni + j, p * ni + j);
        }
        x.swap(k, p);
        for i in k + 1..ni {
            let f = m[i * ni + k] / m[k * ni + k];
            for j in k..ni {
                let v = m[k * ni + j];
                m[i * ni + j] -= f * v;
            }
            let v = x[k];
            x[i] -= f * v;
        }
    }
    for k in (0..ni).rev() {
        let s: c64 = (k + 1..ni).map(|j| m[k * ni + j] * x[j]).sum();
        x[k] = (x[k] - s) / m[k * ni + k];
    }
    x
}

/// The groups of the data with the index of their first output.
fn groups(state: &Fitted) -> impl Iterator<Item = (usize, &Group)> {
    state.data.groups.iter().scan(0, |o0, g| {
        let first = *o0;
        *o0 += g.n_out;
        Some((first, g))
    })
}

/// The noise model of one order: σ per output and line, and the correlation r(d) of lags 1…L.
struct Noise {
    /// σ_k per output, over its group's lines.
    sigma: Vec<Vec<f64>>,
    rho: Vec<c64>,
}

impl Noise {
    fn of(state: &Fitted, k: usize, fit: &Fit, opts: &NoiseOptions) -> Noise {
        let (n, ni) = (state.orders[k].n, state.data.n_ref);
        let rows = n + state.extra + 1;
        let n_out = state.data.n_out();
        let mut resid: Vec<Vec<Vec<c64>>> = Vec::with_capacity(n_out); // [output][line][ref]
        let mut sigma = Vec::with_capacity(n_out);
        let mut zp = vec![c64::new(0.0, 0.0); rows.max(n + 1)];
        for (o0, g) in groups(state) {
            let nf = g.n_freq();
            let mut eps = vec![vec![vec![c64::new(0.0, 0.0); ni]; nf]; g.n_out];
            for line in 0..nf {
                powers(state.map.root(c64::new(0.0, g.omega[line])).unit_circle(), &mut zp);
                let a = denominator(&fit.alpha, n, ni, &zp);
                for (o, e) in eps.iter_mut().enumerate() {
                    let model = solve_row(&a, &numerator(&fit.betas[o0 + o], rows, ni, &zp), ni);
                    let h = &g.h[(o * nf + line) * ni..(o * nf + line + 1) * ni];
                    e[line] = h.iter().zip(&model).map(|(x, y)| x - y).collect();
                }
            }
            for (o, e) in eps.into_iter().enumerate() {
                let w = &g.w[o * nf..(o + 1) * nf];
                sigma.push(local_sigma(&e, w, rows * ni + n * ni * ni / n_out, opts.half_width));
                resid.push(e);
            }
        }
        let weights: Vec<&[f64]> = groups(state)
            .flat_map(|(_, g)| (0..g.n_out).map(move |o| &g.w[o * g.n_freq()..(o + 1) * g.n_freq()]))
            .collect();
        let rho = correlation(&resid, &sigma, &weights, opts.max_lag);
        Noise { sigma, rho }
    }

    /// The mean noise power σ² over every output and line.
    fn power(&self) -> f64 {
        let (sum, n) = self
            .sigma
            .iter()
            .flatten()
            .fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
        if n == 0 {
            f64::INFINITY
        } else {
            sum / n as f64
        }
    }

    /// var x = ½ Re Σ_{k,k′} γ_k γ*_{k′} σ_k σ_{k′} r(k′ − k) for one real quantity's sensitivity `g`
    /// ([output][line][ref]).
    fn std(&self, g: &[Vec<Vec<c64>>]) -> f64 {
        let mut var = 0.0;
        for (go, so) in g.iter().zip(&self.sigma) {
            let nf = go.len();
            for (line, gk) in go.iter().enumerate() {
                var += gk.iter().map(|x| x.norm_sqr()).sum::<f64>() * so[line] * so[line];
                for (d, r) in self.rho.iter().enumerate() {
                    let l2 = line + d + 1;
                    if l2 >= nf {
                        break;
                    }
                    let cross: c64 = gk.iter().zip(&go[l2]).map(|(a, b)| a * b.conj()).sum();
                    var += 2.0 * (cross * r).re * so[line] * so[l2];
                }
            }
        }
        0.5 * var.max(0.0)
    }
}

trait UnitCircle {
    fn unit_circle(self) -> Self;
}

impl UnitCircle for c64 {
    /// The same point of the unit circle, rounding removed (|z| = 1 exactly is what the fit assumed).
    fn unit_circle(self) -> Self {
        self / self.norm()
    }
}

/// σ of one output over its lines: √(mean |ε|² per reference over ±`half` lines of non-zero weight) times the
/// degrees-of-freedom factor √(N/(N − p)) for the `p` real coefficients its fit absorbs.
pub(super) fn local_sigma(eps: &[Vec<c64>], w: &[f64], p: usize, half: usize) -> Vec<f64> {
    let nf = eps.len();
    let used: Vec<bool> = w.iter().map(|x| *x > 0.0).collect();
    let e2: Vec<f64> = eps
        .iter()
        .zip(&used)
        .map(|(e, u)| {
            if *u {
                e.iter().map(|x| x.norm_sqr()).sum::<f64>() / e.len() as f64
            } else {
                0.0
            }
        })
        .collect();
    let n_eq = 2 * used.iter().filter(|u| **u).count() * eps.first().map_or(1, |e| e.len());
    let dof = if n_eq > p { n_eq as f64 / (n_eq - p) as f64 } else { 1.0 };
    let (mut cs, mut cn) = (vec![0.0; nf + 1], vec![0.0; nf + 1]);
    for k in 0..nf {
        cs[k + 1] = cs[k] + e2[k];
        cn[k + 1] = cn[k] + if used[k] { 1.0 } else { 0.0 };
    }
    (0..nf)
        .map(|k| {
            let (lo, hi) = (k.saturating_sub(half), (k + half + 1).min(nf));
            let cnt = cn[hi] - cn[lo];
            if cnt > 0.0 {
                ((cs[hi] - cs[lo]) / cnt * dof).sqrt()
            } else {
                0.0
            }
        })
        .collect()
}

/// r(d) = mean of ε̃_k ε̃*_{k+d} over outputs, references and lines of non-zero weight (ε̃ = ε/σ), for d = 1, 2, …
/// while |r(d)| exceeds 2/√(pairs) and d ≤ `max_lag`.
pub(super) fn correlation(resid: &[Vec<Vec<c64>>], sigma: &[Vec<f64>], weights: &[&[f64]], max_lag: usize) -> Vec<c64> {
    let mut rho = Vec::new();
    for d in 1..=max_lag {
        let (mut num, mut pairs) = (c64::new(0.0, 0.0), 0usize);
        for ((e, s), w) in resid.iter().zip(sigma).zip(weights) {
            for k in 0..e.len().saturating_sub(d) {
                let k2 = k + d;
                if w[k] > 0.0 && w[k2] > 0.0 && s[k] > 0.0 && s[k2] > 0.0 {
                    for (a, b) in e[k].iter().zip(&e[k2]) {
                        num += a * b.conj() / (s[k] * s[k2]);
                        pairs += 1;
                    }
                }
            }
        }
        if pairs == 0 {
            break;
        }
        let r = num / pairs as f64;
        if r.norm() <= 2.0 / (pairs as f64).sqrt() {
            break;
        }
        rho.push(r);
    }
    rho
}

/// The sensitivities γ ([output][line][ref]) of a pole's frequency [Hz] and damping ratio to the data.
struct Sensitivity {
    freq: Vec<Vec<Vec<c64>>>,
    damping: Vec<Vec<Vec<c64>>>,
}

impl Sensitivity {
    /// `lines`: the powers of every group's lines ([`line_powers`], at least as wide as this order needs).
    fn of(state: &Fitted, k: usize, fit: &Fit, lam: c64, lines: &[Mat<c64>]) -> Result<Self> {
        let of = &state.orders[k];
        let (n, ni, e) = (of.n, state.data.n_ref, state.extra);
        let (d, rows) = ((n + 1) * ni, n + e + 1);
        let (free, _) = free_and_fixed(state.constraint, n, ni);
        let z = state.map.root(lam);
        // ∂λ/∂α_j[i, c] = −(dλ/dz) z^j v_i u_c / (vᵀ A′(z) u).
        let mut zp = vec![c64::new(0.0, 0.0); rows.max(n + 1)];
        powers(z, &mut zp);
        let a = denominator(&fit.alpha, n, ni, &zp);
        let mut da = vec![c64::new(0.0, 0.0); ni * ni];
        for j in 1..=n {
            for (q, v) in da.iter_mut().enumerate() {
                *v += zp[j - 1] * (j as f64) * fit.alpha[j * ni * ni + q];
            }
        }
        let u = null_vector(&a, ni);
        let at: Vec<c64> = (0..ni * ni).map(|q| a[(q % ni) * ni + q / ni]).collect();
        let v = null_vector(&at, ni);
        let den: c64 = (0..ni)
            .map(|i| v[i] * (0..ni).map(|c| da[i * ni + c] * u[c]).sum::<c64>())
            .sum();
        let scale = -state.map.dpole(z) / den;
        // Right-hand sides: for Re λ and Im λ (x = 0, 1) and each column c, ∂x/∂α_free[:, c]; solved by M_ff.
        let nf_free = free.len();
        let ncol = 2 * ni;
        let mut y = vec![0.0; nf_free * ncol];
        for (r, a_row) in free.clone().enumerate() {
            let (j, i) = (a_row / ni, a_row % ni);
            for c in 0..ni {
                let g = scale * zp[j] * v[i] * u[c];
                y[r * ncol + c] = g.re;
                y[r * ncol + ni + c] = g.im;
            }
        }
        let mff: Vec<f64> = free
            .clone()
            .flat_map(|p| free.clone().map(move |q| of.m[p * d + q]))
            .collect();
        lu_solve(&mff, nf_free, &mut y, ncol)?;
        // y_full[col] over all (n + 1)·n_ref coefficients (zero on the fixed block).
        let y_full: Vec<Vec<f64>> = (0..ncol)
            .map(|col| {
                let mut yf = vec![0.0; d];
                for (r, a_row) in free.clone().enumerate() {
                    yf[a_row] = y[r * ncol + col];
                }
                yf
            })
            .collect();
        let y_cols = Mat::<f64>::from_fn(d, ncol, |a, col| y_full[col][a]);
        let (re, im) = (lam.re, lam.im);
        let m2 = lam.norm_sqr();
        let m = m2.sqrt();
        let mut freq = Vec::new();
        let mut damping = Vec::new();
        for ((o0, g), zmat) in groups(state).zip(lines) {
            let nf = g.n_freq();
            // Every polynomial of the sensitivity, evaluated at every line of the group in one product
            // P = Z·C (nf × K): Z the powers z_k^j (j < rows), C's columns the coefficients of, in turn, the
            // entries of A (ni²), of p_col (ni per column) and of b_{o,col} (per output and column), with
            // b_{oc} = R_o⁻¹ S_o y_c = L_o⁻ᵀ (Q_o y_c).
            let width = rows.max(n + 1);
            let (k_p, k_b) = (ni * ni, ni * ni + ncol * ni);
            let k = k_b + g.n_out * ncol;
            let mut coef = Mat::<c64>::zeros(width, k);
            for j in 0..=n {
                for q in 0..ni * ni {
                    coef[(j, q)] = c64::new(fit.alpha[j * ni * ni + q], 0.0);
                }
                for (col, yf) in y_full.iter().enumerate() {
                    for i in 0..ni {
                        coef[(j, k_p + col * ni + i)] = c64::new(yf[j * ni + i], 0.0);
                    }
                }
            }
            for o in 0..g.n_out {
                let (l, q) = &state.factors[o0 + o];
                let dmax = q.len() / l.size();
                // Q_o y (rows × ncol, row-major), then L_o⁻ᵀ column by column.
                let mut t = vec![0.0; rows * ncol];
                matmul(
                    MatMut::from_row_major_slice_mut(&mut t, rows, ncol),
                    Accum::Replace,
                    MatRef::from_row_major_slice_with_stride(q, rows, d, dmax),
                    y_cols.as_ref(),
                    1.0,
                    Par::Seq,
                );
                for col in 0..ncol {
                    l.backward(&mut t[col..], rows, ncol);
                    for j in 0..rows {
                        coef[(j, k_b + o * ncol + col)] = c64::new(t[j * ncol + col], 0.0);
                    }
                }
            }
            let mut pv = Mat::<c64>::zeros(nf, k);
            matmul(
                pv.as_mut(),
                Accum::Replace,
                zmat.as_ref().subcols(0, width),
                coef.as_ref(),
                c64::new(1.0, 0.0),
                Par::Seq,
            );
            let mut gf = vec![vec![vec![c64::new(0.0, 0.0); ni]; nf]; g.n_out];
            let mut gz = gf.clone();
            let mut gx = [vec![c64::new(0.0, 0.0); ni], vec![c64::new(0.0, 0.0); ni]];
            for line in 0..nf {
                let ak = |i: usize, c: usize| pv[(line, i * ni + c)];
                for o in 0..g.n_out {
                    let w = g.w[o * nf + line];
                    if w == 0.0 {
                        continue;
                    }
                    let h = &g.h[(o * nf + line) * ni..(o * nf + line + 1) * ni];
                    gx.iter_mut().flatten().for_each(|v| *v = c64::new(0.0, 0.0));
                    for col in 0..ncol {
                        let (x, c) = (col / ni, col % ni);
                        let bz = pv[(line, k_b + o * ncol + col)];
                        let hp: c64 = (0..ni).map(|i| h[i] * pv[(line, k_p + col * ni + i)]).sum();
                        let qv = -(hp + bz) * w;
                        for (i, gi) in gx[x].iter_mut().enumerate() {
                            *gi += qv.conj() * ak(i, c) * w;
                        }
                    }
                    // f = |λ|/2π and ζ = −Re λ/|λ| to first order in (Re λ, Im λ).
                    for i in 0..ni {
                        gf[o][line][i] = (gx[0][i] * re + gx[1][i] * im) / (2.0 * PI * m);
                        gz[o][line][i] = (gx[0][i] * (-im * im) + gx[1][i] * (re * im)) / (m2 * m);
                    }
                }
            }
            freq.extend(gf);
            damping.extend(gz);
        }
        Ok(Sensitivity { freq, damping })
    }
}
