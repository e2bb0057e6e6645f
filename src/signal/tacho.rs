//! Tachometer pulse trains → clean pulse times with their angle indices.
//!
//! Edges: a Schmitt trigger (arm below the low level, fire above the high level) and, inside each armed
//! transition, the mid-level crossing interpolated between samples, t = (i + (L − x[i])/(x[i+1] − x[i]))/fs.
//! One edge polarity is used, never the pulse centre (not a fixed angle while the shaft accelerates).
//!
//! Cleaning, against the expected interval m at each pulse (a robust local trend of the intervals, see
//! [`expected_intervals`]): an interval shorter than m/1.5 holds a glitch, and the pulse whose removal leaves
//! the merged interval closest to m is dropped; an interval of about j·m (j ≥ 2) hides j − 1 missing pulses,
//! which advance the angle index by j. Missing pulses are not invented as knots: the angle model is pinned at
//! the real pulses only, each at its true angle index.

use crate::error::{check, Error, Result};
use crate::named::Named;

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
    /// Schmitt-trigger levels (low, high) in the tacho's unit.
    pub levels: (f64, f64),
    /// Edges found before cleaning.
    pub n_edges: usize,
    /// Times of the edges dropped as glitches, s.
    pub dropped: Vec<f64>,
    /// Angle indices (pulse k is at angle k/ppr) of the pulses found missing.
    pub inserted: Vec<i64>,
}

/// Clean pulses: edge times (s, delay not yet removed) and the angle index of each.
#[derive(Debug, Clone)]
pub struct Pulses {
    pub times: Vec<f64>,
    pub index: Vec<i64>,
    pub report: CleaningReport,
}

/// Glitch threshold: an interval below m/GLITCH_RATIO holds an extra pulse.
const GLITCH_RATIO: f64 = 1.5;
/// Intervals in the window of the local trend (odd).
const TREND_WINDOW: usize = 11;

/// Levels from the 1st and 99th percentiles: hysteresis band between 30 % and 70 % of that range.
pub fn default_levels(tacho: &[f64]) -> Result<(f64, f64)> {
    let mut v = tacho.to_vec();
    let n = v.len();
    let k1 = ((n - 1) as f64 * 0.01).round() as usize;
    let k99 = ((n - 1) as f64 * 0.99).round() as usize;
    let p1 = *v.select_nth_unstable_by(k1, f64::total_cmp).1;
    let p99 = *v.select_nth_unstable_by(k99, f64::total_cmp).1;
    if p99 <= p1 {
        return Err(Error::arg(
            "tacho",
            format!("is flat between its 1st and 99th percentiles ({p1}): no pulses, or pulses high for under 1 % of the record (then pass levels=(low, high))"),
        ));
    }
    Ok((p1 + 0.3 * (p99 - p1), p1 + 0.7 * (p99 - p1)))
}

