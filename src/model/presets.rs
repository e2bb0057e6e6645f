//! Parameter presets: the seed's bench (Tables 1–4 as read by docs/model.md §3) and Lin & Parker's 1999 example.

use super::bearings::BearingParams;
use super::damping::Damping;
use super::geometry::NominalContact;
use super::params::{BenchParams, Body, InputMember, ShaftParams, StageParams, StageWave, WaveShape};
use crate::error::{Error, Result};
use crate::named::Named;

/// Table 4 loads, N·m, and the load-dependent quantities at each.
const TABLE4_LOAD: [f64; 4] = [200.0, 400.0, 600.0, 800.0];
const TABLE4_K_SUN: [f64; 4] = [4.04e8, 4.14e8, 4.23e8, 4.42e8];
const TABLE4_K_RING: [f64; 4] = [5.84e8, 6.07e8, 6.27e8, 6.69e8];
const TABLE4_RING_MASS: [f64; 4] = [38.1, 48.1, 58.1, 68.1];
const TABLE4_RING_INERTIA: [f64; 4] = [0.7479, 1.0588, 1.3698, 1.6807];
/// Mean damping ratio of Table 5 at each load.
const TABLE4_ZETA: [f64; 4] = [0.0336, 0.0438, 0.0529, 0.0638];
/// Rayleigh damping is fitted to equal ζ at the ends of Table 5, Hz.
const RAYLEIGH_F1: f64 = 66.0;
const RAYLEIGH_F2: f64 = 514.0;

/// Module and standard pressure angle of the paper's gears, for the ISO nominal wave geometry.
const MODULE: f64 = 4e-3;
const ALPHA0_DEG: f64 = 20.0;
const TEETH: (i64, i64, i64) = (16, 24, 65);

/// Piecewise-linear interpolation in Table 4 (linear extrapolation from the end segments when allowed).
fn table4(load: f64, values: &[f64; 4]) -> f64 {
    let x = &TABLE4_LOAD;
    let i = if load <= x[1] {
        0
    } else if load <= x[2] {
        1
    } else {
        2
    };
    values[i] + (values[i + 1] - values[i]) * (load - x[i]) / (x[i + 1] - x[i])
}

/// Which base radii the paper preset uses (docs/model.md §4, I2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperGeometry {
    /// Table 3's base diameters as printed (30.70 / 46.05 / 124.70 mm), with a′ = 81.676 mm.
    Table3,
    /// ISO nominal m·Z·cos 20°/2 (30.07 / 45.10 / 122.16 mm), with a′ = 80 mm.
    Iso,
}

impl Named for PaperGeometry {
    const NAMES: &'static [(&'static str, Self)] = &[("table3", PaperGeometry::Table3), ("iso", PaperGeometry::Iso)];
}

/// One stage of the paper's bench on its own (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperStage {
    /// The reaction stage: free ring with the Table 4 masses, flank +1.
    R,
    /// The test stage: ring fixed, flank −1.
    T,
}

impl Named for PaperStage {
    const NAMES: &'static [(&'static str, Self)] = &[("R", PaperStage::R), ("T", PaperStage::T)];
}

/// One stage of the paper's bench at load `load` (N·m). `reaction` picks stage R (free ring with the Table 4
/// masses, flank +1) over stage T (ring fixed, flank −1).
fn paper_stage(load: f64, reaction: bool, geometry: PaperGeometry) -> StageParams {
    let (zs, zp, zr) = TEETH;
    let alpha = ALPHA0_DEG.to_radians();
    let (rbs, rbp, rbr) = match geometry {
        PaperGeometry::Table3 => (0.0614 / 2.0, 0.0921 / 2.0, 0.2494 / 2.0),
        PaperGeometry::Iso => {
            let base = |z: i64| MODULE * z as f64 * alpha.cos() / 2.0;
            (base(zs), base(zp), base(zr))
        }
    };
    // a′ makes the sun–planet operating angle exactly 20° and the ring angle kinematically exact.
    let r_carrier = (rbs + rbp) / alpha.cos();
    let ring = if reaction {
        Body::disc(
            table4(load, &TABLE4_RING_MASS),
            table4(load, &TABLE4_RING_INERTIA),
            [8e8, 8e8, 1e8, 1.5e9, 1.5e9, 1e-3],
        )
    } else {
        Body::disc(28.1, 0.437, [8e8, 8e8, 1e8, 1.5e9, 1.5e9, 8e10])
    };
    StageParams {
        n_planets: 3,
        z_sun: zs,
        z_planet: zp,
        z_ring: zr,
        r_base_sun: rbs,
        r_base_planet: rbp,
        r_base_ring: rbr,
        r_carrier,
        pressure_angle_sun: alpha,
        pressure_angle_ring: ((rbr - rbp) / r_carrier).acos(),
        flank: if reaction { 1 } else { -1 },
        planet_clocking: 0.0,
        planet_position_error: 0.0,
        carrier: Body::disc(3.64, 2.0e-2, [1e8, 1e8, 5e8, 6e9, 6e9, 1e-3]),
        ring,
        sun: Body::disc(0.48, 3.5e-4, [1.5e8, 1.5e8, 1.1e8, 6e9, 6e9, 1e-3]),
        planet: Body::disc(1.22, 2.0e-3, [1.1e8, 1.1e8, 3e8, 6e9, 6e9, 0.0]),
        k_mesh_sun: table4(load, &TABLE4_K_SUN),
        k_mesh_ring: table4(load, &TABLE4_K_RING),
    }
}

