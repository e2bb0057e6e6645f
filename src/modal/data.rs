//! Validated input of the frequency-domain estimators: complex responses of several outputs to the same
//! references, in groups that each have their own frequency grid (one group for an FRF matrix; one per order
//! function in order-based modal analysis), with a weight per output and line.

use crate::error::{check, Error, Result};
use faer::c64;
use std::f64::consts::PI;

/// Outputs measured on one frequency grid.
#[derive(Debug, Clone)]
pub struct Group {
    /// Line frequencies, rad/s, strictly increasing.
    pub omega: Vec<f64>,
    /// Responses, `[output][line][reference]`, flattened.
    pub h: Vec<c64>,
    /// Weights, `[output][line]`, flattened (≥ 0).
    pub w: Vec<f64>,
    /// Number of outputs in the group.
    pub n_out: usize,
}

impl Group {
    /// Number of lines.
    pub fn n_freq(&self) -> usize {
        self.omega.len()
    }
}

/// One group of outputs as given: responses `[output][reference][line]` flattened (NumPy's (n_out, n_ref, n_freq)
/// in C order) at `freq_hz` [Hz], weights `[output][line]` or `None` for unit weights.
#[derive(Debug, Clone)]
pub struct GroupData {
    pub freq_hz: Vec<f64>,
    pub frf: Vec<c64>,
    pub n_out: usize,
    pub n_ref: usize,
    pub weights: Option<Vec<f64>>,
}

/// All groups of one estimation; every group has the same number of references.
#[derive(Debug, Clone)]
pub struct FrfSet {
    pub n_ref: usize,
    pub groups: Vec<Group>,
}

impl FrfSet {
    /// An empty set for `n_ref` references.
    pub fn new(n_ref: usize) -> Result<Self> {
        if n_ref == 0 {
            return Err(Error::arg("frf", "has no references"));
        }
        Ok(FrfSet {
            n_ref,
            groups: Vec::new(),
        })
    }

