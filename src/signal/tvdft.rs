//! Order functions without resampling: the time-variant DFT on the original samples, each sample weighted by
//! the angle it spans (dθₙ = θ′(tₙ)/fs), over the same angle blocks and Hann window as computed order tracking:
//! X_o = 2 Σ wₙxₙdθₙe^{−i2πoθₙ} / Σ wₙdθₙ. With compensation, the orders of a list are estimated jointly:
//! the block projections p_j are modelled as p_j = ½Σ_k [c_k G(o_j − o_k) + c̄_k G(o_j + o_k)], where G is the
//! window's kernel G(Δ) = Σ wdθ e^{−i2πΔθ}/Σ wdθ, and the 2K × 2K real system is solved per block (this
//! removes the leakage of close or crossing orders and of each order's own negative-frequency image).

use crate::error::{Error, Result};
use crate::signal::angle::ShaftAngle;
use crate::signal::order::Blocks;
use crate::signal::phasor::{frac, turns};
use nalgebra::{DMatrix, DVector};
use ndarray::{Array3, ArrayView2};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;

/// Shaft angle and angle increment at every record sample inside the angle span.
#[derive(Debug, Clone)]
pub struct SampleAngles {
    /// First sample index.
    pub n0: usize,
    /// θ(tₙ), rev, for n = n0, n0 + 1, …
    pub theta: Vec<f64>,
    /// θ′(tₙ), rev/s.
    pub speed: Vec<f64>,
}

impl SampleAngles {
    /// Angles of the samples of a record of `n_samples` at `fs` that fall inside the angle span.
    pub fn new(angle: &ShaftAngle, fs: f64, n_samples: usize) -> Result<Self> {
        angle.check_signal(n_samples, fs)?;
        let (n0, n1) = angle.samples_in_span(fs, n_samples);
        // Chunks in parallel: each inverts the spline for its own run of samples.
        let chunk = 8192;
        let parts: Vec<(Vec<f64>, Vec<f64>)> = (n0..n1)
            .step_by(chunk)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|a| angle.angle_at_samples(fs, a, (a + chunk).min(n1)))
            .collect();
        let (mut theta, mut speed) = (Vec::with_capacity(n1 - n0), Vec::with_capacity(n1 - n0));
        for (t, s) in parts {
            theta.extend(t);
            speed.extend(s);
        }
        Ok(SampleAngles { n0, theta, speed })
    }

    /// Sample range (relative to n0) with θ in [a, b).
    pub fn range(&self, a: f64, b: f64) -> (usize, usize) {
        (
            self.theta.partition_point(|&t| t < a),
            self.theta.partition_point(|&t| t < b),
        )
    }
}

/// TVDFT order functions (peak convention) of every channel of `x` (channels × samples): shape
/// (channels, orders, blocks). `revs` is the block length in revolutions.
pub fn tvdft(
    s: &SampleAngles,
    x: ArrayView2<f64>,
    blocks: &Blocks,
    revs: f64,
    orders: &[f64],
    compensate: bool,
) -> Result<Array3<Complex64>> {
    let (nc, ns) = x.dim();
    let x = x.as_standard_layout();
    let flat = x.as_slice().expect("standard layout");
    let m = s.theta.len();
    let phasors: Vec<Vec<Complex64>> = orders
        .iter()
        .map(|&o| s.theta.par_iter().map(|&t| turns(-frac(o * t))).collect())
        .collect();
    // The Hann window of a block starting at angle a is 0.5 − 0.5·Re{E(θ)·e^{−i2πa/revs}} with E = e^{i2πθ/revs}.
    let e: Vec<Complex64> = s.theta.par_iter().map(|&t| turns(frac(t / revs))).collect();
    let (no, nblk) = (orders.len(), blocks.len());
    let per_block: Vec<Result<Vec<Complex64>>> = (0..nblk)
        .into_par_iter()
        .map(|b| {
            let a = blocks.theta_start[b];
            let (i0, i1) = s.range(a, a + revs);
            let rot = turns(-frac(a / revs));
            let q: Vec<f64> = (i0..i1).map(|i| (0.5 - 0.5 * (e[i] * rot).re) * s.speed[i]).collect();
            let qsum: f64 = q.iter().sum();
            let mut out = vec![Complex64::new(0.0, 0.0); nc * no];
            let gram = if compensate {
                Some(gram_system(&q, qsum, &phasors, i0, i1)?)
            } else {
                None
            };
            for c in 0..nc {
                let xc = &flat[c * ns + s.n0..c * ns + s.n0 + m];
                let p: Vec<Complex64> = (0..no)
                    .map(|k| {
                        let ph = &phasors[k][i0..i1];
                        let (mut re, mut im) = (0.0, 0.0);
                        for ((w, v), z) in q.iter().zip(&xc[i0..i1]).zip(ph) {
                            re += w * v * z.re;
                            im += w * v * z.im;
                        }
                        Complex64::new(re, im) / qsum
                    })
                    .collect();
                let est = match &gram {
                    None => p.iter().map(|v| 2.0 * v).collect(),
                    Some(lu) => solve_gram(lu, &p)?,
                };
                out[c * no..(c + 1) * no].copy_from_slice(&est);
            }
            Ok(out)
        })
        .collect();
    let mut arr = Array3::from_elem((nc, no, nblk), Complex64::new(0.0, 0.0));
    for (b, r) in per_block.into_iter().enumerate() {
        let v = r?;
        for c in 0..nc {
            for k in 0..no {
                arr[[c, k, b]] = v[c * no + k];
            }
        }
    }
    Ok(arr)
}

