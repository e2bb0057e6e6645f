//! A tachometer on the input shaft as a data recorder sees it: a zebra tape (or slotted disc) with `ppr`
//! stripes read by an LED/photodiode sensor. The output is `high` volts while a stripe passes and `low`
//! otherwise, with edges of finite rise time (raised-cosine ramps centred on the true edge instants, so the
//! mid-level crossing is exactly at the edge). Stripe k spans the shaft angles
//! [(k + phase)/ppr, (k + phase + duty)/ppr) rev; its rising edge is the pulse whose time is returned exactly.

use crate::error::{Error, Result};
use crate::sim::profile::SpeedProfile;
use std::f64::consts::PI;

/// The tape, sensor and recorder settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Tacho {
    /// Pulses (stripes) per revolution.
    pub ppr: usize,
    /// Fraction of each pitch covered by a stripe, in (0, 1).
    pub duty: f64,
    /// Angle of the first rising edge as a fraction of a pitch, in [0, 1).
    pub phase: f64,
    /// Duration of each edge ramp (0 → 100 %), s; 0 for ideal steps.
    pub rise_time: f64,
    /// Output levels, V.
    pub low: f64,
    pub high: f64,
}

/// The exact rising-edge instants and their shaft angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Pulses {
    /// s
    pub times: Vec<f64>,
    /// rev
    pub angles: Vec<f64>,
}

impl Tacho {
    /// Check the settings (names as in Python: `tacho_ppr`, `tacho_duty`, ...).
    pub fn new(ppr: usize, duty: f64, phase: f64, rise_time: f64, low: f64, high: f64) -> Result<Self> {
        if ppr == 0 {
            return Err(Error::arg("tacho_ppr", "must be >= 1 pulse per revolution"));
        }
        if !(duty.is_finite() && duty > 0.0 && duty < 1.0) {
            return Err(Error::arg("tacho_duty", format!("must be in (0, 1), got {duty}")));
        }
        if !(phase.is_finite() && (0.0..1.0).contains(&phase)) {
            return Err(Error::arg(
                "tacho_phase",
                format!("must be in [0, 1) of a pitch, got {phase}"),
            ));
        }
        if !(rise_time.is_finite() && rise_time >= 0.0) {
            return Err(Error::arg(
                "tacho_rise_time",
                format!("must be finite and >= 0 s, got {rise_time}"),
            ));
        }
        if !(low.is_finite() && high.is_finite() && high != low) {
            return Err(Error::arg(
                "tacho_levels",
                format!("must be two different finite voltages, got ({low}, {high})"),
            ));
        }
        Ok(Tacho {
            ppr,
            duty,
            phase,
            rise_time,
            low,
            high,
        })
    }

    /// Every rising edge in [0, `t_end`], with its angle.
    pub fn pulses(&self, profile: &SpeedProfile, t_end: f64) -> Pulses {
        let (times, angles) = self.edges(profile, t_end, 0.0).into_iter().unzip();
        Pulses { times, angles }
    }

    /// Edge instants and angles in [0, `t_end`] at offset `shift` (fraction of a pitch) from the rising edges.
    fn edges(&self, profile: &SpeedProfile, t_end: f64, shift: f64) -> Vec<(f64, f64)> {
        let pitch = 1.0 / self.ppr as f64;
        let mut out = Vec::new();
        // k = −1 reaches θ ≥ 0 only for edges shifted past a whole pitch.
        for k in -1_i64.. {
            let angle = (k as f64 + self.phase + shift) * pitch;
            if angle < 0.0 {
                continue;
            }
            match profile.time_at_angle(angle) {
                Some(t) if t <= t_end => out.push((t, angle)),
                _ => break,
            }
        }
        out
    }

