//! Second-generation Vold–Kalman order tracking, joint over all orders.
//!
//! Data equation x(n) = Σ_k Re{c_k(n) e^{i2πo_kθ(n)}} + η(n); structural equation Δ²c_k = ε (each envelope is
//! locally linear). The least-squares solution minimises Σ_n η² + Σ_m r_m² Σ_k |Δ²c_k(m)|².
//!
//! Decimation first: the envelopes are carried on nodes every `D` samples and interpolated linearly between
//! them (D = 1 is the classic sample-rate filter). The envelopes are low-pass signals of bandwidth B, so D is
//! chosen with 20 nodes per 1/B, which changes nothing the filter passes while cutting memory and time by D.
//! With the unknowns interleaved per node (Re c₁, Im c₁, …, Re c_K, Im c_K), the normal equations are
//! symmetric positive definite and banded (half-bandwidth 4K): banded Cholesky, O(N·K³/D) time and
//! O(N·K²/D) memory, then iterative refinement (the condition number grows like r²). The matrix depends only
//! on the angle, so it is factored once for all channels.
//!
//! Bandwidth: r_m² = (√2 − 1)·D / (32 sin⁴(πB_mD/fs)) puts the −3 dB point (|H|² = ½) of the envelope's
//! low-pass response at B_m Hz, B_m either constant or proportional to the speed (a bandwidth in orders).

use crate::error::{check, Error, Result};
use crate::limits::check_alloc;
use crate::signal::angle::ShaftAngle;
use crate::signal::banded::SymBand;
use crate::signal::phasor::{frac, turns};
use crate::signal::tvdft::SampleAngles;
use ndarray::{Array3, ArrayView2};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Filter bandwidth: constant in Hz, or a number of orders (B = orders × shaft speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bandwidth {
    Hz(f64),
    Orders(f64),
}

impl Bandwidth {
    /// From the two optional keywords: exactly one must be given, finite and > 0.
    pub fn from_options(hz: Option<f64>, orders: Option<f64>) -> Result<Self> {
        match (hz, orders) {
            (Some(h), None) if h.is_finite() && h > 0.0 => Ok(Bandwidth::Hz(h)),
            (None, Some(o)) if o.is_finite() && o > 0.0 => Ok(Bandwidth::Orders(o)),
            (Some(h), None) => Err(Error::arg("bandwidth_hz", format!("must be finite and > 0, got {h}"))),
            (None, Some(o)) => Err(Error::arg(
                "bandwidth_orders",
                format!("must be finite and > 0, got {o}"),
            )),
            (Some(_), Some(_)) => Err(Error::arg(
                "bandwidth_hz",
                "give either bandwidth_hz or bandwidth_orders, not both",
            )),
            (None, None) => Err(Error::arg(
                "bandwidth_hz",
                "the Vold-Kalman filter needs a bandwidth: give bandwidth_hz or bandwidth_orders",
            )),
        }
    }

    fn hz(self, speed: f64) -> f64 {
        match self {
            Bandwidth::Hz(h) => h,
            Bandwidth::Orders(o) => o * speed,
        }
    }

    /// The keyword the bandwidth was given by.
    fn name(self) -> &'static str {
        match self {
            Bandwidth::Hz(_) => "bandwidth_hz",
            Bandwidth::Orders(_) => "bandwidth_orders",
        }
    }

    /// The bandwidth `b_max` Hz at the top speed must lie between what the `len` samples of the angle span at `fs`
    /// resolve and what samples at `fs` carry: below 1/(1000·span) the envelope is a constant and the structural
    /// equations swamp the data (the banded Cholesky fails); above 0.1·fs (B·D/fs with one sample per node) the
    /// node grid cannot carry the passband.
    fn check_range(self, b_max: f64, fs: f64, len: usize) -> Result<()> {
        let span_s = len as f64 / fs;
        if b_max > MAX_BD_OVER_FS * fs {
            return Err(Error::arg(
                self.name(),
                format!(
                    "gives {b_max:.4e} Hz at the top speed, above 0.1·fs = {} Hz (the envelopes would carry the \
                     signal itself)",
                    MAX_BD_OVER_FS * fs
                ),
            ));
        }
        if b_max * span_s < MIN_BANDWIDTH_SPANS {
            return Err(Error::arg(
                self.name(),
                format!(
                    "gives {b_max:.4e} Hz at the top speed, below 1/(1000 × the {span_s:.4e} s of x inside the \
                     angle span: {len} samples at fs = {fs} Hz) = {:.4e} Hz (the envelope would be a constant)",
                    MIN_BANDWIDTH_SPANS / span_s
                ),
            ));
        }
        Ok(())
    }
}

