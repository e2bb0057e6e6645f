//! Poly-reference least-squares complex exponential (LSCE) in the time domain, a second estimator for
//! cross-checks on uniform frequency grids. The impulse responses h(t) = IDFT of the FRFs (lines 0…f_max,
//! Δt = 1/(2 f_max), so z = e^{λΔt} is the same as pLSCF's) obey Σ_j h_o(t + j) α_j = 0 with α_n = I for every
//! output o and time t; the normal matrix is built once at the highest order over one set of time samples,
//! and each order solves its leading block.

use crate::error::{Error, Result};
use crate::limits::check_alloc;
use crate::modal::data::{FrfSet, Group};
use crate::modal::linalg::lu_solve;
use crate::modal::plscf::{check_order_range, denominator_roots, Constraint, Diagram, OrderPoles};
use crate::modal::zmap::ZMap;
use faer::c64;
use rayon::prelude::*;
use realfft::RealFftPlanner;

/// LSCE diagram for orders `min_order..=max_order` from the FRFs of a one-group `data` on a uniform grid
/// f_k = (k₀ + k)·Δf (missing lines below f₀ are taken as zero). `skip` leading IRF samples are left out (the
/// t = 0 impulse of accelerance), and `n_samples` samples are used (0: half the IRF).
pub fn lsce(data: &FrfSet, max_order: usize, min_order: usize, skip: usize, n_samples: usize) -> Result<Diagram> {
    check_order_range(max_order, min_order)?;
    let [g] = data.groups.as_slice() else {
        return Err(Error::arg(
            "freq_hz",
            "LSCE needs one frequency grid shared by all outputs",
        ));
    };
    let (nf, ni, no) = (g.n_freq(), data.n_ref, g.n_out);
    let k0 = first_line(g)?;
    let lines = k0 + nf;
    let len = 2 * (lines - 1);
    let irf_half = len / 2;
    let used = if n_samples == 0 { irf_half } else { n_samples.min(len) };
    if skip >= used {
        return Err(Error::arg(
            "skip",
            format!("{skip} leaves none of the {used} IRF samples used (n_samples = {n_samples}, 0: half the IRF)"),
        ));
    }
    if used <= skip.saturating_add(max_order).saturating_add(1) {
        let name = if n_samples != 0 && n_samples < irf_half {
            "n_samples"
        } else {
            "max_order"
        };
        return Err(Error::arg(
            name,
            format!("order {max_order} needs more than the {used} − {skip} IRF samples left after skip = {skip}"),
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
    check_alloc(
        "max_order",
        ((max_order + 1) * ni) as f64 * ((max_order + 1) * ni) as f64,
        8,
    )?;
    let irf = impulse_responses(g, ni, k0, len);
    let gram = Gram::new(&irf, no, ni, max_order, skip..skip + rows_t);
    let map = ZMap::Sampled {
        dt: std::f64::consts::PI / g.omega[nf - 1],
    };
    let span = (g.omega[0], g.omega[nf - 1]);
    let mut orders: Vec<OrderPoles> = (min_order..=max_order)
        .rev()
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|n| order_poles(&gram, n, ni, map, span))
        .collect::<Result<_>>()?;
    orders.sort_by_key(|o| o.order);
    Ok(Diagram {
        dt: map.interval(),
        n_out: 0,
        n_ref: ni,
        orders,
        state: None,
    })
}

/// The index k₀ = f₀/Δf of the first line of a uniform grid of whole multiples of its spacing Δf.
fn first_line(g: &Group) -> Result<usize> {
    let dw = g.omega[1] - g.omega[0];
    let uniform = g.omega.windows(2).all(|w| ((w[1] - w[0]) - dw).abs() <= 1e-6 * dw);
    let k0 = g.omega[0] / dw;
    if !uniform || (k0 - k0.round()).abs() > 1e-6 {
        return Err(Error::arg(
            "freq_hz",
            "LSCE needs a uniform grid of whole multiples of the line spacing",
        ));
    }
    Ok(k0.round() as usize)
}

/// Impulse responses h_oi(t), `[output·n_ref + reference][t]`, t = 0…len − 1: the inverse real FFT of lines
/// 0…len/2 with the group's lines placed from `k0` (zero below; the DC and Nyquist lines taken real).
fn impulse_responses(g: &Group, ni: usize, k0: usize, len: usize) -> Vec<Vec<f64>> {
    let (nf, lines) = (g.n_freq(), len / 2 + 1);
    let c2r = RealFftPlanner::<f64>::new().plan_fft_inverse(len);
    (0..g.n_out * ni)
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
        .collect()
}

/// G[(j,i),(j′,i′)] = Σ_o Σ_t h_oi(t + j) h_oi′(t + j′), j, j′ = 0…max_order, over the time samples `t`; the
/// upper triangle is stored, d = (max_order + 1)·n_ref.
struct Gram {
    d: usize,
    upper: Vec<f64>,
}

impl Gram {
    fn new(irf: &[Vec<f64>], no: usize, ni: usize, max_order: usize, t: std::ops::Range<usize>) -> Self {
        let d = (max_order + 1) * ni;
        let upper = (0..d * d)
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
                        t.clone().map(|t| x[t + j] * y[t + jp]).sum::<f64>()
                    })
                    .sum()
            })
            .collect();
        Gram { d, upper }
    }

    fn at(&self, a: usize, b: usize) -> f64 {
        if b >= a {
            self.upper[a * self.d + b]
        } else {
            self.upper[b * self.d + a]
        }
    }
}

