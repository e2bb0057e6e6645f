//! Time-varying mesh stiffness (docs/model.md §6.3–6.5) as a function of the nominal mesh phase φ_m [mesh cycles],
//! independent of any time stepping.
//!
//! Mesh j sees the local phase x_j = φ_m + o_j with o_j = −γ_j + ξ_P,j + c_S, and its stiffness is
//! k_j = k_lo,j + (k_hi,j − k_lo,j)·h_j, where h_j ∈ [0, 1] is the "extra pair in contact" fraction:
//! - rectangular: h = 1 for frac(x) < d = ε − ⌊ε⌋, else 0; its cumulative is C(x) = ⌊x⌋d + min(frac x, d);
//! - trapezoid of width w: the rectangle averaged over a window w, h_w(x) = (C(x + w/2) − C(x − w/2))/w, i.e.
//!   linear ramps of width w centred on each switch (mean unchanged, well defined even when ramps merge).
//!
//! Averages over [φ_a, φ_b] are exact: a first difference of C for the rectangle, a second difference of
//! D(x) = ∫₀ˣ C for the trapezoid. k_lo = k̄/(1 + d(r − 1)) and k_hi = r·k_lo keep the cycle mean at k̄.

use super::params::WaveShape;
use crate::error::{check, Error, Result};
use ndarray::Array2;

/// The wave of one mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshWave {
    /// Mean stiffness k̄, N/m.
    pub k_mean: f64,
    /// Transverse contact ratio ε ≥ 1.
    pub contact_ratio: f64,
    /// Phase offset o_j = −γ_j + ξ_P,j + c_S, mesh cycles.
    pub offset: f64,
}

/// Mesh stiffness of every mesh of a model as a function of the nominal mesh phase.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSchedule {
    shape: WaveShape,
    width: f64,
    k_lo: Vec<f64>,
    k_step: Vec<f64>,
    duty: Vec<f64>,
    offset: Vec<f64>,
    h_min: Vec<f64>,
}

#[inline]
fn frac(x: f64) -> f64 {
    x - x.floor()
}

/// C(x) = ∫₀ˣ h(u) du of the rectangle with duty d.
#[inline]
fn cumulative(x: f64, d: f64) -> f64 {
    x.floor() * d + frac(x).min(d)
}

/// D(x) = ∫₀ˣ C(u) du, for x ≥ 0.
#[inline]
fn cumulative2(x: f64, d: f64) -> f64 {
    let (n, f) = (x.floor(), frac(x));
    let whole = d * n * (n - 1.0) / 2.0 + n * (d - d * d / 2.0);
    let part = if f <= d { f * f / 2.0 } else { d * d / 2.0 + d * (f - d) };
    whole + n * d * f + part
}

/// Intervals shorter than this (mesh cycles) are point-sampled at their midpoint: there the closed forms would
/// divide a round-off-sized difference by a tiny width (a zero-speed start, for instance).
const MIN_INTERVAL: f64 = 1e-9;

impl MeshSchedule {
    /// A schedule for `waves`, wave `shape`, trapezoid width `width` (mesh cycles) and k_hi/k_lo = `ratio`.
    pub fn new(waves: &[MeshWave], shape: WaveShape, width: f64, ratio: f64) -> Result<Self> {
        if !(width.is_finite() && width > 0.0 && width < 1.0) {
            return Err(Error::arg(
                "ramp_width",
                format!("must be in (0, 1) mesh cycles, got {width}"),
            ));
        }
        if !(ratio.is_finite() && ratio >= 1.0) {
            return Err(Error::arg(
                "stiffness_ratio",
                format!("must be finite and >= 1, got {ratio}"),
            ));
        }
        let mut s = MeshSchedule {
            shape,
            width,
            k_lo: vec![],
            k_step: vec![],
            duty: vec![],
            offset: vec![],
            h_min: vec![],
        };
        for w in waves {
            check::positive("k_mean", w.k_mean)?;
            check::finite("offset", w.offset)?;
            if !(w.contact_ratio.is_finite() && w.contact_ratio >= 1.0) {
                return Err(Error::arg(
                    "contact_ratio",
                    format!("must be finite and >= 1, got {}", w.contact_ratio),
                ));
            }
            let d = frac(w.contact_ratio);
            let k_lo = w.k_mean / (1.0 + d * (ratio - 1.0));
            s.k_lo.push(k_lo);
            s.k_step.push((ratio - 1.0) * k_lo);
            s.duty.push(d);
            s.offset.push(frac(w.offset));
            // The lowest h: 0 unless a window of width w cannot fit inside the low stretch 1 − d.
            s.h_min.push(match shape {
                WaveShape::Rectangular => 0.0,
                WaveShape::Trapezoid => ((width - (1.0 - d)) / width).max(0.0),
            });
        }
        Ok(s)
    }

