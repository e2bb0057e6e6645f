//! Band-by-band refinement: the fallback of [`refine`] where the joint fit of all selected poles is rejected
//! (docs/algorithms.md §3.3).
//!
//! A joint fit of every selected pole fails as soon as one pole has nothing to fit (a spurious pole of the
//! selection, a mode the data barely hold): it wanders off to fit the model's misfit elsewhere and the whole
//! result is refused. Here the modes are refined in bands instead:
//!
//! 1. Bands: the modes by ascending frequency, chained while their intervals [f − K·h, f + K·h] overlap (h = |Re λ|/2π
//!    the half-power half-width, Hz; K = [`BAND_HALF_WIDTHS`]).
//! 2. Peeling: on every group of the data, the LSFD residues of the modes inside the group's span at the start
//!    poles; in a band's fit the other modes' terms A_r/(jω − λ_r) + B_r/(jω − λ_r*) are subtracted from the data
//!    (a group whose lines cannot resolve its modes, or whose terms exceed [`MAX_TERM`] × its largest |data| and so
//!    cancel each other, enters unpeeled). Without this the lower and
//!    upper residuals of a narrow band cannot follow the tails of strong neighbours, and that misfit, counted as
//!    noise, made σ 2–40 times the scatter (nine-mode accelerances, 1 % noise).
//! 3. Each band is refined by [`refine`] on the peeled lines of its interval (of the groups with at least
//!    [`LINES_PER_HALF_WIDTH`] lines per half-width of its narrowest mode), and again on the narrower interval
//!    K = [`CHECK_HALF_WIDTHS`]. A mode the selection missed inside or beside the band pulls its poles by an amount
//!    that depends on the interval, so the band is accepted only when both fits converge and every pole of the two
//!    agrees within [`AGREEMENT`]·|Re λ| + 3·σ_d, σ_d² = σ²_narrow − σ²_wide the variance of the difference of the two
//!    nested estimates (σ² = var Re λ + var Im λ). Measured on the closed-loop run-ups: accepted bands 0.001–0.05
//!    half-widths apart, a missed neighbour 0.13, a damping rise of 17 % at an isolated mode 0.09.
//!
//! Two rounds ([`PASSES`]): the second peels with the poles of the first, and a band refused in the second keeps
//! the start. The poles and σ of an accepted band are its wide fit's; the others keep the start (σ NaN).

use crate::error::Result;
use crate::modal::lsfd::{lsfd, Residues};
use crate::modal::refine::{check, refine, RefineGroup, RefineOptions};
use faer::c64;
use std::f64::consts::PI;

/// Half-widths on each side of a mode that its band spans.
pub const BAND_HALF_WIDTHS: f64 = 2.0;
/// Half-widths of the narrower interval of the check fit.
pub const CHECK_HALF_WIDTHS: f64 = 1.5;
/// Fewest lines per half-power half-width (of the band's narrowest mode) of a group that enters a band: the check
/// fit's interval is 0.5 half-widths shorter on each side, which must hold several lines (5 here) for the two fits
/// to differ where a neighbour pulls. A 3 s run-up (lines 6–10 Hz apart, h 34–50 Hz) has 4–8 and was refined to
/// ζ −42 % at 933 Hz (its pLSCF pole −8 %).
pub const LINES_PER_HALF_WIDTH: f64 = 10.0;
/// Rounds of peeling and fitting: the second peels with the first round's poles, so a band's fit no longer
/// carries the error of its neighbours' starting poles.
pub const PASSES: usize = 2;
/// Largest systematic difference of the two fits' poles, in units of |Re λ| (the half-width, rad/s).
pub const AGREEMENT: f64 = 0.05;

/// Largest term of a peeled mode, in units of its group's largest |data|.
pub const MAX_TERM: f64 = 2.0;

/// The poles after band-by-band refinement.
#[derive(Debug, Clone)]
pub struct BandRefined {
    /// Poles, rad/s: the band's fit where `refined`, else the start.
    pub poles: Vec<c64>,
    /// Whether each mode's band was accepted.
    pub refined: Vec<bool>,
    /// Standard deviation of each mode's frequency [Hz] and damping ratio (NaN where not `refined`).
    pub freq_std: Vec<f64>,
    pub damping_std: Vec<f64>,
    /// The bands: indices of `poles`, by ascending frequency.
    pub bands: Vec<Vec<usize>>,
}

