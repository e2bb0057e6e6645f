//! Time-varying mesh stiffness as the integrator sees it: a bank of per-mesh waves k_j(φ) of the nominal mesh
//! phase φ (mesh cycles), and the way each step samples them (§6.5 of MODEL_SPEC).
//!
//! A point-sampled rectangular wave makes Newmark first order (the switching instants are quantised to the
//! grid); the step-centred average k_j(t) = mean of k_j over [φ(t − Δt/2), φ(t + Δt/2)] restores second order.

use crate::error::{Error, Result};

/// Per-mesh stiffness waves of the nominal mesh phase φ (mesh cycles), in N/m.
pub trait MeshStiffness: Send + Sync {
    /// Number of meshes (columns of the mesh-vector matrix V).
    fn n_mesh(&self) -> usize;
    /// Lower bound of each k_j over all phases, N/m (the base of the Woodbury update).
    fn k_min(&self, out: &mut [f64]);
    /// k_j(φ), N/m.
    fn k_point(&self, phi: f64, out: &mut [f64]);
    /// Mean of k_j over [phi_a, phi_b] (phi_b > phi_a), N/m.
    fn k_average(&self, phi_a: f64, phi_b: f64, out: &mut [f64]);
    /// True if every k_j is piecewise constant in φ, so point samples take finitely many values.
    fn piecewise_constant(&self) -> bool;
}

/// How a step samples the waves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// k at the step's instant t_{n+1} (first order for rectangular waves).
    Point,
    /// Mean of k over the step-centred interval [t_{n+1} − Δt/2, t_{n+1} + Δt/2] (second order; default).
    Centred,
}

impl Sampling {
    /// `"centred"` (also `"centered"`, `"average"`) or `"point"`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "centred" | "centered" | "average" => Ok(Sampling::Centred),
            "point" => Ok(Sampling::Point),
            _ => Err(Error::arg("stiffness_sampling", format!("unknown sampling {name:?}; expected \"centred\" or \"point\""))),
        }
    }

    /// The name as [`Sampling::parse`] spells it.
    pub fn name(self) -> &'static str {
        match self {
            Sampling::Point => "point",
            Sampling::Centred => "centred",
        }
    }
}

/// Two-level periodic waves, one per mesh: k_j = k_lo + (k_hi − k_lo)·g(frac(φ − offset_j)), where the unit
/// wave g is 1 on [0, duty) and 0 on [duty, 1) (a rectangle), optionally with linear ramps of width `ramp`
/// (mesh cycles) centred on both switches (a trapezoid; the mean is unchanged by the ramps).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoLevelWaves {
    k_lo: Vec<f64>,
    k_hi: Vec<f64>,
    duty: Vec<f64>,
    offset: Vec<f64>,
    ramp: f64,
}

impl TwoLevelWaves {
    /// Waves with per-mesh low/high stiffness (N/m), duty (fraction of a cycle at k_hi), offset (mesh cycles)
    /// and a common ramp width (mesh cycles; 0 for rectangles).
    pub fn new(k_lo: Vec<f64>, k_hi: Vec<f64>, duty: Vec<f64>, offset: Vec<f64>, ramp: f64) -> Result<Self> {
        let m = k_lo.len();
        for (name, v) in [("k_high", &k_hi), ("duty", &duty), ("offset", &offset)] {
            if v.len() != m {
                return Err(Error::arg(name, format!("has {} entries but k_low has {m}", v.len())));
            }
        }
        for j in 0..m {
            if !(k_lo[j].is_finite() && k_lo[j] >= 0.0) {
                return Err(Error::arg("k_low", format!("entry {j} must be finite and >= 0 N/m, got {}", k_lo[j])));
            }
            if !(k_hi[j].is_finite() && k_hi[j] >= k_lo[j]) {
                return Err(Error::arg("k_high", format!("entry {j} must be finite and >= k_low ({}), got {}", k_lo[j], k_hi[j])));
            }
            if !(0.0..=1.0).contains(&duty[j]) {
                return Err(Error::arg("duty", format!("entry {j} must be in [0, 1], got {}", duty[j])));
            }
            if !offset[j].is_finite() {
                return Err(Error::arg("offset", format!("entry {j} must be finite, got {}", offset[j])));
            }
            if !(ramp.is_finite() && ramp >= 0.0 && ramp <= duty[j].min(1.0 - duty[j])) {
                return Err(Error::arg(
                    "ramp",
                    format!("must be in [0, min(duty, 1 − duty)] = [0, {}] mesh cycles so the ramps do not overlap (mesh {j}), got {ramp}", duty[j].min(1.0 - duty[j])),
                ));
            }
        }
        Ok(TwoLevelWaves { k_lo, k_hi, duty, offset, ramp })
    }

    /// Unit wave g(ξ) for any real ξ (period 1).
    fn unit(&self, duty: f64, xi: f64) -> f64 {
        let f = xi - xi.floor();
        if self.ramp == 0.0 {
            return if f < duty { 1.0 } else { 0.0 };
        }
        // Superposition of a rising ramp at each integer and a falling one at each integer + duty; on [0, 1)
        // only the periods −1, 0, 1 reach.
        (-1..=1).map(|n| ramp_step(f - n as f64, self.ramp) - ramp_step(f - n as f64 - duty, self.ramp)).sum()
    }

