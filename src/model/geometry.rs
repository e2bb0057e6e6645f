//! ISO nominal tooth geometry of a planetary stage (x = 0, h_a* = 1, standard centre distances): contact ratios
//! and pitch-point offsets of the mesh waves (docs/model.md §6.2, §6.4). The seed's tip diameters are unusable (I4),
//! so the waves come from this geometry.

use crate::error::{check, Error, Result};

/// Contact ratios and pitch offsets of the two meshes of one stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalContact {
    pub contact_ratio_sun: f64,
    pub contact_ratio_ring: f64,
    /// ξ_P of the sun–planet mesh when the sun drives (contact starts at the planet tip), in [0, 1).
    pub pitch_offset_sun: f64,
    /// ξ_P of the ring–planet mesh when the planet drives the ring (contact starts at the ring tip), in [0, 1).
    pub pitch_offset_ring: f64,
}

impl NominalContact {
    /// Standard gears of `module` [m] and pressure angle `alpha0` [rad]. Errors name the argument.
    pub fn iso(module: f64, alpha0: f64, z_sun: i64, z_planet: i64, z_ring: i64) -> Result<Self> {
        check::positive("module", module)?;
        if !(alpha0 > 0.0 && alpha0 < std::f64::consts::FRAC_PI_2) {
            return Err(Error::arg("alpha0", format!("must be in (0, π/2) rad, got {alpha0}")));
        }
        let (zs, zp, zr) = (z_sun as f64, z_planet as f64, z_ring as f64);
        let (m, c, tan) = (module, alpha0.cos(), alpha0.tan());
        let base = |z: f64| m * z * c / 2.0;
        let (rbs, rbp, rbr) = (base(zs), base(zp), base(zr));
        // Tip radii: external gears m(z/2 + 1), the internal ring m(z/2 − 1).
        let (ras, rap, rar) = (m * (zs / 2.0 + 1.0), m * (zp / 2.0 + 1.0), m * (zr / 2.0 - 1.0));
        if rar <= rbr {
            return Err(Error::arg(
                "z_ring",
                format!("{z_ring} teeth: the ring tip circle lies inside its base circle"),
            ));
        }
        let g = |ra: f64, rb: f64| (ra * ra - rb * rb).sqrt();
        let (gs, gp, gr) = (g(ras, rbs), g(rap, rbp), g(rar, rbr));
        let pitch = std::f64::consts::PI * m * c;
        let a_sp = m * (zs + zp) / 2.0;
        let a_rp = m * (zr - zp) / 2.0;
        let sin = alpha0.sin();
        let frac = |x: f64| x - x.floor();
        Ok(NominalContact {
            contact_ratio_sun: (gs + gp - a_sp * sin) / pitch,
            contact_ratio_ring: (gp - gr + a_rp * sin) / pitch,
            // Distance along the line of action from the driven tip circle to the pitch point.
            pitch_offset_sun: frac((gp - rbp * tan) / pitch),
            pitch_offset_ring: frac((rbr * tan - gr) / pitch),
        })
    }

    /// The pitch offsets for the loaded flank `flank` (±1): swapping the driver maps ξ_P → frac(ε − ξ_P).
    pub fn pitch_offsets(&self, flank: i64) -> (f64, f64) {
        let swap = |eps: f64, xi: f64| {
            let x = eps - xi;
            x - x.floor()
        };
        if flank > 0 {
            (self.pitch_offset_sun, self.pitch_offset_ring)
        } else {
            (
                swap(self.contact_ratio_sun, self.pitch_offset_sun),
                swap(self.contact_ratio_ring, self.pitch_offset_ring),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_teeth_give_the_spec_contact_ratios_and_offsets() {
        // docs/model.md §6.2 and §6.4: ε = 1.550 / 1.952; ξ_P = 0.801 / 0.152 (stage R), 0.749 / 0.801 (stage T).
        let c = NominalContact::iso(4e-3, 20f64.to_radians(), 16, 24, 65).unwrap();
        assert!((c.contact_ratio_sun - 1.550).abs() < 5e-4, "{c:?}");
        assert!((c.contact_ratio_ring - 1.952).abs() < 5e-4, "{c:?}");
        let (s, r) = c.pitch_offsets(1);
        assert!((s - 0.801).abs() < 5e-4 && (r - 0.152).abs() < 1e-3, "{s} {r}");
        let (s, r) = c.pitch_offsets(-1);
        assert!((s - 0.749).abs() < 5e-4 && (r - 0.801).abs() < 5e-4, "{s} {r}");
    }

    #[test]
    fn a_ring_too_small_for_its_tips_is_refused() {
        let e = NominalContact::iso(4e-3, 20f64.to_radians(), 16, 24, 5).unwrap_err();
        assert!(e.to_string().starts_with("z_ring:"), "{e}");
    }
}
