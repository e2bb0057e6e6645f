//! Automatic order detection on an rpm–order map (docs/algorithms.md §4.4).
//!
//! An order is a line that stays at one order while the speed changes; a structural resonance (a fixed frequency
//! f) moves across orders (f·60/rpm) and noise is nowhere in particular. Per channel and block, a peak is a line
//! whose level is a local maximum standing `snr_db` above the median level of the lines within ±`background` lines;
//! its order is refined off the line grid by a parabola through the log levels of the line and its neighbours.
//! Peaks of all blocks and channels are pooled and sorted by order; a gap of more than half a line starts a new
//! cluster. A cluster is an order when, in some channel, it peaks in at least `persistence` of the blocks; its
//! order is the median of its peaks' orders and its level the highest band reading (three lines, Hann noise
//! bandwidth 1.5 lines) over the blocks and channels at that order.
//!
//! Grouping: a family is a fundamental f₀ with an optional sideband spacing c, whose members are l·f₀ + s·c
//! (l ≥ 1, s ∈ {−1, 0, 1}) within `tol`. Two members with the same s differ by a multiple of f₀ and two with
//! opposite s add up to one, so every |oᵢ ± oⱼ|/m (and oᵢ/m) is a candidate f₀; for each, the residuals
//! rᵢ = oᵢ − round(oᵢ/f₀)·f₀ cluster at 0 and ±c, c is their most popular magnitude, and the candidate scores its
//! explained members minus a quarter per missing harmonic below its highest (so f₀/2 loses to f₀); c is at most
//! f₀/4 (sidebands lie near their harmonic). The best family (at least three members on two harmonics, scoring
//! [`MIN_SCORE`] or more) is refined by least squares, its members removed, and the search repeats on the rest.

use crate::error::{check, Error, Result};
use ndarray::ArrayView3;

/// Settings of [`detect`].
#[derive(Debug, Clone, Copy)]
pub struct DetectOptions {
    /// A peak stands this far above the local median level, dB.
    pub snr_db: f64,
    /// Lines on each side that make the local median.
    pub background: usize,
    /// Fraction of the blocks an order must peak in (in some channel), (0, 1].
    pub persistence: f64,
    /// Orders more than this far below the strongest are dropped, dB.
    pub level_db: f64,
}

/// A detected order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detected {
    /// Order, cycles per reference revolution.
    pub order: f64,
    /// Highest band reading over blocks and channels, in the map's (peak) amplitude.
    pub level: f64,
    /// Largest fraction of blocks it peaks in, over the channels.
    pub persistence: f64,
    /// The channel of that fraction.
    pub channel: usize,
}

/// The speed change an order analysis needs: the highest of the speeds `rpm` (rpm) at least 1.1 times the lowest
/// (> 0), or an error naming `angle` (the argument the speeds come from) that says they span too little over
/// `over` (what they were sampled on: "map" for an order map's blocks, "recording" for a whole record). One rule
/// for `detect_orders` and `analyze`.
pub fn speed_span(rpm: &[f64], over: &str) -> Result<()> {
    let (lo, hi) = rpm
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    if !(lo > 0.0 && hi >= 1.1 * lo) {
        return Err(Error::arg(
            "angle",
            format!(
                "the speed only spans {lo:.1}–{hi:.1} rpm over the {over}: an order cannot be told from a fixed \
                 frequency (a resonance) without a run-up or run-down of at least 10 %"
            ),
        ));
    }
    Ok(())
}

