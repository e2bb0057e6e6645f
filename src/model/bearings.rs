//! Load-dependent radial bearing stiffness (docs/model.md §3.6): each bearing's radial stiffness follows its
//! static load, k = k_ref·((F + F_pre)/(F_ref + F_pre))^e, iterated with the bench's static solution.
//!
//! F is the magnitude of the bearing's in-plane (radial) force in the static state under the arm torque T_L, F_ref
//! the same bearing's force under the reference torque T_ref (the load at which Table 1 holds; 200 N·m, the lowest
//! load of Table 4, by default), F_pre a preload that keeps a bearing whose radial loads cancel (the sun, ring and
//! carrier of the symmetric bench carry none) at k_ref instead of letting it go to zero. The exponent is Hertz's:
//! 1/3 for point contact (ball bearings), about 0.1 for line contact (roller bearings), 0 for a linear mount. Only
//! the two radial stiffnesses (local x, y) follow the load; axial and tilt stiffnesses stay as given.

use super::assembly::{Assembly, RING};
use super::modes;
use super::params::Slot;
use super::statics;
use crate::error::{check, Error, Result};
use crate::named::Named;
use nalgebra::DVector;

/// How a bearing's radial stiffness depends on its load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BearingLaw {
    /// The stiffnesses as given (Table 1), at any load.
    Linear,
    /// Hertzian contact: k = k_ref·((F + F_pre)/(F_ref + F_pre))^e per bearing.
    Hertz,
}

impl Named for BearingLaw {
    const NAMES: &'static [(&'static str, Self)] = &[("linear", BearingLaw::Linear), ("hertz", BearingLaw::Hertz)];
}

/// Bodies of a stage that sit in a bearing, in the order of [`BearingParams::exponent`].
pub const BEARING_BODIES: [&str; 4] = ["carrier", "ring", "sun", "planet"];

/// The bearing law of the bench and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingParams {
    pub law: BearingLaw,
    /// F_pre, N (> 0 with the Hertz law).
    pub preload: f64,
    /// T_ref: the arm torque at which the given stiffnesses hold, N·m (> 0 with the Hertz law).
    pub reference_load: f64,
    /// Hertz exponent e per stage (R, T) and body (carrier, ring, sun, planet), in [0, 1].
    pub exponent: [[f64; 4]; 2],
}

impl BearingParams {
    /// Linear bearings, with the Hertz defaults ready: F_pre = 100 N, T_ref = 200 N·m, ball bearings (e = 1/3)
    /// everywhere except the test ring, whose flange is bolted to the housing (e = 0).
    pub fn paper() -> Self {
        let ball = 1.0 / 3.0;
        BearingParams {
            law: BearingLaw::Linear,
            preload: 100.0,
            reference_load: 200.0,
            exponent: [[ball; 4], [ball, 0.0, ball, ball]],
        }
    }

    pub(crate) fn slots<'a>(&'a mut self, stages: &[&str; 2], out: &mut Vec<(String, Slot<'a>)>) {
        let BearingParams {
            law,
            preload,
            reference_load,
            exponent,
        } = self;
        out.push(("bearings".into(), Slot::Choice(law)));
        out.push(("bearing_preload".into(), Slot::Real(preload)));
        out.push(("bearing_reference_load".into(), Slot::Real(reference_load)));
        for (row, stage) in exponent.iter_mut().zip(stages) {
            for (e, body) in row.iter_mut().zip(BEARING_BODIES) {
                out.push((format!("{stage}.{body}.hertz_exponent"), Slot::Real(e)));
            }
        }
    }

    pub(crate) fn validate(&self, stages: &[&str; 2]) -> Result<()> {
        for (row, stage) in self.exponent.iter().zip(stages) {
            for (e, body) in row.iter().zip(BEARING_BODIES) {
                if !(e.is_finite() && (0.0..=1.0).contains(e)) {
                    return Err(Error::arg(
                        format!("{stage}.{body}.hertz_exponent"),
                        format!("must be in [0, 1] (1/3 ball, about 0.1 roller, 0 linear), got {e}"),
                    ));
                }
            }
        }
        check::non_negative("bearing_preload", self.preload)?;
        check::non_negative("bearing_reference_load", self.reference_load)?;
        if self.law == BearingLaw::Hertz {
            check::positive("bearing_preload", self.preload)?;
            check::positive("bearing_reference_load", self.reference_load)?;
        }
        Ok(())
    }
}

