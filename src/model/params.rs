//! Named parameters of a planetary stage and of the back-to-back bench, with their checks.
//!
//! Every parameter has one name (the one `params()` lists and overrides use). One table per struct
//! ([`StageParams::slots`], ...) serves listing, reading and writing, so the three can never disagree.
//! Units are SI: m, kg, kg·m², N/m, N·m/rad, rad; mesh phases are in mesh cycles.

use super::bearings::BearingParams;
use super::damping::Damping;
use crate::error::{check, Error, Result};
use crate::named::{self, Named};
use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// The value of a named parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Int(i64),
    Text(String),
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Real(v) => write!(f, "{v}"),
            ParamValue::Int(v) => write!(f, "{v}"),
            ParamValue::Text(v) => write!(f, "{v:?}"),
        }
    }
}

/// A parameter that takes one of a few names (object-safe view of a [`Named`] enum).
pub(crate) trait Choice {
    fn current(&self) -> &'static str;
    /// Set the parameter `name` from `value`, or the error of [`named::parse`].
    fn set(&mut self, name: &str, value: &str) -> Result<()>;
}

impl<T: Named> Choice for T {
    fn current(&self) -> &'static str {
        self.name()
    }
    fn set(&mut self, name: &str, value: &str) -> Result<()> {
        *self = named::parse(name, value)?;
        Ok(())
    }
}

