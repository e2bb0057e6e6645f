//! Shaft angles without a tacho (docs/algorithms.md §4): from a speed trace, or from the vibration itself.
//!
//! From vibration, three steps:
//! 1. the ridge of an order family on the STFT ([`crate::signal::ridge`]): a speed per frame, its energy ratio;
//! 2. a smoothing spline through the speeds of the frames that hold the ridge (prominent frames, grown into the
//!    weaker ones whose speed continues theirs; the residual rms set to the frames' own scatter), integrated
//!    exactly to the angle θ₀(t);
//! 3. demodulation: every member's narrow-band order signal on θ₀ (computed order tracking, blocks of `revs`
//!    revolutions at a quarter-block hop) has the phase ψ = Φ − 2π·o·e, where e = θ₀ − θ is the angle error and Φ
//!    the structural phase of the transfer path. The phase increments of the members and channels, each turned
//!    into an angle increment −Δψ/(2πo), are fused by their amplitude-weighted median (a member crossing a
//!    resonance, whose Φ moves fastest, is outvoted) and summed to ê. Φ drifts by up to a few hundred degrees over
//!    a sweep, so ê is only trusted where the ridge is blind: its part faster than `crossover` seconds (ê minus
//!    its Gaussian moving average), which holds speed changes within a frame (torsional fluctuation); the slow
//!    part stays the ridge's. The refined knots are θ₀ − ê_fast at the block centres.
//!
//! The angle zero is arbitrary (θ = 0 at the first knot) and the model says so ([`ShaftAngle::zero_known`]);
//! phases between channels are exact, since every channel shares the one angle.

use crate::error::{check, Error, Result};
use crate::signal::angle::ShaftAngle;
use crate::signal::order::{cot, Blocks};
use crate::signal::resample::{default_spr, AnglePlan, PASS};
use crate::signal::ridge::{track, Family, Rescan, Ridge, RidgeOptions};
use crate::signal::spline::CubicSpline;
use ndarray::ArrayView2;
use std::f64::consts::PI;

/// The demodulation step of [`angle_from_vibration`].
#[derive(Debug, Clone, Copy)]
pub struct Refinement {
    /// Block length of the narrow-band order signals, revolutions.
    pub revs: f64,
    /// Time scale below which the demodulated phase corrects the ridge, s.
    pub crossover: f64,
    /// Members and channels within this many dB of the strongest at a block vote on its angle increment.
    pub dynamic_db: f64,
}

/// Block-centre times [s] and the demodulation's correction there [rev].
pub type Correction = (Vec<f64>, Vec<f64>);

/// The result of [`angle_from_vibration`].
#[derive(Debug, Clone)]
pub struct Tacholess {
    pub angle: ShaftAngle,
    pub ridge: Ridge,
    /// The frames whose speed shaped the angle (they hold the ridge, off the range's bounds).
    pub used: Vec<bool>,
    /// Block-centre times [s] and the demodulation's correction there [rev] (empty without refinement).
    pub correction: Correction,
}

/// The shaft angle of the record `x` (channels × samples) from the ridge of `family`.
pub fn angle_from_vibration(
    x: ArrayView2<f64>,
    fs: f64,
    family: &Family,
    opt: RidgeOptions,
    refine: Option<Refinement>,
) -> Result<Tacholess> {
    let flat = x.as_standard_layout();
    check::all_finite("x", flat.as_slice().expect("standard layout"))?;
    if let Some(r) = refine {
        check::positive("refine_revs", r.revs)?;
        check::positive("crossover", r.crossover)?;
        check::positive("dynamic_db", r.dynamic_db)?;
    }
    let mut ridge = track(x, fs, family, opt)?;
    let used = check_ridge(&mut ridge, x, fs, family, opt)?;
    let angle0 = integrate_ridge(&ridge, &used)?.with_record(x.ncols(), fs);
    let (angle, correction) = match refine {
        None => (angle0, (Vec::new(), Vec::new())),
        Some(r) => demodulate(&angle0, x, fs, family, r)?,
    };
    Ok(Tacholess {
        angle,
        ridge,
        used,
        correction,
    })
}