/// Refine `poles` (rad/s, Im λ > 0) band by band on `groups` (see the module documentation).
pub fn refine_bands(groups: &[RefineGroup], poles: &[c64], opts: &RefineOptions) -> Result<BandRefined> {
    check(groups, poles, opts)?;
    let nm = poles.len();
    let bands = bands_of(poles, BAND_HALF_WIDTHS);
    let mut out = BandRefined {
        poles: poles.to_vec(),
        refined: vec![false; nm],
        freq_std: vec![f64::NAN; nm],
        damping_std: vec![f64::NAN; nm],
        bands: bands.clone(),
    };
    for _ in 0..PASSES {
        let current = out.poles.clone();
        let peels: Vec<Peel> = groups.iter().map(|g| Peel::new(g, &current, opts)).collect();
        for band in &bands {
            let start: Vec<c64> = band.iter().map(|&r| current[r]).collect();
            let h_min = start
                .iter()
                .map(|p| p.re.abs() / (2.0 * PI))
                .fold(f64::INFINITY, f64::min);
            let fit = |k: f64| {
                let (lo, hi) = interval(&start, k);
                let peeled: Vec<Peeled> = groups
                    .iter()
                    .zip(&peels)
                    .filter_map(|(g, peel)| Peeled::new(g, peel, &current, band, lo, hi))
                    .filter(|p| p.freq_hz.len() >= 4 * band.len() + 8 && p.resolves(h_min))
                    .collect();
                if peeled.is_empty() {
                    return None;
                }
                let gs: Vec<RefineGroup> = peeled.iter().map(Peeled::group).collect();
                refine(&gs, &start, opts).ok().filter(|r| r.converged)
            };
            let accepted = fit(BAND_HALF_WIDTHS).filter(|wide| {
                fit(CHECK_HALF_WIDTHS).is_some_and(|narrow| {
                    let var = |cov: &[f64], i: usize| {
                        let n = 2 * band.len();
                        cov[2 * i * n + 2 * i] + cov[(2 * i + 1) * n + 2 * i + 1]
                    };
                    (0..band.len()).all(|i| {
                        let sd = (var(&narrow.cov, i) - var(&wide.cov, i)).max(0.0).sqrt();
                        (narrow.poles[i] - wide.poles[i]).norm() <= AGREEMENT * wide.poles[i].re.abs() + 3.0 * sd
                    })
                })
            });
            for (i, &r) in band.iter().enumerate() {
                out.refined[r] = accepted.is_some();
                out.poles[r] = accepted.as_ref().map_or(poles[r], |w| w.poles[i]);
                out.freq_std[r] = accepted.as_ref().map_or(f64::NAN, |w| w.freq_std[i]);
                out.damping_std[r] = accepted.as_ref().map_or(f64::NAN, |w| w.damping_std[i]);
            }
        }
    }
    Ok(out)
}

/// The modes by ascending frequency, chained while [f − k·h, f + k·h] overlap.
fn bands_of(poles: &[c64], k: f64) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..poles.len()).collect();
    order.sort_by(|&a, &b| poles[a].norm().total_cmp(&poles[b].norm()));
    let mut bands: Vec<Vec<usize>> = Vec::new();
    let mut top = f64::NEG_INFINITY;
    for r in order {
        let (lo, hi) = interval(&poles[r..=r], k);
        match bands.last_mut() {
            Some(b) if lo <= top => b.push(r),
            _ => bands.push(vec![r]),
        }
        top = top.max(hi);
    }
    bands
}

/// [min (f − k·h), max (f + k·h)] over `poles`, Hz.
fn interval(poles: &[c64], k: f64) -> (f64, f64) {
    poles.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        let (f, h) = (p.norm() / (2.0 * PI), p.re.abs() / (2.0 * PI));
        (lo.min(f - k * h), hi.max(f + k * h))
    })
}

/// The LSFD residues of one group at the modes inside its lines' span (an order function covers part of the
/// band; the modes beyond its span are left to the band fit's residuals). None when the group cannot resolve
/// them: its data then enter the bands unpeeled.
struct Peel {
    modes: Vec<usize>,
    residues: Option<Residues>,
}

impl Peel {
    fn new(g: &RefineGroup, poles: &[c64], opts: &RefineOptions) -> Self {
        let (lo, hi) = (g.freq_hz[0], g.freq_hz[g.freq_hz.len() - 1]);
        let modes: Vec<usize> = (0..poles.len())
            .filter(|&r| (lo..=hi).contains(&(poles[r].norm() / (2.0 * PI))))
            .collect();
        let lam: Vec<c64> = modes.iter().map(|&r| poles[r]).collect();
        let residues = if lam.is_empty() {
            None
        } else {
            lsfd(
                g.freq_hz,
                g.data,
                g.n_rows,
                &lam,
                opts.conjugate,
                opts.residuals,
                g.weights,
            )
            .ok()
            .filter(|res| bounded(g, &lam, res))
        };
        Peel { modes, residues }
    }
}

