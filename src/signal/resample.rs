//! Computed order tracking: resampling a record onto a uniform shaft-angle grid θⱼ = j / spr.
//!
//! Each output sample is a windowed-sinc (Kaiser, 16 zero crossings a side, polyphase table) evaluation of
//! the record at τⱼ = t(θⱼ). Anti-aliasing happens **in the angle domain**: the kernel's cut-off is a fixed
//! order (`max_order`, passband flat to it), so in time it follows the speed, B(t) = max_order/PASS · θ′(t),
//! capped at the time-domain rate fs. This is exactly what "interpolate onto a dense angle grid, low-pass FIR
//! in angle, decimate" computes, with the three stages fused analytically into one kernel evaluated on the
//! original samples (cost ∝ fs/B per output sample, no dense grid held in memory). When even the top speed's
//! kernel rate is far below fs, the record is first halved (halfband FIR, [`crate::signal::halfband`]) as
//! long as the rate stays ≥ 1.5·B, which keeps every output at 32–48 taps. Where the speed falls below
//! `speed_floor` × its maximum, the kernel stops widening: that bounds work and memory at near-standstill,
//! and orders there may alias (documented to the user).

use crate::error::{check, Error, Result};
use crate::limits::check_alloc;
use crate::signal::angle::ShaftAngle;
use crate::signal::halfband;
use crate::signal::kaiser::WindowedSinc;
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use std::sync::OnceLock;

/// Zero crossings of the kernel on each side (32 taps at the time-domain rate).
const ZEROS: usize = 16;
/// Table points per zero crossing (linear interpolation between them: error < 2e-6 of the peak).
const PER_ZERO: usize = 512;
/// Kaiser β for about 100 dB stopband attenuation with 2·ZEROS taps and a transition of 0.2 × rate.
const BETA: f64 = 10.0;
/// Passband edge of the kernel as a fraction of its rate B (gain within 0.001 dB below it).
pub const PASS: f64 = 0.4;
/// Stopband edge of the kernel as a fraction of its rate B (≥ 95 dB attenuation above it).
pub const STOP: f64 = 0.6;

/// The windowed-sinc kernel h(u) = sinc(u)·kaiser(u/ZEROS), tabulated on u ∈ [0, ZEROS] as interleaved
/// (value, slope-to-next) pairs, so a linear interpolation reads one cache line.
struct SincTable {
    table: Vec<f64>,
}

impl SincTable {
    fn get() -> &'static SincTable {
        static TABLE: OnceLock<SincTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            let n = ZEROS * PER_ZERO;
            // sinc(u) = sin(πu)/(πu) is the windowed sinc of cut-off ½ (cycles per unit of u).
            let kernel = WindowedSinc::new(0.5, ZEROS as f64, BETA);
            let h: Vec<f64> = (0..=n).map(|i| kernel.at(i as f64 / PER_ZERO as f64)).collect();
            // Pairs (h_i, h_{i+1} − h_i); the last pair (at u = ZEROS, where h = 0) has slope 0.
            let table = (0..=n)
                .flat_map(|i| [h[i], if i < n { h[i + 1] - h[i] } else { 0.0 }])
                .collect();
            SincTable { table }
        })
    }

    /// h(u), for the tests of the kernel's response.
    #[cfg(test)]
    fn eval(&self, u: f64) -> f64 {
        let p = u.abs() * PER_ZERO as f64;
        if p >= (ZEROS * PER_ZERO) as f64 {
            return 0.0;
        }
        let i = p as usize;
        self.table[2 * i] + (p - i as f64) * self.table[2 * i + 1]
    }

    /// Σₙ x[n]·h((pos − n)·rho) over the kernel's support, for n in [n0, n1] (inside the kernel).
    #[inline]
    fn dot(&self, x: &[f64], pos: f64, rho: f64, n0: usize, n1: usize) -> f64 {
        let scale = rho * PER_ZERO as f64;
        let c = pos * scale;
        // Left half (n ≤ pos, positive argument) and right half, each without a branch on the sign.
        let mid = (pos.floor() as usize).clamp(n0.saturating_sub(1), n1);
        let left = if mid >= n0 {
            self.half_dot(&x[n0..=mid], c - n0 as f64 * scale, -scale)
        } else {
            0.0
        };
        left + self.half_dot(&x[mid + 1..=n1], (mid + 1) as f64 * scale - c, scale)
    }

    /// Σₖ x[k]·h at table positions p0 + k·step (all inside the table). The position runs in 32.32 fixed
    /// point (integer steps; the drift over a kernel is below 1e-6 of a table cell), and four partial sums
    /// break the dependency chain of one accumulator.
    #[inline]
    fn half_dot(&self, x: &[f64], p0: f64, step: f64) -> f64 {
        const ONE: f64 = 4294967296.0; // 2^32
        let t = &self.table;
        let mut p = (p0.max(0.0) * ONE) as i64;
        let dp = (step * ONE) as i64;
        let mut acc = [0.0; 4];
        let chunks = x.chunks_exact(4);
        let rest = chunks.remainder();
        for v in chunks {
            for (l, a) in acc.iter_mut().enumerate() {
                let q = p.max(0) as u64;
                let i = 2 * (q >> 32) as usize;
                let f = (q & 0xFFFF_FFFF) as f64 * (1.0 / ONE);
                *a += v[l] * (t[i] + f * t[i + 1]);
                p += dp;
            }
        }
        for (l, v) in rest.iter().enumerate() {
            let q = p.max(0) as u64;
            let i = 2 * (q >> 32) as usize;
            let f = (q & 0xFFFF_FFFF) as f64 * (1.0 / ONE);
            acc[l] += v * (t[i] + f * t[i + 1]);
            p += dp;
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    }
}