/// A mutable view of one named parameter.
pub(crate) enum Slot<'a> {
    Real(&'a mut f64),
    Int(&'a mut i64),
    Choice(&'a mut dyn Choice),
}

impl Slot<'_> {
    fn read(&self) -> ParamValue {
        match self {
            Slot::Real(v) => ParamValue::Real(**v),
            Slot::Int(v) => ParamValue::Int(**v),
            Slot::Choice(c) => ParamValue::Text(c.current().to_owned()),
        }
    }

    /// Store `value`; a real parameter also takes an integer, nothing else converts.
    fn write(self, name: &str, value: &ParamValue) -> Result<()> {
        match (self, value) {
            (Slot::Real(v), ParamValue::Real(x)) => *v = *x,
            (Slot::Real(v), ParamValue::Int(x)) => *v = *x as f64,
            (Slot::Int(v), ParamValue::Int(x)) => *v = *x,
            (Slot::Choice(c), ParamValue::Text(s)) => c.set(name, s)?,
            (slot, value) => {
                let expected = match slot {
                    Slot::Real(_) => "a real number",
                    Slot::Int(_) => "an integer",
                    Slot::Choice(_) => "a string",
                };
                return Err(Error::arg(name, format!("expected {expected}, got {value}")));
            }
        }
        Ok(())
    }
}

/// Read every slot as (name, value).
pub(crate) fn list(slots: Vec<(String, Slot<'_>)>) -> Vec<(String, ParamValue)> {
    slots
        .into_iter()
        .map(|(n, s)| {
            let v = s.read();
            (n, v)
        })
        .collect()
}

/// Write `value` into the slot called `name`; an unknown name is an error naming it.
pub(crate) fn assign(slots: Vec<(String, Slot<'_>)>, name: &str, value: &ParamValue) -> Result<()> {
    match slots.into_iter().find(|(n, _)| n == name) {
        Some((_, slot)) => slot.write(name, value),
        None => Err(Error::arg(name, "unknown parameter name; params() lists the names")),
    }
}

/// One rigid body of a stage: mass, inertias and the bearing that holds it.
///
/// `bearing` is (k_x, k_y, k_z [N/m], k_rot_x, k_rot_y, k_rot_z [N·m/rad]) in the body's bearing frame: the carrier
/// frame for carrier, ring and sun (to ground); for a planet, the bearing to the carrier pin, with x radial
/// (e_n), y tangential (t_n) and z axial.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub inertia: f64,
    pub inertia_diametral: f64,
    pub bearing: [f64; 6],
}

impl Body {
    /// Mass and inertias with the diametral inertia of a thin disc, I_d = I_p/2 (docs/model.md §3.2).
    pub fn disc(mass: f64, inertia: f64, bearing: [f64; 6]) -> Self {
        Body {
            mass,
            inertia,
            inertia_diametral: inertia / 2.0,
            bearing,
        }
    }

    /// Diagonal of the body mass matrix on (x, y, z, θx, θy, θz).
    pub fn mass_diagonal(&self) -> [f64; 6] {
        let (m, d) = (self.mass, self.inertia_diametral);
        [m, m, m, d, d, self.inertia]
    }

    fn slots<'a>(&'a mut self, prefix: &str, out: &mut Vec<(String, Slot<'a>)>) {
        let Body {
            mass,
            inertia,
            inertia_diametral,
            bearing,
        } = self;
        out.push((format!("{prefix}.mass"), Slot::Real(mass)));
        out.push((format!("{prefix}.inertia"), Slot::Real(inertia)));
        out.push((format!("{prefix}.inertia_diametral"), Slot::Real(inertia_diametral)));
        for (k, name) in bearing.iter_mut().zip(BEARING_NAMES) {
            out.push((format!("{prefix}.{name}"), Slot::Real(k)));
        }
    }

    fn validate(&self, prefix: &str) -> Result<()> {
        check::positive(&format!("{prefix}.mass"), self.mass)?;
        check::positive(&format!("{prefix}.inertia"), self.inertia)?;
        check::positive(&format!("{prefix}.inertia_diametral"), self.inertia_diametral)?;
        for (k, name) in self.bearing.iter().zip(BEARING_NAMES) {
            check::non_negative(&format!("{prefix}.{name}"), *k)?;
        }
        Ok(())
    }
}

const BEARING_NAMES: [&str; 6] = ["k_x", "k_y", "k_z", "k_rot_x", "k_rot_y", "k_rot_z"];

/// One spur planetary stage (docs/model.md §3): carrier, ring, sun and `n_planets` equally spaced planets.
#[derive(Debug, Clone, PartialEq)]
pub struct StageParams {
    pub n_planets: i64,
    pub z_sun: i64,
    pub z_planet: i64,
    pub z_ring: i64,
    /// Base radii of sun, planet and ring, m.
    pub r_base_sun: f64,
    pub r_base_planet: f64,
    pub r_base_ring: f64,
    /// Radius of the planet centres (operating centre distance), m.
    pub r_carrier: f64,
    /// Operating pressure angles of the sun–planet and ring–planet meshes, rad.
    pub pressure_angle_sun: f64,
    pub pressure_angle_ring: f64,
    /// Loaded tooth flank, +1 or −1 (docs/model.md §5.3): the mesh lines of action use ±α.
    pub flank: i64,
    /// Angle of planet 1, rad; planet n sits at 2π(n−1)/N + planet_clocking.
    pub planet_clocking: f64,
    /// Angular position error of planet 1, rad (docs/model.md §3.1): planet 1 sits at planet_clocking +
    /// planet_position_error, the others where equal spacing puts them; its bearing and mesh directions and its
    /// mesh phases follow the displaced angle. Zero (the default) keeps the cyclic symmetry.
    pub planet_position_error: f64,
    pub carrier: Body,
    pub ring: Body,
    pub sun: Body,
    pub planet: Body,
    /// Mean mesh stiffnesses, N/m.
    pub k_mesh_sun: f64,
    pub k_mesh_ring: f64,
}

impl StageParams {
    pub(crate) fn slots<'a>(&'a mut self, prefix: &str) -> Vec<(String, Slot<'a>)> {
        let StageParams {
            n_planets,
            z_sun,
            z_planet,
            z_ring,
            r_base_sun,
            r_base_planet,
            r_base_ring,
            r_carrier,
            pressure_angle_sun,
            pressure_angle_ring,
            flank,
            planet_clocking,
            planet_position_error,
            carrier,
            ring,
            sun,
            planet,
            k_mesh_sun,
            k_mesh_ring,
        } = self;
        let mut out: Vec<(String, Slot<'a>)> = vec![
            (format!("{prefix}n_planets"), Slot::Int(n_planets)),
            (format!("{prefix}z_sun"), Slot::Int(z_sun)),
            (format!("{prefix}z_planet"), Slot::Int(z_planet)),
            (format!("{prefix}z_ring"), Slot::Int(z_ring)),
            (format!("{prefix}r_base_sun"), Slot::Real(r_base_sun)),
            (format!("{prefix}r_base_planet"), Slot::Real(r_base_planet)),
            (format!("{prefix}r_base_ring"), Slot::Real(r_base_ring)),
            (format!("{prefix}r_carrier"), Slot::Real(r_carrier)),
            (format!("{prefix}pressure_angle_sun"), Slot::Real(pressure_angle_sun)),
            (format!("{prefix}pressure_angle_ring"), Slot::Real(pressure_angle_ring)),
            (format!("{prefix}flank"), Slot::Int(flank)),
            (format!("{prefix}planet_clocking"), Slot::Real(planet_clocking)),
            (
                format!("{prefix}planet_position_error"),
                Slot::Real(planet_position_error),
            ),
            (format!("{prefix}k_mesh_sun"), Slot::Real(k_mesh_sun)),
            (format!("{prefix}k_mesh_ring"), Slot::Real(k_mesh_ring)),
        ];
        carrier.slots(&format!("{prefix}carrier"), &mut out);
        ring.slots(&format!("{prefix}ring"), &mut out);
        sun.slots(&format!("{prefix}sun"), &mut out);
        planet.slots(&format!("{prefix}planet"), &mut out);
        out
    }

    /// Every check of docs/model.md §3, each error naming `prefix` + the parameter.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let name = |n: &str| format!("{prefix}{n}");
        if !(1..=64).contains(&self.n_planets) {
            return Err(Error::arg(
                name("n_planets"),
                format!("must be an integer in 1..=64, got {}", self.n_planets),
            ));
        }
        for (n, z) in [
            ("z_sun", self.z_sun),
            ("z_planet", self.z_planet),
            ("z_ring", self.z_ring),
        ] {
            if !(3..=10_000).contains(&z) {
                return Err(Error::arg(
                    name(n),
                    format!("must be a tooth count in 3..=10000, got {z}"),
                ));
            }
        }
        if self.z_ring <= self.z_sun {
            return Err(Error::arg(
                name("z_ring"),
                format!("must exceed z_sun ({}), got {}", self.z_sun, self.z_ring),
            ));
        }
        if (self.z_sun + self.z_ring) % self.n_planets != 0 {
            return Err(Error::arg(
                name("n_planets"),
                format!(
                    "{} equally spaced planets need (z_sun + z_ring)/n_planets to be an integer; ({} + {})/{} is not",
                    self.n_planets, self.z_sun, self.z_ring, self.n_planets
                ),
            ));
        }
        for (n, r) in [
            ("r_base_sun", self.r_base_sun),
            ("r_base_planet", self.r_base_planet),
            ("r_base_ring", self.r_base_ring),
            ("r_carrier", self.r_carrier),
        ] {
            check::positive(&name(n), r)?;
        }
        for (n, a) in [
            ("pressure_angle_sun", self.pressure_angle_sun),
            ("pressure_angle_ring", self.pressure_angle_ring),
        ] {
            if !(a.is_finite() && a > 0.0 && a < FRAC_PI_2) {
                return Err(Error::arg(name(n), format!("must be in (0, π/2) rad, got {a}")));
            }
        }
        if self.flank != 1 && self.flank != -1 {
            return Err(Error::arg(
                name("flank"),
                format!("must be +1 or -1, got {}", self.flank),
            ));
        }
        check::finite(&name("planet_clocking"), self.planet_clocking)?;
        let spacing = 2.0 * std::f64::consts::PI / self.n_planets as f64;
        if !(self.planet_position_error.is_finite() && self.planet_position_error.abs() < 0.5 * spacing) {
            return Err(Error::arg(
                name("planet_position_error"),
                format!(
                    "must be finite and smaller in magnitude than half the planet spacing ({:.6} rad), got {}",
                    0.5 * spacing,
                    self.planet_position_error
                ),
            ));
        }
        check::positive(&name("k_mesh_sun"), self.k_mesh_sun)?;
        check::positive(&name("k_mesh_ring"), self.k_mesh_ring)?;
        self.carrier.validate(&name("carrier"))?;
        self.ring.validate(&name("ring"))?;
        self.sun.validate(&name("sun"))?;
        self.planet.validate(&name("planet"))
    }

    /// Angles ψ_n of the planet centres, rad (planet 1 with its position error).
    pub fn planet_angles(&self) -> Vec<f64> {
        let n = self.n_planets as usize;
        (0..n)
            .map(|i| 2.0 * std::f64::consts::PI * i as f64 / n as f64 + self.planet_clocking)
            .enumerate()
            .map(|(i, psi)| if i == 0 { psi + self.planet_position_error } else { psi })
            .collect()
    }

    /// Angle of planet n (0-based) past the nominal angle of planet 1, in revolutions: n/N, plus the position
    /// error for planet 1. Its mesh phases lag by Z_s and −Z_r times this (docs/model.md §6.4).
    pub fn planet_lag(&self, n: usize) -> f64 {
        let nominal = n as f64 / self.n_planets as f64;
        if n == 0 {
            nominal + self.planet_position_error / (2.0 * std::f64::consts::PI)
        } else {
            nominal
        }
    }
}

