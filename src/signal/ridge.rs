//! Tacholess speed, first stage: the ridge of an order family on the STFT (docs/algorithms.md §4).
//!
//! A family is a set of orders o_k (cycles per reference revolution) whose lines all move with the shaft speed s
//! (rev/s): harmonics h·o of a named order and their sidebands h·o ± c. Each frame of the STFT (Hann, zero-padded
//! twice, power summed over the channels) becomes a log spectrum Q(f) = ln P(f) − ⟨ln P⟩ (the mean over the band
//! up to `max_freq`), and every candidate speed s on a log-spaced grid scores the comb C(s) = Σ_k Q(o_k·s) over the
//! members below `max_freq`. In log units every member counts, not only the loudest one: a member on a line adds
//! its signal-to-background ratio, a member between lines (a sub-multiple of the true speed) subtracts, so the true
//! speed beats its sub-harmonics. A Viterbi path through the frames, whose speed may change by at most
//! `max_rate`·hop between frames, maximises Σ C; each frame's speed is then refined off the grid (parabola through
//! the best of a fine local scan).
//!
//! Per frame the ridge also reports its energy ratio (the power on the members' lines over the power in the band),
//! its prominence (how far its comb score stands out of the scores of every other speed, or of noise), whether it
//! sits on a bound of the speed range, and whether twice or half its speed, outside the range, would score higher
//! (the true speed lies outside). [`Rescan`] re-scores single frames near a given speed (the ridge's growth in
//! [`crate::signal::tacholess`]).

use crate::error::{check, Error, Result};
use crate::signal::window::Window;
use ndarray::ArrayView2;
use rayon::prelude::*;
use realfft::{RealFftPlanner, RealToComplex};
use std::collections::VecDeque;
use std::sync::Arc;

/// Relative step of the speed grid (0.4 %: the off-grid refinement takes it further).
const GRID_STEP: f64 = 0.004;
/// Largest score matrix (frames × grid speeds) the tracker allocates.
const MAX_CELLS: usize = 1 << 27;
/// Half-width of a member's line, zero-padded bins (one bin of the unpadded frame).
const LINE_HALF_WIDTH: f64 = 2.0;

/// An order family: the orders (cycles per reference revolution) whose lines move together with the speed.
#[derive(Debug, Clone)]
pub struct Family {
    /// The order the user named.
    pub order: f64,
    /// Every member, ascending and distinct.
    pub members: Vec<f64>,
}

impl Family {
    /// Members h·order + k·c for every harmonic h, every sideband spacing c and k ∈ {−1, 0, 1}.
    pub fn new(order: f64, harmonics: &[u32], sidebands: &[f64]) -> Result<Self> {
        check::positive("order", order)?;
        if harmonics.is_empty() {
            return Err(Error::arg("harmonics", "no harmonic given"));
        }
        if let Some(h) = harmonics.iter().find(|&&h| h == 0) {
            return Err(Error::arg("harmonics", format!("must be >= 1, got {h}")));
        }
        for &c in sidebands {
            check::positive("sidebands", c)?;
        }
        let mut members = Vec::with_capacity(harmonics.len() * (1 + 2 * sidebands.len()));
        for &h in harmonics {
            let centre = f64::from(h) * order;
            members.push(centre);
            for &c in sidebands {
                if c >= centre {
                    return Err(Error::arg(
                        "sidebands",
                        format!("spacing {c} reaches below order 0 at harmonic {h} (order {centre})"),
                    ));
                }
                members.extend([centre - c, centre + c]);
            }
        }
        members.sort_by(f64::total_cmp);
        members.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
        Ok(Family { order, members })
    }
}

/// Settings of [`track`].
#[derive(Debug, Clone, Copy)]
pub struct RidgeOptions {
    /// (lowest, highest) speed the ridge may take, rpm.
    pub rpm_range: (f64, f64),
    /// Line spacing of the unpadded STFT frame, Hz (frame length fs/resolution samples, hop a quarter of it).
    pub resolution: f64,
    /// Highest member frequency used, Hz.
    pub max_freq: f64,
    /// Largest speed change of the ridge, rpm/s.
    pub max_rate: f64,
}