/// One bearing's static radial load and the stiffness scale it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingLoad {
    /// The body in the bearing, e.g. "R.sun", "T.planet2".
    pub body: String,
    /// Index of its spring in the assembly.
    pub(crate) spring: usize,
    /// Hertz exponent e.
    pub exponent: f64,
    /// F_ref: radial force under the reference torque, N.
    pub reference_force: f64,
    /// F: radial force under the bench's torque, N.
    pub force: f64,
    /// k/k_ref = ((F + F_pre)/(F_ref + F_pre))^e.
    pub scale: f64,
}

impl BearingLoad {
    /// r = (F + F_pre)/(F_ref + F_pre), the load ratio the stiffness scale is a power of.
    pub fn ratio(&self, preload: f64) -> f64 {
        (self.force + preload) / (self.reference_force + preload)
    }
}

/// At most this many passes of statics and stiffness update.
const MAX_PASSES: usize = 50;
/// Converged when no stiffness scale changes by more than this (relative) in a pass. Not tighter: with soft
/// supports the static solution's round-off alone moves the scales by ~1e-11 from pass to pass, and 1e-10 of a
/// stiffness is ~5e-11 of a frequency.
const TOLERANCE: f64 = 1e-10;

/// F = T on θz of the reaction ring (stage 0), as `Bench::load_vector` builds it.
fn torque_vector(s: &Assembly, torque: f64) -> DVector<f64> {
    let mut f = DVector::zeros(s.n_dof());
    f[6 * (s.stages[0].first_body + RING) + 5] = torque;
    f
}

/// Radial force magnitude of every bearing in the static deflection under `torque`.
fn radial_forces(s: &Assembly, torque: f64) -> Result<Vec<f64>> {
    let rigid = modes::rigid_modes(s, modes::ModalOptions::default().rigid_below_hz)?;
    let q = statics::deflection(s, &torque_vector(s, torque), &rigid)?;
    Ok(s.bearings
        .iter()
        .map(|b| {
            let f = s.springs[b.spring].local_force(q.as_slice());
            f[0].hypot(f[1])
        })
        .collect())
}

/// Apply the Hertz law to the bearings of `s` (assembled at k_ref) under `torque`: alternate the static solution
/// and the stiffness update until no scale changes by more than [`TOLERANCE`]. A symmetric bench converges in
/// the second pass, its bearing loads being set by equilibrium; no convergence in [`MAX_PASSES`] is an error.
pub(crate) fn apply_hertz(s: &mut Assembly, p: &BearingParams, torque: f64) -> Result<Vec<BearingLoad>> {
    let k_ref: Vec<[f64; 6]> = s.bearings.iter().map(|b| s.springs[b.spring].k).collect();
    let reference = radial_forces(s, p.reference_load)?;
    let mut loads: Vec<BearingLoad> = s
        .bearings
        .iter()
        .zip(&reference)
        .map(|(b, &f_ref)| BearingLoad {
            body: b.body.clone(),
            spring: b.spring,
            exponent: p.exponent[b.stage][b.kind],
            reference_force: f_ref,
            force: f_ref,
            scale: 1.0,
        })
        .collect();
    let mut change = f64::INFINITY;
    for _ in 0..MAX_PASSES {
        let forces = radial_forces(s, torque)?;
        change = 0.0;
        for ((load, f), k) in loads.iter_mut().zip(forces).zip(&k_ref) {
            load.force = f;
            let scale = load.ratio(p.preload).powf(load.exponent);
            change = change.max((scale / load.scale - 1.0).abs());
            load.scale = scale;
            let spring = &mut s.springs[load.spring];
            spring.k[0] = k[0] * scale;
            spring.k[1] = k[1] * scale;
        }
        if change <= TOLERANCE {
            return Ok(loads);
        }
    }
    Err(Error::numerical(format!(
        "bearings: the Hertzian stiffness did not converge with the statics in {MAX_PASSES} passes (last relative \
         change {change:.2e})"
    )))
}