/// Time-varying mesh stiffness of one stage (docs/model.md §6.2–6.4), all in mesh cycles except the contact ratios.
#[derive(Debug, Clone, PartialEq)]
pub struct StageWave {
    pub contact_ratio_sun: f64,
    pub contact_ratio_ring: f64,
    /// ξ_P: fraction of a base pitch from the start of active contact to the pitch point, in [0, 1).
    pub pitch_offset_sun: f64,
    pub pitch_offset_ring: f64,
    /// c_S: assembly clocking of this stage's mesh waves.
    pub mesh_clocking: f64,
}

impl StageWave {
    fn slots<'a>(&'a mut self, prefix: &str, out: &mut Vec<(String, Slot<'a>)>) {
        let StageWave {
            contact_ratio_sun,
            contact_ratio_ring,
            pitch_offset_sun,
            pitch_offset_ring,
            mesh_clocking,
        } = self;
        out.push((format!("{prefix}contact_ratio_sun"), Slot::Real(contact_ratio_sun)));
        out.push((format!("{prefix}contact_ratio_ring"), Slot::Real(contact_ratio_ring)));
        out.push((format!("{prefix}pitch_offset_sun"), Slot::Real(pitch_offset_sun)));
        out.push((format!("{prefix}pitch_offset_ring"), Slot::Real(pitch_offset_ring)));
        out.push((format!("{prefix}mesh_clocking"), Slot::Real(mesh_clocking)));
    }

