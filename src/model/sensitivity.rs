//! Frequency sensitivities to named parameters from the modal energies (docs/model.md §9.4).
//!
//! K is a sum of element terms k_e B_eᵀB_e and M is diagonal, so for a mass-normalised mode φ with λ = ω²,
//! ∂λ/∂p = φᵀ(∂K/∂p)φ − λ φᵀ(∂M/∂p)φ, and in logarithms
//!
//!   ∂ln f/∂ln p = ½ [ Σ_e (∂ln k_e/∂ln p) U_e/U − Σ_d (∂ln m_d/∂ln p) T_d/T ],
//!
//! with U_e = ½ k_e (B_eφ)² the strain energy of element term e, T_d = ½ m_d φ_d² the kinetic energy of DOF d, U and
//! T their sums. A stiffness or inertia parameter scales its terms linearly (∂ln k/∂ln p = 1); the Hertz law's
//! exponent, preload and reference load scale the radial bearing terms by the closed forms of [`pattern`]. The
//! bearing loads are held fixed: on the symmetric bench equilibrium sets them, whatever the stiffnesses.

use super::assembly::{Assembly, FIRST_PLANET};
use super::bearings::{BearingLaw, BEARING_BODIES};
use super::bench::Bench;
use super::modes::Modes;
use super::params::STAGE_NAMES;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVectorView};

/// How one named parameter scales the model: ∂ln k/∂ln p per spring term (spring, local row) and per mesh, and
/// ∂ln m/∂ln p per mass DOF.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Pattern {
    pub springs: Vec<(usize, usize, f64)>,
    pub meshes: Vec<(usize, f64)>,
    pub masses: Vec<(usize, f64)>,
}

/// Local rows of a bearing or shaft spring that a stiffness name sets.
fn spring_rows(field: &str, shaft: bool) -> Option<&'static [usize]> {
    Some(match (field, shaft) {
        ("k_x", false) => &[0],
        ("k_y", false) => &[1],
        ("k_z", false) => &[2],
        ("k_rot_x", false) => &[3],
        ("k_rot_y", false) => &[4],
        ("k_rot_z", false) => &[5],
        ("k_flex", true) => &[0, 1],
        ("k_axial", true) => &[2],
        ("k_tilt", true) => &[3, 4],
        ("k_torsion", true) => &[5],
        _ => return None,
    })
}

/// Mass-matrix DOFs of a body that an inertia name sets.
fn mass_dofs(field: &str) -> Option<&'static [usize]> {
    Some(match field {
        "mass" => &[0, 1, 2],
        "inertia_diametral" => &[3, 4],
        "inertia" => &[5],
        _ => return None,
    })
}

fn group_index(s: &Assembly, name: &str) -> Vec<usize> {
    s.groups
        .iter()
        .enumerate()
        .filter(|(_, g)| *g == name)
        .map(|(i, _)| i)
        .collect()
}

