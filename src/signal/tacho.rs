//! Tachometer pulse trains → clean pulse times with their angle indices.
//!
//! Edges: a Schmitt trigger (arm below the low level, fire above the high level) and, inside each armed
//! transition, the mid-level crossing interpolated between samples, t = (i + (L − x[i])/(x[i+1] − x[i]))/fs.
//! One edge polarity is used, never the pulse centre (not a fixed angle while the shaft accelerates). By default
//! the levels follow the tacho's slow baseline ([`pulse_levels`](super::pulse_levels)), in blocks of two of the
//! longest pulse periods a first pass finds.
//!
//! Cleaning, against the expected interval m at each pulse (a robust local trend of the intervals, see
//! [`pulse_timing`](super::pulse_timing)):
//! 1. spikes: an edge whose pulse stays high for under 30 % of the typical duty cycle (measured where a pulse is
//!    at least 4 samples high) is a glitch or a noise edge, not a pulse;
//! 2. glitches: an interval shorter than m/1.5 holds an extra pulse, and the pulse whose removal leaves the
//!    intervals around it closest to m is dropped;
//! 3. gaps: an interval of about j·m (j ≥ 2) hides j − 1 missing pulses, which advance the angle index by j;
//! 4. timing: a pulse further than 10 % of a period (or 8 robust standard deviations) from where its neighbours
//!    put it (a cubic in the angle index through the four nearest pulses) is dropped (a noise edge that passed
//!    1–3).
//!
//! Missing pulses are not invented as knots: the angle model is pinned at the real pulses only, each at its true
//! angle index. The [`CleaningReport`] says how far the kept pulses sit from a smooth timing (the worst and rms
//! deviation, in pulse periods), which tells a good tacho from a poor one.

use crate::error::{check, Error, Result};
use crate::named::Named;
use crate::signal::pulse_levels::{check_not_flat, median, tracking_levels, Levels};
use crate::signal::pulse_timing::{
    assign_indices, drop_glitches, drop_off_timing, drop_spikes, timing_residuals, Crossing,
};

/// Which edge of the pulse marks the angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Edge {
    Rising,
    Falling,
}

impl Named for Edge {
    const NAMES: &'static [(&'static str, Self)] = &[("rising", Edge::Rising), ("falling", Edge::Falling)];
}

/// What the cleaning did, for the user to audit.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CleaningReport {
    /// Schmitt-trigger levels (low, high) in the tacho's unit; for levels that follow the baseline, their median.
    pub levels: (f64, f64),
    /// How far the low level moves over the record (max − min), tacho unit (0 for fixed levels).
    pub baseline_drift: f64,
    /// Edges found before cleaning.
    pub n_edges: usize,
    /// Times of the edges dropped (spikes, glitches, edges off the pulse timing), s.
    pub dropped: Vec<f64>,
    /// Angle indices (pulse k is at angle k/ppr) of the pulses found missing.
    pub inserted: Vec<i64>,
    /// Largest distance of a kept pulse (with neighbours on both sides) from where its neighbours put it, in
    /// pulse periods.
    pub max_deviation: f64,
    /// Rms of those distances, pulse periods.
    pub rms_deviation: f64,
    /// Median fraction of a pulse period the signal spends past the mid level after an edge (NaN if unmeasured).
    pub duty: f64,
    /// Rms of the interpolation-error correction applied to the edge times, samples (0: none applied).
    pub edge_correction: f64,
}

/// Clean pulses: edge times (s, delay not yet removed) and the angle index of each.
#[derive(Debug, Clone)]
pub struct Pulses {
    pub times: Vec<f64>,
    pub index: Vec<i64>,
    pub report: CleaningReport,
}

/// A channel where more than this fraction of the edges is dropped, or whose kept pulses deviate from a smooth
/// timing by more than this rms (pulse periods), is not a pulse train.
const MAX_DROPPED_FRACTION: f64 = 0.5;
const MAX_RMS_DEVIATION: f64 = 0.15;
/// Samples per pulse period below which edges cannot be timed (the fastest clean pulses may come 2.5 % closer).
const MIN_SAMPLES_PER_PULSE: f64 = 4.0;

/// Levels whose low and high values each vary by less than this fraction of the pulse height over the first
/// pass's blocks are not refined by a second pass (see [`pulses_from_tacho`]).
const FLAT_LEVELS: f64 = 0.005;

