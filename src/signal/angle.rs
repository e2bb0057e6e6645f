//! The shaft-angle model: a cubic spline t(θ) pinned at the pulses (θ in revolutions of the reference shaft,
//! pulse k at θ = k/ppr, θ = 0 at the first accepted pulse). Computed order tracking needs t at uniform θ, so
//! no inversion is needed there; speed is rpm = 60 / t′(θ). The model is valid from the first to the last
//! pulse and is never extrapolated. The angle is never obtained by integrating a smoothed speed (that drifts:
//! a tenth of a revolution over a run-up, tens of degrees of order phase).

use crate::error::{check, Error, Result};
use crate::signal::edge_phase::correct_edge_phase;
use crate::signal::spline::CubicSpline;
use crate::signal::tacho::{pulses_from_tacho, CleaningReport, Edge};

/// The record a tacho-derived angle belongs to: signals analysed with it must have this length and rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    pub n_samples: usize,
    pub fs: f64,
}

/// Shaft angle as a function of time, and its inverse.
#[derive(Debug, Clone)]
pub struct ShaftAngle {
    spline: CubicSpline,
    /// t at the knots (the spline's own values; equal to the pulse times unless smoothed).
    knot_t: Vec<f64>,
    /// Pulse times after cleaning and delay removal, s (the knot times for a model built from a speed).
    pulse_times: Vec<f64>,
    /// θ = 0 is a pulse (tacho, encoder), not an arbitrary start.
    zero_known: bool,
    record: Option<Record>,
    report: Option<CleaningReport>,
}

/// Options of [`ShaftAngle::from_tacho`].
#[derive(Debug, Clone, Copy)]
pub struct TachoOptions {
    pub ppr: i64,
    pub levels: Option<(f64, f64)>,
    pub edge: Edge,
    /// Tacho delay, s: the pulse is recorded this long after the shaft passes its angle.
    pub delay: f64,
    /// Rms pulse-timing jitter to smooth away, s (None: interpolate the pulses).
    pub smoothing: Option<f64>,
    /// Correct the edge times for their interpolation error (see [`edge_phase`](super::edge_phase)).
    pub edge_correction: bool,
}

impl ShaftAngle {
    /// From a tacho pulse signal sampled at `fs` (edges, cleaning, spline).
    pub fn from_tacho(tacho: &[f64], fs: f64, opt: TachoOptions) -> Result<Self> {
        check_ppr(opt.ppr)?;
        check::finite("delay", opt.delay)?;
        let mut pulses = pulses_from_tacho(tacho, fs, opt.levels, opt.edge)?;
        if opt.edge_correction {
            pulses.report.edge_correction = correct_edge_phase(&mut pulses.times, &pulses.index, fs);
        }
        let theta: Vec<f64> = pulses.index.iter().map(|&k| k as f64 / opt.ppr as f64).collect();
        let times: Vec<f64> = pulses.times.iter().map(|t| t - opt.delay).collect();
        let mut angle = Self::from_knots(&theta, &times, opt.smoothing, "tacho")?;
        angle.record = Some(Record {
            n_samples: tacho.len(),
            fs,
        });
        angle.report = Some(pulses.report);
        Ok(angle)
    }

    /// From known pulse times (an encoder, or pulses cleaned elsewhere): pulse k at angle k/ppr.
    pub fn from_pulse_times(times: &[f64], ppr: i64, smoothing: Option<f64>) -> Result<Self> {
        check_ppr(ppr)?;
        if times.len() < 3 {
            return Err(Error::arg(
                "times",
                format!("has {} pulse time(s); the angle model needs at least 3", times.len()),
            ));
        }
        check::strictly_increasing("times", times)?;
        let theta: Vec<f64> = (0..times.len()).map(|k| k as f64 / ppr as f64).collect();
        Self::from_knots(&theta, times, smoothing, "times")
    }

    /// From a known speed rpm(t) (> 0) at times t: θ(t) is the exact integral of the not-a-knot cubic spline
    /// of rpm/60, θ = 0 at t[0]; the angle model is the cubic Hermite interpolant of t(θ) at those points with
    /// the known slopes t′(θ) = 60/rpm, so the speed is exact at every given time.
    pub fn from_rpm(t: &[f64], rpm: &[f64]) -> Result<Self> {
        if t.len() != rpm.len() {
            return Err(Error::arg(
                "rpm",
                format!("has {} values for {} times", rpm.len(), t.len()),
            ));
        }
        if t.len() < 3 {
            return Err(Error::arg("t", format!("needs at least 3 samples, got {}", t.len())));
        }
        check::strictly_increasing("t", t)?;
        check::all_finite("rpm", rpm)?;
        if let Some(i) = rpm.iter().position(|&r| r <= 0.0) {
            return Err(Error::arg(
                "rpm",
                format!("must be > 0 (the angle must advance), got {} at index {i}", rpm[i]),
            ));
        }
        let rev_s: Vec<f64> = rpm.iter().map(|r| r / 60.0).collect();
        let speed = CubicSpline::interpolate(t, &rev_s)?;
        let (min_speed, at) = speed.min_value();
        if min_speed <= 0.0 {
            return Err(Error::arg(
                "rpm",
                format!(
                    "its spline interpolant dips to {:.3e} rpm near t = {at} s; sample it more densely",
                    60.0 * min_speed
                ),
            ));
        }
        let theta = speed.integral_at_knots();
        if theta.iter().any(|v| !v.is_finite()) {
            return Err(Error::arg(
                "t",
                "the angle ∫ rpm dt over these times is not finite in f64 (time steps at the limits of floating point)",
            ));
        }
        let slopes: Vec<f64> = rev_s.iter().map(|r| 1.0 / r).collect();
        Self::from_spline(CubicSpline::hermite(&theta, t, &slopes)?, t, false, "rpm")
    }