    /// Add outputs measured at `freq_hz` (Hz): `frf` is `[output][reference][line]` flattened (NumPy's
    /// (n_out, n_ref, n_freq) in C order), `weights` `[output][line]` or `None` for unit weights.
    pub fn push(&mut self, freq_hz: &[f64], frf: &[c64], n_out: usize, weights: Option<&[f64]>) -> Result<()> {
        let (nf, ni) = (freq_hz.len(), self.n_ref);
        if n_out == 0 {
            return Err(Error::arg("frf", "has no outputs"));
        }
        if frf.len() != n_out * ni * nf {
            return Err(Error::arg(
                "frf",
                format!("has {} values but freq_hz has {nf} lines for {n_out} outputs × {ni} references: the last axis must match freq_hz", frf.len()),
            ));
        }
        if nf < 2 {
            return Err(Error::arg(
                "freq_hz",
                format!("needs at least 2 frequency lines, got {nf}"),
            ));
        }
        check::strictly_increasing("freq_hz", freq_hz)?;
        if freq_hz[0] < 0.0 {
            return Err(Error::arg("freq_hz", format!("must be >= 0 Hz, got {}", freq_hz[0])));
        }
        if let Some(i) = frf.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
            let (o, r, k) = (i / (ni * nf), (i / nf) % ni, i % nf);
            return Err(Error::arg(
                "frf",
                format!(
                    "contains a non-finite value at output {o}, reference {r}, line {k} ({})",
                    frf[i]
                ),
            ));
        }
        let w = match weights {
            None => vec![1.0; n_out * nf],
            Some(w) => {
                if w.len() != n_out * nf {
                    return Err(Error::arg(
                        "weights",
                        format!("must have n_out × n_freq = {} values, got {}", n_out * nf, w.len()),
                    ));
                }
                check::all_finite("weights", w)?;
                if let Some(i) = w.iter().position(|v| *v < 0.0) {
                    return Err(Error::arg(
                        "weights",
                        format!("must be >= 0, got {} at index {i}", w[i]),
                    ));
                }
                w.to_vec()
            }
        };
        // Line-major per output, so a line's references are contiguous.
        let mut h = vec![c64::new(0.0, 0.0); n_out * nf * ni];
        for o in 0..n_out {
            for r in 0..ni {
                for k in 0..nf {
                    h[(o * nf + k) * ni + r] = frf[(o * ni + r) * nf + k];
                }
            }
        }
        let omega = freq_hz.iter().map(|f| 2.0 * PI * f).collect();
        self.groups.push(Group { omega, h, w, n_out });
        Ok(())
    }

    /// The set of `groups`, which must all have the same number of references, restricted to `band` = (lo, hi)
    /// Hz if given (see [`FrfSet::restrict`]).
    pub fn from_groups(groups: &[GroupData], band: Option<(f64, f64)>) -> Result<Self> {
        let n_ref = groups.first().map_or(0, |g| g.n_ref);
        if groups.iter().any(|g| g.n_ref != n_ref) {
            return Err(Error::arg("frf", "every group must have the same number of references"));
        }
        let mut set = FrfSet::new(n_ref)?;
        for g in groups {
            set.push(&g.freq_hz, &g.frf, g.n_out, g.weights.as_deref())?;
        }
        match band {
            Some(b) => set.restrict(b),
            None => Ok(set),
        }
    }

    /// Total number of outputs.
    pub fn n_out(&self) -> usize {
        self.groups.iter().map(|g| g.n_out).sum()
    }

    /// Lowest and highest line over all groups, rad/s.
    pub fn span(&self) -> (f64, f64) {
        let lo = self.groups.iter().map(|g| g.omega[0]).fold(f64::INFINITY, f64::min);
        let hi = self
            .groups
            .iter()
            .map(|g| g.omega[g.n_freq() - 1])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// The lines inside `band` = (lo, hi) Hz, inclusive. The band must lie inside the data's span and keep at
    /// least 2 lines; groups left without lines are dropped.
    pub fn restrict(&self, band: (f64, f64)) -> Result<FrfSet> {
        let (lo, hi) = band;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(Error::arg(
                "band",
                format!("must be (low, high) Hz with 0 <= low < high, got ({lo}, {hi})"),
            ));
        }
        let (dlo, dhi) = self.span();
        let (flo, fhi) = (dlo / (2.0 * PI), dhi / (2.0 * PI));
        let slack = 1e-9 * fhi;
        if lo < flo - slack || hi > fhi + slack {
            return Err(Error::arg(
                "band",
                format!(
                    "({}, {}) Hz is outside the data: freq_hz spans {} to {} Hz",
                    readable(lo),
                    readable(hi),
                    readable(flo),
                    readable(fhi)
                ),
            ));
        }
        let (wlo, whi) = (2.0 * PI * lo, 2.0 * PI * hi);
        let ni = self.n_ref;
        let mut out = FrfSet {
            n_ref: ni,
            groups: Vec::new(),
        };
        for g in &self.groups {
            let keep: Vec<usize> = (0..g.n_freq())
                .filter(|&k| g.omega[k] >= wlo * (1.0 - 1e-12) && g.omega[k] <= whi * (1.0 + 1e-12))
                .collect();
            if keep.is_empty() {
                continue;
            }
            let nf = g.n_freq();
            let mut h = Vec::with_capacity(g.n_out * keep.len() * ni);
            let mut w = Vec::with_capacity(g.n_out * keep.len());
            for o in 0..g.n_out {
                for &k in &keep {
                    h.extend_from_slice(&g.h[(o * nf + k) * ni..(o * nf + k + 1) * ni]);
                    w.push(g.w[o * nf + k]);
                }
            }
            out.groups.push(Group {
                omega: keep.iter().map(|&k| g.omega[k]).collect(),
                h,
                w,
                n_out: g.n_out,
            });
        }
        let lines: usize = out.groups.iter().map(|g| g.n_freq()).max().unwrap_or(0);
        if lines < 2 {
            return Err(Error::arg(
                "band",
                format!("({lo}, {hi}) Hz keeps {lines} frequency line(s); at least 2 are needed"),
            ));
        }
        Ok(out)
    }

    /// Every weight zero?
    pub fn all_weights_zero(&self) -> bool {
        self.groups.iter().all(|g| g.w.iter().all(|v| *v == 0.0))
    }
}