/// The significant orders of an order map: `orders` are its lines (k/N_rev), `values` its peak amplitudes
/// (channels × lines × blocks), `rpm` the blocks' mean speeds.
pub fn detect(orders: &[f64], values: ArrayView3<f64>, rpm: &[f64], opt: DetectOptions) -> Result<Vec<Detected>> {
    check::positive("snr_db", opt.snr_db)?;
    check::positive("level_db", opt.level_db)?;
    if !(opt.persistence > 0.0 && opt.persistence <= 1.0) {
        return Err(Error::arg(
            "persistence",
            format!("must be in (0, 1], got {}", opt.persistence),
        ));
    }
    let (nc, nl, nb) = values.dim();
    if nl != orders.len() || nb != rpm.len() || nl < 8 || nb == 0 {
        return Err(Error::arg(
            "values",
            format!(
                "shape ({nc}, {nl}, {nb}) does not match {} lines and {} blocks",
                orders.len(),
                rpm.len()
            ),
        ));
    }
    speed_span(rpm, "map")?;
    let res = orders[1] - orders[0];
    if nb < 4 {
        return Err(Error::arg(
            "revs_per_block",
            format!(
                "blocks of {} rev leave {nb} block(s) in the record; persistence over speed needs at least 4",
                (1e6 / res).round() / 1e6
            ),
        ));
    }
    let db: Vec<f64> = values.iter().map(|&v| 20.0 * (v.max(1e-300)).log10()).collect();
    let level = |c: usize, k: usize, b: usize| db[(c * nl + k) * nb + b];
    // (order, channel, block) of every peak.
    let mut peaks: Vec<(f64, usize, usize)> = Vec::new();
    let mut window: Vec<f64> = Vec::with_capacity(2 * opt.background + 1);
    for c in 0..nc {
        for b in 0..nb {
            for (k, &order) in orders.iter().enumerate().take(nl - 1).skip(1) {
                let (l0, l1, l2) = (level(c, k - 1, b), level(c, k, b), level(c, k + 1, b));
                if !(l1 >= l0 && l1 > l2) {
                    continue;
                }
                window.clear();
                let (a, e) = (k.saturating_sub(opt.background), (k + opt.background).min(nl - 1));
                window.extend((a..=e).map(|j| level(c, j, b)));
                window.sort_by(f64::total_cmp);
                if l1 - window[window.len() / 2] < opt.snr_db {
                    continue;
                }
                let den = l0 - 2.0 * l1 + l2;
                let d = if den < 0.0 {
                    (0.5 * (l0 - l2) / den).clamp(-0.5, 0.5)
                } else {
                    0.0
                };
                peaks.push((order + d * res, c, b));
            }
        }
    }
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut found = Vec::new();
    let mut start = 0;
    while start < peaks.len() {
        let mut end = start + 1;
        while end < peaks.len() && peaks[end].0 - peaks[end - 1].0 <= 0.5 * res {
            end += 1;
        }
        if let Some(d) = cluster(&peaks[start..end], nc, nb, opt.persistence) {
            found.push(d);
        }
        start = end;
    }
    // Levels: the band reading at each order, highest over blocks and channels.
    for d in found.iter_mut() {
        let mut best = 0.0f64;
        for c in 0..nc {
            for b in 0..nb {
                let power: f64 = (0..nl)
                    .filter(|&k| (orders[k] - d.order).abs() <= 1.5 * res)
                    .map(|k| 0.5 * values[[c, k, b]].powi(2))
                    .sum();
                best = best.max((2.0 * power / 1.5).sqrt());
            }
        }
        d.level = best;
    }
    let top = found.iter().map(|d| d.level).fold(0.0, f64::max);
    let floor = top * 10f64.powf(-opt.level_db / 20.0);
    found.retain(|d| d.level >= floor && d.level > 0.0);
    Ok(found)
}

/// The order a cluster of peaks (sorted by order) stands for, if it persists.
fn cluster(peaks: &[(f64, usize, usize)], nc: usize, nb: usize, persistence: f64) -> Option<Detected> {
    let mut best = (0.0, 0usize);
    for c in 0..nc {
        let mut blocks: Vec<usize> = peaks.iter().filter(|p| p.1 == c).map(|p| p.2).collect();
        blocks.sort_unstable();
        blocks.dedup();
        let frac = blocks.len() as f64 / nb as f64;
        if frac > best.0 {
            best = (frac, c);
        }
    }
    (best.0 >= persistence).then(|| Detected {
        order: peaks[peaks.len() / 2].0,
        level: 0.0,
        persistence: best.0,
        channel: best.1,
    })
}

/// A family must score this much (three members on harmonics 1–3, or 1, 3, 5): two free parameters (f₀, c)
/// explain three scattered orders on far-apart harmonics by chance.
const MIN_SCORE: f64 = 2.5;

/// A family of orders l·f₀ + s·c.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyFit {
    /// Fundamental f₀, orders.
    pub fundamental: f64,
    /// Sideband spacing c, orders (None: no member is a sideband).
    pub sideband: Option<f64>,
    /// (index into the grouped orders, harmonic l, sideband s) of each member, by order.
    pub members: Vec<(usize, u32, i32)>,
}