    pub fn n_mesh(&self) -> usize {
        self.k_lo.len()
    }

    pub fn shape(&self) -> WaveShape {
        self.shape
    }

    /// Trapezoid ramp width w, mesh cycles.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Phase offsets o_j (mesh cycles, in [0, 1)): mesh j is at local phase φ_m + o_j.
    pub fn offsets(&self) -> &[f64] {
        &self.offset
    }

    /// Per-mesh minimum of k_j over a cycle, N/m (the Woodbury base: k_j − k_min,j ≥ 0 always).
    pub fn k_min(&self) -> Vec<f64> {
        (0..self.n_mesh())
            .map(|j| self.k_lo[j] + self.k_step[j] * self.h_min[j])
            .collect()
    }

    /// Per-mesh cycle mean, N/m.
    pub fn k_mean(&self) -> Vec<f64> {
        (0..self.n_mesh())
            .map(|j| self.k_lo[j] + self.k_step[j] * self.duty[j])
            .collect()
    }

    #[inline]
    fn stiffness(&self, j: usize, h: f64) -> f64 {
        // h is a mean of values in [h_min, 1]; clamp only the round-off of the differences.
        self.k_lo[j] + self.k_step[j] * h.clamp(self.h_min[j], 1.0)
    }

    #[inline]
    fn h_point(&self, j: usize, x: f64) -> f64 {
        let d = self.duty[j];
        match self.shape {
            WaveShape::Rectangular => {
                if frac(x) < d {
                    1.0
                } else {
                    0.0
                }
            }
            WaveShape::Trapezoid => {
                let w = self.width;
                let base = (x - w / 2.0).floor();
                (cumulative(x + w / 2.0 - base, d) - cumulative(x - w / 2.0 - base, d)) / w
            }
        }
    }

    #[inline]
    fn h_average(&self, j: usize, a: f64, b: f64) -> f64 {
        let d = self.duty[j];
        match self.shape {
            WaveShape::Rectangular => {
                let base = a.floor();
                (cumulative(b - base, d) - cumulative(a - base, d)) / (b - a)
            }
            WaveShape::Trapezoid => {
                // C(x + n) = C(x) + n d adds a term linear in x to D, which the second difference cancels: shift
                // to a small origin for accuracy.
                let h = self.width / 2.0;
                let base = (a - h).floor();
                let dd = |x: f64| cumulative2(x - base, d);
                (dd(b + h) - dd(a + h) - dd(b - h) + dd(a - h)) / (self.width * (b - a))
            }
        }
    }

    /// k_j at each mesh phase of `phi` [mesh cycles], averaged over [φ − width/2, φ + width/2] (width 0: point
    /// values): (n_mesh, len(phi)), N/m, row-major (NumPy takes it without a copy).
    pub fn k_table(&self, phi: &[f64], width: f64) -> Result<Array2<f64>> {
        check::all_finite("phi", phi)?;
        check::non_negative("width", width)?;
        let mut out = Array2::zeros((self.n_mesh(), phi.len()));
        let mut k = vec![0.0; self.n_mesh()];
        for (i, &p) in phi.iter().enumerate() {
            if width == 0.0 {
                self.k_point(p, &mut k);
            } else {
                self.k_average(p - width / 2.0, p + width / 2.0, &mut k);
            }
            out.column_mut(i).iter_mut().zip(&k).for_each(|(o, v)| *o = *v);
        }
        Ok(out)
    }

