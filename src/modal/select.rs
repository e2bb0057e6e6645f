//! Stabilization labels and the selection of modes from a diagram (docs/algorithms.md §3.2).
//!
//! Every pole of order n is compared with the nearest pole (in |λ|) of each of the `levels` previous orders:
//! frequency stable when the relative change of |λ| is ≤ `tol_freq`, damping stable when that of ζ is
//! ≤ `tol_damping`, vector stable when 1 − MAC of the shapes (participation vectors for LSCE) is ≤ `tol_mac`.
//! Automatic selection clusters the fully stable poles of all orders by frequency and shape; manual selection
//! picks, per requested frequency, the poles of every order nearest to it. A mode's frequency and damping are
//! the medians over its cluster (one pole per order), their population standard deviations its spreads.

use crate::error::{Error, Result};
use crate::modal::plscf::{Diagram, OrderPoles};
use faer::c64;
use std::f64::consts::PI;

/// Stability of one pole against the previous orders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    /// New or unstable ("o"), and every pole of the first `levels` orders.
    New,
    /// Frequency stable only ("f").
    Freq,
    /// Frequency and damping ("d").
    Damping,
    /// Frequency and vector ("v").
    Vector,
    /// Frequency, damping and vector ("s").
    Stable,
}

impl Label {
    /// The letter of the classic diagram.
    pub fn letter(self) -> u8 {
        match self {
            Label::New => b'o',
            Label::Freq => b'f',
            Label::Damping => b'd',
            Label::Vector => b'v',
            Label::Stable => b's',
        }
    }
}

/// Tolerances of the stability labels.
#[derive(Debug, Clone, Copy)]
pub struct LabelOptions {
    /// Relative change of |λ| (0.01 = 1 %).
    pub tol_freq: f64,
    /// Relative change of the damping ratio.
    pub tol_damping: f64,
    /// 1 − MAC of the vectors.
    pub tol_mac: f64,
    /// Number of previous orders a pole must be stable against (multi-level stability).
    pub levels: usize,
}

impl LabelOptions {
    fn check(&self) -> Result<()> {
        for (name, tol) in [
            ("tol_freq", self.tol_freq),
            ("tol_damping", self.tol_damping),
            ("tol_mac", self.tol_mac),
        ] {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(Error::arg(name, format!("must be > 0, got {tol}")));
            }
        }
        if self.levels == 0 {
            return Err(Error::arg("levels", "must be >= 1"));
        }
        Ok(())
    }
}

/// A pole of the diagram: (index of its order in `Diagram::orders`, index among that order's poles).
pub type PoleRef = (usize, usize);

/// The vectors a diagram compares poles by: shapes over the outputs, or participation factors over the
/// references when it has no shapes (LSCE); and, for shapes fitted on several frequency grids, the span
/// (rad/s) of the data behind each output row.
struct Vectors<'a> {
    d: &'a Diagram,
    width: usize,
    spans: Option<Vec<(f64, f64)>>,
}

impl<'a> Vectors<'a> {
    fn new(d: &'a Diagram) -> Self {
        let width = if d.n_out > 0 { d.n_out } else { d.n_ref };
        let spans = (d.n_out > 0).then(|| d.output_spans()).flatten();
        Vectors { d, width, spans }
    }

    fn of(&self, (k, i): PoleRef) -> &[c64] {
        let o: &OrderPoles = &self.d.orders[k];
        let all = if self.d.n_out > 0 { &o.shapes } else { &o.participation };
        &all[i * self.width..(i + 1) * self.width]
    }