/// The [`Pattern`] of parameter `name` of `bench`.
pub(crate) fn pattern(bench: &Bench, name: &str) -> Result<Pattern> {
    if !bench.param_list().iter().any(|(n, _)| n == name) {
        return Err(Error::arg(name, "unknown parameter name; params() lists the names"));
    }
    let s = bench.assembly();
    let mut p = Pattern::default();
    let rows_of = |p: &mut Pattern, group: &str, rows: &[usize]| {
        let groups = group_index(s, group);
        for (i, spring) in s
            .springs
            .iter()
            .enumerate()
            .filter(|(_, sp)| groups.contains(&sp.group))
        {
            p.springs
                .extend(rows.iter().filter(|&&r| spring.k[r] != 0.0).map(|&r| (i, r, 1.0)));
        }
    };
    let hertz = bench.params().bearings.law == BearingLaw::Hertz;
    let bearing_law = |p: &mut Pattern, stage_kind: Option<(usize, usize)>, f: &dyn Fn(f64, f64) -> f64| {
        let sites = s.bearings.iter().zip(bench.bearing_loads());
        for (site, load) in sites.filter(|(b, _)| stage_kind.map_or(true, |sk| sk == (b.stage, b.kind))) {
            let w = f(load.exponent, load.ratio(bench.params().bearings.preload));
            p.springs.extend([(site.spring, 0, w), (site.spring, 1, w)]);
        }
    };
    let parts: Vec<&str> = name.split('.').collect();
    match parts.as_slice() {
        [shaft @ ("sun_shaft" | "carrier_shaft"), field] => {
            let rows = spring_rows(field, true).ok_or_else(|| unsupported(name))?;
            rows_of(&mut p, &format!("shaft.{}", shaft.trim_end_matches("_shaft")), rows);
        }
        [stage, mesh @ ("k_mesh_sun" | "k_mesh_ring")] if STAGE_NAMES.contains(stage) => {
            let groups = group_index(s, &format!("{stage}.mesh.{}", mesh.trim_start_matches("k_mesh_")));
            p.meshes = (0..s.meshes.len())
                .filter(|&j| groups.contains(&s.meshes[j].group))
                .map(|j| (j, 1.0))
                .collect();
        }
        [stage, body, field] if STAGE_NAMES.contains(stage) && BEARING_BODIES.contains(body) => {
            let st = STAGE_NAMES.iter().position(|x| x == stage).expect("a stage name");
            let kind = BEARING_BODIES.iter().position(|x| x == body).expect("a bearing body");
            if let Some(rows) = spring_rows(field, false) {
                let group = if kind == FIRST_PLANET { "planets" } else { body };
                rows_of(&mut p, &format!("{stage}.bearing.{group}"), rows);
            } else if let Some(dofs) = mass_dofs(field) {
                let prefix = format!("{stage}.{body}");
                for (b, n) in s.body_names.iter().enumerate() {
                    let planet =
                        kind == FIRST_PLANET && n.strip_prefix(&prefix).is_some_and(|r| r.parse::<u32>().is_ok());
                    if *n == prefix || planet {
                        p.masses.extend(dofs.iter().map(|d| (6 * b + d, 1.0)));
                    }
                }
            } else if *field == "hertz_exponent" {
                // ln k = ln k_ref + e ln r: ∂ln k/∂ln e = e ln r.
                if hertz {
                    bearing_law(&mut p, Some((st, kind)), &|e, r| e * r.ln());
                }
            } else {
                return Err(unsupported(name));
            }
        }
        ["bearing_preload"] => {
            if hertz {
                let fp = bench.params().bearings.preload;
                // ∂ln k/∂ln F_pre = e F_pre (1/(F + F_pre) − 1/(F_ref + F_pre)).
                for (site, load) in s.bearings.iter().zip(bench.bearing_loads()) {
                    let w = load.exponent * fp * (1.0 / (load.force + fp) - 1.0 / (load.reference_force + fp));
                    p.springs.extend([(site.spring, 0, w), (site.spring, 1, w)]);
                }
            }
        }
        ["bearing_reference_load"] => {
            if hertz {
                let fp = bench.params().bearings.preload;
                // F_ref is proportional to T_ref (linear statics at k_ref): ∂ln k/∂ln T_ref = −e F_ref/(F_ref + F_pre).
                for (site, load) in s.bearings.iter().zip(bench.bearing_loads()) {
                    let w = -load.exponent * load.reference_force / (load.reference_force + fp);
                    p.springs.extend([(site.spring, 0, w), (site.spring, 1, w)]);
                }
            }
        }
        _ => return Err(unsupported(name)),
    }
    Ok(p)
}

fn unsupported(name: &str) -> Error {
    Error::arg(
        name,
        "sensitivities are defined for stiffnesses (bearings, shafts, meshes), masses and inertias, and the Hertz \
         law's hertz_exponent, bearing_preload and bearing_reference_load; this parameter changes the geometry, \
         the load or the excitation",
    )
}

/// ∂ln f_k/∂ln s_g for every mode k of `modes` (this bench's, full-length shapes) and every group g of patterns
/// scaled together by one factor s_g (the sum of the members' sensitivities).
pub(crate) fn sensitivities(s: &Assembly, modes: &Modes, groups: &[Vec<Pattern>]) -> DMatrix<f64> {
    let mass = s.mass_diagonal();
    let mut out = DMatrix::zeros(modes.freq_hz.len(), groups.len());
    for k in 0..modes.freq_hz.len() {
        let phi: DVectorView<f64> = modes.shapes.column(k);
        let q = phi.as_slice();
        let springs: Vec<[f64; 6]> = s.springs.iter().map(|sp| sp.row_energies(q)).collect();
        let meshes: Vec<f64> = s
            .meshes
            .iter()
            .map(|m| {
                let d = m.deflection(q);
                0.5 * m.k_mean * d * d
            })
            .collect();
        let strain: f64 = springs.iter().flatten().sum::<f64>() + meshes.iter().sum::<f64>();
        let kinetic_of = |d: usize| 0.5 * mass[d] * q[d] * q[d];
        let kinetic: f64 = (0..q.len()).map(kinetic_of).sum();
        for (g, patterns) in groups.iter().enumerate() {
            let mut value = 0.0;
            for p in patterns {
                let u: f64 = p.springs.iter().map(|&(i, r, w)| w * springs[i][r]).sum::<f64>()
                    + p.meshes.iter().map(|&(j, w)| w * meshes[j]).sum::<f64>();
                let t: f64 = p.masses.iter().map(|&(d, w)| w * kinetic_of(d)).sum();
                value += 0.5 * (u / strain - t / kinetic);
            }
            out[(k, g)] = value;
        }
    }
    out
}