/// Everything about an angle grid that does not depend on the signal: angles, times, speeds and kernel
/// rates of the output samples. Build once, resample many channels.
#[derive(Debug, Clone)]
pub struct AnglePlan {
    fs: f64,
    n_samples: usize,
    spr: usize,
    max_order: f64,
    /// θⱼ = (j0 + j)/spr.
    j0: i64,
    /// τⱼ = t(θⱼ), s.
    tau: Vec<f64>,
    /// Shaft speed at θⱼ, rev/s.
    speed: Vec<f64>,
    /// Kernel rate at θⱼ, Hz.
    rate: Vec<f64>,
    /// Halvings of the record before the kernel runs (its rate is then fs / 2^stages).
    stages: u32,
}

/// The alias-free limit of `max_order` for `spr` samples per revolution: spr · PASS/(PASS + STOP).
pub fn max_order_limit(spr: usize) -> f64 {
    spr as f64 * PASS / (PASS + STOP)
}

/// Default samples per revolution for orders up to `order`: the next power of two that keeps it alias-free
/// (at least 16).
pub fn default_spr(order: f64) -> usize {
    ((order * (PASS + STOP) / PASS).ceil().max(16.0) as usize).next_power_of_two()
}

impl AnglePlan {
    /// Plan the grid of `spr` samples per revolution for a record of `n_samples` at `fs`, alias-free up to
    /// `max_order` (default: the limit [`max_order_limit`]). The grid covers the angle span where the kernel
    /// lies wholly inside the record.
    pub fn new(
        angle: &ShaftAngle,
        fs: f64,
        n_samples: usize,
        spr: usize,
        max_order: Option<f64>,
        speed_floor: f64,
    ) -> Result<Self> {
        check::positive("fs", fs)?;
        angle.check_signal(n_samples, fs)?;
        if spr < 4 {
            return Err(Error::arg("samples_per_rev", format!("must be >= 4, got {spr}")));
        }
        if !(speed_floor.is_finite() && speed_floor > 0.0 && speed_floor <= 1.0) {
            return Err(Error::arg(
                "speed_floor",
                format!("must be in (0, 1], got {speed_floor}"),
            ));
        }
        let limit = max_order_limit(spr);
        let max_order = match max_order {
            None => limit,
            Some(o) => {
                check::positive("max_order", o)?;
                if o > limit * (1.0 + 1e-12) {
                    return Err(Error::arg(
                        "max_order",
                        format!(
                            "{o} is above the alias-free limit {limit:.4} of samples_per_rev = {spr} (the anti-aliasing filter needs samples_per_rev >= {:.2} x max_order)",
                            (PASS + STOP) / PASS
                        ),
                    ));
                }
                o
            }
        };
        let (a, b) = angle.revolutions();
        // samples_per_rev × revolutions outputs (times, speeds and rates of each), sized before any is made.
        check_alloc("samples_per_rev", ((b - a) * spr as f64).floor() + 1.0, 8)?;
        let (jlo, jhi) = ((a * spr as f64).ceil() as i64, (b * spr as f64).floor() as i64);
        let theta: Vec<f64> = (jlo..=jhi).map(|j| j as f64 / spr as f64).collect();
        // In parallel chunks: each walks the spline segments in order.
        let parts: Vec<(Vec<f64>, Vec<f64>)> = theta
            .par_chunks(8192)
            .map(|c| angle.time_at(c, "angle"))
            .collect::<Result<_>>()?;
        let (mut tau, mut dt) = (Vec::with_capacity(theta.len()), Vec::with_capacity(theta.len()));
        for (a, b) in parts {
            tau.extend(a);
            dt.extend(b);
        }
        let speed: Vec<f64> = dt.iter().map(|d| 1.0 / d).collect();
        let top = speed.iter().copied().fold(0.0, f64::max);
        let order_rate = max_order / PASS;
        let rate: Vec<f64> = speed
            .iter()
            .map(|&r| (order_rate * r.max(speed_floor * top)).min(fs))
            .collect();
        // Halve the record while its rate stays ≥ 1.5 × the highest kernel rate (and it keeps some length).
        let b_max = rate.iter().copied().fold(0.0, f64::max);
        let mut stages = 0u32;
        while stages < 12
            && fs / f64::from(1u32 << (stages + 1)) >= 1.5 * b_max
            && (n_samples >> (stages + 1)) > 4 * halfband::SUPPORT
        {
            stages += 1;
        }
        // Keep the contiguous run of outputs whose kernel support lies on valid (decimated) samples.
        let m = halfband::margin(stages) as f64 / fs;
        let (t_lo, t_hi) = (m, (n_samples - 1) as f64 / fs - m);
        let fits = |j: usize| tau[j] - ZEROS as f64 / rate[j] >= t_lo && tau[j] + ZEROS as f64 / rate[j] <= t_hi;
        let first = (0..tau.len()).find(|&j| fits(j));
        let last = (0..tau.len()).rev().find(|&j| fits(j));
        let (first, last) = match (first, last) {
            (Some(f), Some(l)) if l >= f => (f, l),
            _ => {
                return Err(Error::arg(
                    "x",
                    format!(
                        "the record is too short around the angle span for the resampling kernel, which spans ±{ZEROS} / (max_order / {PASS} × speed) s (max_order = {max_order}, speed_floor = {speed_floor}): a longer record, a higher max_order or speed_floor"
                    ),
                ))
            }
        };
        Ok(AnglePlan {
            fs,
            n_samples,
            spr,
            max_order,
            j0: jlo + first as i64,
            tau: tau[first..=last].to_vec(),
            speed: speed[first..=last].to_vec(),
            rate: rate[first..=last].to_vec(),
            stages,
        })
    }

