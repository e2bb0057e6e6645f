//! Nominal kinematics and characteristic orders (docs/model.md §6.1). Both rings are stationary in the mean (the
//! free reaction ring is locked because the stages are identical), so one planetary ratio serves the bench:
//! ω_c/ω_s = Z_s/(Z_s + Z_r), and the mesh phase φ_m = Z_s(θ_s − θ_c)/2π = Z_r(θ_c − θ_r)/2π in mesh cycles.

use super::params::InputMember;
use crate::named::Named;

/// A rotating member.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Member {
    Sun,
    Carrier,
    Ring,
    /// Absolute planet spin (about its own axis, in the fixed frame).
    Planet,
}

/// The shaft that orders are referenced to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    Input,
    Sun,
    Carrier,
}

impl Named for Reference {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("input", Reference::Input),
        ("sun", Reference::Sun),
        ("carrier", Reference::Carrier),
    ];
}

/// Speeds of the members per revolution of the input shaft, ring fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    pub input: InputMember,
    pub z_sun: f64,
    pub z_planet: f64,
    pub z_ring: f64,
    pub n_planets: f64,
}

impl Kinematics {
    /// Revolutions of `member` per input revolution (signed: counter-clockwise positive).
    pub fn revs_per_input_rev(&self, member: Member) -> f64 {
        let carrier_per_sun = self.z_sun / (self.z_sun + self.z_ring);
        let (sun, carrier) = match self.input {
            InputMember::Sun => (1.0, carrier_per_sun),
            InputMember::Carrier => (1.0 / carrier_per_sun, 1.0),
        };
        match member {
            Member::Sun => sun,
            Member::Carrier => carrier,
            Member::Ring => 0.0,
            // The external mesh reverses the spin relative to the carrier: ω_p − ω_c = −(Z_s/Z_p)(ω_s − ω_c).
            Member::Planet => carrier - self.z_sun / self.z_planet * (sun - carrier),
        }
    }

    /// Mesh cycles per input revolution: the gear-mesh order referenced to the input shaft.
    pub fn mesh_cycles_per_input_rev(&self) -> f64 {
        self.z_ring * self.revs_per_input_rev(Member::Carrier)
    }

    /// Nominal mesh phase φ_m [mesh cycles] at the input angle `input_rev` [rev].
    pub fn mesh_phase(&self, input_rev: f64) -> f64 {
        self.mesh_cycles_per_input_rev() * input_rev
    }

    fn reference_revs(&self, reference: Reference) -> f64 {
        match reference {
            Reference::Input => 1.0,
            Reference::Sun => self.revs_per_input_rev(Member::Sun),
            Reference::Carrier => self.revs_per_input_rev(Member::Carrier),
        }
    }

    /// Gear-mesh order referenced to `reference`.
    pub fn gear_mesh_order(&self, reference: Reference) -> f64 {
        self.mesh_cycles_per_input_rev() / self.reference_revs(reference)
    }

    /// The characteristic orders of docs/model.md §6.1 (magnitudes) referenced to `reference`.
    pub fn orders(&self, reference: Reference) -> Vec<(&'static str, f64)> {
        let r = self.reference_revs(reference);
        let c = self.revs_per_input_rev(Member::Carrier);
        let gmf = self.mesh_cycles_per_input_rev();
        let spin = self.revs_per_input_rev(Member::Planet);
        [
            ("sun", self.revs_per_input_rev(Member::Sun)),
            ("carrier", c),
            ("planet_pass", self.n_planets * c),
            ("planet_spin", gmf / self.z_planet),
            ("planet_absolute", spin),
            ("gmf", gmf),
            ("5gmf", 5.0 * gmf),
            ("5gmf-carrier", 5.0 * gmf - c),
            ("5gmf+carrier", 5.0 * gmf + c),
        ]
        .into_iter()
        .map(|(name, revs)| (name, (revs / r).abs()))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(input: InputMember) -> Kinematics {
        Kinematics {
            input,
            z_sun: 16.0,
            z_planet: 24.0,
            z_ring: 65.0,
            n_planets: 3.0,
        }
    }

    #[test]
    fn orders_match_the_spec_table() {
        // docs/model.md §6.1: sun reference 12.840, 0.1975, 0.5926, 0.5350, 64.198, 64.000, 64.395; carrier reference 65.
        let k = paper(InputMember::Sun);
        let o: std::collections::HashMap<_, _> = k.orders(Reference::Input).into_iter().collect();
        for (name, want) in [
            ("gmf", 12.840),
            ("carrier", 0.1975),
            ("planet_pass", 0.5926),
            ("planet_spin", 0.5350),
            ("5gmf", 64.198),
            ("5gmf-carrier", 64.000),
            ("5gmf+carrier", 64.395),
        ] {
            assert!((o[name] - want).abs() < 6e-4, "{name}: {} vs {want}", o[name]);
        }
        for input in [InputMember::Sun, InputMember::Carrier] {
            let k = paper(input);
            assert!((k.gear_mesh_order(Reference::Carrier) - 65.0).abs() < 1e-12);
            assert!((k.gear_mesh_order(Reference::Sun) - 65.0 * 16.0 / 81.0).abs() < 1e-12);
        }
        assert!((paper(InputMember::Carrier).gear_mesh_order(Reference::Input) - 65.0).abs() < 1e-12);
    }

    #[test]
    fn mesh_phase_is_the_same_from_sun_and_from_ring() {
        // Z_s(θ_s − θ_c) = Z_r(θ_c − θ_r), θ_r = 0: the planets roll without slip on both.
        for input in [InputMember::Sun, InputMember::Carrier] {
            let k = paper(input);
            let (s, c) = (k.revs_per_input_rev(Member::Sun), k.revs_per_input_rev(Member::Carrier));
            assert!((16.0 * (s - c) - k.mesh_cycles_per_input_rev()).abs() < 1e-12);
            // Planet: its own mesh count Z_p(θ_c − θ_p) equals the mesh phase too.
            let p = k.revs_per_input_rev(Member::Planet);
            assert!((24.0 * (c - p) - k.mesh_cycles_per_input_rev()).abs() < 1e-12);
        }
    }
}