/// Which frames hold the ridge, and θ₀; errors when the range misses the speed or the family has no ridge.
///
/// Runs of frames of prominence ≥ [`STRONG`] seed the ridge; it then grows frame by frame towards both ends (and into
/// gaps): a frame within [`GAP`] frames of a used one is re-scanned within [`AGREE`] of the speed that continues the
/// used frames, and joins if its comb there scores [`WEAK`] robust deviations above its median. So a weak but
/// continuous start of a run-up is kept (even where the global path took an alias), and noise is not.
fn check_ridge(r: &mut Ridge, x: ArrayView2<f64>, fs: f64, family: &Family, opt: RidgeOptions) -> Result<Vec<bool>> {
    let n = r.time.len();
    let outside = (0..n).filter(|&i| r.at_bound[i] || r.octave[i]).count();
    let (lo, hi) = opt.rpm_range;
    if 2 * outside > n {
        return Err(Error::arg(
            "rpm_range",
            format!(
                "the ridge of order {} sits on a bound of ({lo}, {hi}) rpm, or twice or half its speed outside the range fits better, in {:.0} % of the frames: the shaft speed lies outside rpm_range",
                family.order,
                100.0 * outside as f64 / n as f64
            ),
        ));
    }
    let inside = |i: usize| !r.at_bound[i] && !r.octave[i];
    // Seeds: runs of at least SEED_RUN consecutive prominent frames (an isolated prominent frame may be an alias).
    let strong: Vec<bool> = (0..n).map(|i| inside(i) && r.prominence[i] >= STRONG).collect();
    let mut used = vec![false; n];
    let mut i = 0;
    while i < n {
        let start = i;
        while i < n && strong[i] {
            i += 1;
        }
        if i - start >= SEED_RUN {
            used[start..i].iter_mut().for_each(|u| *u = true);
        }
        i += 1;
    }
    let n_strong = used.iter().filter(|u| **u).count();
    if n_strong < 8 || 10 * n_strong < n {
        let mut p = r.prominence.clone();
        p.sort_by(f64::total_cmp);
        return Err(Error::arg(
            "order",
            format!(
                "no ridge of order {} (family of {} members) in {lo}–{hi} rpm: only {n_strong} of {n} frames hold it (prominence {STRONG} or more in runs of {SEED_RUN}; the median frame has {:.1}); check that x has energy at this order and that rpm_range holds the shaft speed",
                family.order,
                family.members.len(),
                p[n / 2]
            ),
        ));
    }
    // Grow: each pass re-scans the frames near used ones (within GAP) around the speed that continues the nearest
    // used frames (a least-squares line through the ten closest), within AGREE; a frame whose best comb there stands
    // WEAK robust deviations above its median joins, with that speed (the global path may have taken an alias).
    let rescan = Rescan::new(fs, opt, r);
    let (s_lo, s_hi) = (lo / 60.0, hi / 60.0);
    loop {
        let mut grown = false;
        for i in 0..n {
            if used[i] || !used[i.saturating_sub(GAP)..(i + GAP + 1).min(n)].iter().any(|u| *u) {
                continue;
            }
            let expected = local_line(r, &used, i) / 60.0;
            if !(expected > s_lo * (1.0 + AGREE) && expected < s_hi / (1.0 + AGREE)) {
                continue;
            }
            let (s, score) = rescan.best_near(x, &family.members, i, expected, AGREE);
            let z = if r.score_spread[i] > 0.0 {
                (score - r.score_median[i]) / r.score_spread[i]
            } else {
                0.0
            };
            if z >= WEAK {
                r.rpm[i] = 60.0 * s;
                r.prominence[i] = z;
                r.octave[i] = false;
                used[i] = true;
                grown = true;
            }
        }
        if !grown {
            return Ok(used);
        }
    }
}

/// The speed [rpm] at frame `i` of the least-squares line through the ten used frames closest to it.
fn local_line(r: &Ridge, used: &[bool], i: usize) -> f64 {
    let mut near: Vec<usize> = (0..used.len()).filter(|&j| used[j]).collect();
    near.sort_by_key(|&j| j.abs_diff(i));
    near.truncate(10);
    let m = near.len() as f64;
    let tm = near.iter().map(|&j| r.time[j]).sum::<f64>() / m;
    let vm = near.iter().map(|&j| r.rpm[j]).sum::<f64>() / m;
    let (sxy, sxx) = near.iter().fold((0.0, 0.0), |(a, b), &j| {
        let dt = r.time[j] - tm;
        (a + dt * (r.rpm[j] - vm), b + dt * dt)
    });
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    vm + slope * (r.time[i] - tm)
}

