//! Poly-reference least-squares complex frequency-domain estimator (pLSCF, "PolyMAX") on any frequency grid.
//!
//! Right matrix-fraction model with real coefficients in z on the unit circle, H_o(ω) = B_o(z) A(z)⁻¹, with the
//! bilinear map z = (1 + jωT/2)/(1 − jωT/2), T = 2/(ω_min + (ω_max − ω_min)/4) (see `zmap` for why not
//! z = e^{jωΔt}; order functions keep that sampled map):
//! B_o = Σ_{j≤n_b} z^j β_{o,j} (1 × n_ref), A = Σ_{j≤n} z^j α_j (n_ref × n_ref). Eliminating the numerators of
//! the linearised weighted error w·(B_o − H_o A) leaves the reduced normal equations M α = 0 with
//! M = Σ_o (T_o − S_oᵀ R_o⁻¹ S_o). As |z| = 1 every block of R, S and T depends only on j′ − j, so they are
//! filled from moments Σ_k w_k² z_k^d (·) computed once at the highest order; each lower order uses leading
//! blocks. With R_o = L_o L_oᵀ, Q_o = L_o⁻¹ S_o is also computed once, and Σ_o S_oᵀ R_o⁻¹ S_o at order n is
//! the sum over the first n_b + 1 rows of the Q_o: one sweep over the rows gives every order.

use crate::error::{Error, Result};
use crate::limits::check_alloc;
use crate::modal::data::FrfSet;
use crate::modal::linalg::{lu_solve, null_vector, SkipCholesky};
use crate::modal::moments::Moments;
use crate::modal::roots::{companion_roots, roots};
use crate::modal::zmap::{Mapping, ZMap};
use crate::named::Named;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;
use std::sync::Arc;

/// Which denominator coefficient is fixed to the identity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Constraint {
    /// α₀ = I (the default: fewer spurious stable poles on noisy data).
    A0,
    /// α_n = I.
    An,
}

impl Named for Constraint {
    const NAMES: &'static [(&'static str, Self)] = &[("a0", Constraint::A0), ("an", Constraint::An)];
}

/// Settings of one stabilization diagram.
#[derive(Debug, Clone, Copy)]
pub struct PlscfOptions {
    /// Highest model order n (degree of A).
    pub max_order: usize,
    /// Lowest model order computed.
    pub min_order: usize,
    pub constraint: Constraint,
    /// Numerator degree n_b = n + `extra_numerator` (e.g. 2 to keep an ω² factor in the data).
    pub extra_numerator: usize,
    /// Map of the frequency axis onto the unit circle (see `zmap`).
    pub mapping: Mapping,
}

/// Poles of one model order with Im λ > 0, Re λ < 0 and |λ| inside the data's span, by ascending frequency.
#[derive(Debug, Clone)]
pub struct OrderPoles {
    pub order: usize,
    /// λ, rad/s.
    pub poles: Vec<c64>,
    /// Mode shape estimates B_o(z_r) u_r, `[pole][output]`, scaled so the largest component is 1.
    pub shapes: Vec<c64>,
    /// Participation factors (left null vectors of A(z_r)), `[pole][reference]`, largest component 1.
    pub participation: Vec<c64>,
}

/// Every order of a diagram.
#[derive(Debug, Clone)]
pub struct Diagram {
    /// Interval of the map between frequency and z, s: Δt of z = e^{sΔt} (LSCE), T of the bilinear map (pLSCF).
    pub dt: f64,
    pub n_out: usize,
    pub n_ref: usize,
    pub orders: Vec<OrderPoles>,
    /// What a pLSCF diagram keeps for the covariance of its poles (`uncertainty`); None for LSCE.
    pub(crate) state: Option<Arc<Fitted>>,
}

impl Diagram {
    /// The same diagram with only its orders ≤ `max_order` (the fit state is shared).
    pub fn truncated(&self, max_order: usize) -> Diagram {
        Diagram {
            orders: self
                .orders
                .iter()
                .take_while(|o| o.order <= max_order)
                .cloned()
                .collect(),
            state: self.state.clone(),
            ..*self
        }
    }

    /// The span (lowest, highest line, rad/s) of the data behind each output, when the diagram keeps its data.
    pub(crate) fn output_spans(&self) -> Option<Vec<(f64, f64)>> {
        let data = &self.state.as_ref()?.data;
        let spans: Vec<(f64, f64)> = data
            .groups
            .iter()
            .flat_map(|g| std::iter::repeat((g.omega[0], g.omega[g.n_freq() - 1])).take(g.n_out))
            .collect();
        (spans.len() == self.n_out).then_some(spans)
    }
}

