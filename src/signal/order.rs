//! Angle-domain blocks, order spectra (rpm–order maps) and order functions by computed order tracking.
//!
//! A block holds N_rev revolutions of the resampled signal (order resolution 1/N_rev), Hann-windowed in angle
//! (the periodic window, centred at N_rev/2), hopping by (1 − overlap)·N_rev. Each block is labelled with the
//! time at its centre angle and the window-weighted mean, min and max speed over it. Order functions are the
//! seed's Fourier kernels (eq. 1–2) at the exact order, X_o = 2 Σ wₙyₙe^{−i2πoθₙ} / Σ wₙ, with θ the absolute
//! angle from the tacho zero, so x ≈ Re{X_o e^{i2πoθ}}: the phase of a fractional order o = p/q repeats every
//! q revolutions and is referenced to θ = 0 (the first accepted pulse).

use crate::error::{check, Error, Result};
use crate::named::Named;
use crate::signal::angle::ShaftAngle;
use crate::signal::phasor::{frac, turns};
use crate::signal::resample::{AnglePlan, PASS};
use crate::signal::window::Window;
use ndarray::{Array3, ArrayView2};
use rayon::prelude::*;
use realfft::RealFftPlanner;
use rustfft::num_complex::Complex64;

/// Amplitude convention of order spectra and order functions: for a tone of peak A, "peak" reads A, "rms"
/// reads A/√2 and "power" reads A²/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amplitude {
    Peak,
    Rms,
    Power,
}

impl Named for Amplitude {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("peak", Amplitude::Peak),
        ("rms", Amplitude::Rms),
        ("power", Amplitude::Power),
    ];
}

impl Amplitude {
    /// A peak magnitude in this convention.
    pub fn of_peak(self, peak: f64) -> f64 {
        match self {
            Amplitude::Peak => peak,
            Amplitude::Rms => peak * std::f64::consts::FRAC_1_SQRT_2,
            Amplitude::Power => 0.5 * peak * peak,
        }
    }
}

/// Where the blocks lie on an angle grid, and what each is labelled with.
#[derive(Debug, Clone)]
pub struct Blocks {
    /// Samples per block on the grid.
    pub nb: usize,
    /// First grid sample of each block (index into the plan's outputs).
    pub starts: Vec<usize>,
    /// Angle at the start of each block, rev.
    pub theta_start: Vec<f64>,
    /// Time at each block's centre angle, s.
    pub time: Vec<f64>,
    /// Window-weighted mean, min and max speed over each block, rpm.
    pub rpm: Vec<f64>,
    pub rpm_min: Vec<f64>,
    pub rpm_max: Vec<f64>,
    /// The Hann window of the block.
    pub window: Vec<f64>,
}

impl Blocks {
    /// Blocks of `revs_per_block` revolutions (rounded to whole grid samples) overlapping by `overlap`.
    pub fn new(plan: &AnglePlan, angle: &ShaftAngle, revs_per_block: f64, overlap: f64) -> Result<Self> {
        check::positive("revs_per_block", revs_per_block)?;
        if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
            return Err(Error::arg("overlap", format!("must be in [0, 1), got {overlap}")));
        }
        let spr = plan.spr() as f64;
        let nb = (revs_per_block * spr).round() as usize;
        if nb < 4 {
            return Err(Error::arg(
                "revs_per_block",
                format!("{revs_per_block} rev is under 4 samples at {spr} samples/rev"),
            ));
        }
        let n = plan.len();
        if n < nb {
            return Err(Error::arg(
                "revs_per_block",
                format!(
                    "a block of {revs_per_block} rev is longer than the usable angle span ({:.3} rev)",
                    n as f64 / spr
                ),
            ));
        }
        let hop = ((nb as f64 * (1.0 - overlap)).round() as usize).max(1);
        let starts: Vec<usize> = (0..=(n - nb) / hop).map(|b| b * hop).collect();
        let window = Window::Hann.samples(nb);
        let wsum: f64 = window.iter().sum();
        let speed = plan.speed();
        let theta_start: Vec<f64> = starts.iter().map(|&s| (plan.j0() + s as i64) as f64 / spr).collect();
        let centres: Vec<f64> = theta_start.iter().map(|t| t + 0.5 * nb as f64 / spr).collect();
        let (time, _) = angle.time_at(&centres, "angle")?;
        let mut rpm = Vec::with_capacity(starts.len());
        let (mut rpm_min, mut rpm_max) = (Vec::with_capacity(starts.len()), Vec::with_capacity(starts.len()));
        for &s in &starts {
            let seg = &speed[s..s + nb];
            rpm.push(60.0 * seg.iter().zip(&window).map(|(v, w)| v * w).sum::<f64>() / wsum);
            rpm_min.push(60.0 * seg.iter().copied().fold(f64::INFINITY, f64::min));
            rpm_max.push(60.0 * seg.iter().copied().fold(0.0, f64::max));
        }
        Ok(Blocks {
            nb,
            starts,
            theta_start,
            time,
            rpm,
            rpm_min,
            rpm_max,
            window,
        })
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.starts.len()
    }

    /// Whether there are no blocks (never, for built blocks).
    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }
}

