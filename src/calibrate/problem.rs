//! The calibration's least-squares problem (docs/calibration.md §3): residuals and their analytic Jacobian in the
//! log factors θ_g = ln s_g of the parameter groups, over all loads at once.
//!
//! At each load the base bench's group parameters are scaled, p = p_nominal·e^θ_g, the bench is rebuilt (the Hertz
//! bearings re-iterate with the statics, Table 4 stays as the base has it) and its modes paired with the targets.
//! Rows per load: (ln f_model − ln f_target)/σ per target (zero for an unobserved one), then, with the `order`
//! rule, (ln f_unused − ln f_high)/σ ≤ 0 for each unused multiplet inside the band (the "complete spectrum"
//! penalty, continuous as a mode leaves the band), padded to one slot per target. A Gaussian prior on θ_g adds
//! (θ_g − ln μ_g)/σ_g. The Jacobian of a multiplet's ln f is the mean of its members' energy sensitivities
//! (docs/model.md §9.4). Loads are evaluated in parallel and assembled in load order, so the result does not
//! depend on the number of threads.

use super::pairing::{self, Family, Paired, Pairing, TargetShapes};
use crate::error::{check, Error, Result};
use crate::model::{Bench, ModalOptions, ParamValue};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Largest problem accepted: groups, loads and targets per load (the matrices are a few MB at most).
pub const MAX_GROUPS: usize = 64;
pub const MAX_LOADS: usize = 64;
pub const MAX_TARGETS: usize = 1000;

/// What is fitted at one load.
#[derive(Debug, Clone)]
pub struct LoadTargets {
    /// The bench at this load before scaling (its parameters are the nominal values of the groups).
    pub base: Bench,
    /// Target frequencies, Hz, ascending among the observed; NaN for a mode not observed.
    pub freq_hz: Vec<f64>,
    /// (low, high) Hz.
    pub band: (f64, f64),
    pub shapes: Option<TargetShapes>,
}

/// Everything the residuals depend on besides θ.
#[derive(Debug, Clone)]
pub struct Problem {
    pub loads: Vec<LoadTargets>,
    pub groups: Vec<Vec<String>>,
    pub pairing: Pairing,
    pub family: Family,
    pub multiplicity_tol: f64,
    /// σ of the frequency rows, ln units (a relative frequency error).
    pub sigma: f64,
    /// Per group: (ln μ, σ) of a Gaussian prior on θ, or none.
    pub prior: Vec<Option<(f64, f64)>>,
    /// Nominal value of every group member at every load.
    nominal: Vec<Vec<Vec<f64>>>,
}

/// One load's model at θ: its multiplets (Hz), the pairing, and its rows.
#[derive(Debug, Clone)]
pub struct LoadEvaluation {
    pub multiplets_hz: Vec<f64>,
    /// The paired model frequency of each target, Hz.
    pub paired_hz: Vec<f64>,
    /// Unused multiplets inside the band, Hz.
    pub unused_hz: Vec<f64>,
    residuals: Vec<f64>,
    jacobian: Vec<Vec<f64>>,
}

/// The residuals and Jacobian at θ, and each load's model.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub residuals: DVector<f64>,
    pub jacobian: DMatrix<f64>,
    pub loads: Vec<LoadEvaluation>,
}