/// Group `orders` into families within `tol` orders (see the module doc); orders of no family are left out.
pub fn group(orders: &[f64], tol: f64) -> Result<Vec<FamilyFit>> {
    check::positive("tol", tol)?;
    check::all_finite("orders", orders)?;
    let mut left: Vec<usize> = (0..orders.len()).filter(|&i| orders[i] > tol).collect();
    let mut out = Vec::new();
    while left.len() >= 3 {
        let o: Vec<f64> = left.iter().map(|&i| orders[i]).collect();
        let Some(fit) = best_family(&o, tol) else { break };
        let members: Vec<(usize, u32, i32)> = fit.members.iter().map(|&(j, l, s)| (left[j], l, s)).collect();
        let taken: Vec<usize> = members.iter().map(|m| m.0).collect();
        left.retain(|i| !taken.contains(i));
        out.push(FamilyFit { members, ..fit });
    }
    Ok(out)
}

/// Labels (l, s) of every order under (f₀, c), or None for an unexplained one.
fn labels(o: &[f64], f0: f64, c: Option<f64>, tol: f64) -> Vec<Option<(u32, i32)>> {
    o.iter()
        .map(|&v| {
            let l = (v / f0).round();
            let r = v - l * f0;
            if l >= 1.0 && r.abs() <= tol {
                return Some((l as u32, 0));
            }
            let c = c?;
            // The nearest harmonic with a sideband on either side.
            [(v - c) / f0, (v + c) / f0]
                .into_iter()
                .zip([1, -1])
                .map(|(q, s)| (q.round(), s))
                .find(|&(l, s)| l >= 1.0 && (v - l * f0 - f64::from(s) * c).abs() <= tol)
                .map(|(l, s)| (l as u32, s))
        })
        .collect()
}

/// A labelling's score, members explained and harmonics present (see [`score`]).
type Score = (f64, usize, usize);

/// Score of a labelling: members minus a quarter per missing harmonic below the highest.
fn score(lab: &[Option<(u32, i32)>]) -> Score {
    let mut harmonics: Vec<u32> = lab.iter().flatten().map(|m| m.0).collect();
    harmonics.sort_unstable();
    harmonics.dedup();
    let n = lab.iter().flatten().count();
    let top = harmonics.last().copied().unwrap_or(0) as usize;
    (n as f64 - 0.25 * (top - harmonics.len()) as f64, n, harmonics.len())
}

/// The most popular residual magnitude between 2·`tol` and f₀/4 (None if no two residuals agree on one). Wider
/// spacings are refused: with them a lattice of 1.5·f₀ and c ≈ f₀/2 would explain the same orders.
fn sideband_spacing(o: &[f64], f0: f64, tol: f64) -> Option<f64> {
    let mags: Vec<f64> = o
        .iter()
        .map(|&v| (v - (v / f0).round() * f0).abs())
        .filter(|&m| m > 2.0 * tol && m <= 0.25 * f0)
        .collect();
    let mut best: Option<(usize, f64)> = None;
    for &m in &mags {
        let near: Vec<f64> = mags.iter().copied().filter(|v| (v - m).abs() <= tol).collect();
        if near.len() >= 2 && best.map_or(true, |b| near.len() > b.0) {
            best = Some((near.len(), near.iter().sum::<f64>() / near.len() as f64));
        }
    }
    best.map(|b| b.1)
}

/// Least-squares (f₀, c) of labelled members: oᵢ = lᵢ·f₀ + sᵢ·c.
fn refit(o: &[f64], lab: &[Option<(u32, i32)>], f0: f64, c: Option<f64>) -> (f64, Option<f64>) {
    let (mut a, mut b, mut d, mut u, mut v) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&x, m) in o.iter().zip(lab) {
        if let Some((l, s)) = *m {
            let (l, s) = (f64::from(l), f64::from(s));
            a += l * l;
            b += l * s;
            d += s * s;
            u += l * x;
            v += s * x;
        }
    }
    if d == 0.0 || c.is_none() {
        return (if a > 0.0 { u / a } else { f0 }, None);
    }
    let det = a * d - b * b;
    if det.abs() < 1e-12 * a * d {
        return (f0, c);
    }
    ((u * d - b * v) / det, Some((a * v - b * u) / det))
}