/// The argument names of a list of orders: the first order's and the others' (`("order", "compensate")` for order
/// functions, the same name twice for a map or the Vold–Kalman filter).
pub type OrderNames<'a> = (&'a str, &'a str);

fn order_name<'a>(names: OrderNames<'a>, i: usize) -> &'a str {
    if i == 0 {
        names.0
    } else {
        names.1
    }
}

/// Every order finite, > 0 and below the usable band of the record at the angle's top speed (the interpolation
/// kernel's passband, PASS · fs), checked before any angle grid is planned: so no order, however large, sizes one.
pub fn check_order_band(names: OrderNames, orders: &[f64], angle: &ShaftAngle, fs: f64) -> Result<()> {
    check::positive("fs", fs)?;
    let top = angle.top_speed();
    for (i, &o) in orders.iter().enumerate() {
        let name = order_name(names, i);
        check::positive(name, o)?;
        let f = o * top;
        if f > PASS * fs * (1.0 + 1e-12) {
            return Err(Error::arg(
                name,
                format!("order {o} reaches {f:.1} Hz at the top speed, above the usable band {:.1} Hz (0.4 fs) of the record", PASS * fs),
            ));
        }
    }
    Ok(())
}

/// Every order must be inside the plan's alias-free band (and, as [`check_order_band`] checked, below the usable
/// band of the record at the top speed).
pub fn check_orders(names: OrderNames, orders: &[f64], plan: &AnglePlan) -> Result<()> {
    for (i, &o) in orders.iter().enumerate() {
        if o > plan.max_order() * (1.0 + 1e-12) {
            return Err(Error::arg(
                order_name(names, i),
                format!(
                    "order {o} is above the order-domain limit {:.4} (samples_per_rev = {}: Nyquist order {}, alias-free up to max_order); raise samples_per_rev or max_order",
                    plan.max_order(),
                    plan.spr(),
                    plan.spr() / 2
                ),
            ));
        }
    }
    Ok(())
}

/// Complex order functions (peak convention) of every channel of the resampled signal `y` (channels × grid):
/// shape (channels, orders, blocks).
pub fn cot(plan: &AnglePlan, y: ArrayView2<f64>, blocks: &Blocks, orders: &[f64]) -> Array3<Complex64> {
    let (nc, nb, spr) = (y.nrows(), blocks.nb, plan.spr() as f64);
    let wsum: f64 = blocks.window.iter().sum();
    // Windowed phasor of each order over one block, relative to the block start; scaled to the peak convention.
    let tables: Vec<Vec<Complex64>> = orders
        .iter()
        .map(|&o| {
            (0..nb)
                .map(|n| turns(-frac(o * n as f64 / spr)) * (2.0 * blocks.window[n] / wsum))
                .collect()
        })
        .collect();
    let y = y.as_standard_layout();
    let flat = y.as_slice().expect("standard layout");
    let ng = plan.len();
    let (no, nblk) = (orders.len(), blocks.len());
    let mut out = vec![Complex64::new(0.0, 0.0); nc * no * nblk];
    out.par_chunks_mut(nblk).enumerate().for_each(|(row, dst)| {
        let (c, k) = (row / no, row % no);
        let yc = &flat[c * ng..(c + 1) * ng];
        let o = orders[k];
        for (b, d) in dst.iter_mut().enumerate() {
            let s = blocks.starts[b];
            let seg = &yc[s..s + nb];
            let (mut re, mut im) = (0.0, 0.0);
            for (v, t) in seg.iter().zip(&tables[k]) {
                re += v * t.re;
                im += v * t.im;
            }
            let start = turns(-frac(o * (plan.j0() + s as i64) as f64 / spr));
            *d = start * Complex64::new(re, im);
        }
    });
    Array3::from_shape_vec((nc, no, nblk), out).expect("shape matches buffer")
}