/// `x` as Rust prints it inside 1e-3…1e7, in exponent form outside (a band or grid scaled by 1e±300 would
/// otherwise print as hundreds of digits).
fn readable(x: f64) -> String {
    if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two outputs × three references on five lines, every value distinct: frf[(o, r, k)] = o + 10 r + 100 k
    /// (+ j·k).
    fn case() -> (Vec<f64>, Vec<c64>) {
        let f = vec![0.0, 2.5, 5.0, 7.5, 10.0];
        let mut frf = Vec::new();
        for o in 0..2 {
            for r in 0..3 {
                for k in 0..5 {
                    frf.push(c64::new((o + 10 * r + 100 * k) as f64, k as f64));
                }
            }
        }
        (f, frf)
    }

    #[test]
    fn push_reorders_to_line_major_and_converts_the_grid() {
        let (f, frf) = case();
        let mut set = FrfSet::new(3).unwrap();
        set.push(&f, &frf, 2, None).unwrap();
        let g = &set.groups[0];
        assert_eq!((g.n_out, g.n_freq(), set.n_out()), (2, 5, 2));
        for (k, fk) in f.iter().enumerate() {
            assert_eq!(g.omega[k], 2.0 * PI * fk);
            for o in 0..2 {
                for r in 0..3 {
                    assert_eq!(g.h[(o * 5 + k) * 3 + r], frf[(o * 3 + r) * 5 + k]);
                }
            }
        }
        assert!(g.w.iter().all(|w| *w == 1.0) && g.w.len() == 10);
    }

    #[test]
    fn restrict_keeps_the_band_and_round_trips_the_full_span() {
        let (f, frf) = case();
        let weights: Vec<f64> = (0..10).map(|i| i as f64 * 0.5).collect();
        let mut set = FrfSet::new(3).unwrap();
        set.push(&f, &frf, 2, Some(&weights)).unwrap();
        // A second group on its own grid, of which the band keeps nothing.
        let g2: Vec<c64> = (0..6).map(|i| c64::new(i as f64, -1.0)).collect();
        set.push(&[9.0, 10.0], &g2, 1, None).unwrap();
        assert_eq!(set.span(), (0.0, 2.0 * PI * 10.0));

        let all = set.restrict((0.0, 10.0)).unwrap();
        assert_eq!(all.groups.len(), 2);
        for (a, b) in all.groups.iter().zip(&set.groups) {
            assert_eq!((&a.omega, &a.h, &a.w, a.n_out), (&b.omega, &b.h, &b.w, b.n_out));
        }

        let band = set.restrict((2.5, 7.5)).unwrap();
        assert_eq!(band.groups.len(), 1, "the 9–10 Hz group has no line in the band");
        let g = &band.groups[0];
        assert_eq!(g.omega, vec![2.0 * PI * 2.5, 2.0 * PI * 5.0, 2.0 * PI * 7.5]);
        let src = &set.groups[0];
        for o in 0..2 {
            for (q, k) in (1..=3).enumerate() {
                assert_eq!(g.w[o * 3 + q], src.w[o * 5 + k]);
                assert_eq!(
                    g.h[(o * 3 + q) * 3..(o * 3 + q + 1) * 3],
                    src.h[(o * 5 + k) * 3..(o * 5 + k + 1) * 3]
                );
            }
        }
    }

    #[test]
    fn bad_bands_and_inputs_name_their_argument() {
        let (f, frf) = case();
        let mut set = FrfSet::new(3).unwrap();
        set.push(&f, &frf, 2, None).unwrap();
        for band in [(-1.0, 5.0), (5.0, 5.0), (0.0, 11.0), (3.0, 4.0), (f64::NAN, 5.0)] {
            let e = set.restrict(band).unwrap_err().to_string();
            assert!(e.starts_with("band: "), "{band:?}: {e}");
        }
        let mut s = FrfSet::new(3).unwrap();
        let bad = |r: Result<()>| r.unwrap_err().to_string();
        assert!(bad(s.push(&f, &frf[..29], 2, None)).starts_with("frf: "));
        assert!(bad(s.push(&f[..1], &frf[..6], 2, None)).starts_with("freq_hz: "));
        assert!(bad(s.push(&[0.0, 2.5, 2.5, 7.5, 10.0], &frf, 2, None)).starts_with("freq_hz: "));
        assert!(bad(s.push(&[-1.0, 2.5, 5.0, 7.5, 10.0], &frf, 2, None)).starts_with("freq_hz: "));
        let mut nan = frf.clone();
        nan[(3 + 2) * 5 + 4] = c64::new(f64::NAN, 0.0);
        let e = bad(s.push(&f, &nan, 2, None));
        assert!(
            e.starts_with("frf: ") && e.contains("output 1, reference 2, line 4"),
            "{e}"
        );
        assert!(bad(s.push(&f, &frf, 2, Some(&[1.0; 9]))).starts_with("weights: "));
        let mut w = [1.0; 10];
        w[3] = -0.5;
        assert!(bad(s.push(&f, &frf, 2, Some(&w))).starts_with("weights: "));
        assert!(s.groups.is_empty(), "a refused group is not added");
        s.push(&f, &frf, 2, Some(&[0.0; 10])).unwrap();
        assert!(s.all_weights_zero());
        assert!(FrfSet::new(0).unwrap_err().to_string().starts_with("frf: "));
    }
}