/// Sub-sample edge times: one per armed low → high transition (or high → low for falling edges).
fn detect_edges(tacho: &[f64], fs: f64, levels: &Levels, edge: Edge) -> Vec<Crossing> {
    let rising = edge == Edge::Rising;
    let sign = if rising { 1.0 } else { -1.0 };
    let oriented = |(l, h): (f64, f64)| if rising { (l, h) } else { (-h, -l) };
    // The mid level at a sample of the look back from an edge (a few samples, once per edge).
    let mid = |k: usize| {
        let (l, h) = oriented(levels.at(k));
        0.5 * (l + h)
    };
    let mut edges: Vec<Crossing> = Vec::new();
    let mut armed_at: Option<usize> = None;
    let mut high_since: Option<f64> = None;
    let mut below = false; // the previous sample was below the mid level
    let mut start = 0;
    // Stretch by stretch of one line of the levels: no search per sample.
    for (end, line) in levels.lines(tacho.len()) {
        if end <= start {
            continue;
        }
        // Bounds of the levels over the stretch (a line: at its ends), widened by far more than the rounding of
        // `Line::at`: a sample beyond them takes the same branch as with the exact levels, which are computed
        // only for the samples near a level (the transitions).
        let ((la, ha), (lb, hb)) = (oriented(line.at(start)), oriented(line.at(end - 1)));
        let margin = 1e-9 * (1.0 + la.abs().max(ha.abs()).max(lb.abs()).max(hb.abs()) + line.scale());
        let (lo_min, lo_max) = (la.min(lb) - margin, la.max(lb) + margin);
        let hi_min = ha.min(hb) - margin;
        let mid_max = (0.5 * (la + ha)).max(0.5 * (lb + hb)) + margin;
        for (i, &raw) in tacho.iter().enumerate().take(end).skip(start) {
            let v = sign * raw;
            if high_since.is_none() || v >= mid_max {
                // Surely not below the mid level (so no pulse end), and surely below the low level (arm) or
                // surely between the levels while armed, or above the low level while not armed.
                if v < lo_min {
                    below = false;
                    armed_at = Some(i);
                    continue;
                }
                if v >= lo_max && (armed_at.is_none() || v <= hi_min) {
                    below = false;
                    continue;
                }
            }
            let (lo, hi) = oriented(line.at(i));
            if let Some(t0) = high_since {
                // The pulse ends at the first of two samples in a row below the mid level (one is a noise dip).
                let now_below = v < 0.5 * (lo + hi);
                if now_below && below {
                    if let Some(e) = edges.last_mut() {
                        e.width = (i - 1) as f64 / fs - t0;
                    }
                    high_since = None;
                }
                below = now_below;
            }
            match armed_at {
                None if v < lo => armed_at = Some(i),
                Some(a) if v > hi => {
                    // The last mid-level crossing of this transition, between samples j and j + 1.
                    let mut j = i - 1;
                    while j > a && sign * tacho[j] >= mid(j) {
                        j -= 1;
                    }
                    let (x0, x1) = (sign * tacho[j] - mid(j), sign * tacho[j + 1] - mid(j + 1));
                    let frac = if x1 > x0 {
                        (-x0 / (x1 - x0)).clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    let t = (j as f64 + frac) / fs;
                    edges.push(Crossing {
                        t,
                        width: f64::INFINITY,
                    });
                    high_since = Some(t);
                    below = false;
                    armed_at = None;
                }
                Some(_) if v < lo => armed_at = Some(i),
                _ => {}
            }
        }
        start = start.max(end);
    }
    edges
}

/// Pulses of a tacho record: edges, cleaning, indexing. Needs at least 3 clean pulses.
pub fn pulses_from_tacho(tacho: &[f64], fs: f64, levels: Option<(f64, f64)>, edge: Edge) -> Result<Pulses> {
    check::positive("fs", fs)?;
    if tacho.is_empty() {
        return Err(Error::arg("tacho", "is empty"));
    }
    check::all_finite("tacho", tacho)?;
    if let Some((lo, hi)) = levels {
        check::finite("levels", lo)?;
        check::finite("levels", hi)?;
        if lo >= hi {
            return Err(Error::arg("levels", format!("need low < high, got ({lo}, {hi})")));
        }
        return clean(tacho, fs, &Levels::Fixed(lo, hi), edge);
    }
    check_not_flat(tacho)?;
    // First pass with blocks of an eighth of the record (a block that sees a single state borrows its
    // neighbour's levels), then blocks of two of the longest pulse periods found.
    let n = tacho.len();
    let first = tracking_levels(tacho, n / 8);
    let p = match clean(tacho, fs, &first, edge) {
        Ok(p) => p,
        Err(e) => return clean(tacho, fs, &tracking_levels(tacho, n), edge).map_err(|_| e),
    };
    // Finer blocks matter only where the levels move. Levels flat over the record's eighths to FLAT_LEVELS of the
    // pulse height move the mid level, and with it an edge of r samples' rise, by at most FLAT_LEVELS · r samples
    // (0.01 samples for the two-sample edges of a simulated tacho): the first pass stands.
    if first.flat_within(FLAT_LEVELS) {
        return Ok(p);
    }
    let longest = p
        .times
        .windows(2)
        .zip(p.index.windows(2))
        .map(|(t, k)| (t[1] - t[0]) / (k[1] - k[0]) as f64)
        .fold(0.0, f64::max);
    let block = ((2.0 * longest * fs).ceil() as usize).clamp(16, n);
    Ok(clean(tacho, fs, &tracking_levels(tacho, block), edge).unwrap_or(p))
}

/// The error for pulses closer than `MIN_SAMPLES_PER_PULSE` samples (`samples` apart).
fn undersampled(samples: f64, fs: f64) -> Error {
    Error::arg(
        "tacho",
        format!(
            "its pulses come {samples:.2} samples apart (at fs = {fs} Hz): the edges need at least \
             {MIN_SAMPLES_PER_PULSE} samples per pulse period to be timed; record at a higher rate or use fewer \
             pulses per revolution"
        ),
    )
}

/// Edges with `levels`, then the cleaning of the module notes.
fn clean(tacho: &[f64], fs: f64, levels: &Levels, edge: Edge) -> Result<Pulses> {
    let (summary, baseline_drift) = levels.summary(tacho.len());
    let edges = detect_edges(tacho, fs, levels, edge);
    if edges.is_empty() {
        let (mn, mx) = tacho
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        return Err(Error::arg(
            "tacho",
            format!(
                "no pulse crosses the levels ({}, {}) (the signal spans [{mn}, {mx}])",
                summary.0, summary.1
            ),
        ));
    }
    if edges.len() < 3 {
        return Err(Error::arg(
            "tacho",
            format!("has only {} pulse(s); the angle model needs at least 3", edges.len()),
        ));
    }
    let n_edges = edges.len();
    let mut gaps: Vec<f64> = edges.windows(2).map(|w| (w[1].t - w[0].t) * fs).collect();
    if median(&mut gaps) < MIN_SAMPLES_PER_PULSE {
        return Err(undersampled(median(&mut gaps), fs));
    }
    let (edges, mut dropped, duty) = drop_spikes(&edges, fs);
    let times: Vec<f64> = edges.iter().map(|e| e.t).collect();
    let (times, glitches) = if times.len() > 3 {
        drop_glitches(&times)
    } else {
        (times, Vec::new())
    };
    dropped.extend(glitches);
    if times.len() < 3 {
        return Err(Error::arg(
            "tacho",
            format!(
                "has only {} pulse(s) left after removing {} glitch(es) of {n_edges} edges; at least 3 are needed",
                times.len(),
                dropped.len()
            ),
        ));
    }
    let index = assign_indices(&times);
    let (times, index, off) = drop_off_timing(times, index);
    dropped.extend(off);
    dropped.sort_by(f64::total_cmp);
    // The report's deviations: of the pulses with neighbours on both sides (at the ends the cubic extrapolates).
    let (e, inside) = timing_residuals(&times, &index, &vec![true; times.len()]);
    let inner: Vec<f64> = e.iter().zip(&inside).filter(|(_, &i)| i).map(|(v, _)| *v).collect();
    let max_deviation = inner.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let rms_deviation = if inner.is_empty() {
        0.0
    } else {
        (inner.iter().map(|v| v * v).sum::<f64>() / inner.len() as f64).sqrt()
    };
    if dropped.len() as f64 > MAX_DROPPED_FRACTION * n_edges as f64 || rms_deviation > MAX_RMS_DEVIATION {
        return Err(Error::arg(
            "tacho",
            format!(
                "does not look like a pulse train: {} of its {n_edges} edges are spikes, glitches or off the \
                 timing of the others, and the rest deviate from a smooth timing by {:.0} % of a period rms; is \
                 it the tachometer channel? (a pulse train sits at two levels with brief transitions)",
                dropped.len(),
                100.0 * rms_deviation
            ),
        ));
    }
    let fastest = times
        .windows(2)
        .zip(index.windows(2))
        .map(|(t, k)| (t[1] - t[0]) * fs / (k[1] - k[0]) as f64)
        .fold(f64::INFINITY, f64::min);
    if fastest < 0.975 * MIN_SAMPLES_PER_PULSE {
        return Err(undersampled(fastest, fs));
    }
    let inserted: Vec<i64> = index.windows(2).flat_map(|w| w[0] + 1..w[1]).collect();
    Ok(Pulses {
        times,
        index,
        report: CleaningReport {
            levels: summary,
            baseline_drift,
            n_edges,
            dropped,
            inserted,
            max_deviation,
            rms_deviation,
            duty,
            edge_correction: 0.0,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1/rev square-ish pulse train at a linearly rising speed, with rising edges at θ = k.
    fn runup_tacho(fs: f64, dur: f64, rise_s: f64) -> (Vec<f64>, Vec<f64>) {
        let theta = |t: f64| (100.0 * t + 45.0 * t * t) / 60.0 + 0.25;
        let n = (fs * dur) as usize;
        let mut x = vec![0.0; n];
        let mut edges = Vec::new();
        let t_of = |k: f64| (-100.0 + (100.0f64.powi(2) + 4.0 * 45.0 * 60.0 * (k - 0.25)).sqrt()) / 90.0;
        for k in 1.. {
            let te = t_of(k as f64);
            if te > dur {
                break;
            }
            edges.push(te);
        }
        for (i, v) in x.iter_mut().enumerate() {
            let t = i as f64 / fs;
            let k = theta(t).floor() as i64;
            // High for the first quarter revolution after each edge; smooth edges of `rise_s`, summed over
            // the neighbouring pulses so that every edge is the whole tanh.
            *v = (k - 1..=k + 1)
                .filter(|&j| j >= 0)
                .map(|j| {
                    let (te, tf) = (t_of(j as f64), t_of(j as f64 + 0.25));
                    0.5 * (1.0 + ((t - te) / rise_s).tanh()) * 0.5 * (1.0 - ((t - tf) / rise_s).tanh())
                })
                .sum();
        }
        (x, edges)
    }

    #[test]
    fn edges_are_found_to_a_small_fraction_of_a_sample() {
        // Edges of about one sample: linear interpolation of the mid-level crossing is good to 5 % of a sample.
        let fs = 10_000.0;
        let (x, truth) = runup_tacho(fs, 5.0, 1e-4);
        let p = pulses_from_tacho(&x, fs, None, Edge::Rising).unwrap();
        assert_eq!(p.times.len(), truth.len());
        for (a, b) in p.times.iter().zip(&truth) {
            assert!((a - b).abs() < 0.05 / fs, "{a} vs {b}");
        }
        assert!(p.report.dropped.is_empty() && p.report.inserted.is_empty());
        assert_eq!(p.index, (0..truth.len() as i64).collect::<Vec<_>>());
    }

    #[test]
    fn glitches_are_dropped_and_gaps_indexed() {
        let fs = 10_000.0;
        let (mut x, truth) = runup_tacho(fs, 8.0, 1e-4);
        // Remove pulses 5 and 20 (zero the signal over their high state) and add a spike mid-interval.
        for &k in &[5usize, 20] {
            let i0 = (truth[k] * fs) as usize - 5;
            let i1 = ((truth[k] + 0.25 * (truth[k + 1] - truth[k])) * fs) as usize + 20;
            x[i0..i1].iter_mut().for_each(|v| *v = 0.0);
        }
        let g = 0.5 * (truth[12] + truth[13]);
        let ig = (g * fs) as usize;
        x[ig..ig + 3].iter_mut().for_each(|v| *v = 1.0);
        let p = pulses_from_tacho(&x, fs, None, Edge::Rising).unwrap();
        assert_eq!(p.report.inserted, vec![5, 20]);
        assert_eq!(p.report.dropped.len(), 1);
        assert!((p.report.dropped[0] - ig as f64 / fs).abs() < 2.0 / fs);
        assert_eq!(p.times.len(), truth.len() - 2);
    }

    #[test]
    fn too_few_pulses_and_flat_signals_are_errors() {
        let e = pulses_from_tacho(&[0.0; 100], 1000.0, None, Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("tacho:"), "{e}");
        let mut x = vec![0.0; 1000];
        x[100..120].iter_mut().for_each(|v| *v = 1.0);
        x[500..520].iter_mut().for_each(|v| *v = 1.0);
        let e = pulses_from_tacho(&x, 1000.0, None, Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.contains("only 2 pulse"), "{e}");
        let e = pulses_from_tacho(&x, 1000.0, Some((2.0, 3.0)), Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no pulse crosses"), "{e}");
        let e = pulses_from_tacho(&x, 1000.0, Some((0.6, 0.4)), Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("levels:"), "{e}");
        // Ten pulses high for 0.5 % of the record: flat between its 1st and 99th percentiles, refused as such
        // (levels from percentiles would be equal), and found with levels given.
        let mut short = vec![0.0; 20_000];
        for k in 0..10 {
            short[1000 + 2000 * k..1010 + 2000 * k]
                .iter_mut()
                .for_each(|v| *v = 5.0);
        }
        let e = pulses_from_tacho(&short, 1000.0, None, Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.contains("is flat between its 1st and 99th percentiles"), "{e}");
        let p = pulses_from_tacho(&short, 1000.0, Some((1.5, 3.5)), Edge::Rising).unwrap();
        assert_eq!(p.times.len(), 10);
    }

    #[test]
    fn the_levels_follow_a_baseline_drifting_by_twice_the_pulse_height() {
        let fs = 10_000.0;
        let (x, truth) = runup_tacho(fs, 5.0, 1e-4);
        let n = x.len() as f64;
        let drifting: Vec<f64> = x.iter().enumerate().map(|(i, v)| v + 2.0 * i as f64 / n).collect();
        let p = pulses_from_tacho(&drifting, fs, None, Edge::Rising).unwrap();
        assert_eq!(p.times.len(), truth.len());
        for (a, b) in p.times.iter().zip(&truth) {
            assert!((a - b).abs() < 0.1 / fs, "{a} vs {b}");
        }
        assert!((p.report.baseline_drift - 2.0).abs() < 0.2, "{:?}", p.report);
        assert!(p.report.max_deviation < 0.01, "{:?}", p.report);
    }

    #[test]
    fn a_spike_before_the_first_pulse_does_not_become_the_angle_zero() {
        // A 3-sample spike 0.8 of a period before the first edge: neither a glitch (the interval is not short)
        // nor a pulse (it is high for 3 samples, not a quarter period).
        let fs = 10_000.0;
        let (mut x, truth) = runup_tacho(fs, 5.0, 1e-4);
        let ts = truth[0] - 0.8 * (truth[1] - truth[0]);
        let i = (ts * fs) as usize;
        x[i..i + 3].iter_mut().for_each(|v| *v = 1.0);
        let p = pulses_from_tacho(&x, fs, None, Edge::Rising).unwrap();
        assert!(
            (p.times[0] - truth[0]).abs() < 0.1 / fs,
            "{} vs {}",
            p.times[0],
            truth[0]
        );
        assert_eq!(p.index, (0..truth.len() as i64).collect::<Vec<_>>());
        assert_eq!(p.report.dropped.len(), 1);
        assert!((p.report.dropped[0] - ts).abs() < 2.0 / fs);
    }

    #[test]
    fn a_channel_that_is_no_pulse_train_is_named_as_such() {
        // Broadband vibration (a deterministic pseudo-random sequence through a short moving average).
        let mut state = 12345u64;
        let white: Vec<f64> = (0..50_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let x: Vec<f64> = white.windows(4).map(|w| w.iter().sum()).collect();
        let e = pulses_from_tacho(&x, 10_000.0, None, Edge::Rising)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("tacho: does not look like a pulse train"), "{e}");
    }
}