    /// k_j at the mesh phase `phi_m` (point-sampled wave), N/m, into `out` (length n_mesh).
    pub fn k_point(&self, phi_m: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.n_mesh(), "out must hold one value per mesh");
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.stiffness(j, self.h_point(j, phi_m + self.offset[j]));
        }
    }

    /// Mean of each k_j over the mesh-phase interval [phi_a, phi_b] (either order), N/m, into `out`.
    pub fn k_average(&self, phi_a: f64, phi_b: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.n_mesh(), "out must hold one value per mesh");
        let (a, b) = if phi_a <= phi_b { (phi_a, phi_b) } else { (phi_b, phi_a) };
        if b - a < MIN_INTERVAL {
            return self.k_point(0.5 * (a + b), out);
        }
        for (j, o) in out.iter_mut().enumerate() {
            let off = self.offset[j];
            *o = self.stiffness(j, self.h_average(j, a + off, b + off));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schedule(shape: WaveShape) -> MeshSchedule {
        let waves = [
            MeshWave {
                k_mean: 4.04e8,
                contact_ratio: 1.55,
                offset: 0.801,
            },
            MeshWave {
                k_mean: 5.84e8,
                contact_ratio: 1.952,
                offset: 0.3,
            },
            MeshWave {
                k_mean: 3e8,
                contact_ratio: 2.0,
                offset: 0.1,
            },
        ];
        MeshSchedule::new(&waves, shape, 0.05, 1.75).unwrap()
    }

    /// Midpoint-rule mean of the point-sampled wave over [a, b].
    fn quadrature(s: &MeshSchedule, a: f64, b: f64, n: usize) -> Vec<f64> {
        let mut acc = vec![0.0; s.n_mesh()];
        let mut k = vec![0.0; s.n_mesh()];
        for i in 0..n {
            s.k_point(a + (b - a) * (i as f64 + 0.5) / n as f64, &mut k);
            acc.iter_mut().zip(&k).for_each(|(s, k)| *s += k / n as f64);
        }
        acc
    }

    #[test]
    fn the_cycle_mean_is_the_table_stiffness_for_both_shapes() {
        for shape in [WaveShape::Rectangular, WaveShape::Trapezoid] {
            let s = schedule(shape);
            let mut k = vec![0.0; 3];
            for start in [0.0, 0.37, 1234.5678] {
                s.k_average(start, start + 1.0, &mut k);
                for (kj, want) in k.iter().zip([4.04e8, 5.84e8, 3e8]) {
                    assert!((kj - want).abs() < 1e-9 * want, "{shape:?} {kj} {want}");
                }
            }
        }
    }

    #[test]
    fn closed_form_averages_match_quadrature_of_the_point_wave() {
        for shape in [WaveShape::Rectangular, WaveShape::Trapezoid] {
            let s = schedule(shape);
            let mut k = vec![0.0; 3];
            for (a, b) in [(0.1, 0.13), (0.52, 0.58), (7.9, 8.4), (1e4 + 0.2, 1e4 + 0.27)] {
                s.k_average(a, b, &mut k);
                let q = quadrature(&s, a, b, 200_000);
                for (x, y) in k.iter().zip(&q) {
                    assert!((x - y).abs() < 2e-5 * y, "{shape:?} [{a}, {b}]: {x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn rectangle_levels_duty_and_minimum() {
        let s = schedule(WaveShape::Rectangular);
        // docs/model.md §6.3 at 200 N·m: sun–planet k_lo = 2.86e8, k_hi = 5.00e8, duty 0.55.
        let k_min = s.k_min();
        assert!((k_min[0] - 2.86e8).abs() < 0.01e8 && (k_min[0] * 1.75 - 5.00e8).abs() < 0.01e8);
        let mut k = vec![0.0; 3];
        s.k_point(0.0 - 0.801 + 0.54, &mut k); // local phase 0.54 < d
        assert_eq!(k[0], k_min[0] * 1.75);
        s.k_point(0.0 - 0.801 + 0.56, &mut k);
        assert_eq!(k[0], k_min[0]);
        assert_eq!(k[2], 3e8); // integer contact ratio: constant
                               // The trapezoid of the ring mesh (1 − d = 0.048 < w = 0.05) never reaches k_lo.
        let t = schedule(WaveShape::Trapezoid);
        let km = t.k_min();
        assert!(km[1] > s.k_min()[1]);
        let lowest = (0..20_000)
            .map(|i| {
                t.k_point(i as f64 / 20_000.0, &mut k);
                k[1]
            })
            .fold(f64::INFINITY, f64::min);
        assert!((lowest - km[1]).abs() < 1e-6 * km[1], "{lowest} vs {}", km[1]);
    }
}