    /// Output samples per revolution.
    pub fn spr(&self) -> usize {
        self.spr
    }

    /// The alias-free order bandwidth.
    pub fn max_order(&self) -> f64 {
        self.max_order
    }

    /// Number of output samples.
    pub fn len(&self) -> usize {
        self.tau.len()
    }

    /// Whether the grid is empty (never, for a built plan).
    pub fn is_empty(&self) -> bool {
        self.tau.is_empty()
    }

    /// Index of the first output on the global grid: θ₀ = j0/spr.
    pub fn j0(&self) -> i64 {
        self.j0
    }

    /// Output angles, rev.
    pub fn theta(&self) -> Vec<f64> {
        (0..self.len())
            .map(|j| (self.j0 + j as i64) as f64 / self.spr as f64)
            .collect()
    }

    /// Output times τⱼ, s.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// Shaft speed at the outputs, rev/s.
    pub fn speed(&self) -> &[f64] {
        &self.speed
    }

    /// Highest shaft speed on the grid, rev/s.
    pub fn top_speed(&self) -> f64 {
        self.speed.iter().copied().fold(0.0, f64::max)
    }

    fn resample_into(&self, x: &[f64], out: &mut [f64]) {
        let kernel = SincTable::get();
        let decimated = (self.stages > 0).then(|| halfband::decimate(x, self.stages));
        let x = decimated.as_deref().unwrap_or(x);
        let fs = self.fs / f64::from(1u32 << self.stages);
        let last = x.len() - 1;
        // Small chunks: at low speed an output costs many more taps than at high speed.
        out.par_chunks_mut(256).enumerate().for_each(|(c, chunk)| {
            for (k, y) in chunk.iter_mut().enumerate() {
                let j = c * 256 + k;
                let (pos, rho) = (self.tau[j] * fs, self.rate[j] / fs);
                // Support |pos − n|·rho < ZEROS, inside the record by construction of the grid.
                let half = ZEROS as f64 / rho;
                let n0 = ((pos - half).ceil().max(0.0) as usize).min(last);
                let n1 = ((pos + half).floor() as usize).min(last);
                *y = kernel.dot(x, pos, rho, n0, n1) * rho;
            }
        });
    }

