//! Decimation by powers of two with a halfband FIR (Kaiser-windowed sinc, 71 taps, passband flat within
//! 1e-4 dB to 0.2·fs_in, ≥ 100 dB from 0.3·fs_in). After decimation by 2 the band [0, 0.4·fs_out] is clean:
//! what aliases lands in [0.4, 0.5]·fs_out. The angle resampler uses it when its kernel rate is far below the
//! record's rate, so that each output needs 32–48 taps instead of 32·fs/B.

use crate::signal::kaiser::WindowedSinc;
use rayon::prelude::*;
use std::sync::OnceLock;

/// Odd offsets 1, 3, …, 2·HALF_TAPS − 1 carry the non-zero taps (the even ones vanish in a halfband).
const HALF_TAPS: usize = 18;
/// Kaiser β for 100 dB.
const BETA: f64 = 10.06;
/// Input samples a stage needs on each side of an output.
pub const SUPPORT: usize = 2 * HALF_TAPS - 1;

/// The taps at offsets 1, 3, 5, …: h(k) = sin(πk/2)/(πk) · kaiser(k/(SUPPORT + 1)), the windowed sinc of
/// cut-off ¼ (cycles per sample); the centre tap is ½.
fn taps() -> &'static [f64; HALF_TAPS] {
    static TAPS: OnceLock<[f64; HALF_TAPS]> = OnceLock::new();
    TAPS.get_or_init(|| {
        let kernel = WindowedSinc::new(0.25, (SUPPORT + 1) as f64, BETA);
        let mut h = [0.0; HALF_TAPS];
        for (i, v) in h.iter_mut().enumerate() {
            *v = kernel.at((2 * i + 1) as f64);
        }
        // Unit DC gain exactly: ½ + 2 Σ h = 1.
        let s: f64 = h.iter().sum();
        h.iter_mut().for_each(|v| *v *= 0.25 / s);
        h
    })
}

/// One halving: y[m] = ½x[2m] + Σᵢ hᵢ (x[2m − kᵢ] + x[2m + kᵢ]), zero beyond the ends (those outputs are
/// invalid and the caller keeps clear of them).
pub fn halve(x: &[f64]) -> Vec<f64> {
    let h = taps();
    let n = x.len();
    let get = |i: isize| if i >= 0 && (i as usize) < n { x[i as usize] } else { 0.0 };
    let mut y = vec![0.0; n.div_ceil(2)];
    y.par_chunks_mut(4096).enumerate().for_each(|(ci, chunk)| {
        for (k, out) in chunk.iter_mut().enumerate() {
            let c = 2 * (ci * 4096 + k);
            *out = if c >= SUPPORT && c + SUPPORT < n {
                let mut acc = 0.5 * x[c];
                for (i, hi) in h.iter().enumerate() {
                    let k = 2 * i + 1;
                    acc += hi * (x[c - k] + x[c + k]);
                }
                acc
            } else {
                let mut acc = 0.5 * get(c as isize);
                for (i, hi) in h.iter().enumerate() {
                    let k = (2 * i + 1) as isize;
                    acc += hi * (get(c as isize - k) + get(c as isize + k));
                }
                acc
            };
        }
    });
    y
}

/// Decimate by 2^stages; sample m of the result sits at original sample m·2^stages.
pub fn decimate(x: &[f64], stages: u32) -> Vec<f64> {
    let mut y = x.to_vec();
    for _ in 0..stages {
        y = halve(&y);
    }
    y
}

/// Original samples at each end whose decimated values are invalid after `stages` halvings.
pub fn margin(stages: u32) -> usize {
    SUPPORT * ((1usize << stages) - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn gain(f: f64) -> f64 {
        // Response at frequency f (fraction of the input rate).
        let h = taps();
        0.5 + 2.0
            * h.iter()
                .enumerate()
                .map(|(i, v)| v * (2.0 * PI * f * (2 * i + 1) as f64).cos())
                .sum::<f64>()
    }

    #[test]
    fn passband_is_flat_and_stopband_deep() {
        for i in 0..=50 {
            let f = 0.2 * i as f64 / 50.0;
            assert!((20.0 * gain(f).log10()).abs() < 1e-4, "{f}: {}", gain(f));
        }
        for i in 0..=50 {
            let f = 0.3 + 0.2 * i as f64 / 50.0;
            assert!(20.0 * gain(f).abs().log10() < -100.0, "{f}: {}", gain(f));
        }
    }

    #[test]
    fn decimation_keeps_an_in_band_tone_in_place() {
        let n = 4096;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * 0.03 * i as f64 + 0.2).cos()).collect();
        let y = decimate(&x, 2);
        let m = margin(2) / 4 + 1;
        for (j, v) in y.iter().enumerate().take(y.len() - m).skip(m) {
            let want = (2.0 * PI * 0.03 * (4 * j) as f64 + 0.2).cos();
            assert!((v - want).abs() < 2e-5, "{j}: {v} vs {want}");
        }
    }
}
