//! Sub-sample phase correction of tacho edge times.
//!
//! The mid-level crossing interpolated between two samples misses the true instant of an edge by e(φ), which for
//! an edge of fixed shape depends only on where the edge falls between the samples, φ = frac(t·fs) ∈ [0, 1): a
//! raised-cosine edge two samples wide, linearly interpolated, is off by up to 0.045 samples (zero for a linear
//! ramp, more for a steeper edge). At order o that is a phase error of 2π·o·e/(samples per revolution), enough to
//! bury modes 30–40 dB down in the order functions. The edge's shape is not known, and the samples alone cannot
//! tell it from e: a shape warped within each sample interval fits them as well.
//!
//! What identifies e is the timing of the pulses. Wherever the pulse period is not a whole number of samples
//! (a run-up, or any speed but a few special ones), φ hops around [0, 1) from pulse to pulse while the true
//! pulse times t_k are smooth in the angle index k. So the roughness of the measured times is e's: with D the
//! residual of a pulse against the cubic through its four neighbours (k ± 1, k ± 2; for evenly indexed pulses
//! Δ⁴t/6), D(s) = D(t·fs) + D(e(φ)) and the first term is small. e is expanded in harmonics,
//! e(φ) = Σ_{h=1..H} a_h cos 2πhφ + b_h sin 2πhφ, and (a, b) is the least-squares fit of D(s) by D of the
//! harmonics: a linear regression with 2H unknowns over all the pulses, robust to the rough start of a run-up from
//! rest (rows far off in a first and second pass are left out). The constant part of e (a delay common to every
//! edge) is not observable and not an angle error; it is left.
//!
//! The correction is applied only where it is identified and needed: enough pulses, phases spread over the
//! sample interval (the regression well conditioned), the fit significant (F statistic), and e within half a
//! sample. A tacho whose edges span many samples, or whose timing noise exceeds e, is left as it is.

use crate::signal::pulse_levels::median;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::f64::consts::TAU;

/// Harmonics of the sub-sample phase in the model of e(φ).
const HARMONICS: usize = 4;
/// Unknowns of the regression.
const P: usize = 2 * HARMONICS;
/// Rows (pulses with two neighbours each side) below which e is not estimated.
const MIN_ROWS: usize = 64;
/// Smallest ratio of the extreme eigenvalues of the normal matrix: below it the phases are not spread enough.
const MIN_CONDITION: f64 = 1e-2;
/// F statistic of the fit (explained over residual variance per unknown) below which e is not significant.
const MIN_F: f64 = 25.0;
/// Largest correction accepted, samples: linear interpolation of a monotone edge is never off by more.
const MAX_CORRECTION: f64 = 0.5;
/// Robust limits (× 1.4826·median |residual|) of the rows kept in the first and the second pass.
const FIRST_LIMIT: f64 = 10.0;
const SECOND_LIMIT: f64 = 8.0;