/// Nodes per 1/B in the automatic decimation.
const NODES_PER_BANDWIDTH: f64 = 20.0;
/// The largest admissible B·D/fs (beyond it the node grid cannot carry the passband).
const MAX_BD_OVER_FS: f64 = 0.1;
/// The smallest admissible B × the angle span, bandwidths × seconds.
const MIN_BANDWIDTH_SPANS: f64 = 1e-3;

/// Complex envelopes (peak convention) on the node grid: node m sits at sample n0 + m·d.
#[derive(Debug, Clone)]
pub struct Envelopes {
    pub n0: usize,
    pub len: usize,
    pub d: usize,
    /// (channels, orders, nodes).
    pub nodes: Array3<Complex64>,
}

impl Envelopes {
    /// Envelope at fractional sample positions `pos` (absolute sample index units); NaN outside the span.
    pub fn at_positions(&self, pos: &[f64]) -> Array3<Complex64> {
        let (nc, no, nm) = self.nodes.dim();
        let nan = Complex64::new(f64::NAN, f64::NAN);
        let mut out = Array3::from_elem((nc, no, pos.len()), nan);
        let (lo, hi) = (self.n0 as f64, (self.n0 + self.len - 1) as f64);
        for (i, &p) in pos.iter().enumerate() {
            if !(p >= lo && p <= hi) {
                continue;
            }
            let s = (p - lo) / self.d as f64;
            let m = (s.floor() as usize).min(nm - 2);
            let a = s - m as f64;
            for c in 0..nc {
                for k in 0..no {
                    out[[c, k, i]] = self.nodes[[c, k, m]] * (1.0 - a) + self.nodes[[c, k, m + 1]] * a;
                }
            }
        }
        out
    }

    /// Envelope at every sample 0..n_samples of the record (NaN outside the angle span): (channels, orders, n).
    pub fn at_samples(&self, n_samples: usize) -> Array3<Complex64> {
        let pos: Vec<f64> = (0..n_samples).map(|n| n as f64).collect();
        self.at_positions(&pos)
    }
}

/// The node grid: `nm` nodes every `d` samples over the `len` samples of the angle span, with `k2` = 2 × (number
/// of orders) real unknowns per node.
#[derive(Debug, Clone, Copy)]
struct Grid {
    d: usize,
    len: usize,
    nm: usize,
    k2: usize,
}

impl Grid {
    /// Nodes every `decimation` samples (None: 20 per 1/B at the largest bandwidth `b_max` Hz), at most half
    /// the span apart.
    fn new(decimation: Option<usize>, fs: f64, b_max: f64, len: usize, n_orders: usize) -> Result<Self> {
        let d = match decimation {
            None => ((fs / (NODES_PER_BANDWIDTH * b_max)).floor() as usize).clamp(1, ((len - 1) / 2).max(1)),
            Some(0) => return Err(Error::arg("decimation", "must be >= 1")),
            Some(d) => {
                if b_max * d as f64 / fs > MAX_BD_OVER_FS {
                    return Err(Error::arg(
                        "decimation",
                        format!(
                            "{d} samples per node is too coarse for a {b_max:.3} Hz bandwidth at {fs} Hz (need <= {})",
                            (MAX_BD_OVER_FS * fs / b_max).floor()
                        ),
                    ));
                }
                d.min(((len - 1) / 2).max(1))
            }
        };
        let g = Grid {
            d,
            len,
            nm: (len - 1).div_ceil(d) + 1,
            k2: 2 * n_orders,
        };
        // The banded normal matrix (nodes × k2 rows, 2·k2 + 1 diagonals) and the interval moments (3 triangles
        // per interval), counted before either is made.
        let name = if decimation.is_some() { "decimation" } else { "orders" };
        let (nm, k2) = (g.nm as f64, g.k2 as f64);
        check_alloc(name, nm * k2 * (2.0 * k2 + 1.0), 8)?;
        check_alloc(name, nm * 1.5 * k2 * (k2 + 1.0), 8)?;
        Ok(g)
    }