/// The data, the map and every order's fit of a pLSCF diagram.
#[derive(Debug)]
pub(crate) struct Fitted {
    pub data: FrfSet,
    pub map: ZMap,
    pub constraint: Constraint,
    /// Extra numerator degrees (`PlscfOptions::extra_numerator`).
    pub extra: usize,
    /// Per output, R_o = L_o L_oᵀ and Q_o = L_o⁻¹ S_o at the highest order (see `numerator_factors`).
    pub factors: Vec<(SkipCholesky, Vec<f64>)>,
    /// Per order of the diagram (same index): the reduced normal matrix and the fit.
    pub orders: Vec<OrderFit>,
}

/// One order's reduced normal matrix M ((n + 1)·n_ref square, row-major) and its fit (None if M was singular).
#[derive(Debug)]
pub(crate) struct OrderFit {
    pub n: usize,
    pub m: Vec<f64>,
    pub fit: Option<Fit>,
}

/// max_order ≥ 1 and min_order in 1..=max_order (the orders of a diagram).
pub(crate) fn check_order_range(max_order: usize, min_order: usize) -> Result<()> {
    if max_order == 0 {
        return Err(Error::arg("max_order", "must be >= 1"));
    }
    if min_order == 0 || min_order > max_order {
        return Err(Error::arg(
            "min_order",
            format!("must be in 1..=max_order ({max_order}), got {min_order}"),
        ));
    }
    Ok(())
}

/// Check the options and the size of the problem; the map of the data's span onto the circle.
fn prepare(data: &FrfSet, opts: &PlscfOptions) -> Result<ZMap> {
    check_order_range(opts.max_order, opts.min_order)?;
    if data.groups.is_empty() {
        return Err(Error::arg("frf", "is empty"));
    }
    if data.all_weights_zero() {
        return Err(Error::arg("weights", "are all zero"));
    }
    // Each column of α is its own least-squares problem: 2 real equations per line and output, against
    // (n_b + 1) numerator coefficients per output and n·n_ref free denominator coefficients.
    // Counted in f64: a max_order near 2^64 must not wrap around.
    let (n, ni, no) = (opts.max_order as f64, data.n_ref as f64, data.n_out() as f64);
    let nb = n + opts.extra_numerator as f64;
    let equations: f64 = data
        .groups
        .iter()
        .map(|g| 2.0 * g.n_freq() as f64 * g.n_out as f64)
        .sum();
    let unknowns = no * (nb + 1.0) + n * ni;
    if unknowns > equations {
        return Err(Error::arg(
            "max_order",
            format!("{} needs {unknowns:.0} unknowns per reference but the data give only {equations:.0} equations; lower max_order or add lines", opts.max_order),
        ));
    }
    // What is held at once: T and P, (d × d) at d = (n + 1)·n_ref; the numerator factors Q_o, (n_b + 1) × d per
    // output; the reduced normal matrices of every order, Σ (k + 1)² n_ref² over k = min_order…n.
    let d = (n + 1.0) * ni;
    let lo = opts.min_order as f64;
    let reduced = ni * ni * ((n + 1.0) * (n + 2.0) * (2.0 * n + 3.0) - lo * (lo + 1.0) * (2.0 * lo + 1.0)) / 6.0;
    for size in [d * d, no * (nb + 1.0) * d, reduced] {
        check_alloc("max_order", size, 8)?;
    }
    Ok(ZMap::for_span(opts.mapping, data.span()))
}

