//! Anti-alias FIR and streaming decimation from the integration rate to the output rate.
//!
//! A linear-phase Kaiser-windowed sinc, cut off at the output Nyquist frequency with a transition band of
//! ±0.1·fs_out: flat to 1e-5 (1e-4 dB) up to 0.4·fs_out and 100 dB down from 0.6·fs_out, so nothing folds
//! into 0–0.4·fs_out. Output sample m is centred on integration sample m·R (no delay): it needs D = (L−1)/2
//! samples after it, which the caller integrates past the end; before t = 0 the first sample is held.
//! Only the filter window is kept per channel, so memory is O(output samples).

use crate::error::{Error, Result};
use crate::signal::lowpass;
use crate::sim::dense::dot;
use std::sync::Arc;

/// Stop-band attenuation of the anti-alias filter, dB.
const ATTENUATION_DB: f64 = 100.0;

/// The decimation plan shared by every channel: factor R and the FIR taps.
#[derive(Debug, Clone)]
pub struct DecimationPlan {
    factor: usize,
    taps: Arc<Vec<f64>>,
}

impl DecimationPlan {
    /// Plan for integration rate `fs` and output rate `fs_out` (Hz); fs / fs_out must be a whole number.
    pub fn new(fs: f64, fs_out: f64) -> Result<Self> {
        if !(fs_out.is_finite() && fs_out > 0.0) {
            return Err(Error::arg("fs_out", format!("must be finite and > 0 Hz, got {fs_out}")));
        }
        if fs_out > fs {
            return Err(Error::arg(
                "fs_out",
                format!("{fs_out} Hz exceeds the integration rate fs = {fs} Hz"),
            ));
        }
        let ratio = fs / fs_out;
        let factor = ratio.round();
        if (ratio - factor).abs() > 1e-9 * ratio {
            return Err(Error::arg(
                "fs_out",
                format!("fs / fs_out must be a whole number, got {fs} / {fs_out} = {ratio}"),
            ));
        }
        // The low-pass has about 23 taps per unit of the factor (100 dB over a transition of 0.2 fs_out).
        crate::limits::check_alloc("fs_out", 32.0 * factor, 8)?;
        let factor = factor as usize;
        Ok(DecimationPlan {
            factor,
            taps: Arc::new(design(factor)),
        })
    }

    /// Decimation factor R = fs / fs_out.
    pub fn factor(&self) -> usize {
        self.factor
    }

    /// Integration samples needed after the last output sample, D.
    pub fn lookahead(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// A streaming decimator for one channel producing `n_out` output samples.
    pub fn channel(&self, n_out: usize) -> Decimator {
        let len = self.taps.len();
        Decimator {
            plan: self.clone(),
            window: vec![0.0; 2 * len],
            pos: 0,
            seen: 0,
            out: Vec::with_capacity(n_out),
            n_out,
        }
    }
}

/// Low-pass taps for decimation by `factor` (a single unit tap for factor 1).
fn design(factor: usize) -> Vec<f64> {
    if factor == 1 {
        return vec![1.0];
    }
    let r = factor as f64;
    // Cut-off at the output Nyquist frequency, transition from 0.4·fs_out to 0.6·fs_out (cycles per
    // integration sample).
    lowpass(0.5 / r, 0.2 / r, ATTENUATION_DB)
}

/// One channel's filter window and its output samples.
#[derive(Debug, Clone)]
pub struct Decimator {
    plan: DecimationPlan,
    /// The last L samples, written twice (at p and p + L) so the window is always one contiguous slice.
    window: Vec<f64>,
    pos: usize,
    seen: usize,
    out: Vec<f64>,
    n_out: usize,
}

impl Decimator {
    /// Push integration sample j = `seen`; emits output m when j = m·R + D.
    pub fn push(&mut self, x: f64) {
        let len = self.plan.taps.len();
        let d = self.plan.lookahead();
        if self.seen == 0 {
            // Hold the first sample over the D samples before t = 0.
            for _ in 0..d {
                self.write(x, len);
            }
        }
        self.write(x, len);
        self.seen += 1;
        let j = self.seen - 1;
        if j >= d && (j - d) % self.plan.factor == 0 && self.out.len() < self.n_out {
            // window[pos..pos+len] holds x[j−L+1..=j] oldest first; the taps are symmetric.
            let y = dot(&self.window[self.pos..self.pos + len], &self.plan.taps);
            self.out.push(y);
        }
    }

    fn write(&mut self, x: f64, len: usize) {
        self.window[self.pos] = x;
        self.window[self.pos + len] = x;
        self.pos = (self.pos + 1) % len;
    }

    /// True once every output sample has been produced.
    pub fn is_complete(&self) -> bool {
        self.out.len() == self.n_out
    }

    /// The output samples.
    pub fn into_output(self) -> Vec<f64> {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Amplitude and phase of the response to a tone, read at the output times.
    fn tone_response(plan: &DecimationPlan, f: f64, fs: f64) -> (f64, f64) {
        let r = plan.factor();
        let n_out = 600;
        let mut ch = plan.channel(n_out);
        let total = n_out * r + plan.lookahead();
        for j in 0..total {
            ch.push((2.0 * PI * f * j as f64 / fs).cos());
        }
        let y = ch.into_output();
        // Least-squares fit of a cos + b sin over outputs away from the held start.
        let (mut c, mut s, mut cc, mut ss) = (0.0, 0.0, 0.0, 0.0);
        for (m, v) in y.iter().enumerate().skip(100) {
            let ph = 2.0 * PI * f * (m * r) as f64 / fs;
            c += v * ph.cos();
            s += v * ph.sin();
            cc += ph.cos().powi(2);
            ss += ph.sin().powi(2);
        }
        let (a, b) = (c / cc, s / ss);
        ((a * a + b * b).sqrt(), b.atan2(a))
    }

    #[test]
    fn passband_is_flat_and_time_aligned_and_stopband_is_100_db_down() {
        let fs = 40_000.0;
        let plan = DecimationPlan::new(fs, 10_000.0).unwrap();
        assert_eq!(plan.factor(), 4);
        for f in [10.0, 1000.0, 2500.0, 3990.0] {
            let (amp, phase) = tone_response(&plan, f, fs);
            assert!((20.0 * amp.log10()).abs() < 1e-3, "{f} Hz: {} dB", 20.0 * amp.log10());
            assert!(phase.abs() < 1e-6, "{f} Hz: phase {phase}");
        }
        for f in [6010.0, 8000.0, 15_000.0] {
            let mut ch = plan.channel(600);
            for j in 0..600 * 4 + plan.lookahead() {
                ch.push((2.0 * PI * f * j as f64 / fs + 0.3).cos());
            }
            let peak = ch.into_output().iter().skip(100).fold(0.0_f64, |a, v| a.max(v.abs()));
            assert!(20.0 * peak.log10() < -95.0, "{f} Hz: {} dB", 20.0 * peak.log10());
        }
    }

    #[test]
    fn factor_one_passes_samples_through() {
        let plan = DecimationPlan::new(1000.0, 1000.0).unwrap();
        let mut ch = plan.channel(5);
        for x in [1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
            ch.push(x);
        }
        assert_eq!(ch.into_output(), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn bad_rates_name_fs_out() {
        for fs_out in [0.0, 3000.0, 50_000.0, f64::NAN] {
            assert!(DecimationPlan::new(40_000.0, fs_out)
                .unwrap_err()
                .to_string()
                .starts_with("fs_out:"));
        }
    }
}