impl Problem {
    /// Check sizes, names, targets and priors; read the nominal values.
    pub fn new(
        loads: Vec<LoadTargets>,
        groups: Vec<Vec<String>>,
        pairing: Pairing,
        family: Family,
        sigma: f64,
        prior: Vec<Option<(f64, f64)>>,
    ) -> Result<Self> {
        if loads.is_empty() || loads.len() > MAX_LOADS {
            return Err(Error::arg(
                "targets",
                format!("give 1 to {MAX_LOADS} loads, got {}", loads.len()),
            ));
        }
        if groups.is_empty() || groups.len() > MAX_GROUPS {
            return Err(Error::arg(
                "parameters",
                format!("give 1 to {MAX_GROUPS} groups, got {}", groups.len()),
            ));
        }
        check::positive("sigma", sigma)?;
        if prior.len() != groups.len() {
            return Err(Error::arg(
                "prior",
                format!("{} entries for {} groups", prior.len(), groups.len()),
            ));
        }
        for (mu, s) in prior.iter().flatten() {
            check::finite("prior", *mu)?;
            check::positive("prior", *s)?;
        }
        let mut seen: Vec<&str> = vec![];
        for g in &groups {
            if g.is_empty() {
                return Err(Error::arg(
                    "parameters",
                    "every group needs at least one parameter name",
                ));
            }
            for name in g {
                if seen.contains(&name.as_str()) {
                    return Err(Error::arg(
                        name,
                        "appears in two groups (or twice in one); each parameter takes one factor",
                    ));
                }
                seen.push(name);
            }
        }
        let mut nominal = Vec::with_capacity(loads.len());
        for l in &loads {
            let n = l.freq_hz.len();
            if n == 0 || n > MAX_TARGETS {
                return Err(Error::arg(
                    "targets",
                    format!("give 1 to {MAX_TARGETS} frequencies per load, got {n}"),
                ));
            }
            let observed: Vec<f64> = l.freq_hz.iter().copied().filter(|f| f.is_finite()).collect();
            if observed.is_empty() {
                return Err(Error::arg("targets", "a load has no observed frequency (all NaN)"));
            }
            if let Some(f) = l.freq_hz.iter().find(|f| !(f.is_nan() || (f.is_finite() && **f > 0.0))) {
                return Err(Error::arg(
                    "targets",
                    format!("frequencies must be finite and > 0 Hz (NaN: not observed), got {f}"),
                ));
            }
            if observed.windows(2).any(|w| w[1] <= w[0]) {
                return Err(Error::arg(
                    "targets",
                    "the observed frequencies of a load must be strictly increasing",
                ));
            }
            let (lo, hi) = l.band;
            if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
                return Err(Error::arg(
                    "band",
                    format!("expected 0 <= low < high Hz, got ({lo}, {hi})"),
                ));
            }
            if observed[0] < lo || observed[observed.len() - 1] > hi {
                return Err(Error::arg(
                    "band",
                    format!("({lo}, {hi}) Hz does not contain every target"),
                ));
            }
            if let Some(s) = &l.shapes {
                if s.re.len() != n || s.im.len() != n || s.re.iter().chain(&s.im).any(|c| c.len() != s.dofs.len()) {
                    return Err(Error::arg(
                        "targets",
                        "one shape per target, each with one value per sensor DOF",
                    ));
                }
                if s.dofs.iter().any(|&d| d >= l.base.n_dof()) {
                    return Err(Error::arg("targets", "a shape DOF index is out of range"));
                }
            } else if pairing == Pairing::Mac {
                return Err(Error::arg("pairing", "'mac' needs target shapes at sensor DOFs"));
            }
            let params = l.base.param_list();
            let mut per_group = Vec::with_capacity(groups.len());
            for g in &groups {
                let mut values = Vec::with_capacity(g.len());
                for name in g {
                    let value = match params.iter().find(|(n, _)| n == name) {
                        Some((_, ParamValue::Real(v))) => *v,
                        Some(_) => return Err(Error::arg(name, "is not a real parameter: a factor cannot scale it")),
                        None => return Err(Error::arg(name, "unknown parameter name; params() lists the names")),
                    };
                    if !(value.is_finite() && value > 0.0) {
                        return Err(Error::arg(
                            name,
                            format!("is {value}: a factor cannot change it (needs > 0)"),
                        ));
                    }
                    values.push(value);
                }
                per_group.push(values);
            }
            nominal.push(per_group);
        }
        let p = Problem {
            loads,
            groups,
            pairing,
            family,
            multiplicity_tol: ModalOptions::default().multiplicity_tol,
            sigma,
            prior,
            nominal,
        };
        // Every name must also be one the sensitivities know (stiffness, inertia or bearing law).
        p.evaluate(&vec![0.0; p.groups.len()])?;
        Ok(p)
    }

    pub fn n_params(&self) -> usize {
        self.groups.len()
    }

    /// Rows per load (targets, plus as many penalty slots with the `order` rule).
    fn rows_per_load(&self, l: &LoadTargets) -> usize {
        l.freq_hz.len() * if self.pairing == Pairing::Order { 2 } else { 1 }
    }

    /// Rows that measure the model against the data (all but the prior's).
    pub fn n_data_rows(&self) -> usize {
        self.loads.iter().map(|l| self.rows_per_load(l)).sum()
    }

    /// The bench at load `index` with the factors e^θ.
    pub fn bench(&self, index: usize, theta: &[f64]) -> Result<Bench> {
        let l = &self.loads[index];
        let mut overrides = vec![];
        for ((names, values), t) in self.groups.iter().zip(&self.nominal[index]).zip(theta) {
            for (name, v) in names.iter().zip(values) {
                overrides.push((name.clone(), ParamValue::Real(v * t.exp())));
            }
        }
        l.base.with_params(&overrides)
    }

    fn evaluate_load(&self, index: usize, theta: &[f64]) -> Result<LoadEvaluation> {
        let l = &self.loads[index];
        let bench = self.bench(index, theta)?;
        let opts = ModalOptions {
            multiplicity_tol: self.multiplicity_tol,
            ..ModalOptions::default()
        };
        let (modes, s) = bench.sensitivity(&self.groups, &opts)?;
        let list = pairing::multiplets(&modes, self.family);
        let Paired {
            multiplet,
            unused_in_band,
        } = pairing::pair(self.pairing, &l.freq_hz, &list, &modes, l.band, l.shapes.as_ref()).map_err(|e| {
            Error::arg(
                "targets",
                format!("at {} N·m: {e}; widen the band or start elsewhere", bench.params().load),
            )
        })?;
        let grad = |j: usize| -> Vec<f64> {
            let m = &list[j].members;
            (0..self.groups.len())
                .map(|g| m.iter().map(|&k| s[(k, g)]).sum::<f64>() / (m.len() as f64 * self.sigma))
                .collect()
        };
        let n = l.freq_hz.len();
        let mut residuals = vec![0.0; self.rows_per_load(l)];
        let mut jacobian = vec![vec![0.0; self.groups.len()]; residuals.len()];
        for (i, (&t, &j)) in l.freq_hz.iter().zip(&multiplet).enumerate() {
            if let (true, Some(j)) = (t.is_finite(), j) {
                residuals[i] = (list[j].log_freq - t.ln()) / self.sigma;
                jacobian[i] = grad(j);
            }
        }
        if self.pairing == Pairing::Order {
            for (slot, &j) in unused_in_band.iter().take(n).enumerate() {
                residuals[n + slot] = (list[j].log_freq - l.band.1.ln()) / self.sigma;
                jacobian[n + slot] = grad(j);
            }
        }
        Ok(LoadEvaluation {
            multiplets_hz: list.iter().map(|m| m.freq_hz()).collect(),
            paired_hz: multiplet
                .iter()
                .map(|j| j.map_or(f64::NAN, |j| list[j].freq_hz()))
                .collect(),
            unused_hz: unused_in_band.iter().map(|&j| list[j].freq_hz()).collect(),
            residuals,
            jacobian,
        })
    }

    /// Residuals and Jacobian at θ (loads in parallel, assembled in load order).
    pub fn evaluate(&self, theta: &[f64]) -> Result<Evaluation> {
        let loads: Vec<LoadEvaluation> = (0..self.loads.len())
            .into_par_iter()
            .map(|i| self.evaluate_load(i, theta))
            .collect::<Result<_>>()?;
        let n = self.groups.len();
        let n_prior = self.prior.iter().flatten().count();
        let rows = self.n_data_rows() + n_prior;
        let mut residuals = DVector::zeros(rows);
        let mut jacobian = DMatrix::zeros(rows, n);
        let mut row = 0;
        for l in &loads {
            for (r, jr) in l.residuals.iter().zip(&l.jacobian) {
                residuals[row] = *r;
                for (g, v) in jr.iter().enumerate() {
                    jacobian[(row, g)] = *v;
                }
                row += 1;
            }
        }
        for (g, p) in self.prior.iter().enumerate() {
            if let Some((mu, s)) = p {
                residuals[row] = (theta[g] - mu) / s;
                jacobian[(row, g)] = 1.0 / s;
                row += 1;
            }
        }
        Ok(Evaluation {
            residuals,
            jacobian,
            loads,
        })
    }
}