    /// Entries of a k2 × k2 lower triangle.
    fn tri(self) -> usize {
        self.k2 * (self.k2 + 1) / 2
    }
}

/// Per interval m (the samples between nodes m and m+1): the three moments of φφᵀ weighted by the linear
/// interpolation weights (lower triangles, node pairs (m, m), (m+1, m), (m+1, m+1)) and the right-hand sides of
/// every channel of `flat` (channels × `ns` samples), in parallel over the intervals.
fn interval_moments(s: &SampleAngles, flat: &[f64], ns: usize, orders: &[f64], g: Grid) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (tri, k2, d) = (g.tri(), g.k2, g.d);
    let nc = flat.len() / ns;
    (0..g.nm - 1)
        .into_par_iter()
        .map(|m| {
            let mut mom = vec![0.0; 3 * tri];
            let mut rhs = vec![0.0; nc * 2 * k2];
            let mut phi = vec![0.0; k2];
            let end = ((m + 1) * d).min(g.len);
            let last = m + 1 == g.nm - 1;
            let stop = if last { g.len } else { end };
            for i in m * d..stop {
                let a = (i - m * d) as f64 / d as f64;
                let (w0, w1) = (1.0 - a, a);
                for (k, &o) in orders.iter().enumerate() {
                    let z = turns(frac(o * s.theta[i]));
                    phi[2 * k] = z.re;
                    phi[2 * k + 1] = -z.im;
                }
                let (c00, c01, c11) = (w0 * w0, w0 * w1, w1 * w1);
                let mut t = 0;
                for p in 0..k2 {
                    for q in 0..=p {
                        let v = phi[p] * phi[q];
                        mom[t] += c00 * v;
                        mom[tri + t] += c01 * v;
                        mom[2 * tri + t] += c11 * v;
                        t += 1;
                    }
                }
                for c in 0..nc {
                    let xv = flat[c * ns + s.n0 + i];
                    let r = &mut rhs[c * 2 * k2..(c + 1) * 2 * k2];
                    for p in 0..k2 {
                        r[p] += w0 * xv * phi[p];
                        r[k2 + p] += w1 * xv * phi[p];
                    }
                }
            }
            (mom, rhs)
        })
        .collect()
}

/// The data part of the normal equations (banded, half-bandwidth 2·k2) and the right-hand side of each of the
/// `nc` channels, summed from the interval moments.
fn data_equations(moments: &[(Vec<f64>, Vec<f64>)], nc: usize, g: Grid) -> (SymBand, Vec<Vec<f64>>) {
    let (tri, k2) = (g.tri(), g.k2);
    let mut a = SymBand::zeros(g.nm * k2, 2 * k2);
    let mut rhs = vec![vec![0.0; g.nm * k2]; nc];
    for (m, (mom, r)) in moments.iter().enumerate() {
        let (i0, i1) = (m * k2, (m + 1) * k2);
        let mut t = 0;
        for p in 0..k2 {
            for q in 0..=p {
                a.add(i0 + p, i0 + q, mom[t]);
                a.add(i1 + p, i1 + q, mom[2 * tri + t]);
                a.add(i1 + p, i0 + q, mom[tri + t]);
                if p != q {
                    a.add(i1 + q, i0 + p, mom[tri + t]);
                }
                t += 1;
            }
        }
        for c in 0..nc {
            for p in 0..k2 {
                rhs[c][i0 + p] += r[c * 2 * k2 + p];
                rhs[c][i1 + p] += r[c * 2 * k2 + k2 + p];
            }
        }
    }
    (a, rhs)
}