/// The ridge, frame by frame.
#[derive(Debug, Clone)]
pub struct Ridge {
    /// Frame centres, s (time 0 at the first sample).
    pub time: Vec<f64>,
    /// Ridge speed, rpm.
    pub rpm: Vec<f64>,
    /// Energy ratio: power on the members' lines over the power in the band (0–1).
    pub quality: Vec<f64>,
    /// The path sits on the lowest or highest grid speed.
    pub at_bound: Vec<bool>,
    /// Prominence, the larger of two detection statistics in robust standard deviations (1.4826 × MAD): how far
    /// the path's comb score stands out of the frame's scores over the speed grid (above their median), and how
    /// far it stands out of noise (the comb's M lines over a spectrum without lines sum to 0 ± σ_Q·√M).
    pub prominence: Vec<f64>,
    /// Twice or half the ridge speed, outside the range, scores higher.
    pub octave: Vec<bool>,
    /// Median and robust standard deviation (1.4826·MAD) of each frame's comb scores over the speed grid.
    pub score_median: Vec<f64>,
    pub score_spread: Vec<f64>,
    /// Samples per frame and hop.
    pub nperseg: usize,
    pub hop: usize,
}

/// One frame's spectrum machinery: Hann window, zero-padded real FFT, the band's bins.
struct Frames {
    nper: usize,
    hop: usize,
    bmax: usize,
    window: Vec<f64>,
    fft: Arc<dyn RealToComplex<f64>>,
}

impl Frames {
    /// Power spectrum of frame `i` summed over the channels of `x` (each frame mean removed), bins 0..=bmax.
    fn power(&self, x: &ArrayView2<f64>, i: usize, buf: &mut FrameBuffers) -> Vec<f64> {
        let mut p = vec![0.0; self.bmax + 1];
        let start = i * self.hop;
        for row in x.rows() {
            let seg = row.slice(ndarray::s![start..start + self.nper]);
            let mean = seg.sum() / self.nper as f64;
            buf.input.iter_mut().for_each(|v| *v = 0.0);
            for ((d, v), w) in buf.input.iter_mut().zip(seg.iter()).zip(&self.window) {
                *d = (v - mean) * w;
            }
            self.fft
                .process_with_scratch(&mut buf.input, &mut buf.spectrum, &mut buf.scratch)
                .expect("buffer lengths match the plan");
            for (pb, c) in p.iter_mut().zip(&buf.spectrum) {
                *pb += c.norm_sqr();
            }
        }
        p
    }

    /// Log spectrum relative to its mean over bins 1..=bmax (a frame of zeros gives zeros).
    fn log_excess(&self, p: &[f64]) -> Vec<f64> {
        let top = p.iter().copied().fold(0.0, f64::max);
        if top <= 0.0 {
            return vec![0.0; p.len()];
        }
        let floor = 1e-12 * top;
        let q: Vec<f64> = p.iter().map(|v| (v + floor).ln()).collect();
        let mean = q[1..].iter().sum::<f64>() / self.bmax as f64;
        q.into_iter().map(|v| v - mean).collect()
    }
}

struct FrameBuffers {
    input: Vec<f64>,
    spectrum: Vec<realfft::num_complex::Complex<f64>>,
    scratch: Vec<realfft::num_complex::Complex<f64>>,
}

/// Catmull–Rom (C¹ cubic) interpolation of `q` at fractional bin `pos` < bmax: smooth in `pos`, so the comb's
/// maximum falls between bins where the line is (a linear interpolant would pin it to a bin).
#[inline]
fn at(q: &[f64], pos: f64) -> f64 {
    let last = q.len() - 1;
    let i = pos.floor() as usize;
    let a = pos - i as f64;
    let (p0, p1) = (q[i.saturating_sub(1)], q[i]);
    let (p2, p3) = (q[(i + 1).min(last)], q[(i + 2).min(last)]);
    p1 + 0.5 * a * (p2 - p0 + a * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + a * (3.0 * (p1 - p2) + p3 - p0)))
}

/// The lines of the comb at speed `s` [rev/s]: the members below the band edge, with members less than half a bin
/// apart at this speed (sidebands at low speed) merged into one line at their mean order (counted once).
fn lines(members: &[f64], s: f64, df: f64, bmax: usize) -> Vec<f64> {
    let (mut out, mut cluster): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for &o in members {
        if o * s / df >= bmax as f64 {
            break;
        }
        if cluster.first().is_some_and(|&f| (o - f) * s / df >= 0.5) {
            out.push(cluster.iter().sum::<f64>() / cluster.len() as f64);
            cluster.clear();
        }
        cluster.push(o);
    }
    if !cluster.is_empty() {
        out.push(cluster.iter().sum::<f64>() / cluster.len() as f64);
    }
    out
}