/// Frames this prominent, in runs of [`SEED_RUN`], seed the ridge.
const STRONG: f64 = 6.0;
const SEED_RUN: usize = 8;
/// Frames this prominent extend it when their speed agrees.
const WEAK: f64 = 3.0;
/// A frame grows the ridge when a used frame lies within this many frames of it.
const GAP: usize = 4;
/// Relative speed agreement with the extrapolated ridge.
const AGREE: f64 = 0.03;

/// The smoothing spline of the used frames' speeds [rev/s] vs time, each frame weighted by its local scatter:
/// the robust spread of the second differences four frames apart (frames overlap by 3/4) among its ±20 used
/// neighbours (the ridge is noisier at low speed, where fewer members carry energy).
fn speed_spline(r: &Ridge, used: &[bool]) -> Result<CubicSpline> {
    let (t, s): (Vec<f64>, Vec<f64>) = r
        .time
        .iter()
        .zip(&r.rpm)
        .zip(used)
        .filter(|(_, u)| **u)
        .map(|((t, v), _)| (*t, v / 60.0))
        .unzip();
    let n = s.len();
    let d2: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(4), (i + 4).min(n - 1));
            (s[b] - 2.0 * s[i] + s[a]).abs()
        })
        .collect();
    let sigma: Vec<f64> = (0..n)
        .map(|i| {
            let mut w: Vec<f64> = d2[i.saturating_sub(20)..(i + 21).min(n)].to_vec();
            w.sort_by(f64::total_cmp);
            (1.4826 * w[w.len() / 2] / 6f64.sqrt()).max(1e-6 * s[i])
        })
        .collect();
    CubicSpline::smoothing_weighted(&t, &s, &sigma)
}

/// θ₀: the speed spline of the used frames, from the first to the last used frame, integrated exactly.
fn integrate_ridge(r: &Ridge, used: &[bool]) -> Result<ShaftAngle> {
    let spline = speed_spline(r, used)?;
    let (first, last) = spline.domain();
    let grid: Vec<f64> = r.time.iter().copied().filter(|&v| v >= first && v <= last).collect();
    let mut seg = 0;
    let mut rpm = Vec::with_capacity(grid.len());
    for &v in &grid {
        seg = spline.segment(v, seg);
        rpm.push(60.0 * spline.eval_in(seg, v).0);
    }
    if let Some(i) = rpm.iter().position(|&v| v <= 0.0) {
        return Err(Error::numerical(format!(
            "the smoothed ridge speed reaches {:.3} rpm at t = {:.3} s: the ridge is too sparse to integrate",
            rpm[i], grid[i]
        )));
    }
    ShaftAngle::from_rpm(&grid, &rpm)
}