/// Add the structural equation r_m² |Δ²c(m)|² on the nodes, weighted at the stencil centre.
fn add_structural(a: &mut SymBand, s: &SampleAngles, fs: f64, bandwidth: Bandwidth, g: Grid) {
    let (d, k2) = (g.d, g.k2);
    for m in 0..g.nm.saturating_sub(2) {
        let centre = ((m + 1) * d).min(g.len - 1);
        let b = bandwidth.hz(s.speed[centre]);
        let sn = (PI * b * d as f64 / fs).sin();
        let r2 = (2f64.sqrt() - 1.0) * d as f64 / (32.0 * sn.powi(4));
        let stencil = [1.0, -2.0, 1.0];
        for p in 0..k2 {
            for (u, &su) in stencil.iter().enumerate() {
                for (v, &sv) in stencil.iter().enumerate().take(u + 1) {
                    a.add((m + u) * k2 + p, (m + v) * k2 + p, r2 * su * sv);
                }
            }
        }
    }
}

/// Solve A u = r for every right-hand side: banded Cholesky, then two steps of iterative refinement.
fn solve_refined(a: &SymBand, rhs: Vec<Vec<f64>>) -> Result<Vec<Vec<f64>>> {
    let chol = a.cholesky("vold_kalman")?;
    Ok(rhs
        .into_par_iter()
        .map(|r| {
            let mut u = r.clone();
            chol.solve_in_place(&mut u);
            for _ in 0..2 {
                let au = a.mul(&u);
                let mut res: Vec<f64> = r.iter().zip(&au).map(|(b, v)| b - v).collect();
                chol.solve_in_place(&mut res);
                u.iter_mut().zip(&res).for_each(|(v, e)| *v += e);
            }
            u
        })
        .collect())
}

/// Joint VK envelopes of `orders` in every channel of `x` (channels × samples) at `fs`.
pub fn vold_kalman(
    s: &SampleAngles,
    x: ArrayView2<f64>,
    fs: f64,
    orders: &[f64],
    bandwidth: Bandwidth,
    decimation: Option<usize>,
) -> Result<Envelopes> {
    let (nc, ns) = x.dim();
    let len = s.theta.len();
    if len < 3 {
        return Err(Error::arg("x", "fewer than 3 samples inside the angle span"));
    }
    let top = s.speed.iter().copied().fold(0.0, f64::max);
    bandwidth.check_range(bandwidth.hz(top), fs, len)?;
    let g = Grid::new(decimation, fs, bandwidth.hz(top), len, orders.len())?;
    let x = x.as_standard_layout();
    let flat = x.as_slice().expect("standard layout");
    check::all_finite("x", flat)?;
    let moments = interval_moments(s, flat, ns, orders, g);
    let (mut a, rhs) = data_equations(&moments, nc, g);
    add_structural(&mut a, s, fs, bandwidth, g);
    let sols = solve_refined(&a, rhs)?;
    let no = orders.len();
    let mut nodes = Array3::from_elem((nc, no, g.nm), Complex64::new(0.0, 0.0));
    for (c, u) in sols.iter().enumerate() {
        for m in 0..g.nm {
            for k in 0..no {
                nodes[[c, k, m]] = Complex64::new(u[m * g.k2 + 2 * k], u[m * g.k2 + 2 * k + 1]);
            }
        }
    }
    Ok(Envelopes {
        n0: s.n0,
        len,
        d: g.d,
        nodes,
    })
}

