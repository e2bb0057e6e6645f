//! Cubic splines y(x) on strictly increasing knots: interpolating (not-a-knot ends, as scipy's `CubicSpline`)
//! or smoothing (Reinsch: the natural spline minimising Σ(yᵢ − g(xᵢ))² + λ∫g″², λ set so that the residual
//! matches a given noise level). Evaluation of y, y′ and, for increasing splines, the inverse x(y).

use crate::error::{check, Error, Result};
use crate::signal::banded::{solve_refined, SymBand};

/// A piecewise cubic: on [xᵢ, xᵢ₊₁], y = c0 + c1·s + c2·s² + c3·s³ with s = x − xᵢ.
#[derive(Debug, Clone)]
pub struct CubicSpline {
    x: Vec<f64>,
    c: Vec<[f64; 4]>,
}

impl CubicSpline {
    /// The interpolating spline with not-a-knot ends (3 knots: the parabola through them).
    pub fn interpolate(x: &[f64], y: &[f64]) -> Result<Self> {
        check_knots(x, y)?;
        let m = not_a_knot_curvatures(x, y);
        Ok(Self::from_curvatures(x, y, &m))
    }

    /// The smoothing spline whose residual rms at the knots equals `sigma` (the noise std of y), or the
    /// least-squares line if even that leaves less residual. `sigma = 0` gives the natural interpolating spline.
    pub fn smoothing(x: &[f64], y: &[f64], sigma: f64) -> Result<Self> {
        check_knots(x, y)?;
        check::non_negative("smoothing", sigma)?;
        let n = x.len();
        let target = n as f64 * sigma * sigma;
        // Residual sum of squares grows monotonically with λ: bisect on log λ. λ is scaled by the knot
        // spacing so that the bracket is independent of the units of x; its top is LOG_LAMBDA_MAX.
        let h_mean = (x[n - 1] - x[0]) / (n - 1) as f64;
        let ones = vec![1.0; n];
        let fit = |log_lambda: f64| reinsch(x, y, 10f64.powf(log_lambda) * h_mean.powi(3), &ones);
        let (mut lo, mut hi) = (-20.0f64, LOG_LAMBDA_MAX);
        if rss(y, &fit(hi)?.0) <= target {
            lo = hi; // Even the straightest fit leaves less residual than asked: take it.
        }
        for _ in 0..80 {
            if hi - lo < 1e-6 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let (gm, _) = fit(mid)?;
            if rss(y, &gm) > target {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (g, m) = fit(lo)?;
        Ok(Self::from_curvatures(x, &g, &m))
    }

    /// The smoothing spline for data of unequal noise: the natural spline minimising Σ((yᵢ − g(xᵢ))/σᵢ)² + λ∫g″²
    /// with λ set so that Σ((yᵢ − gᵢ)/σᵢ)² equals the number of knots (`sigma` > 0, the noise std of each y).
    pub fn smoothing_weighted(x: &[f64], y: &[f64], sigma: &[f64]) -> Result<Self> {
        check_knots(x, y)?;
        if sigma.len() != x.len() {
            return Err(Error::arg(
                "sigma",
                format!("has {} values for {} knots", sigma.len(), x.len()),
            ));
        }
        for &v in sigma {
            check::positive("sigma", v)?;
        }
        let n = x.len();
        // Var(yᵢ) relative to its mean, so that λ keeps the units of the unweighted fit.
        let mean_var = sigma.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let d: Vec<f64> = sigma.iter().map(|v| v * v / mean_var).collect();
        let target = n as f64 * mean_var;
        let h_mean = (x[n - 1] - x[0]) / (n - 1) as f64;
        let fit = |log_lambda: f64| reinsch(x, y, 10f64.powf(log_lambda) * h_mean.powi(3), &d);
        let chi2 = |g: &[f64]| -> f64 { y.iter().zip(g).zip(&d).map(|((a, b), w)| (a - b) * (a - b) / w).sum() };
        let (mut lo, mut hi) = (-20.0f64, LOG_LAMBDA_MAX);
        if chi2(&fit(hi)?.0) <= target {
            lo = hi;
        }
        for _ in 0..80 {
            if hi - lo < 1e-6 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if chi2(&fit(mid)?.0) > target {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (g, m) = fit(lo)?;
        Ok(Self::from_curvatures(x, &g, &m))
    }

    /// The cubic Hermite interpolant of values `y` and slopes `dy` at the knots (C¹, exact slopes).
    pub fn hermite(x: &[f64], y: &[f64], dy: &[f64]) -> Result<Self> {
        check_knots(x, y)?;
        if dy.len() != x.len() {
            return Err(Error::arg(
                "dy",
                format!("has {} slopes for {} knots", dy.len(), x.len()),
            ));
        }
        check::all_finite("dy", dy)?;
        let c = (0..x.len() - 1)
            .map(|i| {
                let h = x[i + 1] - x[i];
                let d = (y[i + 1] - y[i]) / h;
                [
                    y[i],
                    dy[i],
                    (3.0 * d - 2.0 * dy[i] - dy[i + 1]) / h,
                    (dy[i] + dy[i + 1] - 2.0 * d) / (h * h),
                ]
            })
            .collect();
        Ok(CubicSpline { x: x.to_vec(), c })
    }

    /// Coefficients from knot values and second derivatives mᵢ.
    fn from_curvatures(x: &[f64], y: &[f64], m: &[f64]) -> Self {
        let c = (0..x.len() - 1)
            .map(|i| {
                let h = x[i + 1] - x[i];
                let d = (y[i + 1] - y[i]) / h;
                [
                    y[i],
                    d - h * (2.0 * m[i] + m[i + 1]) / 6.0,
                    m[i] / 2.0,
                    (m[i + 1] - m[i]) / (6.0 * h),
                ]
            })
            .collect();
        CubicSpline { x: x.to_vec(), c }
    }

    /// Knots.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// Domain [x₀, x_last].
    pub fn domain(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// Segment holding `v` (the last segment holds the right end), starting the search at `hint`.
    #[inline]
    pub fn segment(&self, v: f64, hint: usize) -> usize {
        let last = self.c.len() - 1;
        let mut i = hint.min(last);
        // Local walk first: evaluation points usually arrive in order.
        for _ in 0..4 {
            if v < self.x[i] {
                if i == 0 {
                    return 0;
                }
                i -= 1;
            } else if v >= self.x[i + 1] && i < last {
                i += 1;
            } else {
                return i;
            }
        }
        let p = self.x.partition_point(|&k| k <= v);
        p.saturating_sub(1).min(last)
    }

    /// y(v) and y′(v) in segment `i` (no domain check).
    #[inline]
    pub fn eval_in(&self, i: usize, v: f64) -> (f64, f64) {
        let [c0, c1, c2, c3] = self.c[i];
        let s = v - self.x[i];
        (c0 + s * (c1 + s * (c2 + s * c3)), c1 + s * (2.0 * c2 + s * 3.0 * c3))
    }

    /// y(v) and y′(v); `v` must lie in the domain (for the tests; the callers keep a segment hint).
    #[cfg(test)]
    pub fn eval(&self, v: f64) -> (f64, f64) {
        self.eval_in(self.segment(v, 0), v)
    }

    /// Value at the knots (the spline's own, which differs from the data for a smoothing spline).
    pub fn knot_values(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.c.iter().map(|c| c[0]).collect();
        let last = self.c.len() - 1;
        v.push(self.eval_in(last, self.x[last + 1]).0);
        v
    }

    /// The smallest derivative over the whole domain and where it occurs (each segment's y′ is a parabola).
    pub fn min_derivative(&self) -> (f64, f64) {
        let mut best = (f64::INFINITY, self.x[0]);
        for (i, &[_, c1, c2, c3]) in self.c.iter().enumerate() {
            let h = self.x[i + 1] - self.x[i];
            let mut cands = vec![0.0, h];
            if c3 > 0.0 {
                let s = -c2 / (3.0 * c3);
                if s > 0.0 && s < h {
                    cands.push(s);
                }
            }
            for s in cands {
                let d = c1 + s * (2.0 * c2 + s * 3.0 * c3);
                if d < best.0 {
                    best = (d, self.x[i] + s);
                }
            }
        }
        best
    }

    /// The smallest value over the whole domain and where it occurs.
    pub fn min_value(&self) -> (f64, f64) {
        let mut best = (f64::INFINITY, self.x[0]);
        for (i, &[_, c1, c2, c3]) in self.c.iter().enumerate() {
            let h = self.x[i + 1] - self.x[i];
            let mut cands = vec![0.0, h];
            // Stationary points: c1 + 2c2·s + 3c3·s² = 0.
            let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
            if qa.abs() > 0.0 {
                let disc = qb * qb - 4.0 * qa * qc;
                if disc >= 0.0 {
                    let r = disc.sqrt();
                    cands.extend([(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)]);
                }
            } else if qb != 0.0 {
                cands.push(-qc / qb);
            }
            for s in cands.into_iter().filter(|s| *s >= 0.0 && *s <= h) {
                let v = self.eval_in(i, self.x[i] + s).0;
                if v < best.0 {
                    best = (v, self.x[i] + s);
                }
            }
        }
        best
    }

    /// ∫ y dx from x₀ to each knot (exact for the piecewise cubic).
    pub fn integral_at_knots(&self) -> Vec<f64> {
        let mut acc = 0.0;
        let mut out = Vec::with_capacity(self.x.len());
        out.push(0.0);
        for (i, &[c0, c1, c2, c3]) in self.c.iter().enumerate() {
            let h = self.x[i + 1] - self.x[i];
            acc += h * (c0 + h * (c1 / 2.0 + h * (c2 / 3.0 + h * c3 / 4.0)));
            out.push(acc);
        }
        out
    }

    /// The x with y(x) = target for an increasing spline, searching from segment `hint`; returns (x, segment).
    /// `target` must lie within [y(x₀), y(x_last)] (checked by the caller).
    pub fn inverse(&self, target: f64, knot_y: &[f64], hint: usize) -> (f64, usize) {
        let last = self.c.len() - 1;
        let mut i = hint.min(last);
        while i > 0 && target < knot_y[i] {
            i -= 1;
        }
        while i < last && target >= knot_y[i + 1] {
            i += 1;
        }
        if !(target >= knot_y[i] && target <= knot_y[i + 1]) {
            i = knot_y.partition_point(|&k| k <= target).saturating_sub(1).min(last);
        }
        let (a, b) = (self.x[i], self.x[i + 1]);
        let (ya, yb) = (knot_y[i], knot_y[i + 1]);
        // Newton from the chord, kept inside the bracket [lo, hi] (bisection if a step leaves it).
        let (mut lo, mut hi) = (a, b);
        let mut v = if yb > ya {
            a + (target - ya) / (yb - ya) * (b - a)
        } else {
            a
        };
        for _ in 0..50 {
            let (y, d) = self.eval_in(i, v);
            let f = y - target;
            if f > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let step = if d > 0.0 { f / d } else { f64::INFINITY };
            let next = v - step;
            let next = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
            // Converged to ~1e-15 of the segment or of |x| (relative: a segment of 1e-9 rev keeps its digits).
            if (next - v).abs() <= 1e-15 * ((b - a) + v.abs()) {
                v = next;
                break;
            }
            v = next;
        }
        (v, i)
    }
}

impl CubicSpline {
    /// Like [`CubicSpline::inverse`] from a close first guess `x0` in segment `seg` (e.g. the previous sample's
    /// root plus one step): two Newton steps, or None if they leave the segment or do not converge.
    #[inline]
    pub fn inverse_near(&self, target: f64, x0: f64, seg: usize) -> Option<f64> {
        let (a, b) = (self.x[seg], self.x[seg + 1]);
        if !(x0 >= a && x0 <= b) {
            return None;
        }
        let mut v = x0;
        for _ in 0..2 {
            let (y, d) = self.eval_in(seg, v);
            v -= (y - target) / d;
        }
        let (y, d) = self.eval_in(seg, v);
        let ok = v >= a && v <= b && ((y - target) / d).abs() <= 1e-14 * ((b - a) + v.abs());
        ok.then_some(v)
    }
}

fn check_knots(x: &[f64], y: &[f64]) -> Result<()> {
    if x.len() != y.len() {
        return Err(Error::arg("y", format!("has {} values for {} knots", y.len(), x.len())));
    }
    if x.len() < 3 {
        return Err(Error::arg(
            "x",
            format!("a spline needs at least 3 knots, got {}", x.len()),
        ));
    }
    check::strictly_increasing("x", x)?;
    check::all_finite("y", y)
}

fn rss(y: &[f64], g: &[f64]) -> f64 {
    y.iter().zip(g).map(|(a, b)| (a - b) * (a - b)).sum()
}

/// Second derivatives of the not-a-knot interpolating spline (third derivative continuous at x₁ and x_{n−2}).
fn not_a_knot_curvatures(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if n == 3 {
        // The parabola through three points: one constant curvature.
        let c = 2.0 * (d[1] - d[0]) / (h[0] + h[1]);
        return vec![c; 3];
    }
    // Rows i = 1..n−2 of hᵢ₋₁mᵢ₋₁ + 2(hᵢ₋₁+hᵢ)mᵢ + hᵢmᵢ₊₁ = 6(dᵢ − dᵢ₋₁), with m₀ and m_{n−1} eliminated
    // through the not-a-knot conditions; the result is tridiagonal and diagonally dominant (Thomas algorithm).
    let k = n - 2;
    let (mut lo, mut di, mut up, mut r) = (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![0.0; k]);
    for row in 0..k {
        let i = row + 1;
        lo[row] = h[i - 1];
        di[row] = 2.0 * (h[i - 1] + h[i]);
        up[row] = h[i];
        r[row] = 6.0 * (d[i] - d[i - 1]);
    }
    // m₀ = ((h₀+h₁)m₁ − h₀m₂)/h₁ into row 1.
    di[0] += h[0] * (h[0] + h[1]) / h[1];
    up[0] -= h[0] * h[0] / h[1];
    // m_{n−1} = ((h_{n−3}+h_{n−2})m_{n−2} − h_{n−2}m_{n−3})/h_{n−3} into row n−2.
    let (ha, hb) = (h[n - 3], h[n - 2]);
    di[k - 1] += hb * (ha + hb) / ha;
    lo[k - 1] -= hb * hb / ha;
    for row in 1..k {
        let w = lo[row] / di[row - 1];
        di[row] -= w * up[row - 1];
        r[row] -= w * r[row - 1];
    }
    let mut m = vec![0.0; n];
    m[k] = r[k - 1] / di[k - 1];
    for row in (0..k - 1).rev() {
        m[row + 1] = (r[row] - up[row] * m[row + 2]) / di[row];
    }
    m[0] = ((h[0] + h[1]) * m[1] - h[0] * m[2]) / h[1];
    m[n - 1] = ((ha + hb) * m[n - 2] - hb * m[n - 3]) / ha;
    m
}

/// Top of the bracket of log₁₀(λ/h³), h the mean knot spacing. The system R + λQᵀQ has eigenvalues from about
/// h/3 (R's smallest, where λQᵀQ's smallest, (λ/h²)(π/n)⁴, is below it) to h + 16λ/h²: at λ = 10¹⁰h³ its condition
/// number is about 5·10¹¹, which the banded Cholesky with one refinement step solves to about 10⁻⁸. A
/// larger λ gains nothing a few thousand knots would show, and over tens of thousands of knots it made the system
/// numerically indefinite (λ = 10²⁰h³, 54 000 knots: condition 10¹⁸). Below a few hundred knots λ = 10¹⁰h³ is
/// already the least-squares line.
const LOG_LAMBDA_MAX: f64 = 10.0;

/// Reinsch's smoothing spline for penalty λ and relative data variances `d` (Green & Silverman's formulation):
/// (R + λQᵀDQ)γ = Qᵀy, g = y − λDQγ; returns the knot values g and the second derivatives (natural ends: zero).
fn reinsch(x: &[f64], y: &[f64], lambda: f64, d: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let k = n - 2;
    // Column j of Q (interior knot j+1) has 1/hⱼ, −1/hⱼ − 1/hⱼ₊₁, 1/hⱼ₊₁ at rows j, j+1, j+2.
    let q = |j: usize| [1.0 / h[j], -1.0 / h[j] - 1.0 / h[j + 1], 1.0 / h[j + 1]];
    let mut a = SymBand::zeros(k, 2);
    let mut rhs = vec![0.0; k];
    for j in 0..k {
        a.add(j, j, (h[j] + h[j + 1]) / 3.0);
        if j + 1 < k {
            a.add(j + 1, j, h[j + 1] / 6.0);
        }
        let qj = q(j);
        rhs[j] = qj[0] * y[j] + qj[1] * y[j + 1] + qj[2] * y[j + 2];
        // (QᵀQ)ⱼₗ for l = j, j+1, j+2: overlapping rows of columns j and l.
        for l in j..(j + 3).min(k) {
            let ql = q(l);
            // Row j + r of column j meets row j + r − (l − j) of column l.
            let s: f64 = qj
                .iter()
                .enumerate()
                .filter(|&(r, _)| j + r >= l)
                .map(|(r, v)| v * d[j + r] * ql[j + r - l])
                .sum();
            a.add(l, j, lambda * s);
        }
    }
    let gamma = solve_refined(&a, &rhs, 1, "smoothing")?;
    let mut g = y.to_vec();
    for j in 0..k {
        for (r, qr) in q(j).iter().enumerate() {
            g[j + r] -= lambda * d[j + r] * qr * gamma[j];
        }
    }
    let mut m = vec![0.0; n];
    m[1..n - 1].copy_from_slice(&gamma);
    Ok((g, m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_cubic_exactly() {
        // Not-a-knot reproduces any cubic, on non-uniform knots too.
        let x = [0.0, 0.3, 1.0, 1.7, 2.0, 3.1, 4.0];
        let f = |v: f64| 1.0 - 2.0 * v + 0.5 * v * v + 0.25 * v * v * v;
        let df = |v: f64| -2.0 + v + 0.75 * v * v;
        let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
        let s = CubicSpline::interpolate(&x, &y).unwrap();
        for i in 0..=40 {
            let v = 4.0 * i as f64 / 40.0;
            let (a, d) = s.eval(v);
            assert!((a - f(v)).abs() < 1e-12 && (d - df(v)).abs() < 1e-11, "{v}: {a} {d}");
        }
        let p = CubicSpline::interpolate(&[0.0, 1.0, 3.0], &[1.0, 2.0, 10.0]).unwrap();
        assert!((p.eval(2.0).0 - 5.0).abs() < 1e-12); // y = 1 + x²... through the three points
    }

    #[test]
    fn inverse_round_trips() {
        let x: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| v + 0.2 * v.sin()).collect();
        let s = CubicSpline::interpolate(&x, &y).unwrap();
        let ky = s.knot_values();
        let mut hint = 0;
        for i in 0..=190 {
            let v = i as f64 * 0.1;
            let (yv, _) = s.eval(v);
            let (back, seg) = s.inverse(yv, &ky, hint);
            hint = seg;
            assert!((back - v).abs() < 1e-12, "{v} -> {back}");
        }
    }

    /// Roughly Gaussian, unit variance: the sum of 12 uniforms of a linear congruential sequence, minus 6.
    fn gaussian(seed: &mut u64) -> f64 {
        let mut s = 0.0;
        for _ in 0..12 {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            s += (*seed >> 11) as f64 / (1u64 << 53) as f64;
        }
        s - 6.0
    }

    #[test]
    fn smoothing_spline_leaves_the_requested_residual_and_beats_interpolation() {
        let n = 200;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
        let truth = |v: f64| (0.7 * v).sin();
        let mut seed = 7u64;
        let mut noise = || 0.01 * gaussian(&mut seed);
        let y: Vec<f64> = x.iter().map(|&v| truth(v) + noise()).collect();
        let smooth = CubicSpline::smoothing(&x, &y, 0.01).unwrap();
        let g = smooth.knot_values();
        let resid = (rss(&y, &g) / n as f64).sqrt();
        assert!((resid - 0.01).abs() < 1e-4, "{resid}");
        let interp = CubicSpline::interpolate(&x, &y).unwrap();
        let err = |s: &CubicSpline| {
            x.iter()
                .map(|&v| (s.eval(v).1 - 0.7 * (0.7 * v).cos()).powi(2))
                .sum::<f64>()
        };
        assert!(
            err(&smooth) < 0.01 * err(&interp),
            "{} vs {}",
            err(&smooth),
            err(&interp)
        );
        // Equal weights give the unweighted fit; a knot declared noisier is followed less.
        let same = CubicSpline::smoothing_weighted(&x, &y, &vec![0.01; n])
            .unwrap()
            .knot_values();
        assert!(same.iter().zip(&g).all(|(a, b)| (a - b).abs() < 1e-9));
        let mut yb = y.clone();
        yb[100] += 0.5;
        let mut sig = vec![0.01; n];
        sig[100] = 0.5;
        let w = CubicSpline::smoothing_weighted(&x, &yb, &sig).unwrap().knot_values();
        assert!((w[100] - truth(x[100])).abs() < 0.02, "{}", w[100] - truth(x[100]));
    }

    #[test]
    fn smoothing_runs_over_the_pulses_of_a_60_pulse_tacho_on_a_90_s_run_up() {
        // 54 000 pulses, t(θ) = √(2θ/a) from θ = 1 rev (0 → 1000 rpm in 90 s), 2 µs of timing jitter: the
        // system was refused as not positive definite at the bracket's old top (λ = 10²⁰h³).
        let a = 1000.0 / 60.0 / 90.0;
        let x: Vec<f64> = (60..54_060).map(|k| k as f64 / 60.0).collect();
        let mut seed = 11u64;
        let mut jitter = || 2e-6 * gaussian(&mut seed);
        let truth: Vec<f64> = x.iter().map(|&v| (2.0 * v / a).sqrt()).collect();
        let y: Vec<f64> = truth.iter().map(|&t| t + jitter()).collect();
        let smooth = CubicSpline::smoothing(&x, &y, 2e-6).unwrap();
        let g = smooth.knot_values();
        let resid = (rss(&y, &g) / x.len() as f64).sqrt();
        assert!((resid / 2e-6 - 1.0).abs() < 0.01, "{resid}");
        // Below the jitter, though one λ for the whole ramp leaves a bias where t(θ) bends most (the first
        // revolutions) and so smooths the rest less than it could: about half the jitter there.
        let err = (rss(&truth, &g) / x.len() as f64).sqrt();
        let later = (rss(&truth[600..], &g[600..]) / (x.len() - 600) as f64).sqrt();
        assert!(err < 0.85 * 2e-6 && later < 0.55 * 2e-6, "{err} {later}");
    }
}