/// Whether no mode's term exceeds [`MAX_TERM`] × the group's largest |data|: larger terms cancel each other
/// (poles the lines barely resolve, a spurious pole beside a real one), and subtracting them would leave a
/// band with data dominated by their rounding and by their noise (σ 100 times too small on a run-up).
fn bounded(g: &RefineGroup, lam: &[c64], res: &Residues) -> bool {
    let n = lam.len();
    let top = g.data.iter().map(|v| v.norm()).fold(0.0, f64::max);
    (0..g.n_rows).all(|row| {
        g.freq_hz.iter().all(|&f| {
            let jw = c64::new(0.0, 2.0 * PI * f);
            (0..n).all(|q| {
                let t = res.a[row * n + q] / (jw - lam[q]) + res.b[row * n + q] / (jw - lam[q].conj());
                t.norm() <= MAX_TERM * top
            })
        })
    })
}

/// One group's lines in a band, with the peel's terms of the modes outside the band subtracted.
struct Peeled {
    freq_hz: Vec<f64>,
    data: Vec<c64>,
    n_rows: usize,
    weights: Option<Vec<f64>>,
}

impl Peeled {
    fn new(g: &RefineGroup, peel: &Peel, poles: &[c64], band: &[usize], lo: f64, hi: f64) -> Option<Self> {
        let lines: Vec<usize> = (0..g.freq_hz.len())
            .filter(|&k| g.freq_hz[k] >= lo && g.freq_hz[k] <= hi)
            .collect();
        if lines.is_empty() {
            return None;
        }
        let n = peel.modes.len();
        let nf = g.freq_hz.len();
        let mut data = Vec::with_capacity(g.n_rows * lines.len());
        for row in 0..g.n_rows {
            for &k in &lines {
                let jw = c64::new(0.0, 2.0 * PI * g.freq_hz[k]);
                let mut v = g.data[row * nf + k];
                if let Some(res) = &peel.residues {
                    for (q, &r) in peel.modes.iter().enumerate().filter(|(_, r)| !band.contains(r)) {
                        v -= res.a[row * n + q] / (jw - poles[r]) + res.b[row * n + q] / (jw - poles[r].conj());
                    }
                }
                data.push(v);
            }
        }
        Some(Peeled {
            freq_hz: lines.iter().map(|&k| g.freq_hz[k]).collect(),
            data,
            n_rows: g.n_rows,
            weights: g.weights.map(|w| lines.iter().map(|&k| w[k]).collect()),
        })
    }

    /// Whether the lines are [`LINES_PER_HALF_WIDTH`] or more per half-width `h` [Hz] (mean spacing).
    fn resolves(&self, h: f64) -> bool {
        let n = self.freq_hz.len();
        n >= 2 && (self.freq_hz[n - 1] - self.freq_hz[0]) / (n - 1) as f64 <= h / LINES_PER_HALF_WIDTH
    }

    fn group(&self) -> RefineGroup<'_> {
        RefineGroup {
            freq_hz: &self.freq_hz,
            data: &self.data,
            n_rows: self.n_rows,
            weights: self.weights.as_deref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::lsfd::Conjugate;
    use crate::modal::refine::tests::{model_data, Normal};

    fn pole(f: f64, z: f64) -> c64 {
        let wn = 2.0 * PI * f;
        c64::new(-z * wn, wn * (1.0 - z * z).sqrt())
    }

    /// An isolated mode (300 Hz, 3 %) and an overlapping pair (810 Hz 5 %, 870 Hz 6 %) with independent λ and λ*
    /// residues and complex residuals at three rows on 200…1100 Hz (0.5 Hz lines).
    fn truth() -> (Vec<f64>, Vec<c64>, Vec<c64>) {
        let poles = vec![pole(300.0, 0.03), pole(810.0, 0.05), pole(870.0, 0.06)];
        let f: Vec<f64> = (0..=1800).map(|k| 200.0 + 0.5 * k as f64).collect();
        let data = model_data(
            &f,
            &poles,
            3,
            |rf| (c64::new(2e-3, -1e-3 * rf), c64::new(-2e2, 50.0 * rf)),
            |rf, rr| {
                (
                    c64::new(1.0 + 0.4 * rf - 0.3 * rr, 0.4 - 0.3 * rr + 0.2 * rf) * 60.0,
                    c64::new(-0.2 + 0.3 * rr, 0.6 - 0.2 * rf) * 60.0,
                )
            },
        );
        (f, data, poles)
    }

    fn group<'a>(f: &'a [f64], d: &'a [c64]) -> [RefineGroup<'a>; 1] {
        [RefineGroup {
            freq_hz: f,
            data: d,
            n_rows: 3,
            weights: None,
        }]
    }