/// The comb score Σ_k Q(o_k·s) of speed `s` over the members `lines` (those of [`lines`] at a nearby speed; any
/// that fall past the band edge are skipped).
fn comb(q: &[f64], lines: &[f64], s: f64, df: f64, bmax: usize) -> f64 {
    lines
        .iter()
        .map(|o| o * s / df)
        .take_while(|&pos| pos < bmax as f64)
        .map(|pos| at(q, pos))
        .sum()
}

/// The energy ratio of the members' lines at speed `s`: the power within a bin of each line over the power in
/// the band.
fn energy_ratio(p: &[f64], members: &[f64], s: f64, df: f64, bmax: usize) -> f64 {
    let mut mask = vec![false; bmax + 1];
    for &o in members {
        let pos = o * s / df;
        if pos >= bmax as f64 {
            break;
        }
        let lo = (pos - LINE_HALF_WIDTH).ceil().max(1.0) as usize;
        let hi = ((pos + LINE_HALF_WIDTH).floor() as usize).min(bmax);
        mask[lo..=hi].iter_mut().for_each(|m| *m = true);
    }
    let band: f64 = p[1..].iter().sum();
    let on: f64 = p[1..].iter().zip(&mask[1..]).filter(|(_, m)| **m).map(|(v, _)| v).sum();
    if band > 0.0 {
        on / band
    } else {
        0.0
    }
}

/// Off-grid refinement with the comb's lines fixed: the best of a fine scan of [s/(1+step), s·(1+step)], then a parabola through it and its
/// neighbours (in log speed).
fn refine(q: &[f64], lines: &[f64], s: f64, df: f64, bmax: usize) -> f64 {
    const N: i32 = 8;
    let h = GRID_STEP.ln_1p() / f64::from(N);
    let score = |k: i32| comb(q, lines, s * (h * f64::from(k)).exp(), df, bmax);
    let scores: Vec<f64> = (-N - 1..=N + 1).map(score).collect();
    let inner = 1..scores.len() - 1;
    let best = inner
        .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
        .expect("a non-empty scan");
    let (a, b, c) = (scores[best - 1], scores[best], scores[best + 1]);
    let den = a - 2.0 * b + c;
    let d = if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    s * (h * (best as f64 - f64::from(N + 1) + d)).exp()
}