    /// Resample every row of `x` (channels × samples) onto the grid: shape (channels, len()).
    pub fn resample(&self, x: ArrayView2<f64>) -> Result<Array2<f64>> {
        let (nc, ns) = x.dim();
        if ns != self.n_samples {
            return Err(Error::arg(
                "x",
                format!("has {ns} samples per channel, the plan was made for {}", self.n_samples),
            ));
        }
        let x = x.as_standard_layout();
        let flat = x.as_slice().expect("standard layout");
        check::all_finite("x", flat)?;
        let n = self.len();
        check_alloc("samples_per_rev", nc as f64 * n as f64, 8)?;
        let mut out = vec![0.0; nc * n];
        out.par_chunks_mut(n)
            .zip(flat.par_chunks(ns))
            .for_each(|(o, xi)| self.resample_into(xi, o));
        Ok(Array2::from_shape_vec((nc, n), out).expect("shape matches buffer"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn tone_gain(f_over_rate: f64) -> f64 {
        // Continuous frequency response of the kernel at rate 1: H(f) = Σ_k h(k/8)·cos(2πf k/8)/8.
        let t = SincTable::get();
        let m = 8.0;
        let mut s = t.eval(0.0);
        let mut k = 1.0;
        while k / m < ZEROS as f64 {
            s += 2.0 * t.eval(k / m) * (2.0 * PI * f_over_rate * k / m).cos();
            k += 1.0;
        }
        s / m
    }

    #[test]
    fn kernel_passband_and_stopband_are_as_documented() {
        for i in 0..=40 {
            let f = PASS * i as f64 / 40.0;
            let db = 20.0 * tone_gain(f).log10();
            assert!(db.abs() < 1e-3, "passband {f}: {db} dB");
        }
        for i in 0..=40 {
            let f = STOP + (4.0 - STOP) * i as f64 / 40.0;
            let db = 20.0 * tone_gain(f).abs().log10();
            assert!(db < -95.0, "stopband {f}: {db} dB");
        }
    }

    #[test]
    fn constant_speed_resampling_reproduces_a_tone() {
        // 10 rev/s, fs = 1 kHz, 64 samples/rev = 640 Hz output: a 37 Hz tone (order 3.7) comes out exact.
        let fs = 1000.0;
        let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
        let angle = ShaftAngle::from_rpm(&t, &vec![600.0; t.len()]).unwrap();
        let n = 2001;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * 37.0 * i as f64 / fs + 0.3).cos()).collect();
        let plan = AnglePlan::new(&angle, fs, n, 64, None, 0.02).unwrap();
        let y = plan.resample(ArrayView2::from_shape((1, n), &x).unwrap()).unwrap();
        let th = plan.theta();
        let err = th
            .iter()
            .zip(y.row(0))
            .map(|(th, y)| (y - (2.0 * PI * 3.7 * th + 0.3).cos()).abs())
            .fold(0.0, f64::max);
        assert!(err < 2e-5, "{err}");
    }

    #[test]
    fn max_order_above_the_alias_free_limit_is_an_error() {
        let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.01).collect();
        let angle = ShaftAngle::from_rpm(&t, &vec![600.0; t.len()]).unwrap();
        let e = AnglePlan::new(&angle, 1000.0, 2001, 64, Some(30.0), 0.02)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("max_order:"), "{e}");
    }
}
