//! Virtual sensors: named outputs read from the state after every step, before decimation.
//!
//! A probe sees the step's time, the nominal kinematics of the input shaft and the state (q, q̇, q̈, k), and
//! returns one number. Linear probes are rows applied to q, q̇ or q̈; a mesh-force probe is k_j(t)·v_jᵀq.

use crate::error::{Error, Result};
use crate::named::Named;
use std::fmt::Debug;

/// The nominal orientation of the rotating frame the coordinates are written in (the carrier's for a
/// planetary model; at rest for a fixed one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Angle θ, rad, with its cosine and sine.
    pub angle: f64,
    pub cos: f64,
    pub sin: f64,
    /// Ω = θ̇, rad/s, and Ω̇, rad/s².
    pub rate: f64,
    pub acceleration: f64,
}

/// What a probe may read at one instant.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'a> {
    /// Time, s.
    pub t: f64,
    /// Input-shaft angle, rev.
    pub angle: f64,
    /// Input-shaft speed, rev/s.
    pub speed: f64,
    /// Input-shaft angular acceleration, rev/s².
    pub acceleration: f64,
    pub frame: Frame,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    /// Mesh stiffness used by the step, N/m.
    pub k: &'a [f64],
}

/// A virtual sensor.
pub trait Probe: Send + Sync + Debug {
    fn read(&self, s: &StepView) -> f64;
}

/// Which state vector a linear probe reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Displacement,
    Velocity,
    Acceleration,
}

impl Named for Source {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("displacement", Source::Displacement),
        ("velocity", Source::Velocity),
        ("acceleration", Source::Acceleration),
    ];
}

impl Source {
    /// The unit of this quantity of a coordinate in m: m, m/s or m/s^2.
    pub fn metre_unit(self) -> &'static str {
        match self {
            Source::Displacement => "m",
            Source::Velocity => "m/s",
            Source::Acceleration => "m/s^2",
        }
    }

    fn of<'a>(self, s: &StepView<'a>) -> &'a [f64] {
        match self {
            Source::Displacement => s.q,
            Source::Velocity => s.qd,
            Source::Acceleration => s.qdd,
        }
    }
}

/// The nonzero entries (index, weight) of a dense row.
pub fn sparse(row: &[f64]) -> Vec<(usize, f64)> {
    row.iter()
        .enumerate()
        .filter(|(_, w)| **w != 0.0)
        .map(|(i, w)| (i, *w))
        .collect()
}

/// Σᵢ wᵢ zᵢ with z one of q, q̇, q̈.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    pub source: Source,
    pub terms: Vec<(usize, f64)>,
}

impl Probe for Linear {
    fn read(&self, s: &StepView) -> f64 {
        let z = self.source.of(s);
        self.terms.iter().map(|&(i, w)| w * z[i]).sum()
    }
}

/// Dynamic mesh force k_j(t)·v_jᵀq, N.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshForce {
    pub mesh: usize,
    /// The nonzero entries of v_j.
    pub terms: Vec<(usize, f64)>,
}

impl Probe for MeshForce {
    fn read(&self, s: &StepView) -> f64 {
        s.k[self.mesh] * self.terms.iter().map(|&(i, w)| w * s.q[i]).sum::<f64>()
    }
}

/// A named output with its unit.
#[derive(Debug)]
pub struct Channel {
    pub name: String,
    pub unit: String,
    pub probe: Box<dyn Probe>,
}

impl Channel {
    pub fn new(name: impl Into<String>, unit: impl Into<String>, probe: impl Probe + 'static) -> Self {
        Channel {
            name: name.into(),
            unit: unit.into(),
            probe: Box::new(probe),
        }
    }
}

/// Refuse duplicate channel names (the result is a name → signal mapping).
pub fn check_unique(channels: &[Channel]) -> Result<()> {
    for (i, c) in channels.iter().enumerate() {
        if channels[..i].iter().any(|d| d.name == c.name) {
            return Err(Error::arg(
                "outputs",
                format!("the output name {:?} appears twice", c.name),
            ));
        }
    }
    Ok(())
}