/// Step 3 of the module doc: refine `angle0` by the phase of the family's narrow-band order signals.
fn demodulate(
    angle0: &ShaftAngle,
    x: ArrayView2<f64>,
    fs: f64,
    family: &Family,
    r: Refinement,
) -> Result<(ShaftAngle, Correction)> {
    let n = x.ncols();
    let probe = AnglePlan::new(angle0, fs, n, 16, None, 0.02)?;
    let top = probe.top_speed();
    let members: Vec<f64> = family
        .members
        .iter()
        .copied()
        .filter(|&o| o * top <= PASS * fs)
        .collect();
    if members.is_empty() {
        return Err(Error::arg(
            "order",
            format!(
                "no member of the family lies below 0.4·fs = {} Hz at the top speed",
                PASS * fs
            ),
        ));
    }
    let spr = default_spr(members[members.len() - 1]);
    let plan = AnglePlan::new(angle0, fs, n, spr, None, 0.02)?;
    let blocks = Blocks::new(&plan, angle0, r.revs, 0.75).map_err(|e| match e {
        Error::InvalidArgument { reason, .. } => Error::arg("refine_revs", reason),
        other => other,
    })?;
    if blocks.len() < 4 {
        return Err(Error::arg(
            "refine_revs",
            format!(
                "blocks of {} rev leave {} blocks in the angle span",
                r.revs,
                blocks.len()
            ),
        ));
    }
    let y = plan.resample(x)?;
    let z = cot(&plan, y.view(), &blocks, &members);
    let spr_f = spr as f64;
    let chosen = strongest_per_cluster(&members, &z, 2.0 * spr_f / blocks.nb as f64);
    let nb = blocks.len();
    let floor = 10f64.powf(-r.dynamic_db / 20.0);
    // ê at the block centres: the weighted median of the members' angle increments, summed.
    let mut e = vec![0.0; nb];
    let mut votes: Vec<(f64, f64)> = Vec::new();
    for b in 0..nb - 1 {
        votes.clear();
        for &k in &chosen {
            for c in 0..z.dim().0 {
                let inc = z[[c, k, b + 1]] * z[[c, k, b]].conj();
                votes.push((-inc.arg() / (2.0 * PI * members[k]), inc.norm().sqrt()));
            }
        }
        let top = votes.iter().map(|v| v.1).fold(0.0, f64::max);
        votes.retain(|v| v.1 > 0.0 && v.1 >= floor * top);
        e[b + 1] = e[b] + weighted_median(&mut votes);
    }
    let t = &blocks.time;
    let fast: Vec<f64> = (0..nb)
        .map(|b| e[b] - gaussian_mean(t, &e, t[b], r.crossover))
        .collect();
    // Knots at the block centres, and at θ₀'s own ends (with the nearest block's correction) to keep its span.
    let (a0, a1) = angle0.revolutions();
    let (s0, s1) = angle0.span();
    // Blocks closer than half a hop to an end give way to the end knot (a short last segment would bend the speed).
    let half_hop = 0.5 * (t[nb - 1] - t[0]) / (nb - 1) as f64;
    let mut theta = vec![a0 - fast[0]];
    let mut times = vec![s0];
    for b in 0..nb {
        if t[b] - s0 >= half_hop && s1 - t[b] >= half_hop {
            theta.push(blocks.theta_start[b] + 0.5 * blocks.nb as f64 / spr_f - fast[b]);
            times.push(t[b]);
        }
    }
    theta.push(a1 - fast[nb - 1]);
    times.push(s1);
    if let Some(b) = theta.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::numerical(format!(
            "the demodulated angle runs backwards near t = {:.3} s; pass refine=False",
            times[b]
        )));
    }
    let angle = ShaftAngle::from_angle_knots(&theta, &times)?.with_record(n, fs);
    Ok((angle, (t.clone(), fast)))
}

/// Of members closer than `gap` orders (one line in a block), the one with the most energy over the blocks.
fn strongest_per_cluster(
    members: &[f64],
    z: &ndarray::Array3<rustfft::num_complex::Complex64>,
    gap: f64,
) -> Vec<usize> {
    let energy = |k: usize| -> f64 { z.slice(ndarray::s![.., k, ..]).iter().map(|v| v.norm_sqr()).sum() };
    let mut chosen: Vec<usize> = Vec::new();
    let mut cluster_end = f64::NEG_INFINITY;
    for (k, &o) in members.iter().enumerate() {
        if o - cluster_end < gap {
            let last = chosen.last_mut().expect("a cluster is open");
            if energy(k) > energy(*last) {
                *last = k;
            }
        } else {
            chosen.push(k);
        }
        cluster_end = o;
    }
    chosen
}

/// The weighted median of (value, weight) pairs (0 if there are none).
fn weighted_median(v: &mut [(f64, f64)]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let half = 0.5 * v.iter().map(|p| p.1).sum::<f64>();
    let mut acc = 0.0;
    for p in v.iter() {
        acc += p.1;
        if acc >= half {
            return p.0;
        }
    }
    v[v.len() - 1].0
}