/// The poles of order n: solve the leading block of the Gram matrix for α_0…α_{n−1} with α_n = I (an order
/// whose system is singular has no poles), then the physical roots of the denominator.
fn order_poles(gram: &Gram, n: usize, ni: usize, map: ZMap, span: (f64, f64)) -> Result<OrderPoles> {
    let nn = n * ni;
    let a: Vec<f64> = (0..nn * nn).map(|k| gram.at(k / nn, k % nn)).collect();
    let mut x: Vec<f64> = (0..nn * ni).map(|k| -gram.at(k / ni, nn + k % ni)).collect();
    let mut out = OrderPoles {
        order: n,
        poles: Vec::new(),
        shapes: Vec::new(),
        participation: Vec::new(),
    };
    if lu_solve(&a, nn, &mut x, ni).is_err() || x.iter().any(|v| !v.is_finite()) {
        return Ok(out);
    }
    let mut alpha = x;
    alpha.extend((0..ni * ni).map(|k| if k / ni == k % ni { 1.0 } else { 0.0 }));
    for r in denominator_roots(&alpha, n, ni, Constraint::An, map, span)? {
        out.poles.push(r.lam);
        out.participation.extend(r.v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT: f64 = 1e-3;
    const N: usize = 1024;

    /// Two modes, 80 Hz at 2 % and 210 Hz at 1 % damping, as λ (rad/s).
    fn truth() -> [c64; 2] {
        [(80.0, 0.02), (210.0, 0.01)].map(|(f, z): (f64, f64)| {
            let w = 2.0 * PI * f;
            c64::new(-z * w, w * (1.0 - z * z).sqrt())
        })
    }

    /// The lines 0…N/2 of the DFT of h_o(n) = Σ_r A_or z_r^n + c.c., n = 0…N − 1, z = e^{λΔt}: the inverse
    /// transform LSCE takes gives back exactly a sum of damped sinusoids, with no leakage or aliasing.
    fn exact_irf_set(residues: &[[c64; 2]], n_ref: usize) -> FrfSet {
        let lam = truth();
        let n_out = residues.len() / n_ref;
        let lines = N / 2 + 1;
        let mut frf = vec![c64::new(0.0, 0.0); n_out * n_ref * lines];
        for (row, a) in residues.iter().enumerate() {
            for k in 0..lines {
                let w = c64::from_polar(1.0, -2.0 * PI * k as f64 / N as f64);
                // Σ_n (z w)^n = (1 − (z w)^N) / (1 − z w), for z and z*.
                let mut v = c64::new(0.0, 0.0);
                for (r, l) in lam.iter().enumerate() {
                    for (ar, zr) in [(a[r], (l * DT).exp()), (a[r].conj(), (l.conj() * DT).exp())] {
                        let q = zr * w;
                        v += ar * (c64::new(1.0, 0.0) - q.powu(N as u32)) / (c64::new(1.0, 0.0) - q);
                    }
                }
                frf[row * lines + k] = v;
            }
        }
        let df = 1.0 / (N as f64 * DT);
        let f: Vec<f64> = (0..lines).map(|k| k as f64 * df).collect();
        let mut set = FrfSet::new(n_ref).unwrap();
        set.push(&f, &frf, n_out, None).unwrap();
        set
    }

    fn nearest(poles: &[c64], p: c64) -> f64 {
        poles
            .iter()
            .map(|q| (q - p).norm() / p.norm())
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn recovers_the_poles_of_a_sum_of_damped_sinusoids() {
        // Three outputs, one reference: the scalar model needs order 4 (two modes and their conjugates).
        let residues = [
            [c64::new(1.0, 0.3), c64::new(-0.4, 0.8)],
            [c64::new(0.5, -0.2), c64::new(1.2, 0.1)],
            [c64::new(-0.7, 0.0), c64::new(0.3, -0.6)],
        ];
        let set = exact_irf_set(&residues, 1);
        let d = lsce(&set, 10, 4, 1, 0).unwrap();
        assert_eq!(
            d.orders.iter().map(|o| o.order).collect::<Vec<_>>(),
            (4..=10).collect::<Vec<_>>()
        );
        assert!((d.dt - DT).abs() < 1e-15, "z = e^(λΔt) with Δt = 1/(2 f_max)");
        let o4 = &d.orders[0];
        assert_eq!(o4.poles.len(), 2, "{:?}", o4.poles);
        for (got, want) in o4.poles.iter().zip(truth()) {
            assert!((got - want).norm() < 1e-8 * want.norm(), "{got} vs {want}");
        }
        // Higher orders keep the true poles (the extra roots fit nothing in exact data).
        for o in &d.orders {
            for p in truth() {
                assert!(nearest(&o.poles, p) < 1e-7, "order {}: {p} missed", o.order);
            }
        }
    }

    #[test]
    fn two_references_need_half_the_order_and_give_the_participation() {
        // Output o, reference i: A_oir = φ_or·L_ir with participation L_r = (1, l_r).
        let phi = [[1.0, 0.4], [-0.6, 1.0]];
        let l = [c64::new(0.5, 0.2), c64::new(-1.5, 0.0)];
        let residues: Vec<[c64; 2]> = (0..2)
            .flat_map(|o| (0..2).map(move |i| (o, i)))
            .map(|(o, i)| [0, 1].map(|r| phi[o][r] * if i == 0 { c64::new(1.0, 0.0) } else { l[r] }))
            .collect();
        let set = exact_irf_set(&residues, 2);
        let d = lsce(&set, 2, 2, 1, 0).unwrap();
        let o2 = &d.orders[0];
        assert_eq!(o2.poles.len(), 2);
        for (r, (got, want)) in o2.poles.iter().zip(truth()).enumerate() {
            assert!((got - want).norm() < 1e-8 * want.norm(), "{got} vs {want}");
            // The left null vector of A(z_r) is parallel to the participation (1, l_r) (up to scale).
            let v = &o2.participation[2 * r..2 * r + 2];
            assert!((v[1] / v[0] - l[r]).norm() < 1e-6, "mode {r}: {:?} vs {}", v, l[r]);
        }
    }

    #[test]
    fn grids_and_orders_it_cannot_use_are_refused() {
        let residues = [[c64::new(1.0, 0.0), c64::new(0.0, 1.0)]];
        let set = exact_irf_set(&residues, 1);
        let msg = |r: Result<Diagram>| r.unwrap_err().to_string();
        assert!(msg(lsce(&set, 0, 1, 1, 0)).starts_with("max_order: "));
        assert!(msg(lsce(&set, 4, 5, 1, 0)).starts_with("min_order: "));
        assert!(msg(lsce(&set, 600, 1, 1, 0)).starts_with("max_order: "));
        assert!(msg(lsce(&set, 8, 1, 1, 9)).starts_with("n_samples: "));
        assert!(msg(lsce(&set, 8, 1, 600, 0)).starts_with("skip: "));
        let mut uneven = FrfSet::new(1).unwrap();
        uneven
            .push(&[0.0, 1.0, 2.5, 3.0], &[c64::new(1.0, 0.0); 4], 1, None)
            .unwrap();
        assert!(msg(lsce(&uneven, 1, 1, 0, 0)).starts_with("freq_hz: "));
        let mut offset = FrfSet::new(1).unwrap();
        offset
            .push(&[0.5, 1.5, 2.5, 3.5], &[c64::new(1.0, 0.0); 4], 1, None)
            .unwrap();
        assert!(msg(lsce(&offset, 1, 1, 0, 0)).starts_with("freq_hz: "));
        let mut two = set.clone();
        two.push(&[1.0, 2.0, 3.0], &[c64::new(1.0, 0.0); 3], 1, None).unwrap();
        assert!(msg(lsce(&two, 4, 1, 1, 0)).starts_with("freq_hz: "));
    }
}