    /// The analogue signal at times m / `fs` for m = 0..`n`, V. Refuses a rise time too long for the
    /// shortest stripe or gap of the run (the ramps of two edges would overlap).
    pub fn signal(&self, profile: &SpeedProfile, fs: f64, n: usize) -> Result<Vec<f64>> {
        let t_end = (n as f64 - 1.0) / fs;
        // Every stripe is shorter than the run: a longer ramp cannot fit (and must not drive the edge count).
        if self.rise_time > 0.0 && self.rise_time >= t_end {
            return Err(Error::arg(
                "tacho_rise_time",
                format!(
                    "{} s is not shorter than the run ({t_end} s): the ramps of two edges would overlap",
                    self.rise_time
                ),
            ));
        }
        let horizon = t_end + self.rise_time;
        let rising = self.edges(profile, horizon, 0.0);
        let falling = self.edges(profile, horizon, self.duty);
        let mut edges: Vec<(f64, bool)> = rising
            .iter()
            .map(|e| (e.0, true))
            .chain(falling.iter().map(|e| (e.0, false)))
            .collect();
        edges.sort_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(w) = edges.windows(2).find(|w| w[1].0 - w[0].0 < self.rise_time) {
            return Err(Error::arg(
                "tacho_rise_time",
                format!(
                    "{} s is longer than the shortest stripe or gap of this run ({} s at t = {} s); lower it or tacho_ppr",
                    self.rise_time,
                    w[1].0 - w[0].0,
                    w[0].0
                ),
            ));
        }
        // On a stripe at θ = 0? (position within the pitch, measured from a rising edge)
        let u = (-self.phase).rem_euclid(1.0);
        let mut state = u < self.duty;
        let mut out = Vec::with_capacity(n);
        let mut next = 0;
        let half = 0.5 * self.rise_time;
        for m in 0..n {
            let t = m as f64 / fs;
            // Edges whose ramps are over by t fix the level.
            while next < edges.len() && edges[next].0 + half <= t {
                state = edges[next].1;
                next += 1;
            }
            let mut level = if state { 1.0 } else { 0.0 };
            if next < edges.len() && edges[next].0 - half < t && half > 0.0 {
                // Inside a ramp: raised cosine from the old level to the new one.
                let s = (t - (edges[next].0 - half)) / self.rise_time;
                let rise = 0.5 * (1.0 - (PI * s).cos());
                level = if edges[next].1 { rise } else { 1.0 - rise };
            }
            out.push(self.low + (self.high - self.low) * level);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulse_times_are_exact_on_a_run_up() {
        // 0 → 1000 rpm in 10 s, 4 ppr, first edge a quarter pitch in: θ_k = (k + ¼)/4 = ½ a t² with a in rev/s².
        let p = SpeedProfile::linear(0.0, 1000.0, 10.0).unwrap();
        let tacho = Tacho::new(4, 0.5, 0.25, 1e-4, 0.0, 5.0).unwrap();
        let pulses = tacho.pulses(&p, 10.0);
        let a: f64 = 1000.0 / 60.0 / 10.0;
        let revs = 0.5 * a * 100.0;
        assert_eq!(pulses.times.len(), (revs * 4.0 - 0.25).floor() as usize + 1);
        for (k, (t, th)) in pulses.times.iter().zip(&pulses.angles).enumerate() {
            assert!((th - (k as f64 + 0.25) / 4.0).abs() < 1e-15);
            assert!((t - (2.0 * th / a).sqrt()).abs() < 1e-12, "pulse {k}");
        }
    }

    #[test]
    fn signal_crosses_mid_level_at_the_edges() {
        let p = SpeedProfile::constant(600.0).unwrap(); // 10 rev/s
        let fs = 10_000.0;
        let tacho = Tacho::new(1, 0.5, 0.25, 3e-4, 0.0, 5.0).unwrap();
        let x = tacho.signal(&p, fs, 5000).unwrap();
        assert_eq!(x[0], 0.0, "off the stripe at θ = 0 with phase ¼");
        let pulses = tacho.pulses(&p, 0.5);
        for &t in &pulses.times {
            // Linear interpolation of the 2.5 V crossing in the sample interval that holds it.
            let i0 = (t * fs).floor() as usize;
            let i = (i0 - 1..=i0)
                .find(|&i| x[i] < 2.5 && x[i + 1] >= 2.5)
                .expect("a rising crossing next to the edge");
            let (a, b) = (x[i] - 2.5, x[i + 1] - 2.5);
            let tc = (i as f64 + a / (a - b)) / fs;
            assert!((tc - t).abs() < 2e-6, "{tc} vs {t}");
        }
        // Levels settle between edges.
        assert_eq!(x[(0.05 * fs) as usize], 5.0);
        assert_eq!(x[(0.01 * fs) as usize], 0.0);
    }

    #[test]
    fn too_slow_an_edge_is_refused() {
        let p = SpeedProfile::constant(6000.0).unwrap(); // 100 rev/s, 100 ppr: 50 µs stripes
        let tacho = Tacho::new(100, 0.5, 0.0, 1e-4, 0.0, 5.0).unwrap();
        let e = tacho.signal(&p, 100_000.0, 1000).unwrap_err().to_string();
        assert!(e.starts_with("tacho_rise_time:"), "{e}");
        assert!(Tacho::new(0, 0.5, 0.0, 0.0, 0.0, 5.0)
            .unwrap_err()
            .to_string()
            .starts_with("tacho_ppr:"));
        assert!(Tacho::new(1, 1.0, 0.0, 0.0, 0.0, 5.0)
            .unwrap_err()
            .to_string()
            .starts_with("tacho_duty:"));
    }
}