/// Sub-sample edge times, s: one per armed low → high transition (or high → low for falling edges).
pub fn detect_edges(tacho: &[f64], fs: f64, levels: (f64, f64), edge: Edge) -> Vec<f64> {
    let sign = if edge == Edge::Rising { 1.0 } else { -1.0 };
    let (lo, hi) = if edge == Edge::Rising {
        levels
    } else {
        (-levels.1, -levels.0)
    };
    let mid = 0.5 * (lo + hi);
    let mut edges = Vec::new();
    let mut armed_at: Option<usize> = None;
    for (i, &raw) in tacho.iter().enumerate() {
        let v = sign * raw;
        match armed_at {
            None if v < lo => armed_at = Some(i),
            Some(a) if v > hi => {
                // The last mid-level crossing of this transition, between samples j and j + 1.
                let mut j = i - 1;
                while j > a && sign * tacho[j] >= mid {
                    j -= 1;
                }
                let (x0, x1) = (sign * tacho[j], sign * tacho[j + 1]);
                let frac = if x1 > x0 {
                    ((mid - x0) / (x1 - x0)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                edges.push((j as f64 + frac) / fs);
                armed_at = None;
            }
            Some(_) if v < lo => armed_at = Some(i),
            _ => {}
        }
    }
    edges
}

/// The expected interval at each interval: a robust straight-line trend (Theil–Sen) of log-interval against
/// interval mid-time over the nearest `TREND_WINDOW` intervals. Robust to isolated glitches and gaps (up to
/// 3 outliers in 11), and follows a run-up's changing speed, which a plain running median would not at the
/// start of a ramp (there the intervals shrink by half within nine revolutions).
fn expected_intervals(times: &[f64]) -> Vec<f64> {
    let n = times.len() - 1;
    let iv: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).ln()).collect();
    let tm: Vec<f64> = times.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let w = TREND_WINDOW.min(n);
    let mut slopes = Vec::with_capacity(w * w / 2);
    let mut inter = Vec::with_capacity(w);
    (0..n)
        .map(|j| {
            let start = j.saturating_sub(w / 2).min(n - w);
            let r = start..start + w;
            slopes.clear();
            for a in r.clone() {
                for b in a + 1..r.end {
                    slopes.push((iv[b] - iv[a]) / (tm[b] - tm[a]));
                }
            }
            let slope = if slopes.is_empty() { 0.0 } else { median(&mut slopes) };
            inter.clear();
            inter.extend(r.map(|i| iv[i] - slope * (tm[i] - tm[j])));
            median(&mut inter).exp()
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let k = n / 2;
    let upper = *v.select_nth_unstable_by(k, f64::total_cmp).1;
    if n % 2 == 1 {
        upper
    } else {
        let lower = v[..k].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    }
}

/// Drop glitch pulses: returns the kept times and the dropped ones.
fn drop_glitches(times: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let m = expected_intervals(times);
    let mut keep = vec![true; times.len()];
    let mut dropped = Vec::new();
    // Walk the intervals between kept pulses; `prev` is the previous kept pulse.
    let mut prev = 0usize;
    let mut i = 1usize;
    while i < times.len() {
        let expect = m[(i - 1).min(m.len() - 1)];
        if times[i] - times[prev] < expect / GLITCH_RATIO {
            // Either `prev` or `i` is the glitch: keep the pair whose merged interval is closest to m.
            let before = (0..prev).rev().find(|&k| keep[k]);
            let after = i + 1 < times.len();
            let cost = |a: f64, b: f64| ((b - a) / expect).ln().abs();
            let drop_prev = before.map(|b| cost(times[b], times[i]));
            let drop_this = if after {
                Some(cost(times[prev], times[i + 1]))
            } else {
                None
            };
            let drop_i = match (drop_prev, drop_this) {
                (Some(p), Some(t)) => t <= p,
                (None, _) => true,
                (Some(_), None) => false,
            };
            if drop_i {
                keep[i] = false;
                dropped.push(times[i]);
                i += 1;
            } else {
                keep[prev] = false;
                dropped.push(times[prev]);
                prev = i;
                i += 1;
            }
            continue;
        }
        prev = i;
        i += 1;
    }
    let kept = times.iter().zip(&keep).filter(|(_, &k)| k).map(|(&t, _)| t).collect();
    dropped.sort_by(f64::total_cmp);
    (kept, dropped)
}

/// Angle indices of clean pulses: an interval of about j·m advances the index by j (j − 1 pulses missing).
fn assign_indices(times: &[f64]) -> (Vec<i64>, Vec<i64>) {
    let m = expected_intervals(times);
    let mut index = Vec::with_capacity(times.len());
    let mut missing = Vec::new();
    let mut k = 0i64;
    index.push(0);
    for (j, w) in times.windows(2).enumerate() {
        let ratio = (w[1] - w[0]) / m[j];
        let step = if ratio >= GLITCH_RATIO {
            ratio.round().max(2.0) as i64
        } else {
            1
        };
        missing.extend(k + 1..k + step);
        k += step;
        index.push(k);
    }
    (index, missing)
}

/// Pulses of a tacho record: edges, glitch removal, missing-pulse indexing. Needs at least 3 clean pulses.
pub fn pulses_from_tacho(tacho: &[f64], fs: f64, levels: Option<(f64, f64)>, edge: Edge) -> Result<Pulses> {
    check::positive("fs", fs)?;
    if tacho.is_empty() {
        return Err(Error::arg("tacho", "is empty"));
    }
    check::all_finite("tacho", tacho)?;
    let levels = match levels {
        Some((lo, hi)) => {
            check::finite("levels", lo)?;
            check::finite("levels", hi)?;
            if lo >= hi {
                return Err(Error::arg("levels", format!("need low < high, got ({lo}, {hi})")));
            }
            (lo, hi)
        }
        None => default_levels(tacho)?,
    };
    let edges = detect_edges(tacho, fs, levels, edge);
    if edges.is_empty() {
        let (mn, mx) = tacho
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        return Err(Error::arg(
            "tacho",
            format!(
                "no pulse crosses the levels ({}, {}) (the signal spans [{mn}, {mx}])",
                levels.0, levels.1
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
    let (times, dropped) = if edges.len() > 3 {
        drop_glitches(&edges)
    } else {
        (edges, Vec::new())
    };
    if times.len() < 3 {
        return Err(Error::arg(
            "tacho",
            format!(
                "has only {} pulse(s) left after removing glitches; at least 3 are needed",
                times.len()
            ),
        ));
    }
    let (index, inserted) = if times.len() > 3 {
        assign_indices(&times)
    } else {
        ((0..times.len() as i64).collect(), Vec::new())
    };
    Ok(Pulses {
        times,
        index,
        report: CleaningReport {
            levels,
            n_edges,
            dropped,
            inserted,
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
    }
}
