//! STFT spectrogram with `scipy.signal.spectrogram`'s conventions (mode "psd", one-sided, no padding, no
//! boundary extension): frame i starts at sample i·hop, its time stamp is the frame centre, each frame is
//! detrended, windowed and transformed with a real FFT; frames run in parallel.

use crate::error::{check, Error, Result};
use crate::limits::check_alloc;
use crate::named::Named;
use crate::signal::window::Window;
use ndarray::{Array2, Array3, ArrayView2};
use rayon::prelude::*;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Power scaling of the spectrogram (scipy's `scaling`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling {
    /// Power spectrum, units x²: a sinusoid of peak A on a bin reads A²/2 (summed over its two one-sided halves).
    Spectrum,
    /// Power spectral density, units x²/Hz.
    Density,
}

impl Named for Scaling {
    const NAMES: &'static [(&'static str, Self)] = &[("spectrum", Scaling::Spectrum), ("density", Scaling::Density)];
}

/// Per-frame trend removal before windowing (scipy's `detrend`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Detrend {
    None,
    Constant,
    Linear,
}

/// `"constant"` is scipy's default.
impl Named for Detrend {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("constant", Detrend::Constant),
        ("linear", Detrend::Linear),
        ("none", Detrend::None),
    ];
}

impl Detrend {
    fn apply(self, frame: &mut [f64]) {
        let n = frame.len() as f64;
        match self {
            Detrend::None => {}
            Detrend::Constant => {
                let mean = frame.iter().sum::<f64>() / n;
                frame.iter_mut().for_each(|v| *v -= mean);
            }
            Detrend::Linear => {
                // Least-squares line against the centred index i − (n−1)/2, so intercept and slope decouple.
                let c = (n - 1.0) / 2.0;
                let mean = frame.iter().sum::<f64>() / n;
                let (mut sxy, mut sxx) = (0.0, 0.0);
                for (i, v) in frame.iter().enumerate() {
                    let u = i as f64 - c;
                    sxy += u * v;
                    sxx += u * u;
                }
                let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
                frame
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v -= mean + slope * (i as f64 - c));
            }
        }
    }
}

/// Everything that is fixed for a given frame length: window, FFT plan, scale. Reuse it over channels.
pub struct SpectrogramPlan {
    fs: f64,
    nperseg: usize,
    hop: usize,
    window: Vec<f64>,
    detrend: Detrend,
    scale: f64,
    fft: Arc<dyn RealToComplex<f64>>,
}

impl std::fmt::Debug for SpectrogramPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrogramPlan")
            .field("fs", &self.fs)
            .field("nperseg", &self.nperseg)
            .field("hop", &self.hop)
            .finish()
    }
}