type Lu = nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>;

/// The real 2K × 2K matrix mapping (Re c, Im c) to (Re p, Im p), factored.
fn gram_system(q: &[f64], qsum: f64, ph: &[Vec<Complex64>], i0: usize, i1: usize) -> Result<Lu> {
    let k = ph.len();
    let g = |j: usize, l: usize, plus: bool| -> Complex64 {
        let mut acc = Complex64::new(0.0, 0.0);
        for (w, i) in q.iter().zip(i0..i1) {
            let z = if plus {
                ph[j][i] * ph[l][i]
            } else {
                ph[j][i] * ph[l][i].conj()
            };
            acc += z * *w;
        }
        acc / qsum
    };
    let mut a = DMatrix::<f64>::zeros(2 * k, 2 * k);
    for j in 0..k {
        for l in 0..k {
            let (gm, gp) = (g(j, l, false), g(j, l, true));
            // p_j = ½ Σ_l [a_l (G⁻ + G⁺) + i b_l (G⁻ − G⁺)].
            let ca = 0.5 * (gm + gp);
            let cb = Complex64::new(0.0, 0.5) * (gm - gp);
            a[(2 * j, 2 * l)] = ca.re;
            a[(2 * j + 1, 2 * l)] = ca.im;
            a[(2 * j, 2 * l + 1)] = cb.re;
            a[(2 * j + 1, 2 * l + 1)] = cb.im;
        }
    }
    let lu = a.lu();
    if !lu.is_invertible() {
        return Err(Error::numerical(
            "compensate: the orders cannot be separated within one block (singular Gram matrix); use longer blocks",
        ));
    }
    Ok(lu)
}

fn solve_gram(lu: &Lu, p: &[Complex64]) -> Result<Vec<Complex64>> {
    let rhs = DVector::from_iterator(2 * p.len(), p.iter().flat_map(|v| [v.re, v.im]));
    let sol = lu
        .solve(&rhs)
        .ok_or_else(|| Error::numerical("compensate: singular Gram matrix"))?;
    Ok((0..p.len())
        .map(|k| Complex64::new(sol[2 * k], sol[2 * k + 1]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::order::cot;
    use crate::signal::resample::AnglePlan;
    use std::f64::consts::PI;

    #[test]
    fn tvdft_agrees_with_cot_and_compensation_separates_close_orders() {
        // A run-up 20 → 30 rev/s; orders 4 and 4.3 (closer than the 0.25-order resolution of 4-rev blocks).
        let fs = 8192.0;
        let n = 3 * 8192;
        let t: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
        let rpm: Vec<f64> = t.iter().map(|v| 60.0 * (20.0 + 10.0 / 3.0 * v)).collect();
        let angle = ShaftAngle::from_rpm(&t, &rpm).unwrap();
        let th = |tt: f64| 20.0 * tt + 5.0 / 3.0 * tt * tt;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let tt = i as f64 / fs;
                1.0 * (2.0 * PI * 4.0 * th(tt) + 0.5).cos() + 0.8 * (2.0 * PI * 4.3 * th(tt) - 1.0).cos()
            })
            .collect();
        let xv = ArrayView2::from_shape((1, n), &x).unwrap();
        let plan = AnglePlan::new(&angle, fs, n, 64, None, 0.02).unwrap();
        let blocks = Blocks::new(&plan, &angle, 4.0, 0.5).unwrap();
        let s = SampleAngles::new(&angle, fs, n).unwrap();
        let y = plan.resample(xv).unwrap();
        let c = cot(&plan, y.view(), &blocks, &[4.0, 4.3]);
        let v = tvdft(&s, xv, &blocks, 4.0, &[4.0, 4.3], false).unwrap();
        for b in 0..blocks.len() {
            for k in 0..2 {
                let db = 20.0 * (v[[0, k, b]].norm() / c[[0, k, b]].norm()).log10();
                assert!(db.abs() < 0.01, "block {b} order {k}: {db} dB");
            }
        }
        let j = tvdft(&s, xv, &blocks, 4.0, &[4.0, 4.3], true).unwrap();
        for b in 0..blocks.len() {
            let (a, e) = (j[[0, 0, b]], j[[0, 1, b]]);
            assert!((a - Complex64::from_polar(1.0, 0.5)).norm() < 1e-3, "{a}");
            assert!((e - Complex64::from_polar(0.8, -1.0)).norm() < 1e-3, "{e}");
            // Without compensation the close orders leak into each other by several percent.
            assert!((v[[0, 0, b]] - Complex64::from_polar(1.0, 0.5)).norm() > 1e-2);
        }
    }
}