/// Track the ridge of `family` through the record `x` (channels × samples) sampled at `fs`.
pub fn track(x: ArrayView2<f64>, fs: f64, family: &Family, opt: RidgeOptions) -> Result<Ridge> {
    check::positive("fs", fs)?;
    let (lo, hi) = opt.rpm_range;
    check::positive("rpm_range", lo)?;
    check::positive("rpm_range", hi)?;
    if hi <= lo * (1.0 + 4.0 * GRID_STEP) {
        return Err(Error::arg(
            "rpm_range",
            format!("expected (low, high) rpm with low < high, got ({lo}, {hi})"),
        ));
    }
    check::positive("resolution", opt.resolution)?;
    check::positive("max_rate", opt.max_rate)?;
    check::positive("max_freq", opt.max_freq)?;
    if opt.max_freq > 0.5 * fs {
        return Err(Error::arg(
            "max_freq",
            format!("{} Hz is above fs/2 = {} Hz", opt.max_freq, 0.5 * fs),
        ));
    }
    let (nc, n) = x.dim();
    if nc == 0 {
        return Err(Error::arg("x", "has no channels"));
    }
    let nper_f = (fs / opt.resolution).round();
    if nper_f < 16.0 {
        return Err(Error::arg(
            "resolution",
            format!(
                "{} Hz leaves frames of {nper_f} samples at fs = {fs} Hz; at most fs/16",
                opt.resolution
            ),
        ));
    }
    if nper_f > n as f64 {
        return Err(Error::arg(
            "resolution",
            format!(
                "{} Hz needs frames of {nper_f} samples but x has {n}: the record is too short",
                opt.resolution
            ),
        ));
    }
    let nper = nper_f as usize;
    let hop = (nper / 4).max(1);
    let n_frames = (n - nper) / hop + 1;
    let s_lo = lo / 60.0;
    let s_hi = hi / 60.0;
    let n_grid = ((s_hi / s_lo).ln() / GRID_STEP.ln_1p()).ceil() as usize + 1;
    if n_frames.saturating_mul(n_grid) > MAX_CELLS {
        return Err(Error::arg(
            "x",
            format!("{n_frames} frames × {n_grid} speeds exceed the tracker's size limit; analyse a shorter record or a narrower rpm_range"),
        ));
    }
    let nfft = 2 * nper;
    let df = fs / nfft as f64;
    let bmax = ((opt.max_freq / df).floor() as usize).min(nfft / 2);
    let members = &family.members;
    if members[0] * s_lo >= bmax as f64 * df {
        return Err(Error::arg(
            "order",
            format!(
                "no member of the family lies below max_freq = {} Hz at {lo} rpm (lowest member order {})",
                opt.max_freq, members[0]
            ),
        ));
    }
    let frames = Frames {
        nper,
        hop,
        bmax,
        window: Window::Hann.samples(nper),
        fft: RealFftPlanner::<f64>::new().plan_fft_forward(nfft),
    };
    let grid: Vec<f64> = (0..n_grid)
        .map(|j| (s_lo * (j as f64 * GRID_STEP.ln_1p()).exp()).min(s_hi))
        .collect();
    let buffers = || FrameBuffers {
        input: frames.fft.make_input_vec(),
        spectrum: frames.fft.make_output_vec(),
        scratch: frames.fft.make_scratch_vec(),
    };
    // Comb scores of every frame on the grid.
    let scores: Vec<Vec<f64>> = (0..n_frames)
        .into_par_iter()
        .map_init(buffers, |buf, i| {
            let q = frames.log_excess(&frames.power(&x, i, buf));
            grid.iter()
                .map(|&s| comb(&q, &lines(members, s, df, bmax), s, df, bmax))
                .collect()
        })
        .collect();
    let path = viterbi(&scores, &grid, opt.max_rate / 60.0 * hop as f64 / fs);
    let stats: Vec<(f64, f64)> = scores.iter().map(|row| median_spread(row)).collect();
    let prominence: Vec<f64> = scores
        .iter()
        .zip(&path)
        .zip(&stats)
        .map(|((row, &j), &(med, spread))| if spread > 0.0 { (row[j] - med) / spread } else { 0.0 })
        .collect();
    // Refine, and describe each frame of the path.
    let per_frame: Vec<(f64, f64, bool, f64)> = path
        .par_iter()
        .enumerate()
        .map_init(buffers, |buf, (i, &j)| {
            let p = frames.power(&x, i, buf);
            let q = frames.log_excess(&p);
            let comb_lines = lines(members, grid[j], df, bmax);
            let s = refine(&q, &comb_lines, grid[j], df, bmax).clamp(s_lo, s_hi);
            let ratio = energy_ratio(&p, members, s, df, bmax);
            let own_lines = lines(members, s, df, bmax);
            let own = comb(&q, &own_lines, s, df, bmax);
            let beaten = |alt: f64| comb(&q, &lines(members, alt, df, bmax), alt, df, bmax) > own;
            let octave = (s / 2.0 < s_lo && beaten(s / 2.0)) || (2.0 * s > s_hi && beaten(2.0 * s));
            // Under "no line" the comb sums M values of Q of zero mean, spread σ_Q·√M.
            let spread = robust_std(&q[..=bmax]) * (own_lines.len() as f64).sqrt();
            let z = if spread > 0.0 { own / spread } else { 0.0 };
            (s, ratio, octave, z)
        })
        .collect();
    Ok(Ridge {
        time: (0..n_frames)
            .map(|i| (i * hop) as f64 / fs + nper as f64 / (2.0 * fs))
            .collect(),
        rpm: per_frame.iter().map(|f| 60.0 * f.0).collect(),
        quality: per_frame.iter().map(|f| f.1).collect(),
        at_bound: path.iter().map(|&j| j == 0 || j + 1 == n_grid).collect(),
        octave: per_frame.iter().map(|f| f.2).collect(),
        prominence: prominence.iter().zip(&per_frame).map(|(g, f)| g.max(f.3)).collect(),
        score_median: stats.iter().map(|v| v.0).collect(),
        score_spread: stats.iter().map(|v| v.1).collect(),
        nperseg: nper,
        hop,
    })
}

/// Robust standard deviation 1.4826·MAD of `v[1..]` (the band's bins).
fn robust_std(v: &[f64]) -> f64 {
    let mut a = v[1..].to_vec();
    a.sort_by(f64::total_cmp);
    let med = a[a.len() / 2];
    let mut dev: Vec<f64> = a.iter().map(|x| (x - med).abs()).collect();
    dev.sort_by(f64::total_cmp);
    1.4826 * dev[dev.len() / 2]
}