/// Check the load against Table 4's range and the extrapolated quantities.
fn check_load(load: f64, extrapolate: bool) -> Result<()> {
    if !(load.is_finite() && load >= 0.0) {
        return Err(Error::arg("load", format!("must be finite and >= 0 N·m, got {load}")));
    }
    if !extrapolate && !(TABLE4_LOAD[0]..=TABLE4_LOAD[3]).contains(&load) {
        return Err(Error::arg(
            "load",
            format!("{load} N·m is outside Table 4 (200–800 N·m); pass extrapolate=True to extrapolate linearly"),
        ));
    }
    for (name, t) in [
        ("k_mesh_sun", &TABLE4_K_SUN),
        ("k_mesh_ring", &TABLE4_K_RING),
        ("ring mass", &TABLE4_RING_MASS),
        ("ring inertia", &TABLE4_RING_INERTIA),
    ] {
        if table4(load, t) <= 0.0 {
            return Err(Error::arg(
                "load",
                format!("{load} N·m extrapolates the {name} of Table 4 to a non-positive value"),
            ));
        }
    }
    Ok(())
}

/// The seed's two-stage back-to-back bench at arm torque `load` [N·m] (docs/model.md §3).
pub fn paper_bench(load: f64, extrapolate: bool, geometry: PaperGeometry) -> Result<BenchParams> {
    check_load(load, extrapolate)?;
    let (zs, zp, zr) = TEETH;
    let contact = NominalContact::iso(MODULE, ALPHA0_DEG.to_radians(), zs, zp, zr)?;
    let stages = [paper_stage(load, true, geometry), paper_stage(load, false, geometry)];
    let waves = [0, 1].map(|i| {
        let (sun, ring) = contact.pitch_offsets(stages[i].flank);
        StageWave {
            contact_ratio_sun: contact.contact_ratio_sun,
            contact_ratio_ring: contact.contact_ratio_ring,
            pitch_offset_sun: sun,
            pitch_offset_ring: ring,
            mesh_clocking: 0.0,
        }
    });
    // Equal ζ at f1 and f2: α = 2ζω₁ω₂/(ω₁+ω₂), β = 2ζ/(ω₁+ω₂).
    let zeta = table4(load, &TABLE4_ZETA);
    let (w1, w2) = (
        2.0 * std::f64::consts::PI * RAYLEIGH_F1,
        2.0 * std::f64::consts::PI * RAYLEIGH_F2,
    );
    Ok(BenchParams {
        stages,
        waves,
        sun_shaft: ShaftParams {
            k_flex: 4.9e5,
            k_axial: 4.85e8,
            k_tilt: 0.0,
            k_torsion: 3.73e4,
        },
        carrier_shaft: ShaftParams {
            k_flex: 1.1e7,
            k_axial: 1.25e9,
            k_tilt: 0.0,
            k_torsion: 8.38e5,
        },
        load,
        input_member: InputMember::Sun,
        mesh_wave: WaveShape::Rectangular,
        ramp_width: 0.05,
        stiffness_ratio: 1.75,
        gamma_rs: 0.5,
        rayleigh_alpha: 2.0 * zeta * w1 * w2 / (w1 + w2),
        rayleigh_beta: 2.0 * zeta / (w1 + w2),
        damping: Damping::Rayleigh,
        bearings: BearingParams::paper(),
    })
}