    fn validate(&self, prefix: &str) -> Result<()> {
        for (n, e) in [
            ("contact_ratio_sun", self.contact_ratio_sun),
            ("contact_ratio_ring", self.contact_ratio_ring),
        ] {
            // Below 1 the teeth lose contact once per mesh cycle: outside a linear mesh model.
            if !(e.is_finite() && (1.0..=10.0).contains(&e)) {
                return Err(Error::arg(
                    format!("{prefix}{n}"),
                    format!("must be in [1, 10], got {e}"),
                ));
            }
        }
        for (n, x) in [
            ("pitch_offset_sun", self.pitch_offset_sun),
            ("pitch_offset_ring", self.pitch_offset_ring),
        ] {
            if !(x.is_finite() && (0.0..1.0).contains(&x)) {
                return Err(Error::arg(
                    format!("{prefix}{n}"),
                    format!("must be in [0, 1) mesh cycles, got {x}"),
                ));
            }
        }
        check::finite(&format!("{prefix}mesh_clocking"), self.mesh_clocking).map(|_| ())
    }
}

/// A shaft coupling two bodies (docs/model.md §3.4): translational (flexural x, y; axial z) and rotational
/// (tilt x, y; torsion z) stiffnesses.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaftParams {
    pub k_flex: f64,
    pub k_axial: f64,
    pub k_tilt: f64,
    pub k_torsion: f64,
}