/// Stabilization diagram: the poles of every order `min_order..=max_order`, computed in parallel over orders.
pub fn plscf(data: &FrfSet, opts: &PlscfOptions) -> Result<Diagram> {
    let map = prepare(data, opts)?;
    let (n_max, ni, no) = (opts.max_order, data.n_ref, data.n_out());
    let e = opts.extra_numerator;
    let mom = Moments::new(data, n_max + e, n_max, map);
    let factors = numerator_factors(&mom, no, ni, n_max);
    let reduced = reduced_normal_equations(&factors, &t_matrix(&mom, ni, n_max), ni, n_max, e, opts.min_order);

    // Denominators and numerators of every order (independent LU solves), then the roots order by order.
    let fits: Vec<(usize, Option<Fit>)> = reduced
        .par_iter()
        .map(|(n, m)| (*n, fit_order(*n, m, &factors, ni, e, opts.constraint)))
        .collect();
    let raw = warm_started_roots(&fits, ni, opts.constraint)?;
    let orders: Vec<OrderPoles> = fits
        .par_iter()
        .zip(raw)
        .map(|((n, fit), x)| match (fit, x) {
            (Some(fit), Some(x)) => {
                let found = physical_roots(&fit.alpha, *n, ni, opts.constraint, map, data.span(), x);
                order_poles(*n, fit, found, ni, e)
            }
            _ => OrderPoles {
                order: *n,
                poles: Vec::new(),
                shapes: Vec::new(),
                participation: Vec::new(),
            },
        })
        .collect();
    let state = Fitted {
        data: data.clone(),
        map,
        constraint: opts.constraint,
        extra: e,
        factors,
        orders: reduced
            .into_iter()
            .zip(fits)
            .map(|((n, m), (_, fit))| OrderFit { n, m, fit })
            .collect(),
    };
    Ok(Diagram {
        dt: map.interval(),
        n_out: no,
        n_ref: ni,
        orders,
        state: Some(Arc::new(state)),
    })
}

/// Per output: R_o = L_o L_oᵀ and Q_o = L_o⁻¹ S_o at the highest order `n_max`, Q_o (n_b + 1) × dmax row-major
/// with dmax = (n_max + 1)·n_ref columns, S_o[j, (j′, i)] = −s_o(j′ − j)_i.
fn numerator_factors(mom: &Moments, no: usize, ni: usize, n_max: usize) -> Vec<(SkipCholesky, Vec<f64>)> {
    let dmax = (n_max + 1) * ni;
    (0..no)
        .into_par_iter()
        .map(|o| {
            let m = mom.nb + 1;
            let rm: Vec<f64> = (0..m * m).map(|k| mom.r[o][(k / m).abs_diff(k % m)]).collect();
            let l = SkipCholesky::new(&rm, m);
            let mut q = vec![0.0; m * dmax];
            for j in 0..m {
                for jp in 0..=n_max {
                    let d = jp as isize - j as isize + mom.nb as isize;
                    for i in 0..ni {
                        q[j * dmax + jp * ni + i] = -mom.s[o][d as usize * ni + i];
                    }
                }
            }
            for c in 0..dmax {
                l.forward(&mut q[c..], m, dmax);
            }
            (l, q)
        })
        .collect()
}

/// T at the highest order `n_max`, row-major dmax × dmax: T[(j,i),(j′,i′)] = Re t(j′−j)[i,i′], t(−d) = t(d)ᴴ.
fn t_matrix(mom: &Moments, ni: usize, n_max: usize) -> Vec<f64> {
    let dmax = (n_max + 1) * ni;
    let mut tm = vec![0.0; dmax * dmax];
    for a in 0..dmax {
        for b in 0..dmax {
            let (j, i, jp, ip) = (a / ni, a % ni, b / ni, b % ni);
            tm[a * dmax + b] = if jp >= j {
                mom.t[(jp - j) * ni * ni + i * ni + ip]
            } else {
                mom.t[(j - jp) * ni * ni + ip * ni + i]
            };
        }
    }
    tm
}

/// The reduced normal matrices M = T − Σ_o Q_oᵀQ_o (leading (n + 1)·n_ref block) of every order n from
/// `min_order` to `n_max`, row-major, from the factors and T (`tm`) of the highest order. One sweep over the numerator rows accumulates P = Σ_o qᵀq; order n
/// needs rows 0…n+e. Each row adds the rank-n_out update WᵀW, W the outputs' rows (a small matrix product).
fn reduced_normal_equations(
    factors: &[(SkipCholesky, Vec<f64>)],
    tm: &[f64],
    ni: usize,
    n_max: usize,
    e: usize,
    min_order: usize,
) -> Vec<(usize, Vec<f64>)> {
    let (no, dmax) = (factors.len(), (n_max + 1) * ni);
    let mut p = Mat::<f64>::zeros(dmax, dmax);
    let mut w = Mat::<f64>::zeros(no, dmax);
    let mut rows_in = 0;
    let mut reduced: Vec<(usize, Vec<f64>)> = Vec::with_capacity(n_max + 1 - min_order);
    for n in 1..=n_max {
        while rows_in <= n + e {
            for (o, (_, q)) in factors.iter().enumerate() {
                for (a, v) in q[rows_in * dmax..(rows_in + 1) * dmax].iter().enumerate() {
                    w[(o, a)] = *v;
                }
            }
            matmul(p.as_mut(), Accum::Add, w.transpose(), w.as_ref(), 1.0, Par::Seq);
            rows_in += 1;
        }
        if n >= min_order {
            let d = (n + 1) * ni;
            let mut m = vec![0.0; d * d];
            for a in 0..d {
                for b in 0..d {
                    m[a * d + b] = tm[a * dmax + b] - p[(a, b)];
                }
            }
            reduced.push((n, m));
        }
    }
    reduced
}