    /// MAC of the vectors `a` and `b` over the rows whose data reach the frequency `w` (rad/s): an output measured
    /// on another range (an order function that never reaches the pole) says nothing about the pole's shape, only
    /// its extrapolated numerator, which wanders from order to order. All rows when every or no row reaches it.
    fn mac(&self, a: &[c64], b: &[c64], w: f64) -> f64 {
        let hz = |x: f64| x / (2.0 * PI);
        let covered: Option<Vec<bool>> = self
            .spans
            .as_ref()
            .map(|s| s.iter().map(|&(lo, hi)| hz(lo) <= hz(w) && hz(w) <= hz(hi)).collect());
        match covered {
            Some(c) if c.iter().any(|x| *x) && !c.iter().all(|x| *x) => {
                let rows = |v: &[c64]| -> Vec<c64> { v.iter().zip(&c).filter(|(_, k)| **k).map(|(x, _)| *x).collect() };
                mac(&rows(a), &rows(b))
            }
            _ => mac(a, b),
        }
    }
}

/// |aᴴb|² / (aᴴa · bᴴb), 0 when either vector is zero.
pub(crate) fn mac(a: &[c64], b: &[c64]) -> f64 {
    let num = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum::<c64>().norm_sqr();
    let den = a.iter().map(|x| x.norm_sqr()).sum::<f64>() * b.iter().map(|x| x.norm_sqr()).sum::<f64>();
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

fn damping(p: c64) -> f64 {
    -p.re / p.norm()
}

/// The stability label of every pole of every order of `d`.
pub fn labels(d: &Diagram, opts: &LabelOptions) -> Result<Vec<Vec<Label>>> {
    opts.check()?;
    let vec = Vectors::new(d);
    let mut out = Vec::with_capacity(d.orders.len());
    for (k, o) in d.orders.iter().enumerate() {
        let n = o.poles.len();
        if k < opts.levels || n == 0 {
            out.push(vec![Label::New; n]);
            continue;
        }
        let (mut ok_f, mut ok_d, mut ok_v) = (vec![true; n], vec![true; n], vec![true; n]);
        for lvl in 1..=opts.levels {
            let q = &d.orders[k - lvl].poles;
            if q.is_empty() {
                ok_f.iter_mut().for_each(|x| *x = false);
                continue;
            }
            for (i, p) in o.poles.iter().enumerate() {
                let f = p.norm();
                // The nearest pole of the lower order in |λ| (the first of equals).
                let j = (0..q.len())
                    .min_by(|&a, &b| (f - q[a].norm()).abs().total_cmp(&(f - q[b].norm()).abs()))
                    .expect("q is not empty");
                let fq = q[j].norm();
                ok_f[i] &= (f - fq).abs() <= opts.tol_freq * fq;
                let (z, zq) = (damping(*p), damping(q[j]));
                ok_d[i] &= (z - zq).abs() <= opts.tol_damping * zq;
                let m = if vec.width > 0 {
                    vec.mac(vec.of((k, i)), vec.of((k - lvl, j)), f)
                } else {
                    1.0
                };
                ok_v[i] &= 1.0 - m <= opts.tol_mac;
            }
        }
        out.push(
            (0..n)
                .map(|i| match (ok_f[i], ok_d[i], ok_v[i]) {
                    (false, _, _) => Label::New,
                    (true, true, true) => Label::Stable,
                    (true, _, true) => Label::Vector,
                    (true, true, false) => Label::Damping,
                    (true, false, false) => Label::Freq,
                })
                .collect(),
        );
    }
    Ok(out)
}

/// Settings of [`select`].
#[derive(Debug, Clone, Copy)]
pub struct SelectOptions {
    pub labels: LabelOptions,
    /// A cluster is a mode when it holds poles of at least this fraction of the orders (and of at least 3).
    pub min_fraction: f64,
    /// Manual selection: relative distance in |λ| from a requested frequency.
    pub pick_tol: f64,
}

/// One selected mode: medians and spreads over its poles (one per order).
#[derive(Debug, Clone)]
pub struct Selected {
    /// Median natural frequency, Hz.
    pub freq_hz: f64,
    /// Median damping ratio.
    pub damping: f64,
    /// Population standard deviation of the frequencies, Hz.
    pub spread_freq_hz: f64,
    /// Population standard deviation of the damping ratios.
    pub spread_damping: f64,
    /// The cluster's poles, by ascending order.
    pub members: Vec<PoleRef>,
    /// The member nearest the median frequency (the first of equals).
    pub representative: PoleRef,
}

/// Modes of `d`: automatic clustering of the stable poles when `freqs_hz` is `None`, else the poles nearest each
/// requested frequency [Hz]. By ascending frequency.
pub fn select(d: &Diagram, opts: &SelectOptions, freqs_hz: Option<&[f64]>) -> Result<Vec<Selected>> {
    let labels = labels(d, &opts.labels)?;
    if !(opts.min_fraction > 0.0 && opts.min_fraction <= 1.0) {
        return Err(Error::arg(
            "min_fraction",
            format!("must be in (0, 1], got {}", opts.min_fraction),
        ));
    }
    let clusters = match freqs_hz {
        Some(f) => pick(d, &labels, f, opts.pick_tol)?,
        None => cluster(d, &labels, &opts.labels, opts.min_fraction),
    };
    let mut modes: Vec<Selected> = clusters.into_iter().map(|c| summarize(d, c)).collect();
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(modes)
}

fn pole(d: &Diagram, (k, i): PoleRef) -> c64 {
    d.orders[k].poles[i]
}

/// Median of sorted values (the mean of the two middle ones for an even count).
fn median_sorted(s: &[f64]) -> f64 {
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Median (the mean of the two middle values for an even count).
pub(super) fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    median_sorted(&s)
}

/// Clusters of stable poles, by ascending |λ|: a pole joins the latest of the last three clusters whose running
/// median |λ| is within `tol_freq` and whose last member's vector has MAC ≥ 1 − 5·`tol_mac` with it, else it
/// starts a new cluster; fragments of one mode are merged ([`merge_fragments`]). Each cluster then keeps one pole
/// per order (the one nearest its median |λ|); those with at least max(3, ⌈min_fraction · n_orders⌉) poles are
/// modes.
fn cluster(d: &Diagram, labels: &[Vec<Label>], opts: &LabelOptions, min_fraction: f64) -> Vec<Vec<PoleRef>> {
    let vec = Vectors::new(d);
    let mut rows: Vec<PoleRef> = labels
        .iter()
        .enumerate()
        .flat_map(|(k, lab)| {
            lab.iter()
                .enumerate()
                .filter(|(_, l)| **l == Label::Stable)
                .map(move |(i, _)| (k, i))
        })
        .collect();
    rows.sort_by(|a, b| pole(d, *a).norm().total_cmp(&pole(d, *b).norm()));
    // Members and their |λ|, which arrive in ascending order, so each cluster's list stays sorted.
    let mut clusters: Vec<(Vec<PoleRef>, Vec<f64>)> = Vec::new();
    for r in rows {
        let f = pole(d, r).norm();
        let v = vec.of(r);
        let start = clusters.len().saturating_sub(3);
        let home = (start..clusters.len()).rev().find(|&c| {
            let (members, moduli) = &clusters[c];
            let fm = median_sorted(moduli);
            if (f - fm).abs() > opts.tol_freq * fm {
                return false;
            }
            let last = *members.last().expect("clusters are never empty");
            v.is_empty() || vec.mac(v, vec.of(last), f) >= 1.0 - 5.0 * opts.tol_mac
        });
        match home {
            Some(c) => {
                clusters[c].0.push(r);
                clusters[c].1.push(f);
            }
            None => clusters.push((vec![r], vec![f])),
        }
    }
    merge_fragments(&mut clusters, opts.tol_freq);
    let need = 3usize.max((min_fraction * d.orders.len() as f64).ceil() as usize);
    clusters
        .into_iter()
        .map(|(members, _)| one_per_order(d, &members))
        .filter(|c| c.len() >= need)
        .collect()
}

/// Merge clusters that are fragments of one mode: within `tol_freq` of each other's median |λ| and without an order
/// in common, nearest medians first. A mode has one pole per order, and its shape estimate drifts with the model
/// order; sorted by |λ| the poles of different order ranges interleave, and where the shapes of two ranges differ
/// more than the vector criterion allows each range grows its own cluster (the soft bench's 626 Hz mode at
/// 800 N·m: orders 48–74 and 45–46, 75–96, 24 and 20 poles, each under the fraction of orders a mode needs). Two
/// modes in one window share orders (each order has a pole of both), so they stay apart.
fn merge_fragments(clusters: &mut Vec<(Vec<PoleRef>, Vec<f64>)>, tol_freq: f64) {
    let disjoint = |a: &[PoleRef], b: &[PoleRef]| a.iter().all(|x| b.iter().all(|y| x.0 != y.0));
    loop {
        let medians: Vec<f64> = clusters.iter().map(|(_, m)| median_sorted(m)).collect();
        // By ascending median, so that only neighbours within tol_freq are compared.
        let mut by: Vec<usize> = (0..clusters.len()).collect();
        by.sort_by(|&a, &b| medians[a].total_cmp(&medians[b]).then(a.cmp(&b)));
        let mut best: Option<(f64, usize, usize)> = None;
        for (i, &x) in by.iter().enumerate() {
            for &y in &by[i + 1..] {
                let gap = (medians[y] - medians[x]) / medians[y];
                if gap > tol_freq {
                    break;
                }
                let (a, b) = (x.min(y), x.max(y));
                let better = best.map_or(true, |(g, ba, bb)| gap < g || (gap == g && (a, b) < (ba, bb)));
                if better && disjoint(&clusters[a].0, &clusters[b].0) {
                    best = Some((gap, a, b));
                }
            }
        }
        let Some((_, a, b)) = best else { return };
        let (members, moduli) = clusters.remove(b);
        let (ma, fa) = &mut clusters[a];
        ma.extend(members);
        fa.extend(moduli);
        fa.sort_by(f64::total_cmp);
    }
}

/// The member of each order nearest the cluster's median |λ| (the first of equals), by ascending order.
fn one_per_order(d: &Diagram, rows: &[PoleRef]) -> Vec<PoleRef> {
    let fm = median(&rows.iter().map(|r| pole(d, *r).norm()).collect::<Vec<_>>());
    let mut best: Vec<PoleRef> = Vec::new();
    for &r in rows {
        let dist = |p: PoleRef| (pole(d, p).norm() - fm).abs();
        match best.iter_mut().find(|b| b.0 == r.0) {
            Some(b) if dist(r) < dist(*b) => *b = r,
            Some(_) => {}
            None => best.push(r),
        }
    }
    best.sort_by_key(|r| r.0);
    best
}

/// Per requested frequency, the pole of every order nearest to it within `pick_tol` (relative, in |λ|): stable
/// ones if any order has one, else any.
fn pick(d: &Diagram, labels: &[Vec<Label>], freqs_hz: &[f64], pick_tol: f64) -> Result<Vec<Vec<PoleRef>>> {
    if freqs_hz.is_empty() || freqs_hz.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(Error::arg("freqs", "expected one or more frequencies > 0 Hz"));
    }
    if !(pick_tol.is_finite() && pick_tol > 0.0) {
        return Err(Error::arg("pick_tol", format!("must be > 0, got {pick_tol}")));
    }
    let mut out = Vec::with_capacity(freqs_hz.len());
    for &f0 in freqs_hz {
        let w0 = 2.0 * PI * f0;
        let mut rows = Vec::new();
        for want_stable in [true, false] {
            for (k, o) in d.orders.iter().enumerate() {
                let near = o
                    .poles
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| {
                        (p.norm() - w0).abs() <= pick_tol * w0 && (!want_stable || labels[k][*i] == Label::Stable)
                    })
                    .min_by(|a, b| (a.1.norm() - w0).abs().total_cmp(&(b.1.norm() - w0).abs()));
                if let Some((i, _)) = near {
                    rows.push((k, i));
                }
            }
            if !rows.is_empty() {
                break;
            }
        }
        if rows.is_empty() {
            return Err(Error::arg(
                "freqs",
                format!("no pole within {} % of {f0} Hz in any order", 100.0 * pick_tol),
            ));
        }
        // Two frequencies near one mode take the same poles: one mode twice, whose shapes no LSFD can separate.
        if let Some(j) = out.iter().position(|r| *r == rows) {
            return Err(Error::arg(
                "freqs",
                format!(
                    "{} and {f0} Hz pick the same poles of the diagram: give each mode once",
                    freqs_hz[j]
                ),
            ));
        }
        out.push(rows);
    }
    Ok(out)
}