impl SpectrogramPlan {
    /// Plan from explicit frame length and overlap in samples (scipy's `nperseg`, `noverlap`).
    pub fn new(
        fs: f64,
        nperseg: usize,
        noverlap: usize,
        window: Window,
        scaling: Scaling,
        detrend: Detrend,
    ) -> Result<Self> {
        check::positive("fs", fs)?;
        if nperseg < 2 {
            return Err(Error::arg("nperseg", format!("must be >= 2, got {nperseg}")));
        }
        if noverlap >= nperseg {
            return Err(Error::arg(
                "noverlap",
                format!("must be < nperseg ({nperseg}), got {noverlap}"),
            ));
        }
        // The window, the FFT plan's twiddles and scratch and a frame buffer: about four f64 arrays of a frame.
        check_alloc("nperseg", 4.0 * nperseg as f64, 8)?;
        let w = window.samples(nperseg);
        let scale = match scaling {
            Scaling::Spectrum => 1.0 / w.iter().sum::<f64>().powi(2),
            Scaling::Density => 1.0 / (fs * w.iter().map(|v| v * v).sum::<f64>()),
        };
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nperseg);
        Ok(SpectrogramPlan {
            fs,
            nperseg,
            hop: nperseg - noverlap,
            window: w,
            detrend,
            scale,
            fft,
        })
    }

    /// Plan from a resolution in Hz per line and an overlap fraction in [0, 1):
    /// nperseg = round(fs / resolution) (half away from zero), noverlap = round(overlap · nperseg).
    /// The realised resolution is fs / nperseg.
    pub fn from_resolution(
        fs: f64,
        resolution: f64,
        overlap: f64,
        window: Window,
        scaling: Scaling,
        detrend: Detrend,
    ) -> Result<Self> {
        check::positive("fs", fs)?;
        check::positive("resolution", resolution)?;
        if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
            return Err(Error::arg("overlap", format!("must be in [0, 1), got {overlap}")));
        }
        let n = (fs / resolution).round();
        if n < 2.0 {
            return Err(Error::arg(
                "resolution",
                format!(
                    "{resolution} Hz/line is coarser than fs/2 = {} Hz: a frame needs >= 2 samples",
                    fs / 2.0
                ),
            ));
        }
        // The frame length is fs/resolution: a refusal of it names both (an absurd fs is as likely as a fine
        // resolution).
        if n > (1u64 << 40) as f64 {
            return Err(Error::arg(
                "resolution",
                format!("{resolution} Hz/line at fs = {fs} Hz needs an unreasonably long frame ({n:e} samples)"),
            ));
        }
        check_alloc("resolution", 4.0 * n, 8).map_err(|e| match e {
            Error::InvalidArgument { name, reason } => Error::InvalidArgument {
                name,
                reason: format!("{reason} (frames of fs/resolution = {n} samples at fs = {fs} Hz)"),
            },
            other => other,
        })?;
        let nperseg = n as usize;
        let noverlap = (overlap * nperseg as f64).round() as usize;
        if noverlap >= nperseg {
            return Err(Error::arg(
                "overlap",
                format!("{overlap} leaves no hop for frames of {nperseg} samples"),
            ));
        }
        Self::new(fs, nperseg, noverlap, window, scaling, detrend)
    }

    /// Samples per frame.
    pub fn nperseg(&self) -> usize {
        self.nperseg
    }

    /// Hop between frames, samples.
    pub fn hop(&self) -> usize {
        self.hop
    }

    /// Number of one-sided frequency lines, nperseg/2 + 1.
    pub fn n_freq(&self) -> usize {
        self.nperseg / 2 + 1
    }

    /// Number of whole frames in `n` samples (0 if `n` < nperseg).
    pub fn n_frames(&self, n: usize) -> usize {
        if n < self.nperseg {
            0
        } else {
            (n - self.nperseg) / self.hop + 1
        }
    }

    /// Frequency of each line, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.n_freq())
            .map(|k| k as f64 * self.fs / self.nperseg as f64)
            .collect()
    }

    /// Centre time of each frame of a record of `n` samples, s (time 0 at the first sample).
    pub fn times(&self, n: usize) -> Vec<f64> {
        (0..self.n_frames(n))
            .map(|i| (i * self.hop) as f64 / self.fs + self.nperseg as f64 / 2.0 / self.fs)
            .collect()
    }

    fn check_length(&self, n: usize) -> Result<()> {
        if n == 0 {
            return Err(Error::arg("x", "is empty"));
        }
        if n < self.nperseg {
            return Err(Error::arg(
                "resolution",
                format!(
                    "{:.6} Hz/line needs frames of {} samples at fs = {} Hz but x has only {n} samples (finest possible: {:.6} Hz/line)",
                    self.fs / self.nperseg as f64,
                    self.nperseg,
                    self.fs,
                    self.fs / n as f64
                ),
            ));
        }
        Ok(())
    }

    /// Write the one-sided power of every frame of `x` into `out`, frame-major (`n_frames × n_freq`).
    fn frames_into(&self, x: &[f64], out: &mut [f64]) {
        let nf = self.n_freq();
        let even = self.nperseg % 2 == 0;
        out.par_chunks_mut(nf).enumerate().for_each_init(
            || {
                (
                    self.fft.make_input_vec(),
                    self.fft.make_output_vec(),
                    self.fft.make_scratch_vec(),
                )
            },
            |(inp, spec, scratch), (i, row)| {
                let start = i * self.hop;
                inp.copy_from_slice(&x[start..start + self.nperseg]);
                self.detrend.apply(inp);
                inp.iter_mut().zip(&self.window).for_each(|(v, w)| *v *= w);
                // Lengths are fixed by the plan, so the transform cannot fail.
                self.fft
                    .process_with_scratch(inp, spec, scratch)
                    .expect("buffer lengths match the plan");
                for (k, (r, c)) in row.iter_mut().zip(spec.iter()).enumerate() {
                    // One-sided: double every line that has a negative-frequency twin.
                    let twin = k != 0 && !(even && k == nf - 1);
                    *r = c.norm_sqr() * self.scale * if twin { 2.0 } else { 1.0 };
                }
            },
        );
    }

    /// Spectrogram of one channel: shape (n_freq, n_frames), units x² (spectrum) or x²/Hz (density).
    /// The array is frame-major in memory (Fortran order), as scipy's is.
    pub fn compute(&self, x: &[f64]) -> Result<Array2<f64>> {
        self.check_length(x.len())?;
        check::all_finite("x", x)?;
        let (nt, nf) = (self.n_frames(x.len()), self.n_freq());
        check_alloc("overlap", nt as f64 * nf as f64, 8)?;
        let mut out = vec![0.0; nt * nf];
        self.frames_into(x, &mut out);
        Ok(Array2::from_shape_vec((nt, nf), out)
            .expect("shape matches buffer")
            .reversed_axes())
    }

    /// Spectrogram of every row of `x` (channels × samples): shape (n_channels, n_freq, n_frames).
    pub fn compute_many(&self, x: ArrayView2<f64>) -> Result<Array3<f64>> {
        let (nc, ns) = x.dim();
        if nc == 0 {
            return Err(Error::arg("x", "has no channels"));
        }
        if ns < self.nperseg && nc >= self.nperseg {
            return Err(Error::arg(
                "x",
                format!("time must be the last axis: shape ({nc}, {ns}) has {ns} samples per channel; pass x.T"),
            ));
        }
        self.check_length(ns)?;
        let x = x.as_standard_layout();
        let flat = x.as_slice().expect("standard layout");
        check::all_finite("x", flat)?;
        let (nt, nf) = (self.n_frames(ns), self.n_freq());
        check_alloc("overlap", nc as f64 * nt as f64 * nf as f64, 8)?;
        let mut out = vec![0.0; nc * nt * nf];
        out.par_chunks_mut(nt * nf)
            .zip(flat.par_chunks(ns))
            .for_each(|(o, xi)| self.frames_into(xi, o));
        Ok(Array3::from_shape_vec((nc, nt, nf), out)
            .expect("shape matches buffer")
            .permuted_axes([0, 2, 1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn plan(fs: f64, n: usize, ov: usize, s: Scaling) -> SpectrogramPlan {
        SpectrogramPlan::new(fs, n, ov, Window::Hann, s, Detrend::Constant).unwrap()
    }

    #[test]
    fn tone_on_a_bin_reads_half_its_squared_peak() {
        // 1 kHz fs, 100-sample frames: 50 Hz is bin 5. Spectrum scaling of Hann: A²/4 per side, doubled.
        let fs = 1000.0;
        let x: Vec<f64> = (0..1000)
            .map(|i| 3.0 * (2.0 * PI * 50.0 * i as f64 / fs).cos())
            .collect();
        let s = plan(fs, 100, 50, Scaling::Spectrum).compute(&x).unwrap();
        assert_eq!(s.dim(), (51, 19));
        for t in 0..19 {
            assert!((s[[5, t]] - 9.0 / 2.0).abs() < 1e-9, "{}", s[[5, t]]);
        }
    }

    #[test]
    fn density_integrates_to_the_variance() {
        // Parseval with a boxcar: Σ PSD·df = mean square of the (detrended) frame.
        let fs = 512.0;
        let x: Vec<f64> = (0..512).map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.5).collect();
        let p = SpectrogramPlan::new(fs, 512, 0, Window::Boxcar, Scaling::Density, Detrend::Constant).unwrap();
        let s = p.compute(&x).unwrap();
        let mean = x.iter().sum::<f64>() / 512.0;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 512.0;
        let total: f64 = s.column(0).iter().sum::<f64>() * fs / 512.0;
        assert!((total - var).abs() < 1e-12 * var.max(1.0), "{total} vs {var}");
    }

    #[test]
    fn frame_count_and_times_follow_scipy() {
        let p = plan(100.0, 10, 5, Scaling::Spectrum);
        assert_eq!(p.n_frames(9), 0);
        assert_eq!(p.n_frames(10), 1);
        assert_eq!(p.n_frames(24), 3);
        let t = p.times(24);
        assert!((t[0] - 0.05).abs() < 1e-15 && (t[2] - 0.15).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_name_their_argument() {
        let p = plan(100.0, 10, 5, Scaling::Spectrum);
        let e = p.compute(&[1.0; 5]).unwrap_err().to_string();
        assert!(e.starts_with("resolution:"), "{e}");
        let e = p.compute(&[]).unwrap_err().to_string();
        assert!(e.starts_with("x:"), "{e}");
        let mut x = vec![0.0; 20];
        x[7] = f64::NAN;
        assert!(p.compute(&x).unwrap_err().to_string().contains("index 7"));
        let w = Window::Hann;
        let (sc, dt) = (Scaling::Spectrum, Detrend::Constant);
        assert!(SpectrogramPlan::from_resolution(0.0, 1.0, 0.5, w, sc, dt)
            .unwrap_err()
            .to_string()
            .starts_with("fs:"));
        assert!(SpectrogramPlan::from_resolution(100.0, -1.0, 0.5, w, sc, dt)
            .unwrap_err()
            .to_string()
            .starts_with("resolution:"));
        assert!(SpectrogramPlan::from_resolution(100.0, 1.0, 1.0, w, sc, dt)
            .unwrap_err()
            .to_string()
            .starts_with("overlap:"));
        let x2 = ndarray::Array2::<f64>::zeros((1000, 3));
        let p2 = plan(100.0, 100, 50, Scaling::Spectrum);
        assert!(p2
            .compute_many(x2.view())
            .unwrap_err()
            .to_string()
            .contains("last axis"));
    }
}