/// Median and robust standard deviation 1.4826·MAD of a frame's grid scores.
fn median_spread(row: &[f64]) -> (f64, f64) {
    let mut v = row.to_vec();
    v.sort_by(f64::total_cmp);
    let med = v[v.len() / 2];
    let mut dev: Vec<f64> = v.iter().map(|x| (x - med).abs()).collect();
    dev.sort_by(f64::total_cmp);
    (med, 1.4826 * dev[dev.len() / 2])
}

/// Re-scans single frames of a tracked ridge near a given speed (continuity where the global path took an alias).
pub struct Rescan {
    frames: Frames,
    df: f64,
}

impl Rescan {
    /// For the frames of `ridge`, tracked on a record at `fs` with `opt`.
    pub fn new(fs: f64, opt: RidgeOptions, ridge: &Ridge) -> Self {
        let nfft = 2 * ridge.nperseg;
        let df = fs / nfft as f64;
        let frames = Frames {
            nper: ridge.nperseg,
            hop: ridge.hop,
            bmax: ((opt.max_freq / df).floor() as usize).min(nfft / 2),
            window: Window::Hann.samples(ridge.nperseg),
            fft: RealFftPlanner::<f64>::new().plan_fft_forward(nfft),
        };
        Rescan { frames, df }
    }

    /// The best speed [rev/s] of frame `i` within a factor (1 ± `rel`) of `s`, and its comb score (the comb's lines
    /// fixed at `s`).
    pub fn best_near(&self, x: ArrayView2<f64>, members: &[f64], i: usize, s: f64, rel: f64) -> (f64, f64) {
        let f = &self.frames;
        let mut buf = FrameBuffers {
            input: f.fft.make_input_vec(),
            spectrum: f.fft.make_output_vec(),
            scratch: f.fft.make_scratch_vec(),
        };
        let q = f.log_excess(&f.power(&x, i, &mut buf));
        let comb_lines = lines(members, s, self.df, f.bmax);
        let n = ((1.0 + rel).ln() / GRID_STEP.ln_1p()).ceil() as i32;
        let h = GRID_STEP.ln_1p();
        let best = (-n..=n)
            .map(|k| s * (h * f64::from(k)).exp())
            .max_by(|a, b| {
                let (ca, cb) = (
                    comb(&q, &comb_lines, *a, self.df, f.bmax),
                    comb(&q, &comb_lines, *b, self.df, f.bmax),
                );
                ca.total_cmp(&cb)
            })
            .expect("a non-empty scan");
        let v = refine(&q, &comb_lines, best, self.df, f.bmax);
        (v, comb(&q, &comb_lines, v, self.df, f.bmax))
    }
}