/// Gaussian-weighted mean of `y(t)` around `at` with standard deviation `sigma` [s] (±3σ).
fn gaussian_mean(t: &[f64], y: &[f64], at: f64, sigma: f64) -> f64 {
    let (a, b) = (
        t.partition_point(|&v| v < at - 3.0 * sigma),
        t.partition_point(|&v| v <= at + 3.0 * sigma),
    );
    let (mut num, mut den) = (0.0, 0.0);
    for i in a..b {
        let w = (-0.5 * ((t[i] - at) / sigma).powi(2)).exp();
        num += w * y[i];
        den += w;
    }
    num / den
}

/// The shaft angle of a speed trace: `trace` × `scale` is the speed in rev/s at every sample (rpm: 1/60, Hz: 1).
/// θ is the trapezoidal integral of the trace from the first sample at or above `min_speed` [rev/s] to the last;
/// knots every `knot_every` samples. The zero is arbitrary.
pub fn angle_from_speed_trace(
    trace: &[f64],
    fs: f64,
    scale: f64,
    min_speed: f64,
    knot_every: usize,
) -> Result<ShaftAngle> {
    check::positive("fs", fs)?;
    check::all_finite("speed", trace)?;
    check::positive("min_speed", min_speed)?;
    let s: Vec<f64> = trace.iter().map(|v| v * scale).collect();
    let (n0, n1) = match (
        s.iter().position(|&v| v >= min_speed),
        s.iter().rposition(|&v| v >= min_speed),
    ) {
        (Some(a), Some(b)) if b > a => (a, b),
        _ => {
            let top = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            return Err(Error::arg(
                "speed",
                format!(
                    "the trace never exceeds the minimum speed over two samples (its top is {:.4} rpm)",
                    60.0 * top
                ),
            ));
        }
    };
    let step = knot_every.max(1);
    let mut idx: Vec<usize> = (n0..=n1).step_by(step).collect();
    if *idx.last().expect("n1 > n0") != n1 {
        idx.push(n1);
    }
    if idx.len() < 3 {
        return Err(Error::arg(
            "speed",
            format!("the trace is above the minimum speed for only {} samples", n1 - n0 + 1),
        ));
    }
    let (mut theta, mut acc, mut k) = (Vec::with_capacity(idx.len()), 0.0, 0);
    for n in n0..=n1 {
        if n > n0 {
            acc += 0.5 * (s[n - 1] + s[n]) / fs;
        }
        if idx[k] == n {
            theta.push(acc);
            k += 1;
        }
    }
    if let Some(i) = theta.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::arg(
            "speed",
            format!(
                "the trace's mean over {:.4}–{:.4} s is not positive: the angle must advance",
                idx[i] as f64 / fs,
                idx[i + 1] as f64 / fs
            ),
        ));
    }
    let t: Vec<f64> = idx.iter().map(|&n| n as f64 / fs).collect();
    Ok(ShaftAngle::from_angle_knots(&theta, &t)?.with_record(trace.len(), fs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_speed_trace_integrates_to_the_angle() {
        // rpm = 600 + 120 t on [0, 5] s at 1 kHz: θ = 10 t + t² rev.
        let fs = 1000.0;
        let trace: Vec<f64> = (0..5001).map(|n| 600.0 + 120.0 * n as f64 / fs).collect();
        let a = angle_from_speed_trace(&trace, fs, 1.0 / 60.0, 0.1, 5).unwrap();
        assert!(!a.zero_known());
        let q = [0.5, 2.0, 4.5];
        let (th, w) = a.angle_at(&q, "t").unwrap();
        for ((&t, th), w) in q.iter().zip(th).zip(w) {
            assert!((th - (10.0 * t + t * t)).abs() < 1e-6, "{th}");
            assert!((w - (10.0 + 2.0 * t)).abs() < 1e-4, "{w}");
        }
        let e = angle_from_speed_trace(&[0.0; 100], fs, 1.0, 0.1, 5)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("speed:"), "{e}");
    }

    #[test]
    fn weighted_median_picks_the_middle_weight() {
        let mut v = vec![(3.0, 1.0), (1.0, 1.0), (2.0, 5.0), (10.0, 1.0)];
        assert_eq!(weighted_median(&mut v), 2.0);
        assert_eq!(weighted_median(&mut []), 0.0);
    }
}
