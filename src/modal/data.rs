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
                format!("({lo}, {hi}) Hz is outside the data, which spans {flo} to {fhi} Hz"),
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