/// One stage of the paper's bench: `"R"` (reaction) or `"T"` (test), at `load` N·m.
pub fn paper_single_stage(stage: PaperStage, load: f64, extrapolate: bool) -> Result<StageParams> {
    check_load(load, extrapolate)?;
    Ok(paper_stage(load, stage == PaperStage::R, PaperGeometry::Table3))
}

/// Lin & Parker (1999) Table 1 with `n_planets` planets (docs/model.md §8, O1).
///
/// Published: masses 5.43/2.35/0.4/0.66 kg (carrier, ring, sun, planet), I/r² = 6.29/3.0/0.39/0.61 kg,
/// radii 88.4/137.5/38.7/50.15 mm, k_mesh = 5e8, bearings 1e8 N/m, ring torsion k_ru = 1e9 N/m (scaled, i.e.
/// 1e9·r_r² N·m/rad), sun and carrier torsion 0, α = 24.6°. Not published, chosen so that the 3-D stage is well
/// posed and the equal-spacing check passes: axial bearings 1e8 N/m, tilt bearings 1e8·r² N·m/rad, I_d = I_p/2,
/// teeth 26/34/94 (close to the radii; (26 + 94)/N is an integer for N = 3, 4, 5).
pub fn lin_parker_1999(n_planets: i64) -> StageParams {
    let alpha = 24.6f64.to_radians();
    let (rc, rr, rs, rp) = (0.0884, 0.1375, 0.0387, 0.05015);
    let body = |m: f64, i_over_r2: f64, r: f64, k_rot_z: f64| {
        Body::disc(m, i_over_r2 * r * r, [1e8, 1e8, 1e8, 1e8 * r * r, 1e8 * r * r, k_rot_z])
    };
    StageParams {
        n_planets,
        z_sun: 26,
        z_planet: 34,
        z_ring: 94,
        r_base_sun: rs,
        r_base_planet: rp,
        r_base_ring: rr,
        r_carrier: rc,
        pressure_angle_sun: alpha,
        pressure_angle_ring: alpha,
        flank: 1,
        planet_clocking: 0.0,
        planet_position_error: 0.0,
        carrier: body(5.43, 6.29, rc, 0.0),
        ring: body(2.35, 3.0, rr, 1e9 * rr * rr),
        sun: body(0.4, 0.39, rs, 0.0),
        planet: body(0.66, 0.61, rp, 0.0),
        k_mesh_sun: 5e8,
        k_mesh_ring: 5e8,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table4_interpolates_between_and_hits_the_printed_points() {
        assert_eq!(table4(400.0, &TABLE4_K_SUN), 4.14e8);
        assert!((table4(500.0, &TABLE4_K_RING) - 6.17e8).abs() < 1.0);
        assert!((table4(0.0, &TABLE4_RING_MASS) - 28.1).abs() < 1e-12); // the test ring's mass
    }

    #[test]
    fn paper_rayleigh_coefficients_are_the_spec_table() {
        for (load, alpha, beta) in [
            (200.0, 24.70, 1.844e-5),
            (400.0, 32.19, 2.403e-5),
            (600.0, 38.88, 2.903e-5),
            (800.0, 46.90, 3.502e-5),
        ] {
            let p = paper_bench(load, false, PaperGeometry::Table3).unwrap();
            assert!(
                (p.rayleigh_alpha - alpha).abs() < 5e-4 * alpha,
                "{load}: {}",
                p.rayleigh_alpha
            );
            // The spec's table is rounded loosely (β = 2.40379e-5 printed 2.403e-5, α = 46.893 printed 46.90).
            assert!(
                (p.rayleigh_beta - beta).abs() < 5e-4 * beta,
                "{load}: {}",
                p.rayleigh_beta
            );
        }
    }

    #[test]
    fn paper_geometry_gives_the_operating_angles_of_the_spec() {
        let p = paper_bench(200.0, false, PaperGeometry::Table3).unwrap();
        let s = &p.stages[0];
        assert!((s.r_carrier - 0.081676).abs() < 1e-6);
        assert!((s.pressure_angle_ring.to_degrees() - 15.64).abs() < 0.01);
    }

    #[test]
    fn loads_outside_table4_need_extrapolate() {
        for load in [100.0, 900.0, -1.0, f64::NAN] {
            let e = paper_bench(load, false, PaperGeometry::Table3).unwrap_err();
            assert!(e.to_string().starts_with("load:"), "{e}");
        }
        assert!(paper_bench(100.0, true, PaperGeometry::Table3).is_ok());
        assert!(paper_bench(-1.0, true, PaperGeometry::Table3).is_err());
    }
}