    /// The same model, tied to a record of `n_samples` at `fs` (signals analysed with it must match).
    pub(crate) fn with_record(mut self, n_samples: usize, fs: f64) -> Self {
        self.record = Some(Record { n_samples, fs });
        self
    }

    /// Through knots (θ_k [rev], t_k [s]), θ strictly increasing, that are no pulses (the zero is arbitrary).
    pub(crate) fn from_angle_knots(theta: &[f64], times: &[f64]) -> Result<Self> {
        let mut angle = Self::from_knots(theta, times, None, "times")?;
        angle.zero_known = false;
        Ok(angle)
    }

    fn from_knots(theta: &[f64], times: &[f64], smoothing: Option<f64>, name: &str) -> Result<Self> {
        let spline = match smoothing {
            None => CubicSpline::interpolate(theta, times)?,
            Some(s) => CubicSpline::smoothing(theta, times, s)?,
        };
        Self::from_spline(spline, times, true, name)
    }

    /// The model t(θ) of `spline`, or an error naming `name` (the argument the knots came from) if it runs
    /// backwards or is not finite in f64; `zero_known` says whether θ = 0 is a pulse.
    fn from_spline(spline: CubicSpline, times: &[f64], zero_known: bool, name: &str) -> Result<Self> {
        let (dmin, at) = spline.min_derivative();
        if dmin.is_nan() || dmin <= 0.0 {
            return Err(Error::arg(
                name,
                format!("the angle model runs backwards near θ = {at:.3} rev (t′(θ) = {dmin:.3e} s/rev): pulses are inconsistent"),
            ));
        }
        let knot_t = spline.knot_values();
        if !dmin.is_finite() || knot_t.iter().any(|v| !v.is_finite()) {
            return Err(Error::arg(
                name,
                format!("the angle model is not finite in f64 (t′(θ) reaches {dmin:.3e} s/rev): speeds at the limits of floating point"),
            ));
        }
        Ok(ShaftAngle {
            spline,
            knot_t,
            pulse_times: times.to_vec(),
            zero_known,
            record: None,
            report: None,
        })
    }

    /// Time span (first pulse, last pulse), s.
    pub fn span(&self) -> (f64, f64) {
        (self.knot_t[0], self.knot_t[self.knot_t.len() - 1])
    }

    /// The highest speed of the model over its span, rev/s: 1 / min t′(θ), exact for the cubic pieces.
    pub fn top_speed(&self) -> f64 {
        1.0 / self.spline.min_derivative().0
    }

    /// Angle span, rev.
    pub fn revolutions(&self) -> (f64, f64) {
        self.spline.domain()
    }

    /// The record this angle was derived from (tacho only).
    pub fn record(&self) -> Option<Record> {
        self.record
    }

    /// Cleaning report (tacho only).
    pub fn report(&self) -> Option<&CleaningReport> {
        self.report.as_ref()
    }

    /// Whether θ = 0 is a physical mark (a tacho or encoder pulse). Models built from a speed (a trace, a ridge)
    /// start at θ = 0 at an arbitrary time: phases are then relative, the same offset for every channel.
    pub fn zero_known(&self) -> bool {
        self.zero_known
    }

    /// Pulse times used as knots, s (the knot times when the knots are no pulses).
    pub fn pulse_times(&self) -> &[f64] {
        &self.pulse_times
    }

    /// Pulse angles used as knots, rev.
    pub fn pulse_angles(&self) -> &[f64] {
        self.spline.knots()
    }

    /// t(θ) and t′(θ) (s, s/rev) for angles in any order; `name` is used in the out-of-span error.
    pub fn time_at(&self, theta: &[f64], name: &str) -> Result<(Vec<f64>, Vec<f64>)> {
        within(name, theta, self.revolutions(), "rev")?;
        let mut hint = 0;
        Ok(theta
            .iter()
            .map(|&v| {
                hint = self.spline.segment(v, hint);
                self.spline.eval_in(hint, v)
            })
            .unzip())
    }

    /// θ(t) and θ′(t) (rev, rev/s) for times in any order; `name` is used in the out-of-span error.
    pub fn angle_at(&self, t: &[f64], name: &str) -> Result<(Vec<f64>, Vec<f64>)> {
        within(name, t, self.span(), "s")?;
        let mut hint = 0;
        Ok(t.iter()
            .map(|&v| {
                let (th, seg) = self.spline.inverse(v, &self.knot_t, hint);
                hint = seg;
                (th, 1.0 / self.spline.eval_in(seg, th).1)
            })
            .unzip())
    }