/// The grid path maximising the summed scores with |s_{i+1} − s_i| ≤ `max_step` [rev/s] between frames.
/// Predecessor windows are monotone in the grid index, so each frame is one sliding-window maximum (deque).
fn viterbi(scores: &[Vec<f64>], grid: &[f64], max_step: f64) -> Vec<usize> {
    let (nt, ns) = (scores.len(), grid.len());
    // Allowed predecessors of j: [lo[j], hi[j]] (at least j itself).
    let lo: Vec<usize> = grid
        .iter()
        .map(|&s| grid.partition_point(|&g| g < s - max_step))
        .collect();
    let hi: Vec<usize> = grid
        .iter()
        .enumerate()
        .map(|(j, &s)| grid.partition_point(|&g| g <= s + max_step).saturating_sub(1).max(j))
        .collect();
    let mut acc = scores[0].clone();
    let mut back = vec![0u32; nt * ns];
    let mut next = vec![0.0; ns];
    let mut deque: VecDeque<usize> = VecDeque::new();
    for t in 1..nt {
        deque.clear();
        let mut pushed = 0usize;
        for j in 0..ns {
            while pushed <= hi[j] {
                while deque.back().is_some_and(|&b| acc[b] <= acc[pushed]) {
                    deque.pop_back();
                }
                deque.push_back(pushed);
                pushed += 1;
            }
            while deque.front().is_some_and(|&f| f < lo[j]) {
                deque.pop_front();
            }
            let best = *deque.front().expect("the window holds j");
            back[t * ns + j] = best as u32;
            next[j] = acc[best] + scores[t][j];
        }
        std::mem::swap(&mut acc, &mut next);
    }
    let mut path = vec![0usize; nt];
    path[nt - 1] = (0..ns).max_by(|&a, &b| acc[a].total_cmp(&acc[b])).expect("a grid");
    for t in (1..nt).rev() {
        path[t - 1] = back[t * ns + path[t]] as usize;
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Harmonics 1–6 of order `o` on a linear ramp of `rpm0` → `rpm1` over `dur` s, plus a little noise.
    fn ramp(o: f64, rpm0: f64, rpm1: f64, dur: f64, fs: f64) -> (Vec<f64>, impl Fn(f64) -> f64) {
        let (s0, a) = (rpm0 / 60.0, (rpm1 - rpm0) / 60.0 / dur);
        let n = (dur * fs) as usize;
        let mut seed = 12345u64;
        let x = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                let th = s0 * t + 0.5 * a * t * t;
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let noise = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1;
                (1..=6)
                    .map(|h| (2.0 * PI * h as f64 * o * th).cos() / h as f64)
                    .sum::<f64>()
                    + noise
            })
            .collect();
        (x, move |t: f64| 60.0 * (s0 + a * t))
    }

    #[test]
    fn follows_a_ramp_within_a_twentieth_of_a_percent_rms() {
        let fs = 4000.0;
        let (x, truth) = ramp(3.0, 300.0, 1200.0, 6.0, fs);
        let fam = Family::new(3.0, &[1, 2, 3, 4, 5, 6], &[]).unwrap();
        let opt = RidgeOptions {
            rpm_range: (100.0, 2000.0),
            resolution: 5.0,
            max_freq: 0.4 * fs,
            max_rate: 1000.0,
        };
        let r = track(ArrayView2::from_shape((1, x.len()), &x).unwrap(), fs, &fam, opt).unwrap();
        let err: Vec<f64> = r.time.iter().zip(&r.rpm).map(|(&t, &v)| v / truth(t) - 1.0).collect();
        let worst = err.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
        assert!(worst < 3e-3 && rms < 5e-4, "worst {worst}, rms {rms}");
        assert!(r.at_bound.iter().all(|b| !b) && r.octave.iter().all(|b| !b));
        let weak = r.prominence.iter().filter(|p| **p < 8.0).count();
        assert!(
            weak * 20 < r.time.len(),
            "{weak} frames of {} are not prominent",
            r.time.len()
        );
    }

    #[test]
    fn a_range_above_the_truth_is_seen_as_an_octave() {
        let fs = 4000.0;
        let (x, _) = ramp(3.0, 300.0, 600.0, 4.0, fs);
        let fam = Family::new(3.0, &[1, 2, 3, 4, 5, 6], &[]).unwrap();
        let opt = RidgeOptions {
            rpm_range: (610.0, 1300.0),
            resolution: 5.0,
            max_freq: 0.4 * fs,
            max_rate: 1000.0,
        };
        let r = track(ArrayView2::from_shape((1, x.len()), &x).unwrap(), fs, &fam, opt).unwrap();
        let flagged = r.octave.iter().zip(&r.at_bound).filter(|(o, b)| **o || **b).count();
        assert!(flagged * 2 > r.time.len(), "{flagged} of {}", r.time.len());
    }

    #[test]
    fn bad_options_name_their_argument() {
        let x = vec![0.0; 4000];
        let v = ArrayView2::from_shape((1, 4000), &x).unwrap();
        let fam = Family::new(3.0, &[1], &[]).unwrap();
        let base = RidgeOptions {
            rpm_range: (100.0, 1000.0),
            resolution: 5.0,
            max_freq: 1600.0,
            max_rate: 100.0,
        };
        let e = |o: RidgeOptions| track(v, 4000.0, &fam, o).unwrap_err().to_string();
        assert!(e(RidgeOptions {
            rpm_range: (500.0, 400.0),
            ..base
        })
        .starts_with("rpm_range:"));
        assert!(e(RidgeOptions {
            resolution: 0.5,
            ..base
        })
        .starts_with("resolution:"));
        assert!(e(RidgeOptions {
            max_freq: 3000.0,
            ..base
        })
        .starts_with("max_freq:"));
        assert!(Family::new(3.0, &[0], &[])
            .unwrap_err()
            .to_string()
            .starts_with("harmonics:"));
        assert!(Family::new(3.0, &[1], &[4.0])
            .unwrap_err()
            .to_string()
            .starts_with("sidebands:"));
    }
}