/// Runs of warm-started root searches: a fixed number, so that the roots (each polished from its run's previous
/// order) do not depend on the number of threads.
const ROOT_RUNS: usize = 2;

/// The roots of every fitted order's denominator (None where the fit failed), each warm-started from the order
/// below: the orders are cut into `ROOT_RUNS` runs of equal Σ (n·n_ref)² cost, searched in parallel.
fn warm_started_roots(
    fits: &[(usize, Option<Fit>)],
    ni: usize,
    constraint: Constraint,
) -> Result<Vec<Option<Vec<c64>>>> {
    let runs = runs_of_equal_cost(fits, ROOT_RUNS);
    Ok(runs
        .into_par_iter()
        .map(|run| {
            let mut prev: Option<Vec<c64>> = None;
            run.iter()
                .map(|(n, fit)| {
                    let Some(fit) = fit else {
                        prev = None;
                        return Ok(None);
                    };
                    let c = monic(&fit.alpha, *n, ni, constraint);
                    let x = roots(&c, *n, ni, prev.as_deref())?;
                    prev = Some(x.clone());
                    Ok(Some(x))
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect())
}

/// Denominator α (`(n + 1)·n_ref × n_ref` row-major, blocks α_0…α_n) and numerators β_o (`(n_b + 1) × n_ref`
/// per output) of one model order.
#[derive(Debug)]
pub(crate) struct Fit {
    pub alpha: Vec<f64>,
    pub betas: Vec<Vec<f64>>,
}

/// At most `n_runs` contiguous runs of `fits` (ascending orders) of about equal Σ (n·n_ref)² (the cost of a
/// warm-started root search); a run starts cold.
fn runs_of_equal_cost<T>(fits: &[(usize, T)], n_runs: usize) -> Vec<&[(usize, T)]> {
    let cost = |k: usize| (fits[k].0 as f64).powi(2);
    let total: f64 = (0..fits.len()).map(cost).sum();
    let per = total / n_runs.max(1) as f64;
    let (mut runs, mut start, mut acc) = (Vec::new(), 0, 0.0);
    for k in 0..fits.len() {
        acc += cost(k);
        if acc >= per * (runs.len() + 1) as f64 && runs.len() + 1 < n_runs {
            runs.push(&fits[start..=k]);
            start = k + 1;
        }
    }
    runs.push(&fits[start..]);
    runs
}

/// The rows of α ((n + 1)·n_ref, blocks α_0…α_n) that are free and the n_ref rows fixed to the identity.
pub(crate) fn free_and_fixed(
    constraint: Constraint,
    n: usize,
    ni: usize,
) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
    let (nn, d) = (n * ni, (n + 1) * ni);
    match constraint {
        Constraint::A0 => (ni..d, 0..ni),
        Constraint::An => (0..nn, nn..d),
    }
}

/// Solve the reduced normal equations `m` of order `n` for α, then the numerators; None if singular.
fn fit_order(
    n: usize,
    m: &[f64],
    factors: &[(SkipCholesky, Vec<f64>)],
    ni: usize,
    e: usize,
    constraint: Constraint,
) -> Option<Fit> {
    let d = (n + 1) * ni;
    // Columns of every Q_o: (highest order + 1)·n_ref.
    let dmax = factors.first().map_or(d, |(l, q)| q.len() / l.size());
    let nn = n * ni;
    // α (d × ni, row-major): the fixed block is I, the free block solves M_ff X = −M_fc.
    let (free, fixed) = free_and_fixed(constraint, n, ni);
    let mff: Vec<f64> = free
        .clone()
        .flat_map(|a| free.clone().map(move |b| m[a * d + b]))
        .collect();
    let mut x: Vec<f64> = free
        .clone()
        .flat_map(|a| fixed.clone().map(move |b| -m[a * d + b]))
        .collect();
    // M_ff is symmetric but, inside a narrow band, so ill-conditioned that a Cholesky pivot can round to ≤ 0:
    // LU with partial pivoting stays backward stable. A singular system leaves the order without poles.
    if lu_solve(&mff, nn, &mut x, ni).is_err() || x.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut alpha = vec![0.0; d * ni];
    for (k, a) in free.clone().enumerate() {
        alpha[a * ni..(a + 1) * ni].copy_from_slice(&x[k * ni..(k + 1) * ni]);
    }
    for (k, a) in fixed.clone().enumerate() {
        alpha[a * ni + k] = 1.0;
    }

    // β_o = −L_o⁻ᵀ (Q_o α) on the first n_b + 1 rows: (n_b + 1) × ni per output.
    let rows = n + e + 1;
    let alpha_mat = MatRef::from_row_major_slice(&alpha, d, ni);
    let betas: Vec<Vec<f64>> = factors
        .iter()
        .map(|(l, q)| {
            let mut y = vec![0.0; rows * ni];
            let qv = MatRef::from_row_major_slice_with_stride(q, rows, d, dmax);
            let yv = MatMut::from_row_major_slice_mut(&mut y, rows, ni);
            matmul(yv, Accum::Replace, qv, alpha_mat, -1.0, Par::Seq);
            for c in 0..ni {
                l.backward(&mut y[c..], rows, ni);
            }
            y
        })
        .collect();
    Some(Fit { alpha, betas })
}

/// Poles, shapes B_o(z_r) u_r and participation of one order from its physical roots.
fn order_poles(n: usize, fit: &Fit, roots: Vec<Root>, ni: usize, e: usize) -> OrderPoles {
    let rows = n + e + 1;
    let no = fit.betas.len();
    let mut out = OrderPoles {
        order: n,
        poles: Vec::new(),
        shapes: Vec::new(),
        participation: Vec::new(),
    };
    for Root { lam, z, u, v } in roots {
        let mut shape = Vec::with_capacity(no);
        for beta in &fit.betas {
            let mut bz = vec![c64::new(0.0, 0.0); ni];
            let mut zj = c64::new(1.0, 0.0);
            for j in 0..rows {
                for c in 0..ni {
                    bz[c] += zj * beta[j * ni + c];
                }
                zj *= z;
            }
            shape.push(bz.iter().zip(&u).map(|(b, uu)| b * uu).sum::<c64>());
        }
        out.poles.push(lam);
        out.shapes.extend(unit_max(shape));
        out.participation.extend(unit_max(v));
    }
    out
}

/// A pole of the model with A(z_r)'s right (u) and left (v) null vectors.
pub(crate) struct Root {
    pub lam: c64,
    pub z: c64,
    pub u: Vec<c64>,
    pub v: Vec<c64>,
}

/// The monic matrix polynomial whose roots x are the model's poles: in x = 1/z for α₀ = I (coefficient of x^m
/// is α_{n−m}), in x = z for α_n = I; its blocks C_0…C_{n−1}, row-major.
fn monic(alpha: &[f64], n: usize, ni: usize, constraint: Constraint) -> Vec<f64> {
    let k2 = ni * ni;
    (0..n)
        .flat_map(|m| {
            let src = match constraint {
                Constraint::A0 => n - m,
                Constraint::An => m,
            };
            alpha[src * k2..(src + 1) * k2].iter().copied()
        })
        .collect()
}

/// Roots of det A(z) = 0 for the denominator α (`(n + 1)·ni × ni` row-major, blocks α_0…α_n) that are
/// physical poles: Im λ > 0, Re λ < 0, |λ| in `span` (rad/s); by ascending |λ|. From the block companion.
pub(crate) fn denominator_roots(
    alpha: &[f64],
    n: usize,
    ni: usize,
    constraint: Constraint,
    map: ZMap,
    span: (f64, f64),
) -> Result<Vec<Root>> {
    let x = companion_roots(&monic(alpha, n, ni, constraint), n, ni)?;
    Ok(physical_roots(alpha, n, ni, constraint, map, span, x))
}

/// The physical poles among the roots `x` of `monic(alpha)`, with the null vectors of A(z_r).
fn physical_roots(
    alpha: &[f64],
    n: usize,
    ni: usize,
    constraint: Constraint,
    map: ZMap,
    span: (f64, f64),
    x: Vec<c64>,
) -> Vec<Root> {
    let mut roots = Vec::new();
    for ev in x {
        let z = match constraint {
            Constraint::A0 if ev.norm() > 0.0 => ev.inv(),
            Constraint::A0 => continue,
            Constraint::An => ev,
        };
        if !(z.re.is_finite() && z.im.is_finite()) {
            continue;
        }
        let Some(lam) = map.pole(z) else {
            continue;
        };
        let w = lam.norm();
        if !(lam.im > 0.0 && lam.re < 0.0 && w >= span.0 * (1.0 - 1e-12) && w <= span.1 * (1.0 + 1e-12)) {
            continue;
        }
        // A(z_r) = Σ_j α_j z_r^j.
        let mut a = vec![c64::new(0.0, 0.0); ni * ni];
        let mut zj = c64::new(1.0, 0.0);
        for j in 0..=n {
            for k in 0..ni * ni {
                a[k] += zj * alpha[(j * ni + k / ni) * ni + k % ni];
            }
            zj *= z;
        }
        let u = null_vector(&a, ni);
        let at: Vec<c64> = (0..ni * ni).map(|k| a[(k % ni) * ni + k / ni]).collect();
        roots.push(Root {
            lam,
            z,
            u,
            v: null_vector(&at, ni),
        });
    }
    roots.sort_by(|a, b| a.lam.norm().total_cmp(&b.lam.norm()));
    roots
}

/// Scale so the component of largest modulus is 1 (a zero vector stays zero).
fn unit_max(v: Vec<c64>) -> Vec<c64> {
    let big = v
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(0.0, 0.0));
    if big.norm() == 0.0 {
        return v;
    }
    v.into_iter().map(|x| x / big).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Two modes, three outputs, one reference: receptance Σ A/(jω−λ) + c.c. on 0–500 Hz.
    fn case(constraint: Constraint) -> (Vec<c64>, Diagram) {
        let poles = [
            c64::new(-0.02 * 2.0 * PI * 80.0, 2.0 * PI * 80.0),
            c64::new(-0.04 * 2.0 * PI * 190.0, 2.0 * PI * 190.0),
        ];
        let shapes = [[1.0, -0.5, 0.8], [0.6, 0.9, -1.0]];
        let f: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.5).collect();
        let mut h = vec![c64::new(0.0, 0.0); 3 * f.len()];
        for o in 0..3 {
            for (k, fk) in f.iter().enumerate() {
                let jw = c64::new(0.0, 2.0 * PI * fk);
                for (r, p) in poles.iter().enumerate() {
                    let a = c64::new(0.0, -shapes[r][o] * shapes[r][0] / (2.0 * p.im));
                    h[o * f.len() + k] += a / (jw - p) + a.conj() / (jw - p.conj());
                }
            }
        }
        let mut set = FrfSet::new(1).unwrap();
        set.push(&f, &h, 3, None).unwrap();
        let opts = PlscfOptions {
            max_order: 24,
            min_order: 1,
            constraint,
            extra_numerator: 0,
            mapping: Mapping::Bilinear,
        };
        (poles.to_vec(), plscf(&set, &opts).unwrap())
    }

    #[test]
    fn finds_the_poles_of_a_synthetic_structure_with_either_constraint() {
        for c in [Constraint::A0, Constraint::An] {
            let (truth, d) = case(c);
            let last = d.orders.last().unwrap();
            assert_eq!(last.order, 24);
            for p in &truth {
                let best = last
                    .poles
                    .iter()
                    .map(|q| (q - p).norm() / p.norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-6, "{c:?}: {p} missed by {best}");
            }
            assert!(last.poles.iter().all(|q| q.re < 0.0 && q.im > 0.0));
        }
    }

    #[test]
    fn the_diagram_does_not_depend_on_the_number_of_threads() {
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| case(Constraint::A0).1)
        };
        let (one, three) = (on(1), on(3));
        for (a, b) in one.orders.iter().zip(&three.orders) {
            assert_eq!(a.order, b.order);
            assert_eq!(
                a.poles, b.poles,
                "order {}: poles differ between 1 and 3 threads",
                a.order
            );
            assert_eq!(
                a.shapes, b.shapes,
                "order {}: shapes differ between 1 and 3 threads",
                a.order
            );
        }
    }

    #[test]
    fn too_high_an_order_for_the_data_is_rejected() {
        let mut set = FrfSet::new(1).unwrap();
        set.push(&[1.0, 2.0, 3.0], &[c64::new(1.0, 0.0); 3], 1, None).unwrap();
        let opts = PlscfOptions {
            max_order: 5,
            min_order: 1,
            constraint: Constraint::A0,
            extra_numerator: 0,
            mapping: Mapping::Bilinear,
        };
        assert!(plscf(&set, &opts).unwrap_err().to_string().starts_with("max_order:"));
    }
}