fn summarize(d: &Diagram, members: Vec<PoleRef>) -> Selected {
    let f: Vec<f64> = members.iter().map(|r| pole(d, *r).norm() / (2.0 * PI)).collect();
    let z: Vec<f64> = members.iter().map(|r| damping(pole(d, *r))).collect();
    let std = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let fm = median(&f);
    let rep = (0..f.len())
        .min_by(|&a, &b| (f[a] - fm).abs().total_cmp(&(f[b] - fm).abs()))
        .expect("a cluster has members");
    Selected {
        freq_hz: fm,
        damping: median(&z),
        spread_freq_hz: std(&f),
        spread_damping: std(&z),
        representative: members[rep],
        members,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagram of orders 1…6 with one output: a mode at 100 Hz (ζ 2 %) from order 2 on, wobbling by
    /// ±0.1 %, a spurious pole that jumps about, and nothing at order 4 but the mode.
    fn diagram() -> Diagram {
        let p = |f: f64, z: f64| {
            let w = 2.0 * PI * f;
            c64::new(-z * w, w * (1.0 - z * z).sqrt())
        };
        let mut orders = Vec::new();
        for n in 1..=6usize {
            let mut poles = Vec::new();
            if n >= 2 {
                poles.push(p(100.0 * (1.0 + 0.001 * (n as f64 - 4.0)), 0.02));
            }
            if n != 4 {
                poles.push(p(150.0 + 40.0 * n as f64, 0.05));
            }
            poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
            let shapes = vec![c64::new(1.0, 0.0); poles.len()];
            let participation = shapes.clone();
            orders.push(OrderPoles {
                order: n,
                poles,
                shapes,
                participation,
            });
        }
        Diagram {
            dt: 1e-4,
            n_out: 1,
            n_ref: 1,
            orders,
            state: None,
        }
    }

    const OPTS: LabelOptions = LabelOptions {
        tol_freq: 0.01,
        tol_damping: 0.05,
        tol_mac: 0.02,
        levels: 1,
    };

    #[test]
    fn labels_mark_the_mode_stable_and_the_wandering_pole_new() {
        let lab = labels(&diagram(), &OPTS).unwrap();
        assert_eq!(lab[0], vec![Label::New]);
        assert_eq!(
            lab[1],
            vec![Label::New, Label::New],
            "the mode is new at its first order"
        );
        for (k, lk) in lab.iter().enumerate().skip(2) {
            assert_eq!(lk[0], Label::Stable, "order {}", k + 1);
            assert!(lk[1..].iter().all(|l| *l == Label::New));
        }
        // Two levels: order 3 compares with order 1 too, which has no pole near 100 Hz.
        let two = labels(&diagram(), &LabelOptions { levels: 2, ..OPTS }).unwrap();
        assert_eq!(two[2][0], Label::New);
        assert_eq!(two[3][0], Label::Stable);
    }

    #[test]
    fn selection_gives_the_median_and_spread_of_the_cluster() {
        let d = diagram();
        let opts = SelectOptions {
            labels: OPTS,
            min_fraction: 0.3,
            pick_tol: 0.02,
        };
        let m = select(&d, &opts, None).unwrap();
        assert_eq!(m.len(), 1);
        // Stable at orders 3…6: 100·(1 − 0.001, 1, 1.001, 1.002) → median 100.05 Hz.
        assert!((m[0].freq_hz - 100.05).abs() < 1e-9, "{}", m[0].freq_hz);
        assert!((m[0].damping - 0.02).abs() < 1e-12);
        let f = [99.9, 100.0, 100.1, 100.2];
        let mean = f.iter().sum::<f64>() / 4.0;
        let sd = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
        assert!((m[0].spread_freq_hz - sd).abs() < 1e-9);
        assert_eq!(m[0].members, vec![(2, 0), (3, 0), (4, 0), (5, 0)]);
        assert_eq!(
            m[0].representative,
            (3, 0),
            "100.0 Hz is nearest the median (first of equals)"
        );
        // A fraction of the orders the cluster does not reach leaves no mode.
        assert!(select(
            &d,
            &SelectOptions {
                min_fraction: 0.9,
                ..opts
            },
            None
        )
        .unwrap()
        .is_empty());
        // Manual: the stable poles near 100 Hz, and any pole near 190 Hz (only order 1 has one within 2 %).
        let picked = select(&d, &opts, Some(&[100.0, 190.0])).unwrap();
        assert_eq!(picked[0].members.len(), 4);
        assert_eq!(picked[1].members, vec![(0, 0)]);
        let e = select(&d, &opts, Some(&[5000.0])).unwrap_err().to_string();
        assert!(e.starts_with("freqs: no pole"), "{e}");
        let e = select(&d, &opts, Some(&[100.0, 100.5])).unwrap_err().to_string();
        assert!(e.starts_with("freqs: 100 and 100.5 Hz pick the same poles"), "{e}");
        let e = select(
            &d,
            &SelectOptions {
                min_fraction: 0.0,
                ..opts
            },
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("min_fraction:"), "{e}");
    }

    /// Orders 1…12, two outputs: a 100 Hz mode whose shape estimate turns at order 7 (orders ≤ 6 shape (1, 0.1),
    /// orders ≥ 7 (0.1, 1), MAC 0.04), its frequency interleaving between the two ranges, and, when `twin`, a second
    /// mode 0.5 % above it at every order with the shape (1, −1) (MAC 0.40 with either).
    fn drifting(twin: bool) -> Diagram {
        let p = |f: f64| {
            let w = 2.0 * PI * f;
            c64::new(-0.02 * w, w * (1.0 - 0.0004f64).sqrt())
        };
        let (early, late) = (
            [c64::new(1.0, 0.0), c64::new(0.1, 0.0)],
            [c64::new(0.1, 0.0), c64::new(1.0, 0.0)],
        );
        let orders = (1..=12usize)
            .map(|n| {
                let mut poles = vec![(
                    p(100.0 + 0.01 * (n % 6) as f64 + 0.005 * (n > 6) as u8 as f64),
                    Some(n <= 6),
                )];
                if twin {
                    poles.push((p(100.5 + 0.01 * n as f64), None));
                }
                let shapes = poles
                    .iter()
                    .flat_map(|&(_, e)| match e {
                        Some(true) => early,
                        Some(false) => late,
                        None => [c64::new(1.0, 0.0), c64::new(-1.0, 0.0)],
                    })
                    .collect();
                OrderPoles {
                    order: n,
                    poles: poles.iter().map(|q| q.0).collect(),
                    participation: vec![c64::new(1.0, 0.0); poles.len()],
                    shapes,
                }
            })
            .collect();
        Diagram {
            dt: 1e-4,
            n_out: 2,
            n_ref: 1,
            orders,
            state: None,
        }
    }

    #[test]
    fn fragments_of_one_mode_in_different_orders_are_merged_and_two_modes_are_not() {
        let opts = SelectOptions {
            labels: OPTS,
            min_fraction: 0.6,
            pick_tol: 0.02,
        };
        // Stable: orders 2–6 (early shape) and 8–12 (late; order 7 changed shape). Sorted by |λ| they interleave
        // and the vector criterion keeps them apart: two clusters of 5 poles, each under the 8 of 12 orders a
        // mode needs here. They share no order, so they are one mode of 10 poles.
        let m = select(&drifting(false), &opts, None).unwrap();
        assert_eq!(m.len(), 1, "{m:?}");
        let orders: Vec<usize> = m[0].members.iter().map(|r| r.0 + 1).collect();
        assert_eq!(orders, vec![2, 3, 4, 5, 6, 8, 9, 10, 11, 12]);
        // A second mode 0.5 % away with a pole at every order shares orders with both: it stays a mode of its own
        // and the fragments still merge.
        let m = select(&drifting(true), &opts, None).unwrap();
        assert_eq!(m.len(), 2, "{m:?}");
        assert!(m[0].freq_hz < 100.1 && m[1].freq_hz > 100.5, "{m:?}");
        assert_eq!(m[0].members.len(), 10);
        assert_eq!(m[1].members.len(), 11);
    }

    #[test]
    fn shape_mac_uses_only_the_outputs_whose_data_reach_the_pole() {
        // Two groups of two outputs on different ranges (as the mesh harmonics of a run-up): 30–300 Hz and
        // 320–620 Hz. The rows of a group that never reaches a pole are an extrapolated numerator, which wanders
        // from order to order, so the vector criterion compares only the rows whose data span the pole.
        use crate::modal::data::FrfSet;
        use crate::modal::plscf::{plscf, Constraint, PlscfOptions};
        use crate::modal::zmap::Mapping;
        let mut set = FrfSet::new(1).unwrap();
        for (lo, hi) in [(30.0, 300.0), (320.0, 620.0)] {
            let f: Vec<f64> = (0..200).map(|k| lo + (hi - lo) * k as f64 / 199.0).collect();
            let h: Vec<c64> = (0..2)
                .flat_map(|o| {
                    f.iter()
                        .map(move |x| c64::new(1.0 + o as f64, 0.0) / c64::new(150.0 - x, 5.0))
                })
                .collect();
            set.push(&f, &h, 2, None).unwrap();
        }
        let opts = PlscfOptions {
            max_order: 4,
            min_order: 1,
            constraint: Constraint::A0,
            extra_numerator: 0,
            mapping: Mapping::Sampled,
        };
        let d = plscf(&set, &opts).unwrap();
        let vec = Vectors::new(&d);
        let shape = [
            c64::new(1.0, 0.5),
            c64::new(-0.3, 2.0),
            c64::new(0.7, 0.1),
            c64::new(0.2, -1.0),
        ];
        let mut other = shape;
        (other[2], other[3]) = (c64::new(1.0, 0.0), c64::new(1.0, 0.0)); // the high group's rows differ
        let w = |hz: f64| 2.0 * PI * hz;
        assert!(
            (vec.mac(&shape, &other, w(100.0)) - 1.0).abs() < 1e-12,
            "only the low rows reach 100 Hz"
        );
        assert!(
            vec.mac(&shape, &other, w(500.0)) < 0.9,
            "at 500 Hz the differing rows count"
        );
        assert!(
            vec.mac(&shape, &other, w(310.0)) < 0.9,
            "between the groups every row counts"
        );
    }

    #[test]
    fn mac_of_parallel_orthogonal_and_zero_vectors() {
        let a = [c64::new(1.0, 0.0), c64::new(0.0, 2.0)];
        let b: Vec<c64> = a.iter().map(|x| x * c64::new(0.3, -0.7)).collect();
        assert!((mac(&a, &b) - 1.0).abs() < 1e-14);
        assert!(mac(&a, &[c64::new(0.0, 2.0), c64::new(1.0, 0.0)]).abs() < 1e-14);
        assert_eq!(mac(&a, &[c64::new(0.0, 0.0); 2]), 0.0);
    }
}