/// The best family among the candidate fundamentals of `o`, if one has three members on two harmonics.
fn best_family(o: &[f64], tol: f64) -> Option<FamilyFit> {
    let top = o.iter().copied().fold(0.0, f64::max);
    let mut cands: Vec<f64> = Vec::new();
    for (i, &a) in o.iter().enumerate() {
        for m in 1..=12 {
            cands.push(a / f64::from(m));
        }
        for &b in &o[i + 1..] {
            for m in 1..=12 {
                cands.push((a - b).abs() / f64::from(m));
                cands.push((a + b) / f64::from(m));
            }
        }
    }
    let mut best: Option<(Score, f64, Option<f64>)> = None;
    for f0 in cands {
        // A fundamental must leave room for its sidebands and not exceed the highest order.
        if f0 < 4.0 * tol || f0 > top + tol {
            continue;
        }
        let c = sideband_spacing(o, f0, tol);
        let lab = labels(o, f0, c, tol);
        let (f0, c) = refit(o, &lab, f0, c);
        let lab = labels(o, f0, c, tol);
        let s = score(&lab);
        if s.1 < 3 || s.2 < 2 || s.0 < MIN_SCORE {
            continue;
        }
        let better = match &best {
            None => true,
            Some((bs, bf, _)) => s.0 > bs.0 + 1e-9 || ((s.0 - bs.0).abs() <= 1e-9 && f0 > *bf),
        };
        if better {
            best = Some((s, f0, c));
        }
    }
    let (_, f0, c) = best?;
    let lab = labels(o, f0, c, tol);
    // A spacing that only one member uses is no sideband family.
    let c = c.filter(|_| lab.iter().flatten().filter(|m| m.1 != 0).count() >= 2);
    let lab = labels(o, f0, c, tol);
    let (f0, c) = refit(o, &lab, f0, c);
    let lab = labels(o, f0, c, tol);
    let members = lab
        .iter()
        .enumerate()
        .filter_map(|(j, m)| m.map(|(l, s)| (j, l, s)))
        .collect::<Vec<_>>();
    let s = score(&lab);
    (s.1 >= 3 && s.0 >= MIN_SCORE).then_some(FamilyFit {
        fundamental: f0,
        sideband: c,
        members,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_a_mesh_family_with_carrier_sidebands_and_a_shaft_family() {
        // The bench's fixed-sensor pattern: harmonic l at l·gmf + s·c with s cycling +1, −1, 0; plus 1×, 2×, 3×
        // of a shaft and one stray order.
        let (gmf, c) = (12.839506, 0.197531);
        let mut o: Vec<f64> = (1..=11).map(|l| l as f64 * gmf + [0.0, 1.0, -1.0][l % 3] * c).collect();
        o.extend([1.0, 2.0, 3.0, 7.77]);
        let fams = group(&o, 0.02).unwrap();
        assert_eq!(fams.len(), 2, "{fams:?}");
        assert!((fams[0].fundamental - gmf).abs() < 1e-4, "{fams:?}");
        assert!((fams[0].sideband.unwrap() - c).abs() < 1e-4);
        assert_eq!(fams[0].members.len(), 11);
        assert!(fams[0].members.iter().all(|&(i, l, _)| i == l as usize - 1));
        assert!((fams[1].fundamental - 1.0).abs() < 1e-6 && fams[1].sideband.is_none());
        assert!(
            !fams.iter().any(|f| f.members.iter().any(|m| m.0 == 14)),
            "7.77 belongs to none"
        );
    }

    #[test]
    fn finds_persistent_lines_not_moving_ones() {
        // 21 blocks, lines every 0.05 orders up to 20: order 5 everywhere, a resonance drifting across orders.
        let (nl, nb) = (401, 21);
        let orders: Vec<f64> = (0..nl).map(|k| k as f64 * 0.05).collect();
        let rpm: Vec<f64> = (0..nb).map(|b| 300.0 + 30.0 * b as f64).collect();
        let mut v = ndarray::Array3::<f64>::from_elem((1, nl, nb), 1e-3);
        for b in 0..nb {
            v[[0, 100, b]] = 1.0;
            let k = (200.0 * 300.0 / rpm[b]) as usize; // 1000 Hz at 10·rpm/60 orders: moves from line 200 to 100
            v[[0, k + 5, b]] = 0.5;
        }
        let opt = DetectOptions {
            snr_db: 10.0,
            background: 10,
            persistence: 0.3,
            level_db: 60.0,
        };
        let d = detect(&orders, v.view(), &rpm, opt).unwrap();
        assert_eq!(d.len(), 1, "{d:?}");
        assert!((d[0].order - 5.0).abs() < 1e-9 && (d[0].persistence - 1.0).abs() < 1e-12);
        let flat = vec![600.0; nb];
        assert!(detect(&orders, v.view(), &flat, opt)
            .unwrap_err()
            .to_string()
            .starts_with("angle:"));
    }
}