    /// θ(t) and θ′(t) at the samples n0..n1 of a record at `fs` (all inside the span; n in increasing order).
    /// Each root starts from the previous one advanced by θ′/fs, so Newton needs one or two steps.
    pub fn angle_at_samples(&self, fs: f64, n0: usize, n1: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut theta, mut speed) = (Vec::with_capacity(n1 - n0), Vec::with_capacity(n1 - n0));
        let mut seg = 0;
        let mut prev: Option<(f64, f64)> = None;
        for n in n0..n1 {
            let t = n as f64 / fs;
            let near = prev.and_then(|(th, w)| {
                let guess = th + w / fs;
                if guess > self.spline.knots()[seg + 1] && seg + 2 < self.spline.knots().len() {
                    seg += 1;
                }
                self.spline.inverse_near(t, guess, seg)
            });
            let th = match near {
                Some(th) => th,
                None => {
                    let (th, s) = self.spline.inverse(t, &self.knot_t, seg);
                    seg = s;
                    th
                }
            };
            let w = 1.0 / self.spline.eval_in(seg, th).1;
            theta.push(th);
            speed.push(w);
            prev = Some((th, w));
        }
        (theta, speed)
    }

    /// Sample indices [n0, n1) of a record at `fs` whose times lie inside the span.
    pub fn samples_in_span(&self, fs: f64, n_samples: usize) -> (usize, usize) {
        let (a, b) = self.span();
        let n0 = (a * fs).ceil().max(0.0) as usize;
        let n1 = ((b * fs).floor() + 1.0).clamp(0.0, n_samples as f64) as usize;
        (n0.min(n1), n1)
    }

    /// Check that a signal of `n` samples at `fs` belongs with this angle (same record for a tacho angle; some
    /// overlap with the span in any case).
    pub fn check_signal(&self, n: usize, fs: f64) -> Result<()> {
        if let Some(r) = self.record {
            if r.n_samples != n {
                return Err(Error::arg(
                    "x",
                    format!(
                        "has {n} samples but the record that made `angle` (its tacho, speed trace or vibration) has {}",
                        r.n_samples
                    ),
                ));
            }
            if (r.fs - fs).abs() > 1e-9 * r.fs {
                return Err(Error::arg(
                    "fs",
                    format!(
                        "{fs} Hz differs from the sampling rate {} Hz of the record that made `angle`",
                        r.fs
                    ),
                ));
            }
        }
        let (n0, n1) = self.samples_in_span(fs, n);
        if n1 < n0 + 2 {
            let (a, b) = self.span();
            return Err(Error::arg(
                "x",
                format!("its {n} samples at {fs} Hz do not overlap the angle span [{a}, {b}] s"),
            ));
        }
        Ok(())
    }
}

/// Every value finite and inside [a, b] (the model is never extrapolated).
fn within(name: &str, values: &[f64], (a, b): (f64, f64), unit: &str) -> Result<()> {
    check::all_finite(name, values)?;
    match values.iter().find(|&&v| v < a || v > b) {
        Some(v) => Err(Error::arg(
            name,
            format!("{v} {unit} is outside the angle model's span [{a}, {b}] {unit} (it is never extrapolated)"),
        )),
        None => Ok(()),
    }
}

fn check_ppr(ppr: i64) -> Result<()> {
    if ppr <= 0 {
        return Err(Error::arg(
            "ppr",
            format!("pulses per revolution must be >= 1, got {ppr}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_rpm_integrates_a_linear_ramp_exactly() {
        // rpm = 600 + 120 t: θ = 10 t + t² rev, speed = 10 + 2t rev/s.
        let t: Vec<f64> = (0..=50).map(|i| i as f64 * 0.1).collect();
        let rpm: Vec<f64> = t.iter().map(|v| 600.0 + 120.0 * v).collect();
        let a = ShaftAngle::from_rpm(&t, &rpm).unwrap();
        let q = [0.05, 1.234, 4.9];
        let (th, w) = a.angle_at(&q, "t").unwrap();
        for ((&tq, th), w) in q.iter().zip(th).zip(w) {
            assert!((th - (10.0 * tq + tq * tq)).abs() < 1e-6, "{th}");
            assert!((w - (10.0 + 2.0 * tq)).abs() < 1e-5, "{w}");
        }
        let (tt, _) = a.time_at(&[3.0], "theta").unwrap();
        assert!((tt[0] - (-5.0 + (25.0f64 + 3.0).sqrt())).abs() < 1e-6);
        assert!(a.angle_at(&[5.5], "t").unwrap_err().to_string().starts_with("t:"));
        assert!(ShaftAngle::from_rpm(&t, &vec![-1.0; t.len()])
            .unwrap_err()
            .to_string()
            .starts_with("rpm:"));
    }

    #[test]
    fn ppr_must_be_positive() {
        let e = ShaftAngle::from_pulse_times(&[0.0, 1.0, 2.0], 0, None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("ppr:"), "{e}");
    }
}