    /// The data also hold a weak, lightly damped mode (1060 Hz, 0.5 %, 1/40 of the others' residues) the start
    /// misses, and the start (1 % off in frequency, 15 % in damping) a spurious pole at 560 Hz where there is none:
    /// in the joint fit the spurious pole runs off to the missed mode and the whole fit is refused; band by band
    /// the three modes come back within 3e-5 in frequency and 3e-4 in damping (the missed mode's tail reaches
    /// the pair's band; at 300 Hz, far from it, the damping is within 1e-6).
    #[test]
    fn recovers_the_modes_where_a_spurious_pole_defeats_the_joint_fit() {
        let (f, mut data, truth) = truth();
        let weak = pole(1060.0, 0.005);
        for (i, v) in data.iter_mut().enumerate() {
            let jw = c64::new(0.0, 2.0 * PI * f[i % f.len()]);
            *v += c64::new(0.15, 0.05) / (jw - weak) + c64::new(0.15, -0.05) / (jw - weak.conj());
        }
        let mut start: Vec<c64> = truth.iter().map(|p| c64::new(p.re * 1.15, p.im * 1.01)).collect();
        start.push(pole(560.0, 0.02));
        let opts = RefineOptions::default();
        let joint = refine(&group(&f, &data), &start, &opts).unwrap();
        let out = refine_bands(&group(&f, &data), &start, &opts).unwrap();
        assert!(!joint.converged);
        assert_eq!(out.bands, vec![vec![0], vec![3], vec![1, 2]]);
        assert!(out.refined[..3].iter().all(|&r| r), "{out:?}");
        for (got, want) in out.poles.iter().zip(&truth) {
            let (fg, fw) = (got.norm(), want.norm());
            let (zg, zw) = (-got.re / fg, -want.re / fw);
            assert!(
                (fg / fw - 1.0).abs() < 3e-5 && (zg / zw - 1.0).abs() < 3e-4,
                "{got} vs {want}"
            );
        }
        assert!(out.freq_std[..3]
            .iter()
            .chain(&out.damping_std[..3])
            .all(|s| s.is_finite() && *s >= 0.0));
    }

    /// Only the 810 Hz mode of the overlapping pair given: its band would take the 870 Hz mode's flank; the
    /// narrower check fit moves differently, so the band is refused.
    #[test]
    fn refuses_a_band_beside_a_missed_mode() {
        let (f, data, truth) = truth();
        let start = [truth[0], truth[1]];
        let out = refine_bands(&group(&f, &data), &start, &RefineOptions::default()).unwrap();
        assert_eq!(out.refined, vec![true, false], "{out:?}");
        assert_eq!(out.poles[1], truth[1]);
    }

    /// Over 200 draws of white noise (0.1 % of the peak) the scatter of the band-refined frequencies and dampings
    /// matches the reported σ (a 200-draw scatter estimate has a standard deviation of about 5 %; bound ±20 %),
    /// for the real model (B = A*, real residuals) as the accelerances of a structure have.
    #[test]
    fn covariance_matches_the_scatter_of_noisy_band_fits() {
        let (f, _, truth) = truth();
        let nf = f.len();
        let clean = model_data(
            &f,
            &truth,
            3,
            |rf| (c64::new(1e-3 * (1.0 + rf), 0.0), c64::new(0.0, 0.0)),
            |rf, rr| {
                let a = c64::new(1.0 + rr - 0.5 * rf, 0.5 + 0.3 * rf) * 60.0;
                (a, a.conj())
            },
        );
        let level = 1e-3 * clean.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut rng = Normal(0x2545_f491_4f6c_dd1d);
        let opts = RefineOptions {
            conjugate: Conjugate::Real,
            ..Default::default()
        };
        let draws = 200;
        let mut est = vec![Vec::new(); 6];
        let mut reported = [0.0; 6];
        for _ in 0..draws {
            let noisy: Vec<c64> = clean
                .iter()
                .map(|v| v + c64::new(rng.next(), rng.next()) * level)
                .collect();
            let out = refine_bands(&group(&f, &noisy), &truth, &opts).unwrap();
            assert!(out.refined.iter().all(|&r| r), "{out:?}");
            for r in 0..3 {
                est[2 * r].push(out.poles[r].norm() / (2.0 * PI));
                est[2 * r + 1].push(-out.poles[r].re / out.poles[r].norm());
                reported[2 * r] += out.freq_std[r] / draws as f64;
                reported[2 * r + 1] += out.damping_std[r] / draws as f64;
            }
        }
        assert_eq!(nf * 3, clean.len());
        for (q, xs) in est.iter().enumerate() {
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt();
            let ratio = reported[q] / sd;
            assert!((0.8..1.25).contains(&ratio), "quantity {q}: σ/scatter {ratio}");
        }
    }
}