/// Order spectrum of every block of every channel: magnitudes in `amplitude` at orders k/N_rev up to
/// `max_order`; returns (orders, values of shape (channels, orders, blocks)).
pub fn order_map(
    plan: &AnglePlan,
    y: ArrayView2<f64>,
    blocks: &Blocks,
    max_order: f64,
    amplitude: Amplitude,
) -> (Vec<f64>, Array3<f64>) {
    let (nc, nb) = (y.nrows(), blocks.nb);
    let revs = nb as f64 / plan.spr() as f64;
    let nk = ((max_order * revs).floor() as usize + 1).min(nb / 2 + 1);
    let orders: Vec<f64> = (0..nk).map(|k| k as f64 / revs).collect();
    let wsum: f64 = blocks.window.iter().sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nb);
    let y = y.as_standard_layout();
    let flat = y.as_slice().expect("standard layout");
    let (ng, nblk) = (plan.len(), blocks.len());
    // Block-major scratch (channel, block, order), transposed to (channel, order, block) at the end.
    let mut out = vec![0.0; nc * nblk * nk];
    out.par_chunks_mut(nk).enumerate().for_each_init(
        || (fft.make_input_vec(), fft.make_output_vec(), fft.make_scratch_vec()),
        |(inp, spec, scratch), (row, dst)| {
            let (c, b) = (row / nblk, row % nblk);
            let s = blocks.starts[b];
            let seg = &flat[c * ng + s..c * ng + s + nb];
            inp.iter_mut()
                .zip(seg.iter().zip(&blocks.window))
                .for_each(|(d, (v, w))| *d = v * w);
            fft.process_with_scratch(inp, spec, scratch)
                .expect("buffer lengths match the plan");
            for (k, d) in dst.iter_mut().enumerate() {
                // One-sided peak: twice the line, except DC (and the Nyquist line of an even block).
                let twin = k != 0 && !(nb % 2 == 0 && k == nb / 2);
                let peak = spec[k].norm() / wsum * if twin { 2.0 } else { 1.0 };
                *d = amplitude.of_peak(peak);
            }
        },
    );
    let arr = Array3::from_shape_vec((nc, nblk, nk), out).expect("shape matches buffer");
    (orders, arr.permuted_axes([0, 2, 1]).as_standard_layout().to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn constant_speed(rpm: f64, dur: f64) -> ShaftAngle {
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * dur / 100.0).collect();
        ShaftAngle::from_rpm(&t, &vec![rpm; t.len()]).unwrap()
    }

    #[test]
    fn a_tone_reads_its_amplitude_and_phase_on_and_off_bin() {
        let fs = 4096.0;
        let n = 4 * 4096;
        let angle = constant_speed(1200.0, 4.0); // 20 rev/s
        let plan = AnglePlan::new(&angle, fs, n, 64, None, 0.02).unwrap();
        let blocks = Blocks::new(&plan, &angle, 4.0, 0.5).unwrap();
        for &o in &[3.0, 3.125, 5.37] {
            let x: Vec<f64> = (0..n)
                .map(|i| 1.7 * (2.0 * PI * o * 20.0 * i as f64 / fs + 0.4).cos())
                .collect();
            let xv = ArrayView2::from_shape((1, n), &x).unwrap();
            let y = plan.resample(xv).unwrap();
            let v = cot(&plan, y.view(), &blocks, &[o]);
            for b in 0..blocks.len() {
                let z = v[[0, 0, b]];
                assert!((z.norm() - 1.7).abs() < 2e-3 * 1.7, "order {o}: {}", z.norm());
                assert!((z.arg() - 0.4).abs() < 2e-3, "order {o}: {}", z.arg());
            }
        }
    }

    #[test]
    fn the_order_map_of_a_bin_centred_tone_follows_the_convention() {
        let fs = 4096.0;
        let n = 4 * 4096;
        let angle = constant_speed(1200.0, 4.0);
        let plan = AnglePlan::new(&angle, fs, n, 64, None, 0.02).unwrap();
        let blocks = Blocks::new(&plan, &angle, 4.0, 0.75).unwrap();
        let x: Vec<f64> = (0..n).map(|i| 2.0 * (2.0 * PI * 60.0 * i as f64 / fs).sin()).collect();
        let y = plan.resample(ArrayView2::from_shape((1, n), &x).unwrap()).unwrap();
        for (amp, want) in [
            (Amplitude::Peak, 2.0),
            (Amplitude::Rms, 2.0f64.sqrt()),
            (Amplitude::Power, 2.0),
        ] {
            let (orders, m) = order_map(&plan, y.view(), &blocks, 20.0, amp);
            let k = orders.iter().position(|&o| (o - 3.0).abs() < 1e-12).unwrap();
            for b in 0..blocks.len() {
                assert!((m[[0, k, b]] - want).abs() < 1e-3 * want, "{amp:?}: {}", m[[0, k, b]]);
            }
        }
        assert!((blocks.rpm[0] - 1200.0).abs() < 1e-6 && (blocks.rpm_max[0] - 1200.0).abs() < 1e-6);
    }

    #[test]
    fn a_span_shorter_than_a_block_names_revs_per_block() {
        let angle = constant_speed(60.0, 4.0); // 1 rev/s: 4 rev in the record, less inside the kernel margins
        let plan = AnglePlan::new(&angle, 1000.0, 4001, 64, None, 0.02).unwrap();
        let e = Blocks::new(&plan, &angle, 4.0, 0.5).unwrap_err().to_string();
        assert!(e.starts_with("revs_per_block:"), "{e}");
    }
}