/// The Vold–Kalman filter as the user calls it: envelopes of `orders` (each > 0 and below fs/2 at the top speed)
/// for every channel of `x` (channels × samples, finite) sampled at `fs` Hz along `angle`, read at every sample
/// of the record: (channels, orders, samples), peak convention, NaN outside the angle span.
pub fn vold_kalman_envelopes(
    angle: &ShaftAngle,
    x: ArrayView2<f64>,
    fs: f64,
    orders: &[f64],
    bandwidth: Bandwidth,
    decimation: Option<usize>,
) -> Result<Array3<Complex64>> {
    check::positive("fs", fs)?;
    if orders.is_empty() {
        return Err(Error::arg("orders", "no order given"));
    }
    for &o in orders {
        check::positive("orders", o)?;
    }
    check::all_finite("x", x.as_standard_layout().as_slice().expect("standard layout"))?;
    let s = SampleAngles::new(angle, fs, x.ncols())?;
    let top = s.speed.iter().copied().fold(0.0, f64::max);
    if let Some(&o) = orders.iter().find(|&&o| o * top > 0.5 * fs) {
        return Err(Error::arg(
            "orders",
            format!(
                "order {o} reaches {:.1} Hz at the top speed, above fs/2 = {} Hz",
                o * top,
                0.5 * fs
            ),
        ));
    }
    // The envelopes at every sample: (channels, orders, samples) complex.
    check_alloc("orders", (x.nrows() * orders.len()) as f64 * x.ncols() as f64, 16)?;
    Ok(vold_kalman(&s, x, fs, orders, bandwidth, decimation)?.at_samples(x.ncols()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(fs: f64, n: usize, rev_s: f64) -> SampleAngles {
        let dur = n as f64 / fs;
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * dur / 100.0).collect();
        let angle = ShaftAngle::from_rpm(&t, &vec![60.0 * rev_s; t.len()]).unwrap();
        SampleAngles::new(&angle, fs, n).unwrap()
    }

    #[test]
    fn separates_two_close_orders_jointly() {
        let (fs, n, r) = (2000.0, 20_000, 10.0);
        let s = constant(fs, n, r);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let th = r * i as f64 / fs;
                let env = 1.0 + 0.3 * (2.0 * PI * 0.2 * i as f64 / fs).sin();
                env * (2.0 * PI * 3.0 * th + 0.2).cos() + 0.5 * (2.0 * PI * 3.5 * th).cos()
            })
            .collect();
        let e = vold_kalman(
            &s,
            ArrayView2::from_shape((1, n), &x).unwrap(),
            fs,
            &[3.0, 3.5],
            Bandwidth::Hz(1.0),
            None,
        )
        .unwrap();
        let env = e.at_samples(n);
        for i in (2000..18000).step_by(500) {
            let want = 1.0 + 0.3 * (2.0 * PI * 0.2 * i as f64 / fs).sin();
            let got = env[[0, 0, i]];
            assert!((got.norm() - want).abs() < 5e-3, "{i}: {} vs {want}", got.norm());
            assert!((got.arg() - 0.2).abs() < 5e-3);
            assert!((env[[0, 1, i]].norm() - 0.5).abs() < 5e-3);
        }
    }

    #[test]
    fn bandwidth_is_the_minus_3_db_point() {
        // A tone B Hz above the tracked order frequency reads 1/√2 of its amplitude.
        let (fs, n, r) = (2000.0, 40_000, 10.0);
        let s = constant(fs, n, r);
        let b = 2.0;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * (5.0 * r + b) * i as f64 / fs).cos())
            .collect();
        for d in [Some(1), None] {
            let e = vold_kalman(
                &s,
                ArrayView2::from_shape((1, n), &x).unwrap(),
                fs,
                &[5.0],
                Bandwidth::Hz(b),
                d,
            )
            .unwrap();
            let env = e.at_samples(n);
            let mean: f64 = (10_000..30_000).map(|i| env[[0, 0, i]].norm()).sum::<f64>() / 20_000.0;
            let db = 20.0 * mean.log10();
            assert!((db + 3.01).abs() < 0.15, "decimation {d:?}: {db} dB");
        }
    }

    #[test]
    fn envelopes_refuse_orders_that_are_absent_negative_or_above_nyquist() {
        let (fs, n) = (1000.0, 2000);
        let t: Vec<f64> = (0..=10).map(|i| i as f64 * 0.2).collect();
        let angle = ShaftAngle::from_rpm(&t, &vec![600.0; t.len()]).unwrap();
        let x = vec![0.0; n];
        let x = ArrayView2::from_shape((1, n), &x).unwrap();
        let run = |orders: &[f64]| vold_kalman_envelopes(&angle, x, fs, orders, Bandwidth::Hz(1.0), None);
        for bad in [&[][..], &[-1.0], &[60.0]] {
            let e = run(bad).unwrap_err().to_string();
            assert!(e.starts_with("orders:"), "{bad:?}: {e}");
        }
        // 10 rev/s × 49 = 490 Hz is below fs/2: envelopes at every sample.
        assert_eq!(run(&[49.0]).unwrap().dim(), (1, 1, n));
    }
}