impl ShaftParams {
    /// (k_x, k_y, k_z, k_rot_x, k_rot_y, k_rot_z) of the two-point spring.
    pub fn stiffness(&self) -> [f64; 6] {
        [
            self.k_flex,
            self.k_flex,
            self.k_axial,
            self.k_tilt,
            self.k_tilt,
            self.k_torsion,
        ]
    }

    fn slots<'a>(&'a mut self, prefix: &str, out: &mut Vec<(String, Slot<'a>)>) {
        let ShaftParams {
            k_flex,
            k_axial,
            k_tilt,
            k_torsion,
        } = self;
        out.push((format!("{prefix}.k_flex"), Slot::Real(k_flex)));
        out.push((format!("{prefix}.k_axial"), Slot::Real(k_axial)));
        out.push((format!("{prefix}.k_tilt"), Slot::Real(k_tilt)));
        out.push((format!("{prefix}.k_torsion"), Slot::Real(k_torsion)));
    }

    fn validate(&self, prefix: &str) -> Result<()> {
        for (n, k) in [
            ("k_flex", self.k_flex),
            ("k_axial", self.k_axial),
            ("k_tilt", self.k_tilt),
            ("k_torsion", self.k_torsion),
        ] {
            check::non_negative(&format!("{prefix}.{n}"), k)?;
        }
        Ok(())
    }
}

/// The shaft the motor drives (docs/model.md §6.1, open question Q1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputMember {
    Sun,
    Carrier,
}

impl Named for InputMember {
    const NAMES: &'static [(&'static str, Self)] = &[("sun", InputMember::Sun), ("carrier", InputMember::Carrier)];
}

/// Shape of the mesh-stiffness wave over one mesh cycle (docs/model.md §6.3, §6.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveShape {
    /// k_hi for the double-contact fraction of the cycle, k_lo otherwise.
    Rectangular,
    /// The rectangle averaged over a sliding window of `ramp_width` cycles: linear ramps centred on each switch.
    Trapezoid,
}

impl Named for WaveShape {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("rectangular", WaveShape::Rectangular),
        ("trapezoid", WaveShape::Trapezoid),
    ];
}

/// The back-to-back bench: reaction stage R (index 0), test stage T (index 1), shafts, load, waves, damping.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchParams {
    pub stages: [StageParams; 2],
    pub waves: [StageWave; 2],
    pub sun_shaft: ShaftParams,
    pub carrier_shaft: ShaftParams,
    /// T_L, the arm torque on the reaction ring, N·m (counter-clockwise positive).
    pub load: f64,
    pub input_member: InputMember,
    pub mesh_wave: WaveShape,
    /// w of the trapezoid, mesh cycles, in (0, 1).
    pub ramp_width: f64,
    /// k_hi/k_lo of the wave, ≥ 1.
    pub stiffness_ratio: f64,
    /// γ_rs: ring-mesh delay after the sun mesh of the same planet, mesh cycles, in [0, 1).
    pub gamma_rs: f64,
    /// Rayleigh damping C = αM + βK̄: α [1/s], β [s] (used when `damping` is Rayleigh).
    pub rayleigh_alpha: f64,
    pub rayleigh_beta: f64,
    /// The damping model (docs/model.md §5.10): Rayleigh, or modal ζ per multiplet. Not a named parameter.
    pub damping: Damping,
    /// The radial bearing law (docs/model.md §3.6) and its parameters.
    pub bearings: BearingParams,
}

