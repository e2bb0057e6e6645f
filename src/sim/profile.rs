//! Speed profiles of the input shaft and its angle, integrated exactly.
//!
//! A profile is piecewise linear in rpm between knots (t_i, rpm_i) and held at its end values outside them,
//! so the angle θ(t) = ∫₀ᵗ rpm/60 dt is piecewise quadratic and evaluated in closed form at any t: no
//! time-stepping, hence no drift. θ is in revolutions with θ(0) = 0.

use crate::error::{check, Error, Result};

/// Input-shaft speed vs time (rpm), with its exact angle (rev).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    t: Vec<f64>,
    rpm: Vec<f64>,
    /// θ at each knot, rev, with θ(0) = 0.
    theta: Vec<f64>,
}

impl SpeedProfile {
    /// Linear ramp from `start` to `end` rpm over [0, `duration`] s: a run-up, a run-down or, with
    /// `start == end`, constant speed.
    pub fn linear(start: f64, end: f64, duration: f64) -> Result<Self> {
        check::positive("duration", duration)?;
        for (name, v) in [("rpm", start), ("rpm", end)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::arg(name, format!("speeds must be finite and >= 0 rpm, got {v}")));
            }
        }
        Self::build(vec![0.0, duration], vec![start, end])
    }

    /// Constant speed `rpm`.
    pub fn constant(rpm: f64) -> Result<Self> {
        if !(rpm.is_finite() && rpm >= 0.0) {
            return Err(Error::arg("rpm", format!("must be finite and >= 0 rpm, got {rpm}")));
        }
        Self::build(vec![0.0, 1.0], vec![rpm, rpm])
    }

    /// A user profile through the samples (`t` s, strictly increasing; `rpm` ≥ 0), linear between them.
    pub fn from_samples(t: &[f64], rpm: &[f64]) -> Result<Self> {
        if t.len() != rpm.len() {
            return Err(Error::arg(
                "speed",
                format!("t has {} samples but rpm has {}", t.len(), rpm.len()),
            ));
        }
        if t.len() < 2 {
            return Err(Error::arg(
                "speed",
                format!("needs at least 2 (t, rpm) samples, got {}", t.len()),
            ));
        }
        check::strictly_increasing("speed", t).map_err(|e| match e {
            Error::InvalidArgument { reason, .. } => Error::arg("speed", format!("time {reason}")),
            other => other,
        })?;
        check::all_finite("speed", rpm)?;
        if let Some(i) = rpm.iter().position(|&v| v < 0.0) {
            return Err(Error::arg(
                "speed",
                format!("rpm must be >= 0; sample {i} is {} rpm", rpm[i]),
            ));
        }
        Self::build(t.to_vec(), rpm.to_vec())
    }

    fn build(t: Vec<f64>, rpm: Vec<f64>) -> Result<Self> {
        let mut theta = vec![0.0; t.len()];
        for i in 1..t.len() {
            theta[i] = theta[i - 1] + 0.5 * (rpm[i - 1] + rpm[i]) * (t[i] - t[i - 1]) / 60.0;
        }
        let mut p = SpeedProfile { t, rpm, theta };
        let theta0 = p.angle(0.0);
        p.theta.iter_mut().for_each(|v| *v -= theta0);
        Ok(p)
    }

    /// The profile must define the run [0, `duration`] without extrapolation.
    pub fn check_covers(&self, duration: f64) -> Result<()> {
        let (first, last) = (self.t[0], *self.t.last().expect("at least 2 knots"));
        if first > 0.0 || last < duration {
            return Err(Error::arg(
                "speed",
                format!("covers [{first}, {last}] s but the run needs [0, {duration}] s (duration = {duration} s)"),
            ));
        }
        Ok(())
    }

    /// Index of the segment [t_i, t_{i+1}) holding `t`, clamped to the first and last segments.
    fn segment(&self, t: f64) -> usize {
        let i = self.t.partition_point(|&ti| ti <= t);
        i.saturating_sub(1).min(self.t.len() - 2)
    }

    /// Speed at `t`, rpm.
    pub fn rpm(&self, t: f64) -> f64 {
        let i = self.segment(t);
        let tau = (t - self.t[i]).clamp(0.0, self.t[i + 1] - self.t[i]);
        self.rpm[i] + self.slope(i) * tau
    }

    /// Rate of change of the speed at `t`, rpm/s (0 outside the knots).
    pub fn acceleration(&self, t: f64) -> f64 {
        if t < self.t[0] || t >= *self.t.last().expect("at least 2 knots") {
            return 0.0;
        }
        self.slope(self.segment(t))
    }

    fn slope(&self, i: usize) -> f64 {
        (self.rpm[i + 1] - self.rpm[i]) / (self.t[i + 1] - self.t[i])
    }

    /// Shaft angle at `t`, rev (θ(0) = 0).
    pub fn angle(&self, t: f64) -> f64 {
        let last = self.t.len() - 1;
        if t <= self.t[0] {
            return self.theta[0] + self.rpm[0] * (t - self.t[0]) / 60.0;
        }
        if t >= self.t[last] {
            return self.theta[last] + self.rpm[last] * (t - self.t[last]) / 60.0;
        }
        let i = self.segment(t);
        let tau = t - self.t[i];
        self.theta[i] + (self.rpm[i] + 0.5 * self.slope(i) * tau) * tau / 60.0
    }

    /// Highest speed over [0, `duration`], rpm (a piecewise-linear profile peaks at a knot or an end).
    pub fn max_rpm(&self, duration: f64) -> f64 {
        let inside = self
            .t
            .iter()
            .zip(&self.rpm)
            .filter(|(t, _)| **t > 0.0 && **t < duration)
            .map(|(_, r)| *r);
        inside.chain([self.rpm(0.0), self.rpm(duration)]).fold(0.0, f64::max)
    }

    /// The first time t ≥ 0 at which the angle reaches `target` rev (≥ 0), or `None` if it never does.
    /// Closed-form root of the quadratic on the segment that holds it, in the cancellation-free form.
    pub fn time_at_angle(&self, target: f64) -> Option<f64> {
        if target <= 0.0 {
            return (target == 0.0).then_some(0.0);
        }
        let last = self.t.len() - 1;
        // First knot at or past the target; the root lies in the segment before it.
        let k = self.theta.partition_point(|&th| th < target);
        // Outside the knots the speed is held: a linear angle (c < 0 before the first knot, τ < 0).
        let (t0, th0, r0, s) = if k > last {
            (self.t[last], self.theta[last], self.rpm[last], 0.0)
        } else if k == 0 {
            (self.t[0], self.theta[0], self.rpm[0], 0.0)
        } else {
            (self.t[k - 1], self.theta[k - 1], self.rpm[k - 1], self.slope(k - 1))
        };
        let c = 60.0 * (target - th0); // ½ s τ² + r0 τ = c
        let disc = r0 * r0 + 2.0 * s * c;
        let den = r0 + disc.max(0.0).sqrt();
        if den <= 0.0 {
            return None; // standing still after the last knot
        }
        Some(t0 + 2.0 * c / den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_up_angle_and_speed_are_the_closed_form() {
        // 0 → 1000 rpm in 10 s: θ = ½ (1000/60/10) t² rev.
        let p = SpeedProfile::linear(0.0, 1000.0, 10.0).unwrap();
        for &t in &[0.0, 0.1, 3.7, 9.99, 10.0] {
            assert!((p.angle(t) - 0.5 * 1000.0 / 600.0 * t * t).abs() < 1e-12);
            assert!((p.rpm(t) - 100.0 * t).abs() < 1e-12);
        }
        // Held constant after the end.
        assert!((p.angle(11.0) - (p.angle(10.0) + 1000.0 / 60.0)).abs() < 1e-12);
        assert_eq!(p.max_rpm(10.0), 1000.0);
    }

    #[test]
    fn time_at_angle_inverts_the_angle_to_round_off() {
        let p = SpeedProfile::from_samples(&[0.0, 1.0, 2.5, 4.0], &[0.0, 600.0, 600.0, 100.0]).unwrap();
        for k in 1..200 {
            let target = k as f64 * 0.25;
            match p.time_at_angle(target) {
                Some(t) => assert!((p.angle(t) - target).abs() < 1e-12, "{k}: {}", p.angle(t) - target),
                None => panic!("angle {target} is reached"),
            }
        }
        // A run-up from rest: t_k = sqrt(2 k / a) with a in rev/s².
        let r = SpeedProfile::linear(0.0, 1000.0, 10.0).unwrap();
        let a = 1000.0 / 60.0 / 10.0;
        for k in 1..50 {
            let t = r.time_at_angle(k as f64).unwrap();
            assert!((t - (2.0 * k as f64 / a).sqrt()).abs() < 1e-13);
        }
        assert_eq!(SpeedProfile::constant(0.0).unwrap().time_at_angle(1.0), None);
    }

    #[test]
    fn bad_profiles_name_their_argument() {
        let e = SpeedProfile::from_samples(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("speed:") && e.contains("increasing"), "{e}");
        let e = SpeedProfile::from_samples(&[0.0, 1.0], &[0.0, -5.0])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("speed:") && e.contains("-5"), "{e}");
        assert!(SpeedProfile::linear(0.0, -1.0, 10.0)
            .unwrap_err()
            .to_string()
            .starts_with("rpm:"));
        assert!(SpeedProfile::linear(0.0, 1.0, 0.0)
            .unwrap_err()
            .to_string()
            .starts_with("duration:"));
        assert!(SpeedProfile::linear(0.0, 1.0, -2.0)
            .unwrap_err()
            .to_string()
            .starts_with("duration:"));
        let p = SpeedProfile::from_samples(&[0.0, 5.0], &[0.0, 1.0]).unwrap();
        assert!(p.check_covers(6.0).unwrap_err().to_string().starts_with("speed:"));
    }
}
