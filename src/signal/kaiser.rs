//! The Kaiser window and the Kaiser-windowed sinc: the one FIR design behind the angle resampler's kernel
//! (`resample`), the halfband (`halfband`) and the simulation's anti-alias decimator (`sim::decimate`).
//!
//! The window of shape β and half-width L (samples) is w(x) = I₀(β√(1 − (x/L)²)) / I₀(β) for |x| ≤ L and 0
//! outside; the ideal low-pass of cut-off f_c (cycles per sample) is sin(2π f_c x)/(πx), with 2f_c at x = 0.
//! Kaiser's design rules (his window method, as in Oppenheim & Schafer, *Discrete-Time Signal Processing*) give
//! the shape and the length for a stop-band attenuation A (dB) and a transition width Δf (cycles per sample):
//! β = 0.1102 (A − 8.7) for A > 50 dB (0.5842 (A − 21)^0.4 + 0.07886 (A − 21) for 21 ≤ A ≤ 50, 0 below), and
//! the order N = ⌈(A − 7.95) / (2.285 · 2π Δf)⌉. The pass-band ripple is then about 10^(−A/20) as well.

use std::f64::consts::PI;

/// The modified Bessel function of the first kind and order zero, I₀(x) = Σ_k ((x/2)^k / k!)², by its power
/// series (every term positive, so no cancellation; it converges fast for the β ≤ 20 of a window).
pub(crate) fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term, q) = (1.0, 1.0, x * x / 4.0);
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Kaiser's shape β for a stop-band attenuation of `attenuation_db` (dB).
pub(crate) fn kaiser_beta(attenuation_db: f64) -> f64 {
    let a = attenuation_db;
    if a > 50.0 {
        0.1102 * (a - 8.7)
    } else if a >= 21.0 {
        0.5842 * (a - 21.0).powf(0.4) + 0.07886 * (a - 21.0)
    } else {
        0.0
    }
}

/// Kaiser's estimate of the filter order N (length N + 1) for `attenuation_db` (dB) and a transition width
/// `transition` (cycles per sample, > 0).
pub(crate) fn kaiser_order(attenuation_db: f64, transition: f64) -> usize {
    ((attenuation_db - 7.95) / (2.285 * 2.0 * PI * transition)).ceil() as usize
}

/// A Kaiser-windowed sinc h(x) = sin(2π f_c x)/(πx) · w(x), evaluated anywhere (tables, polyphase kernels).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WindowedSinc {
    /// Cut-off f_c, cycles per sample.
    cutoff: f64,
    /// Half-width L of the window, samples.
    half_width: f64,
    beta: f64,
    /// I₀(β), the window's value at its centre before normalisation.
    norm: f64,
}

impl WindowedSinc {
    /// Cut-off `cutoff` (cycles per sample, ≤ ½), window half-width `half_width` (samples) and shape `beta`.
    pub fn new(cutoff: f64, half_width: f64, beta: f64) -> Self {
        WindowedSinc {
            cutoff,
            half_width,
            beta,
            norm: bessel_i0(beta),
        }
    }

    /// h(x), x in samples from the centre; 0 beyond the window.
    pub fn at(&self, x: f64) -> f64 {
        let r = x / self.half_width;
        if r.abs() > 1.0 {
            return 0.0;
        }
        let sinc = if x == 0.0 {
            2.0 * self.cutoff
        } else {
            (2.0 * PI * self.cutoff * x).sin() / (PI * x)
        };
        sinc * bessel_i0(self.beta * (1.0 - r * r).max(0.0).sqrt()) / self.norm
    }
}

