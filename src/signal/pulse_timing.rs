//! The timing tests of tacho cleaning (see [`tacho`](super::tacho)): the local trend of the pulse intervals, and
//! the spike, glitch, gap and timing-consistency steps that use it.

use crate::signal::pulse_levels::median;

/// Glitch threshold: an interval below m/GLITCH_RATIO holds an extra pulse.
const GLITCH_RATIO: f64 = 1.5;
/// Intervals in the window of the local trend (odd).
const TREND_WINDOW: usize = 11;
/// A pulse high for less than this fraction of the typical duty cycle is a spike.
const SPIKE_FRACTION: f64 = 0.3;
/// Pulse widths are judged only where a typical pulse is at least this many samples high.
const SPIKE_MIN_SAMPLES: f64 = 4.0;
/// Timing test: a pulse further than this many periods from its neighbours' prediction is dropped...
const TIMING_TOLERANCE: f64 = 0.1;
/// ... or than this many robust standard deviations of the timing residuals.
const TIMING_SIGMAS: f64 = 8.0;
/// Pulses the timing test fits a cubic through (the nearest, on either side).
const NEIGHBOURS: usize = 4;

/// An edge: its time (s) and how long the signal stays past the mid level after it (s; ∞ at the record's end).
#[derive(Debug, Clone, Copy)]
pub(super) struct Crossing {
    pub t: f64,
    pub width: f64,
}

/// A robust straight-line trend (Theil–Sen) of `y` against `x` over the nearest `TREND_WINDOW` points, evaluated
/// at each point. Robust to isolated outliers (up to 3 in 11), and follows a run-up's changing speed, which a
/// plain running median would not at the start of a ramp (there the intervals shrink by half within nine
/// revolutions).
fn log_trend(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = y.len();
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
                    slopes.push((y[b] - y[a]) / (x[b] - x[a]));
                }
            }
            let slope = if slopes.is_empty() { 0.0 } else { median(&mut slopes) };
            inter.clear();
            inter.extend(r.map(|i| y[i] - slope * (x[i] - x[j])));
            median(&mut inter)
        })
        .collect()
}

/// The expected interval at each interval of `times` (at least 2): the trend of log-interval against mid-time.
fn expected_intervals(times: &[f64]) -> Vec<f64> {
    let iv: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).ln()).collect();
    let tm: Vec<f64> = times.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    log_trend(&tm, &iv).into_iter().map(f64::exp).collect()
}

/// Edges whose pulse is a spike (see the module notes): returns the kept edges, the dropped times and the duty.
pub(super) fn drop_spikes(edges: &[Crossing], fs: f64) -> (Vec<Crossing>, Vec<f64>, f64) {
    let times: Vec<f64> = edges.iter().map(|e| e.t).collect();
    let m = expected_intervals(&times);
    let period = |k: usize| m[k.min(m.len() - 1)];
    let mut duties: Vec<f64> = (0..edges.len())
        .map(|k| edges[k].width / period(k))
        .filter(|d| d.is_finite())
        .collect();
    if duties.is_empty() {
        return (edges.to_vec(), Vec::new(), f64::NAN);
    }
    let duty = median(&mut duties);
    let (mut kept, mut dropped) = (Vec::with_capacity(edges.len()), Vec::new());
    for (k, e) in edges.iter().enumerate() {
        let typical = duty * period(k);
        if typical * fs >= SPIKE_MIN_SAMPLES && e.width < SPIKE_FRACTION * typical {
            dropped.push(e.t);
        } else {
            kept.push(*e);
        }
    }
    (kept, dropped, duty)
}

/// Drop glitch pulses: returns the kept times and the dropped ones.
pub(super) fn drop_glitches(times: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let m = expected_intervals(times);
    let mut keep = vec![true; times.len()];
    let mut dropped = Vec::new();
    // Walk the intervals between kept pulses; `prev` is the previous kept pulse.
    let mut prev = 0usize;
    let mut i = 1usize;
    while i < times.len() {
        let expect = m[(i - 1).min(m.len() - 1)];
        if times[i] - times[prev] < expect / GLITCH_RATIO {
            // Either `prev` or `i` is the glitch: keep the one whose intervals to the kept pulses around the pair
            // (before `prev`, after `i`) are closest to m. At the record's start only the pulse after counts.
            let before = (0..prev).rev().find(|&k| keep[k]);
            let after = (i + 1 < times.len()).then_some(i + 1);
            let cost = |a: f64, b: f64| ((b - a) / expect).ln().abs();
            let around = |k: usize| {
                before.map_or(0.0, |b| cost(times[b], times[k])) + after.map_or(0.0, |a| cost(times[k], times[a]))
            };
            if around(prev) <= around(i) {
                keep[i] = false;
                dropped.push(times[i]);
            } else {
                keep[prev] = false;
                dropped.push(times[prev]);
                prev = i;
            }
            i += 1;
            continue;
        }
        prev = i;
        i += 1;
    }
    let kept = times.iter().zip(&keep).filter(|(_, &k)| k).map(|(&t, _)| t).collect();
    (kept, dropped)
}