/// cos 2πhφ, sin 2πhφ for h = 1..HARMONICS.
fn harmonics(phi: f64) -> [f64; P] {
    let (s1, c1) = (TAU * phi).sin_cos();
    let (mut c, mut s) = (c1, s1);
    let mut out = [0.0; P];
    for h in 0..HARMONICS {
        out[2 * h] = c;
        out[2 * h + 1] = s;
        (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
    }
    out
}

/// Lagrange weights at u = 0 of the cubic through the points at `u` (four distinct non-zero angle offsets).
fn cubic_weights(u: [f64; 4]) -> [f64; 4] {
    let mut w = [1.0; 4];
    for j in 0..4 {
        for m in 0..4 {
            if m != j {
                w[j] *= -u[m] / (u[j] - u[m]);
            }
        }
    }
    w
}

/// Corrects `times` (s, of the pulses at angle indices `index`, sorted) for the interpolation error e(φ) of the
/// module notes. Returns the rms of the correction applied over the pulses, samples (0 when not applied).
pub(super) fn correct_edge_phase(times: &mut [f64], index: &[i64], fs: f64) -> f64 {
    let n = times.len();
    if n < MIN_ROWS + 4 {
        return 0.0;
    }
    let s: Vec<f64> = times.iter().map(|t| t * fs).collect();
    let basis: Vec<[f64; P]> = s.iter().map(|v| harmonics(v - v.floor())).collect();
    // Row k: D(s) and D of each harmonic, with D the residual against the cubic through k ± 1, k ± 2.
    let rows = n - 4;
    let mut r = DVector::<f64>::zeros(rows);
    let mut f = DMatrix::<f64>::zeros(rows, P);
    for row in 0..rows {
        let k = row + 2;
        let near = [k - 2, k - 1, k + 1, k + 2];
        let w = cubic_weights(near.map(|j| (index[j] - index[k]) as f64));
        // Differences from pulse k keep the samples' magnitude (up to 10⁷) out of the rounding.
        r[row] = -near.iter().zip(&w).map(|(&j, wj)| wj * (s[j] - s[k])).sum::<f64>();
        for p in 0..P {
            f[(row, p)] = basis[k][p] - near.iter().zip(&w).map(|(&j, wj)| wj * basis[j][p]).sum::<f64>();
        }
    }
    let robust = |res: &DVector<f64>| 1.4826 * median(&mut res.iter().map(|v| v.abs()).collect::<Vec<f64>>());
    let mut keep: Vec<bool> = {
        let limit = FIRST_LIMIT * robust(&r);
        r.iter().map(|v| v.abs() <= limit).collect()
    };
    let mut coef = None;
    for pass in 0..2 {
        let used: Vec<usize> = (0..rows).filter(|&i| keep[i]).collect();
        if used.len() < MIN_ROWS {
            return 0.0;
        }
        let fu = f.select_rows(&used);
        let ru = r.select_rows(&used);
        let normal = fu.transpose() * &fu;
        let eig = SymmetricEigen::new(normal.clone()).eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        if !(hi > 0.0 && lo >= MIN_CONDITION * hi) {
            return 0.0;
        }
        let Some(c) = normal.cholesky().map(|ch| ch.solve(&(fu.transpose() * &ru))) else {
            return 0.0;
        };
        let rest = &r - &f * &c;
        if pass == 0 {
            let limit = SECOND_LIMIT * robust(&rest);
            keep = rest.iter().map(|v| v.abs() <= limit).collect();
        } else {
            let rss0: f64 = used.iter().map(|&i| r[i] * r[i]).sum();
            let rss1: f64 = used.iter().map(|&i| rest[i] * rest[i]).sum();
            let dof = (used.len() - P) as f64;
            // Noise-free timing fits exactly (rss1 = 0): significant.
            let significant = rss0 > rss1 && (rss0 - rss1) / P as f64 > MIN_F * rss1 / dof;
            if !significant {
                return 0.0;
            }
            coef = Some(c);
        }
    }
    let Some(c) = coef else { return 0.0 };
    let e = |b: &[f64; P]| b.iter().zip(c.iter()).map(|(x, y)| x * y).sum::<f64>();
    let worst = (0..256)
        .map(|i| e(&harmonics(i as f64 / 256.0)).abs())
        .fold(0.0, f64::max);
    if worst > MAX_CORRECTION {
        return 0.0;
    }
    let mut sum2 = 0.0;
    for (t, b) in times.iter_mut().zip(&basis) {
        let shift = e(b);
        *t -= shift / fs;
        sum2 += shift * shift;
    }
    (sum2 / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rising edges of a run-up 0.5 → 3 rev/s at 1 pulse/rev, fs = 1 kHz: true times and the linearly
    /// interpolated mid-level crossings of raised-cosine edges `rise` samples wide (what the edge scan returns).
    fn runup_edges(rise: f64) -> (Vec<f64>, Vec<f64>, Vec<i64>) {
        let fs = 1000.0;
        let (v0, a) = (0.5, 0.05); // rev/s, rev/s²
        let t_of = |k: f64| (-v0 + (v0 * v0 + 2.0 * a * (k + 0.3)).sqrt()) / a;
        let u = |x: f64| {
            let z = (x / rise + 0.5).clamp(0.0, 1.0);
            0.5 * (1.0 - (std::f64::consts::PI * z).cos())
        };
        let (mut truth, mut measured) = (Vec::new(), Vec::new());
        for k in 0..400 {
            let te = t_of(k as f64) * fs;
            let j = (te - 0.5 * rise).floor() as i64;
            let mut i = j;
            while u(i as f64 + 1.0 - te) < 0.5 {
                i += 1;
            }
            let (x0, x1) = (u(i as f64 - te) - 0.5, u(i as f64 + 1.0 - te) - 0.5);
            measured.push((i as f64 + (-x0 / (x1 - x0)).clamp(0.0, 1.0)) / fs);
            truth.push(te / fs);
        }
        (truth, measured, (0..400).collect())
    }

    fn rms_error(a: &[f64], b: &[f64], fs: f64) -> f64 {
        let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y) * fs).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt()
    }

    #[test]
    fn two_sample_edges_are_timed_to_a_thousandth_of_a_sample() {
        let (truth, mut times, index) = runup_edges(2.0);
        let before = rms_error(&times, &truth, 1000.0);
        let applied = correct_edge_phase(&mut times, &index, 1000.0);
        let after = rms_error(&times, &truth, 1000.0);
        assert!(before > 0.025, "{before}");
        assert!(after < 1e-3, "{before} → {after}");
        assert!((applied - before).abs() < 0.2 * before, "{applied} vs {before}");
    }

    #[test]
    fn linear_edges_and_a_missing_pulse_are_left_exact() {
        // Linear interpolation of a linear ramp is exact: no significant e, nothing applied, even with a gap.
        let fs = 1000.0;
        let (truth, _, _) = runup_edges(2.0);
        let (mut times, mut index): (Vec<f64>, Vec<i64>) = truth.iter().copied().zip(0..).unzip();
        times.remove(100);
        index.remove(100);
        let kept: Vec<f64> = times.clone();
        assert_eq!(correct_edge_phase(&mut times, &index, fs), 0.0);
        assert_eq!(times, kept);
    }

    #[test]
    fn a_whole_number_of_samples_per_pulse_is_not_corrected() {
        // Every edge at the same phase: e is a constant delay, not observable, and the regression is singular.
        let mut times: Vec<f64> = (0..200).map(|k| (40.0 * k as f64 + 0.3) / 1000.0).collect();
        let index: Vec<i64> = (0..200).collect();
        let kept = times.clone();
        assert_eq!(correct_edge_phase(&mut times, &index, 1000.0), 0.0);
        assert_eq!(times, kept);
    }
}
