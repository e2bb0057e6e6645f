//! Poly-reference least-squares complex exponential (LSCE) in the time domain, a second estimator for
//! cross-checks on uniform frequency grids. The impulse responses h(t) = IDFT of the FRFs (lines 0…f_max,
//! Δt = 1/(2 f_max), so z = e^{λΔt} is the same as pLSCF's) obey Σ_j h_o(t + j) α_j = 0 with α_n = I for every
//! output o and time t; the normal matrix is built once at the highest order over one set of time samples,
//! and each order solves its leading block.

use crate::error::{Error, Result};
use crate::modal::data::FrfSet;
use crate::modal::linalg::lu_solve;
use crate::modal::plscf::{denominator_roots, Constraint, Diagram, OrderPoles};
use crate::modal::zmap::ZMap;
use faer::c64;
use rayon::prelude::*;
use realfft::RealFftPlanner;

/// LSCE diagram for orders `min_order..=max_order` from the FRFs of a one-group `data` on a uniform grid
/// f_k = (k₀ + k)·Δf (missing lines below f₀ are taken as zero). `skip` leading IRF samples are left out (the
/// t = 0 impulse of accelerance), and `n_samples` samples are used (0: half the IRF).
pub fn lsce(data: &FrfSet, max_order: usize, min_order: usize, skip: usize, n_samples: usize) -> Result<Diagram> {
    if max_order == 0 {
        return Err(Error::arg("max_order", "must be >= 1"));
    }
    if min_order == 0 || min_order > max_order {
        return Err(Error::arg(
            "min_order",
            format!("must be in 1..=max_order ({max_order}), got {min_order}"),
        ));
    }
    let [g] = data.groups.as_slice() else {
        return Err(Error::arg(
            "freq_hz",
            "LSCE needs one frequency grid shared by all outputs",
        ));
    };
    let (nf, ni, no) = (g.n_freq(), data.n_ref, g.n_out);
    let dw = g.omega[1] - g.omega[0];
    let uniform = g.omega.windows(2).all(|w| ((w[1] - w[0]) - dw).abs() <= 1e-6 * dw);
    let k0 = g.omega[0] / dw;
    if !uniform || (k0 - k0.round()).abs() > 1e-6 {
        return Err(Error::arg(
            "freq_hz",
            "LSCE needs a uniform grid of whole multiples of the line spacing",
        ));
    }
    let k0 = k0.round() as usize;
    let lines = k0 + nf;
    let len = 2 * (lines - 1);
    let irf_half = len / 2;
    let used = if n_samples == 0 { irf_half } else { n_samples.min(len) };
    if used <= skip + max_order + 1 {
        return Err(Error::arg(
            "max_order",
            format!("{max_order} needs more than {used} − {skip} IRF samples"),
        ));
    }
    let rows_t = used - skip - max_order;
    if no * rows_t < max_order * ni {
        return Err(Error::arg(
            "max_order",
            format!(
                "{max_order} needs {} unknowns per reference but the IRFs give {} equations",
                max_order * ni,
                no * rows_t
            ),
        ));
    }

    // Impulse responses, [output][reference][t].
    let c2r = RealFftPlanner::<f64>::new().plan_fft_inverse(len);
    let irf: Vec<Vec<f64>> = (0..no * ni)
        .into_par_iter()
        .map(|oi| {
            let (o, i) = (oi / ni, oi % ni);
            let mut spec = vec![c64::new(0.0, 0.0); lines];
            for k in 0..nf {
                spec[k0 + k] = g.h[(o * nf + k) * ni + i];
            }
            // A real sequence has real DC and Nyquist lines.
            spec[0].im = 0.0;
            spec[lines - 1].im = 0.0;
            let mut out = vec![0.0; len];
            c2r.process(&mut spec, &mut out).expect("buffer lengths match the plan");
            out
        })
        .collect();

    // G[(j,i),(j′,i′)] = Σ_o Σ_t h_oi(t + j) h_oi′(t + j′), j, j′ = 0…max_order, t = skip…skip + rows_t − 1.
    let d = (max_order + 1) * ni;
    let gram: Vec<f64> = (0..d * d)
        .into_par_iter()
        .map(|ab| {
            let (a, b) = (ab / d, ab % d);
            if b < a {
                return 0.0;
            }
            let (j, i, jp, ip) = (a / ni, a % ni, b / ni, b % ni);
            (0..no)
                .map(|o| {
                    let (x, y) = (&irf[o * ni + i], &irf[o * ni + ip]);
                    (skip..skip + rows_t).map(|t| x[t + j] * y[t + jp]).sum::<f64>()
                })
                .sum()
        })
        .collect();
    let gm = |a: usize, b: usize| {
        if b >= a {
            gram[a * d + b]
        } else {
            gram[b * d + a]
        }
    };

    let map = ZMap::Sampled {
        dt: std::f64::consts::PI / g.omega[nf - 1],
    };
    let span = (g.omega[0], g.omega[nf - 1]);
    let mut orders: Vec<OrderPoles> = (min_order..=max_order)
        .rev()
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|n| {
            let nn = n * ni;
            let a: Vec<f64> = (0..nn * nn).map(|k| gm(k / nn, k % nn)).collect();
            let mut x: Vec<f64> = (0..nn * ni).map(|k| -gm(k / ni, nn + k % ni)).collect();
            let empty = OrderPoles {
                order: n,
                poles: Vec::new(),
                shapes: Vec::new(),
                participation: Vec::new(),
            };
            if lu_solve(&a, nn, &mut x, ni).is_err() || x.iter().any(|v| !v.is_finite()) {
                return Ok(empty);
            }
            let mut alpha = x;
            alpha.extend((0..ni * ni).map(|k| if k / ni == k % ni { 1.0 } else { 0.0 }));
            let roots = denominator_roots(&alpha, n, ni, Constraint::An, map, span)?;
            let mut out = empty;
            for r in roots {
                out.poles.push(r.lam);
                out.participation.extend(r.v);
            }
            Ok(out)
        })
        .collect::<Result<_>>()?;
    orders.sort_by_key(|o| o.order);
    Ok(Diagram {
        dt: map.interval(),
        n_out: 0,
        n_ref: ni,
        orders,
    })
}