/// Angle indices of clean pulses: an interval of about j·m advances the index by j (j − 1 pulses missing).
pub(super) fn assign_indices(times: &[f64]) -> Vec<i64> {
    if times.len() <= 3 {
        return (0..times.len() as i64).collect();
    }
    // First against the trend of the raw intervals, then (until the steps settle, at most 3 times) against the
    // trend of the single-pulse periods interval/step, which missing pulses no longer bias.
    let iv: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let tm: Vec<f64> = times.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let steps_for = |m: &[f64]| -> Vec<i64> {
        iv.iter()
            .zip(m)
            .map(|(t, m)| {
                let ratio = t / m;
                if ratio >= GLITCH_RATIO {
                    ratio.round().max(2.0) as i64
                } else {
                    1
                }
            })
            .collect()
    };
    let mut steps = steps_for(&expected_intervals(times));
    for _ in 0..3 {
        let lp: Vec<f64> = iv.iter().zip(&steps).map(|(t, &s)| (t / s as f64).ln()).collect();
        let m: Vec<f64> = log_trend(&tm, &lp).into_iter().map(f64::exp).collect();
        let next = steps_for(&m);
        if next == steps {
            break;
        }
        steps = next;
    }
    std::iter::once(0)
        .chain(steps.iter().scan(0i64, |k, &s| {
            *k += s;
            Some(*k)
        }))
        .collect()
}

/// How far each pulse sits from where its neighbours put it, in pulse periods, and whether it has neighbours on
/// both sides: the cubic t(k) in the angle index through the `NEIGHBOURS` nearest kept pulses (not the pulse
/// itself), evaluated at the pulse's index, against its time, over the cubic's slope there (the local period),
/// over the square of the distance (pulses) to the nearest neighbour when that is more than one. Through two
/// pulses each side the cubic follows a run-up to a fraction of a percent of a period; at the ends of the record
/// it extrapolates, a few percent on a ramp that changes speed by a quarter within a revolution.
pub(super) fn timing_residuals(times: &[f64], index: &[i64], keep: &[bool]) -> (Vec<f64>, Vec<bool>) {
    let kept: Vec<usize> = (0..times.len()).filter(|&k| keep[k]).collect();
    let mut e = vec![0.0; times.len()];
    let mut inside = vec![false; times.len()];
    if kept.len() <= NEIGHBOURS {
        return (e, inside);
    }
    for (pos, &k) in kept.iter().enumerate() {
        let window = &kept[pos.saturating_sub(NEIGHBOURS)..(pos + 1 + NEIGHBOURS).min(kept.len())];
        let mut near: Vec<usize> = window.iter().copied().filter(|&j| j != k).collect();
        near.sort_by_key(|&j| (index[j] - index[k]).abs());
        near.truncate(NEIGHBOURS);
        // Normal equations of t − t_k ≈ c₀ + c₁u + c₂u² + c₃u³ (exact through the 4 points), u = index − index_k.
        let mut a = nalgebra::Matrix4::<f64>::zeros();
        let mut r = nalgebra::Vector4::<f64>::zeros();
        for &j in &near {
            let u = (index[j] - index[k]) as f64;
            let row = nalgebra::Vector4::new(1.0, u, u * u, u * u * u);
            a += row * row.transpose();
            r += row * (times[j] - times[k]);
        }
        let nearest = near.iter().map(|&j| (index[j] - index[k]).abs()).min().unwrap_or(1) as f64;
        inside[k] = near.iter().any(|&j| j < k) && near.iter().any(|&j| j > k);
        if let Some(c) = a.lu().solve(&r) {
            if c[1] > 0.0 {
                e[k] = -c[0] / c[1] / (nearest * nearest).max(1.0);
            }
        }
    }
    (e, inside)
}

/// Drop the pulses off the timing (module notes, 4), the worst first until every kept pulse is within the limit;
/// returns the kept times, their indices (the first at 0) and the dropped times.
pub(super) fn drop_off_timing(times: Vec<f64>, index: Vec<i64>) -> (Vec<f64>, Vec<i64>, Vec<f64>) {
    let n = times.len();
    let mut keep = vec![true; n];
    let mut dropped = Vec::new();
    while dropped.len() < n / 2 && n - dropped.len() > 4 {
        let (e, _) = timing_residuals(&times, &index, &keep);
        let mut dev: Vec<f64> = (0..n).filter(|&k| keep[k]).map(|k| e[k].abs()).collect();
        let limit = TIMING_TOLERANCE.max(TIMING_SIGMAS * 1.4826 * median(&mut dev));
        let worst = (0..n)
            .filter(|&k| keep[k])
            .max_by(|&a, &b| e[a].abs().total_cmp(&e[b].abs()));
        match worst {
            Some(k) if e[k].abs() > limit => {
                keep[k] = false;
                dropped.push(times[k]);
            }
            _ => break,
        }
    }
    let first = (0..n).find(|&k| keep[k]).map_or(0, |k| index[k]);
    let index = (0..n).filter(|&k| keep[k]).map(|k| index[k] - first).collect();
    let times = (0..n).filter(|&k| keep[k]).map(|k| times[k]).collect();
    (times, index, dropped)
}