/// Prefixes of the two stages in parameter names, DOF labels and element names.
pub const STAGE_NAMES: [&str; 2] = ["R", "T"];

impl BenchParams {
    pub(crate) fn slots(&mut self) -> Vec<(String, Slot<'_>)> {
        let BenchParams {
            stages,
            waves,
            sun_shaft,
            carrier_shaft,
            load,
            input_member,
            mesh_wave,
            ramp_width,
            stiffness_ratio,
            gamma_rs,
            rayleigh_alpha,
            rayleigh_beta,
            damping: _,
            bearings,
        } = self;
        let mut out: Vec<(String, Slot<'_>)> = vec![
            ("load".into(), Slot::Real(load)),
            ("input_member".into(), Slot::Choice(input_member)),
            ("mesh_wave".into(), Slot::Choice(mesh_wave)),
            ("ramp_width".into(), Slot::Real(ramp_width)),
            ("stiffness_ratio".into(), Slot::Real(stiffness_ratio)),
            ("gamma_rs".into(), Slot::Real(gamma_rs)),
            ("rayleigh_alpha".into(), Slot::Real(rayleigh_alpha)),
            ("rayleigh_beta".into(), Slot::Real(rayleigh_beta)),
        ];
        bearings.slots(&STAGE_NAMES, &mut out);
        sun_shaft.slots("sun_shaft", &mut out);
        carrier_shaft.slots("carrier_shaft", &mut out);
        for ((stage, wave), name) in stages.iter_mut().zip(waves.iter_mut()).zip(STAGE_NAMES) {
            let prefix = format!("{name}.");
            out.extend(stage.slots(&prefix));
            wave.slots(&prefix, &mut out);
        }
        out
    }

    /// Every check, each error naming the parameter as `params()` spells it.
    pub fn validate(&self) -> Result<()> {
        for ((stage, wave), name) in self.stages.iter().zip(&self.waves).zip(STAGE_NAMES) {
            stage.validate(&format!("{name}."))?;
            wave.validate(&format!("{name}."))?;
        }
        // The free reaction ring stays kinematically locked only if both stages have the same ratio
        // (docs/model.md §6.1), and one nominal mesh phase serves both stages only with the same teeth.
        let (r, t) = (&self.stages[0], &self.stages[1]);
        for (n, zr, zt) in [
            ("z_sun", r.z_sun, t.z_sun),
            ("z_planet", r.z_planet, t.z_planet),
            ("z_ring", r.z_ring, t.z_ring),
        ] {
            if zr != zt {
                return Err(Error::arg(
                    format!("T.{n}"),
                    format!("must equal R.{n} ({zr}): both stages share one kinematics, got {zt}"),
                ));
            }
        }
        self.sun_shaft.validate("sun_shaft")?;
        self.carrier_shaft.validate("carrier_shaft")?;
        check::non_negative("load", self.load)?;
        if !(self.ramp_width.is_finite() && self.ramp_width > 0.0 && self.ramp_width < 1.0) {
            return Err(Error::arg(
                "ramp_width",
                format!("must be in (0, 1) mesh cycles, got {}", self.ramp_width),
            ));
        }
        if !(self.stiffness_ratio.is_finite() && self.stiffness_ratio >= 1.0) {
            return Err(Error::arg(
                "stiffness_ratio",
                format!("must be finite and >= 1, got {}", self.stiffness_ratio),
            ));
        }
        // A delay in mesh cycles: its domain is one cycle (a whole cycle more is the same phase).
        if !(self.gamma_rs.is_finite() && (0.0..1.0).contains(&self.gamma_rs)) {
            return Err(Error::arg(
                "gamma_rs",
                format!("must be in [0, 1) mesh cycles, got {}", self.gamma_rs),
            ));
        }
        check::non_negative("rayleigh_alpha", self.rayleigh_alpha)?;
        check::non_negative("rayleigh_beta", self.rayleigh_beta)?;
        self.damping.validate()?;
        self.bearings.validate(&STAGE_NAMES)
    }
}