/// Linear-phase low-pass taps by Kaiser's rules: cut-off `cutoff` (the middle of the transition band) and
/// transition width `transition` (both in cycles per sample), stop-band attenuation `attenuation_db` (dB). The
/// length is odd (2L + 1, the window's half-width L), the taps symmetric and scaled to unit DC gain.
pub(crate) fn lowpass(cutoff: f64, transition: f64, attenuation_db: f64) -> Vec<f64> {
    let half = kaiser_order(attenuation_db, transition).div_ceil(2);
    let h = WindowedSinc::new(cutoff, half as f64, kaiser_beta(attenuation_db));
    let mut taps: Vec<f64> = (0..2 * half + 1).map(|i| h.at(i as f64 - half as f64)).collect();
    let sum: f64 = taps.iter().sum();
    taps.iter_mut().for_each(|t| *t /= sum);
    taps
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |H(f)| of symmetric taps centred on their middle, f in cycles per sample.
    fn gain(taps: &[f64], f: f64) -> f64 {
        let c = (taps.len() / 2) as f64;
        taps.iter()
            .enumerate()
            .map(|(i, t)| t * (2.0 * PI * f * (i as f64 - c)).cos())
            .sum::<f64>()
            .abs()
    }

    #[test]
    fn bessel_i0_matches_reference_values() {
        // Abramowitz & Stegun Table 9.8 / scipy.special.i0.
        for (x, want) in [
            (0.0, 1.0),
            (1.0, 1.2660658777520082),
            (3.5, 7.3782034322254795),
            (10.0, 2815.716628466254),
            (20.0, 43558282.559553534),
        ] {
            let got = bessel_i0(x);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want,
                "I0({x}) = {got}, want {want}"
            );
            assert_eq!(bessel_i0(-x), got, "I0 is even");
        }
    }

    #[test]
    fn the_windowed_sinc_has_its_zeros_its_centre_and_its_support() {
        let h = WindowedSinc::new(0.25, 12.0, 8.0);
        // Centre 2f_c; zeros at the multiples of 1/(2f_c) = 2 samples; nothing beyond the half-width.
        assert_eq!(h.at(0.0), 0.5);
        for k in [2.0, 4.0, -6.0, 10.0] {
            assert!(h.at(k).abs() < 1e-16, "h({k}) = {}", h.at(k));
        }
        assert_eq!(h.at(12.5), 0.0);
        assert_eq!(h.at(-13.0), 0.0);
        assert_eq!(h.at(3.0), h.at(-3.0));
    }

    #[test]
    fn the_window_falls_from_one_to_one_over_i0_beta() {
        // w(x) = h(x) / ideal(x): 1 at the centre, decreasing, 1/I₀(10) at the edge (reference I₀(10)).
        let (fc, half) = (0.2, 12.0);
        let h = WindowedSinc::new(fc, half, 10.0);
        let w = |x: f64| h.at(x) / ((2.0 * PI * fc * x).sin() / (PI * x));
        assert!((w(1e-9) - 1.0).abs() < 1e-12);
        assert!((w(half) * 2815.716628466254 - 1.0).abs() < 1e-12, "{}", w(half));
        // Points between the zeros of the ideal sinc (multiples of 2.5 samples).
        let samples: Vec<f64> = (1..=48).map(|i| w(0.25 * (i as f64 - 0.5))).collect();
        assert!(samples.windows(2).all(|p| p[1] < p[0]));
    }

    #[test]
    fn kaiser_rules_meet_the_attenuation_they_are_asked_for() {
        for (cutoff, transition, att) in [(0.25, 0.1, 60.0), (0.125, 0.05, 80.0), (0.05, 0.02, 100.0)] {
            let taps = lowpass(cutoff, transition, att);
            assert_eq!(taps.len() % 2, 1);
            assert!((taps.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let delta = 10f64.powf(-att / 20.0);
            // Kaiser's formulas are estimates: allow 1 dB on the stop band and 2δ on the pass band.
            for i in 0..=400 {
                let f = cutoff + transition / 2.0 + (0.5 - cutoff - transition / 2.0) * i as f64 / 400.0;
                let g = gain(&taps, f);
                assert!(
                    20.0 * g.log10() < -(att - 1.0),
                    "{att} dB design: {} dB at {f}",
                    20.0 * g.log10()
                );
            }
            for i in 0..=400 {
                let f = (cutoff - transition / 2.0) * i as f64 / 400.0;
                let g = gain(&taps, f);
                assert!(
                    (g - 1.0).abs() < 2.0 * delta,
                    "{att} dB design: ripple {} at {f}",
                    g - 1.0
                );
            }
        }
    }

    #[test]
    fn kaiser_beta_is_continuous_at_its_breaks() {
        assert_eq!(kaiser_beta(20.0), 0.0);
        assert!(kaiser_beta(21.0).abs() < 1e-15);
        let below = 0.5842 * 29f64.powf(0.4) + 0.07886 * 29.0;
        assert!(
            (below - kaiser_beta(50.0 + 1e-9)).abs() < 0.02,
            "{below} vs {}",
            kaiser_beta(50.0 + 1e-9)
        );
    }
}
