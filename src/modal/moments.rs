//! The moments of pLSCF's reduced normal equations (see `plscf`): on the unit circle every block of R, S and T
//! depends only on the power difference d = j′ − j, so one pass over the lines accumulates, per output o,
//! Re Σ_k w² z_k^d (R), Re Σ_k w² z_k^d H_o (S) and, summed over outputs, Re Σ_k w² z_k^d H_oᴴ H_o (T), at the
//! highest order; every lower order reads leading blocks.
//!
//! The sums run over the lines in line order for every moment, so they are the same bit for bit on any number
//! of threads (docs/api.md, "Threads"): the work is split over blocks of powers d instead, each block a task
//! that walks every line.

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

/// Powers are re-anchored on exact values every `ANCHOR` steps; a block of powers that starts on a multiple of it
/// is therefore computed exactly as the whole run would be, and the blocks of the parallel split are multiples.
const ANCHOR: usize = 32;
/// Powers per task of the parallel split (a multiple of `ANCHOR`).
const BLOCK: usize = 2 * ANCHOR;

/// z^d = e^{jdθ} for d = d0…d0 + re.len() − 1 (d0 a multiple of `ANCHOR`) as real and imaginary parts, by
/// recurrence re-anchored on exact values at every multiple of `ANCHOR` (error ≈ 32 ulp).
fn powers(theta: f64, d0: usize, re: &mut [f64], im: &mut [f64]) {
    let (sin, cos) = theta.sin_cos();
    for j in 0..re.len() {
        let d = d0 + j;
        (re[j], im[j]) = if d % ANCHOR == 0 {
            let (s, c) = (d as f64 * theta).sin_cos();
            (c, s)
        } else {
            (re[j - 1] * cos - im[j - 1] * sin, re[j - 1] * sin + im[j - 1] * cos)
        };
    }
}

/// a·x + b·y accumulated into `acc`, elementwise.
fn axpby(acc: &mut [f64], a: f64, x: &[f64], b: f64, y: &[f64]) {
    for ((v, xv), yv) in acc.iter_mut().zip(x).zip(y) {
        *v += a * xv + b * yv;
    }
}

/// The sums of one group for the powers d = d0…d0 + w − 1, each row of width w with d innermost (contiguous
/// updates): `r[o][d]` (d ≤ n_b), `s_pos[o][i][d]` (d ≤ n), `s_neg[o][i][d]` (power −d, 1 ≤ d ≤ n_b), `t[i][i′][d]`
/// (d ≤ n); entries outside those ranges stay zero.
struct Block {
    d0: usize,
    w: usize,
    r: Vec<f64>,
    s_pos: Vec<f64>,
    s_neg: Vec<f64>,
    t: Vec<f64>,
}

impl Block {
    /// Σ over the lines of `g`, in line order, of the moments' terms at powers d0…d0 + w − 1.
    fn sum(g: &Group, ni: usize, nb: usize, n: usize, map: ZMap, d0: usize, w: usize) -> Self {
        let (nf, no) = (g.n_freq(), g.n_out);
        let mut b = Block {
            d0,
            w,
            r: vec![0.0; no * w],
            s_pos: vec![0.0; no * ni * w],
            s_neg: vec![0.0; no * ni * w],
            t: vec![0.0; ni * ni * w],
        };
        // Widths of the rows that exist in this block: d ≤ n_b for R, d ≤ n for S⁺ and T, 1 ≤ d ≤ n_b for S⁻.
        let upto = |top: usize| (top + 1).saturating_sub(d0).min(w);
        let (wr, wp) = (upto(nb), upto(n));
        let neg0 = usize::from(d0 == 0);
        let wn = upto(nb).max(neg0);
        let (mut zr, mut zi) = (vec![0.0; w], vec![0.0; w]);
        let mut gk = vec![c64::new(0.0, 0.0); ni * ni];
        for k in 0..nf {
            powers(map.angle(g.omega[k]), d0, &mut zr, &mut zi);
            gk.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
            for o in 0..no {
                let w2 = g.w[o * nf + k].powi(2);
                if w2 == 0.0 {
                    continue;
                }
                let h = &g.h[(o * nf + k) * ni..(o * nf + k + 1) * ni];
                let r = &mut b.r[o * w..o * w + wr];
                r.iter_mut().zip(&zr).for_each(|(v, x)| *v += w2 * x);
                for (i, hi) in h.iter().enumerate() {
                    let (a, bb) = (w2 * hi.re, w2 * hi.im);
                    // Re(z^d h) = a Re z^d − b Im z^d; Re(z^{−d} h) = a Re z^d + b Im z^d.
                    let row = (o * ni + i) * w;
                    axpby(&mut b.s_pos[row..row + wp], a, &zr, -bb, &zi);
                    axpby(&mut b.s_neg[row + neg0..row + wn], a, &zr[neg0..], bb, &zi[neg0..]);
                }
                for i in 0..ni {
                    for i2 in 0..ni {
                        gk[i * ni + i2] += w2 * h[i].conj() * h[i2];
                    }
                }
            }
            for (q, gv) in gk.iter().enumerate() {
                axpby(&mut b.t[q * w..q * w + wp], gv.re, &zr, -gv.im, &zi);
            }
        }
        b
    }
}

fn group_moments(g: &Group, ni: usize, nb: usize, n: usize, map: ZMap) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let no = g.n_out;
    let dm = nb.max(n);
    let blocks: Vec<Block> = (0..=dm)
        .step_by(BLOCK)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|d0| Block::sum(g, ni, nb, n, map, d0, BLOCK.min(dm + 1 - d0)))
        .collect();
    // Back to the layouts of `Moments`.
    let at = |d: usize| {
        let b = &blocks[d / BLOCK];
        (b, d - b.d0)
    };
    let r = (0..no)
        .map(|o| {
            (0..=nb)
                .map(|d| {
                    let (b, j) = at(d);
                    b.r[o * b.w + j]
                })
                .collect()
        })
        .collect();
    let ns = nb + n + 1;
    let s = (0..no)
        .map(|o| {
            let mut so = vec![0.0; ns * ni];
            for i in 0..ni {
                for (idx, d) in (-(nb as isize)..=n as isize).enumerate() {
                    let (b, j) = at(d.unsigned_abs());
                    let row = (o * ni + i) * b.w + j;
                    so[idx * ni + i] = if d >= 0 { b.s_pos[row] } else { b.s_neg[row] };
                }
            }
            so
        })
        .collect();
    let mut t = vec![0.0; (n + 1) * ni * ni];
    for q in 0..ni * ni {
        for d in 0..=n {
            let (b, j) = at(d);
            t[d * ni * ni + q] = b.t[q * b.w + j];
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
