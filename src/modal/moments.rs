//! The moments of pLSCF's reduced normal equations (see `plscf`): on the unit circle every block of R, S and T
//! depends only on the power difference d = j′ − j, so one pass over the lines accumulates, per output o,
//! Re Σ_k w² z_k^d (R), Re Σ_k w² z_k^d H_o (S) and, summed over outputs, Re Σ_k w² z_k^d H_oᴴ H_o (T), at the
//! highest order; every lower order reads leading blocks.

use crate::modal::data::{FrfSet, Group};
use crate::modal::zmap::ZMap;
use faer::c64;
use rayon::prelude::*;

/// Real parts of the moments up to the highest order.
pub(crate) struct Moments {
    pub nb: usize,
    /// Re Σ w² z^d, `[output][d]`, d = 0…n_b.
    pub r: Vec<Vec<f64>>,
    /// Re Σ w² z^d H, `[output][(d + n_b)·n_ref + i]`, d = −n_b…n.
    pub s: Vec<Vec<f64>>,
    /// Re Σ_o Σ w² z^d H_oᴴ H_o, `[d][i·n_ref + i′]`, d = 0…n.
    pub t: Vec<f64>,
}

/// z^d = e^{jdθ} for d = 0…m as real and imaginary parts, by recurrence re-anchored on exact values every 32
/// steps (error ≈ 32 ulp).
fn powers(theta: f64, m: usize, re: &mut [f64], im: &mut [f64]) {
    let (sin, cos) = theta.sin_cos();
    re[0] = 1.0;
    im[0] = 0.0;
    for d in 1..=m {
        (re[d], im[d]) = if d % 32 == 0 {
            let (s, c) = (d as f64 * theta).sin_cos();
            (c, s)
        } else {
            (re[d - 1] * cos - im[d - 1] * sin, re[d - 1] * sin + im[d - 1] * cos)
        };
    }
}

/// Per-thread sums of one group, laid out with the power d innermost so the updates are contiguous loops:
/// `r[o][d]`, `s_pos[o][i][d]` (d = 0…n), `s_neg[o][i][d]` (power −d, d = 1…n_b; index 0 unused),
/// `t[i][i′][d]`.
struct Sums {
    r: Vec<f64>,
    s_pos: Vec<f64>,
    s_neg: Vec<f64>,
    t: Vec<f64>,
}

impl Sums {
    fn zero(no: usize, ni: usize, nb: usize, n: usize) -> Self {
        Sums {
            r: vec![0.0; no * (nb + 1)],
            s_pos: vec![0.0; no * ni * (n + 1)],
            s_neg: vec![0.0; no * ni * (nb + 1)],
            t: vec![0.0; ni * ni * (n + 1)],
        }
    }

    fn add(mut self, other: Sums) -> Sums {
        for (a, b) in [
            (&mut self.r, &other.r),
            (&mut self.s_pos, &other.s_pos),
            (&mut self.s_neg, &other.s_neg),
            (&mut self.t, &other.t),
        ] {
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
        self
    }
}

/// a·x + b·y accumulated into `acc`, elementwise.
fn axpby(acc: &mut [f64], a: f64, x: &[f64], b: f64, y: &[f64]) {
    for ((v, xv), yv) in acc.iter_mut().zip(x).zip(y) {
        *v += a * xv + b * yv;
    }
}

fn group_moments(g: &Group, ni: usize, nb: usize, n: usize, map: ZMap) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let (nf, no) = (g.n_freq(), g.n_out);
    let dm = nb.max(n);
    let chunk = (nf / (4 * rayon::current_num_threads()).max(1)).max(16);
    let sums = (0..nf)
        .into_par_iter()
        .with_min_len(chunk)
        .fold(
            || {
                (
                    Sums::zero(no, ni, nb, n),
                    (vec![0.0; dm + 1], vec![0.0; dm + 1]),
                    vec![c64::new(0.0, 0.0); ni * ni],
                )
            },
            |(mut acc, (mut zr, mut zi), mut gk), k| {
                powers(map.angle(g.omega[k]), dm, &mut zr, &mut zi);
                gk.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
                for o in 0..no {
                    let w2 = g.w[o * nf + k].powi(2);
                    if w2 == 0.0 {
                        continue;
                    }
                    let h = &g.h[(o * nf + k) * ni..(o * nf + k + 1) * ni];
                    let r = &mut acc.r[o * (nb + 1)..(o + 1) * (nb + 1)];
                    r.iter_mut().zip(&zr).for_each(|(v, x)| *v += w2 * x);
                    for (i, hi) in h.iter().enumerate() {
                        let (a, b) = (w2 * hi.re, w2 * hi.im);
                        // Re(z^d h) = a Re z^d − b Im z^d; Re(z^{−d} h) = a Re z^d + b Im z^d.
                        let pos = (o * ni + i) * (n + 1);
                        axpby(&mut acc.s_pos[pos..pos + n + 1], a, &zr, -b, &zi);
                        let neg = (o * ni + i) * (nb + 1);
                        axpby(&mut acc.s_neg[neg + 1..neg + nb + 1], a, &zr[1..], b, &zi[1..]);
                    }
                    for i in 0..ni {
                        for i2 in 0..ni {
                            gk[i * ni + i2] += w2 * h[i].conj() * h[i2];
                        }
                    }
                }
                for (q, gv) in gk.iter().enumerate() {
                    let t = &mut acc.t[q * (n + 1)..(q + 1) * (n + 1)];
                    axpby(t, gv.re, &zr, -gv.im, &zi);
                }
                (acc, (zr, zi), gk)
            },
        )
        .map(|(acc, _, _)| acc)
        .reduce(|| Sums::zero(no, ni, nb, n), Sums::add);
    // Back to the layouts of `Moments`.
    let ns = nb + n + 1;
    let r = sums.r.chunks(nb + 1).map(|c| c.to_vec()).collect();
    let s = (0..no)
        .map(|o| {
            let mut so = vec![0.0; ns * ni];
            for i in 0..ni {
                for (idx, d) in (-(nb as isize)..=n as isize).enumerate() {
                    so[idx * ni + i] = if d >= 0 {
                        sums.s_pos[(o * ni + i) * (n + 1) + d as usize]
                    } else {
                        sums.s_neg[(o * ni + i) * (nb + 1) + (-d) as usize]
                    };
                }
            }
            so
        })
        .collect();
    let mut t = vec![0.0; (n + 1) * ni * ni];
    for q in 0..ni * ni {
        for d in 0..=n {
            t[d * ni * ni + q] = sums.t[q * (n + 1) + d];
        }
    }
    (r, s, t)
}

impl Moments {
    /// The moments of `data` for numerator degree `nb` and denominator degree `n` on the map `map`.
    pub fn new(data: &FrfSet, nb: usize, n: usize, map: ZMap) -> Self {
        let ni = data.n_ref;
        let mut m = Moments {
            nb,
            r: Vec::new(),
            s: Vec::new(),
            t: vec![0.0; (n + 1) * ni * ni],
        };
        for g in &data.groups {
            let (r, s, t) = group_moments(g, ni, nb, n, map);
            m.r.extend(r);
            m.s.extend(s);
            m.t.iter_mut().zip(&t).for_each(|(a, b)| *a += b);
        }
        m
    }
}
