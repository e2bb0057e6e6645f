//! Maps between the frequency axis and the unit circle on which the discrete-variable models are fitted.
//!
//! LSCE fits sampled impulse responses, so its roots are z = e^{λΔt}. pLSCF fits continuous-time FRFs, and
//! there the sampled map z = e^{jωΔt} is only approximate: the z-model of a mode at ω_r also carries its images
//! λ + 2jπk/Δt, and the image of the conjugate pole, at 2π/Δt − ω_r, sits just above a band whose top is the
//! model's Nyquist frequency. Near the band top the fit must cancel that image with spare poles; on clean data
//! it can, on noisy data it cannot, and the poles read low (−0.1 to −0.16 % at 372 and 455 Hz in a 100–500 Hz
//! band at 2 % noise). The bilinear (Tustin) map z = (1 + sT/2)/(1 − sT/2) sends the whole jω axis onto the
//! circle once, so a rational H(s) of degree n is a rational function of z of degree n: no images, and the
//! same real-coefficient normal equations on |z| = 1.
//!
//! That exactness needs a real rational H(s). The order functions of a rotating force, ω²(H_x − jH_y), have
//! independent residues at λ and λ* (seed eq. 6), so no real H(s) fits them; there the bilinear map let spare
//! poles settle inside the data's span (4 of 9 modes selected on the noisy OBMA test, against 9 with the
//! sampled map), and order-based analysis keeps z = e^{jωΔt}.

use crate::named::Named;
use faer::c64;

/// Which map pLSCF fits on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mapping {
    /// Bilinear, z = j at the first quarter of the span (FRFs of a real structure).
    Bilinear,
    /// Sampled, Δt = π/ω_max (order functions).
    Sampled,
}

impl Named for Mapping {
    const NAMES: &'static [(&'static str, Self)] = &[("bilinear", Mapping::Bilinear), ("sampled", Mapping::Sampled)];
}

/// A frequency-to-circle map and its inverse for the roots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZMap {
    /// z = e^{sΔt}, Δt in s (sampled data).
    Sampled { dt: f64 },
    /// z = (1 + sT/2)/(1 − sT/2), T in s: ω = 2/T lands at z = j.
    Bilinear { t: f64 },
}

impl ZMap {
    /// The map of `mapping` for data spanning (lo, hi) rad/s.
    pub fn for_span(mapping: Mapping, span: (f64, f64)) -> Self {
        match mapping {
            Mapping::Bilinear => ZMap::bilinear_for(span),
            Mapping::Sampled => ZMap::Sampled {
                dt: std::f64::consts::PI / span.1,
            },
        }
    }

    /// The bilinear map that puts ω_c = ω_lo + (ω_hi − ω_lo)/4 of the span (lo, hi) [rad/s] at z = j. With
    /// ω_c at the middle the lines cover 70 % of the circle for a span from 0, and the monomial basis of the
    /// numerators is then so ill-conditioned that the highest orders are lost to rounding (the Gram matrix of
    /// z^0…z^55 does not factor even from 80-bit moments); at a quarter they cover 84 %, and the diagram is
    /// smooth to order 60 on the benchmark case. Lower still crowds the top lines: measured on 6 noise seeds,
    /// full span and a 100–500 Hz band, a quarter was best for both.
    pub fn bilinear_for(span: (f64, f64)) -> Self {
        ZMap::Bilinear {
            t: 2.0 / (span.0 + 0.25 * (span.1 - span.0)),
        }
    }

    /// The interval of the map, s (Δt, or T of the bilinear map).
    pub fn interval(&self) -> f64 {
        match *self {
            ZMap::Sampled { dt } => dt,
            ZMap::Bilinear { t } => t,
        }
    }

    /// Angle of z on the unit circle for the line ω [rad/s].
    pub fn angle(&self, omega: f64) -> f64 {
        match *self {
            ZMap::Sampled { dt } => omega * dt,
            ZMap::Bilinear { t } => 2.0 * (0.5 * omega * t).atan(),
        }
    }

    /// The pole λ [rad/s] of a root z; None where there is none (z = 0, or z = −1 for the bilinear map).
    pub fn pole(&self, z: c64) -> Option<c64> {
        match *self {
            ZMap::Sampled { dt } => (z.norm() > 0.0).then(|| c64::new(z.norm().ln(), z.im.atan2(z.re)) / dt),
            ZMap::Bilinear { t } => {
                let den = z + 1.0;
                (den.norm() > 0.0).then(|| (z - 1.0) / den * (2.0 / t))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pole_maps_to_a_root_and_back() {
        let lam = c64::new(-30.0, 2000.0);
        for map in [ZMap::Sampled { dt: 1e-4 }, ZMap::bilinear_for((600.0, 3000.0))] {
            let z = match map {
                ZMap::Sampled { dt } => (lam * dt).exp(),
                ZMap::Bilinear { t } => (lam * (t / 2.0) + 1.0) / (-(lam * (t / 2.0)) + 1.0),
            };
            assert!(z.norm() < 1.0 && z.im > 0.0);
            let back = map.pole(z).unwrap();
            assert!((back - lam).norm() < 1e-9 * lam.norm(), "{map:?}: {back}");
            // A line on the jω axis lands on the unit circle at the stated angle.
            let w = 1800.0;
            let zw = match map {
                ZMap::Sampled { dt } => c64::new(0.0, w * dt).exp(),
                ZMap::Bilinear { t } => c64::new(1.0, w * t / 2.0) / c64::new(1.0, -w * t / 2.0),
            };
            assert!((zw.norm() - 1.0).abs() < 1e-14);
            assert!((zw.im.atan2(zw.re) - map.angle(w)).abs() < 1e-12);
        }
        // The first quarter of the span lands at z = j.
        let quarter = 600.0 + 0.25 * 2400.0;
        assert!((ZMap::bilinear_for((600.0, 3000.0)).angle(quarter) - std::f64::consts::FRAC_PI_2).abs() < 1e-14);
    }
}