    /// ∫₀^x g(ξ) dξ for any real x.
    fn cumulative(&self, duty: f64, x: f64) -> f64 {
        let n = x.floor();
        let f = x - n;
        let w = self.ramp;
        let one_period: f64 = (-1..=1)
            .map(|k| {
                let k = k as f64;
                ramp_integral(f - k, w) - ramp_integral(-k, w) - ramp_integral(f - k - duty, w) + ramp_integral(-k - duty, w)
            })
            .sum();
        n * duty + one_period
    }
}

/// Smoothed unit step: 0 below −w/2, 1 above w/2, linear in between (a sharp step for w = 0).
fn ramp_step(x: f64, w: f64) -> f64 {
    if w == 0.0 {
        return if x >= 0.0 { 1.0 } else { 0.0 };
    }
    (x / w + 0.5).clamp(0.0, 1.0)
}

/// ∫_{−∞}^x of [`ramp_step`].
fn ramp_integral(x: f64, w: f64) -> f64 {
    if x <= -0.5 * w {
        0.0
    } else if x >= 0.5 * w {
        x
    } else {
        (x + 0.5 * w).powi(2) / (2.0 * w)
    }
}

impl MeshStiffness for TwoLevelWaves {
    fn n_mesh(&self) -> usize {
        self.k_lo.len()
    }

    fn k_min(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.k_lo);
    }

    fn k_point(&self, phi: f64, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.k_lo[j] + (self.k_hi[j] - self.k_lo[j]) * self.unit(self.duty[j], phi - self.offset[j]);
        }
    }

    fn k_average(&self, phi_a: f64, phi_b: f64, out: &mut [f64]) {
        if phi_b <= phi_a {
            return self.k_point(phi_a, out);
        }
        for (j, o) in out.iter_mut().enumerate() {
            // Whole periods cancel exactly: integrate from the cycle holding a, and divide by the width of the
            // shifted interval, so an interval inside one level gives exactly that level however narrow it is.
            let base = (phi_a - self.offset[j]).floor();
            let (a, b) = (phi_a - self.offset[j] - base, phi_b - self.offset[j] - base);
            if b <= a {
                *o = self.k_lo[j] + (self.k_hi[j] - self.k_lo[j]) * self.unit(self.duty[j], a);
                continue;
            }
            let mean = (self.cumulative(self.duty[j], b) - self.cumulative(self.duty[j], a)) / (b - a);
            *o = self.k_lo[j] + (self.k_hi[j] - self.k_lo[j]) * mean.clamp(0.0, 1.0);
        }
    }

    fn piecewise_constant(&self) -> bool {
        self.ramp == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn waves(ramp: f64) -> TwoLevelWaves {
        TwoLevelWaves::new(vec![2.0, 3.0], vec![5.0, 4.0], vec![0.55, 0.95], vec![0.0, 1.0 / 3.0], ramp).unwrap()
    }

    /// Mean of k over [a, b] by brute-force midpoint quadrature of k_point.
    fn quadrature(w: &TwoLevelWaves, a: f64, b: f64) -> Vec<f64> {
        let n = 200_000;
        let mut acc = vec![0.0; 2];
        let mut k = vec![0.0; 2];
        for i in 0..n {
            w.k_point(a + (b - a) * (i as f64 + 0.5) / n as f64, &mut k);
            acc.iter_mut().zip(&k).for_each(|(s, v)| *s += v / n as f64);
        }
        acc
    }

    #[test]
    fn averages_match_quadrature_and_the_mean_is_unchanged_by_ramps() {
        for ramp in [0.0, 0.05] {
            let w = waves(ramp);
            let mut k = vec![0.0; 2];
            for (a, b) in [(0.1, 0.13), (0.5, 0.6), (0.94, 1.02), (1000.3, 1000.7), (-0.2, 0.05)] {
                w.k_average(a, b, &mut k);
                let q = quadrature(&w, a, b);
                for j in 0..2 {
                    assert!((k[j] - q[j]).abs() < 1e-4, "ramp {ramp} [{a}, {b}] mesh {j}: {} vs {}", k[j], q[j]);
                }
            }
            // Over whole cycles the mean is k_lo + (k_hi − k_lo)·duty, with or without ramps.
            w.k_average(7.25, 10.25, &mut k);
            assert!((k[0] - (2.0 + 3.0 * 0.55)).abs() < 1e-12 && (k[1] - (3.0 + 0.95)).abs() < 1e-12, "{k:?}");
        }
    }

    #[test]
    fn rectangle_switches_at_duty_and_trapezoid_is_continuous() {
        let w = waves(0.0);
        let mut k = vec![0.0; 2];
        w.k_point(0.549, &mut k);
        assert_eq!(k[0], 5.0);
        w.k_point(0.551, &mut k);
        assert_eq!(k[0], 2.0);
        let t = waves(0.05);
        t.k_point(0.55, &mut k);
        assert!((k[0] - 3.5).abs() < 1e-12, "mid-ramp is the mid-level: {}", k[0]);
        t.k_point(1.0, &mut k);
        assert!((k[0] - 3.5).abs() < 1e-12, "rising ramp centred on the cycle start: {}", k[0]);
    }

    #[test]
    fn bad_waves_name_their_argument() {
        let e = TwoLevelWaves::new(vec![1.0], vec![0.5], vec![0.5], vec![0.0], 0.0).unwrap_err().to_string();
        assert!(e.starts_with("k_high:"), "{e}");
        let e = TwoLevelWaves::new(vec![1.0], vec![2.0], vec![0.95], vec![0.0], 0.1).unwrap_err().to_string();
        assert!(e.starts_with("ramp:"), "{e}");
        assert!(Sampling::parse("midpoint").unwrap_err().to_string().starts_with("stiffness_sampling:"));
    }
}
