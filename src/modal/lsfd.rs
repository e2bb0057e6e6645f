//! Least-squares frequency-domain estimation (LSFD) of residues for known poles.
//!
//! Model of each row of the data at ω (rad/s): D(ω) = Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR.
//! For an FRF of a real structure B_r = A_r* and LR, UR are real (`Conjugate::Real`); for an order function of
//! a rotating force (seed eq. 6) A_r, B_r, LR and UR are four independent complex numbers
//! (`Conjugate::Independent`, complex participation L_x − jL_y). Lines at 0 Hz are left out when the lower
//! residual is fitted (its basis 1/(jω)² is infinite there).

use crate::error::{check, Error, Result};
use crate::named::Named;
use faer::c64;
use faer::prelude::*;

/// How the residues of λ and λ* are related.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Conjugate {
    /// B_r = A_r*, real residuals: 2 real unknowns per mode.
    Real,
    /// B_r, A_r and the residuals independent complex numbers.
    Independent,
}

impl Named for Conjugate {
    const NAMES: &'static [(&'static str, Self)] =
        &[("real", Conjugate::Real), ("independent", Conjugate::Independent)];
}

/// Residues of every row of the data.
#[derive(Debug, Clone)]
pub struct Residues {
    /// A_r, `[row][mode]`.
    pub a: Vec<c64>,
    /// B_r, `[row][mode]` (A_r* for `Conjugate::Real`).
    pub b: Vec<c64>,
    /// Lower residual LR per row (0 if not fitted).
    pub lower: Vec<c64>,
    /// Upper residual UR per row (0 if not fitted).
    pub upper: Vec<c64>,
}

/// Fit residues for `poles` (rad/s) to `data` (`[row][line]`, `n_rows` rows on `freq_hz`), weighted per line.
pub fn lsfd(
    freq_hz: &[f64],
    data: &[c64],
    n_rows: usize,
    poles: &[c64],
    conjugate: Conjugate,
    residuals: bool,
    weights: Option<&[f64]>,
) -> Result<Residues> {
    check_inputs(freq_hz, data, n_rows, poles, weights)?;
    let problem = Problem {
        freq_hz,
        data,
        n_rows,
        poles,
        residuals,
        weights,
        lines: (0..freq_hz.len())
            .filter(|&k| !(residuals && freq_hz[k] == 0.0))
            .collect(),
    };
    match conjugate {
        Conjugate::Real => problem.fit_real(),
        Conjugate::Independent => problem.fit_independent(),
    }
}

/// Poles closer than this (relative) are one pole given twice.
const SAME_POLE: f64 = 1e-9;
/// The largest condition of the column-scaled basis (the ratio of the extreme diagonal entries of its pivoted QR)
/// that is still solved: beyond it the residues carry less than about 4 significant digits.
const MAX_CONDITION: f64 = 1e12;

/// Shapes, finiteness, a strictly increasing non-negative grid, distinct poles in the upper half-plane.
fn check_inputs(freq_hz: &[f64], data: &[c64], n_rows: usize, poles: &[c64], weights: Option<&[f64]>) -> Result<()> {
    let nf = freq_hz.len();
    if n_rows == 0 || data.len() != n_rows * nf {
        return Err(Error::arg(
            "frf",
            format!("must have n_rows × n_freq values for {nf} lines, got {}", data.len()),
        ));
    }
    check::strictly_increasing("freq_hz", freq_hz)?;
    if freq_hz.first().is_some_and(|f| *f < 0.0) {
        return Err(Error::arg("freq_hz", "must be >= 0 Hz"));
    }
    if let Some(i) = data.iter().position(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(Error::arg(
            "frf",
            format!("contains a non-finite value at row {}, line {}", i / nf, i % nf),
        ));
    }
    if let Some(p) = poles
        .iter()
        .find(|p| !(p.re.is_finite() && p.im.is_finite()) || p.im <= 0.0)
    {
        return Err(Error::arg(
            "poles",
            format!("must be finite with Im λ > 0 (one per mode), got {p}"),
        ));
    }
    // λ = −ζω_n + jω_d: a mode of a stable structure decays, Re λ ≤ 0. A growing pole is almost surely a sign
    // convention slip (e^{−jωt}, or ζ given negative); fitting residues to it would hide that.
    if let Some((i, p)) = poles.iter().enumerate().find(|(_, p)| p.re > 0.0) {
        return Err(Error::arg(
            "poles",
            format!(
                "pole {i} = {p} has Re λ > 0, a growing (unstable) mode; the poles of a stable structure have \
                 Re λ = −ζω_n ≤ 0 (check the sign convention: λ = −ζω_n + jω_d, rad/s)"
            ),
        ));
    }
    // Each mode needs its own pole: a repeated pole makes two basis columns equal (to the relative distance of the
    // poles), and the least squares then splits one residue into two huge opposite ones.
    for (i, p) in poles.iter().enumerate() {
        if let Some(j) = poles[..i].iter().position(|q| (p - q).norm() <= SAME_POLE * p.norm()) {
            return Err(Error::arg(
                "poles",
                format!("poles {j} and {i} coincide ({p}, within {SAME_POLE:e} of each other); give each mode once"),
            ));
        }
    }
    if let Some(w) = weights {
        if w.len() != nf {
            return Err(Error::arg(
                "weights",
                format!("must have one value per line ({nf}), got {}", w.len()),
            ));
        }
        check::all_finite("weights", w)?;
        if let Some(v) = w.iter().find(|v| **v < 0.0) {
            return Err(Error::arg("weights", format!("must be >= 0, got {v}")));
        }
    }
    Ok(())
}

/// One checked least-squares problem: the data, the poles, and the lines that enter it.
struct Problem<'a> {
    freq_hz: &'a [f64],
    data: &'a [c64],
    n_rows: usize,
    poles: &'a [c64],
    residuals: bool,
    weights: Option<&'a [f64]>,
    /// Lines used: all but 0 Hz when the lower residual is fitted (its basis 1/(jω)² is infinite there).
    lines: Vec<usize>,
}

impl Problem<'_> {
    /// Residual unknowns per row: LR and UR, or none.
    fn n_res(&self) -> usize {
        if self.residuals {
            2
        } else {
            0
        }
    }

    /// Complex basis columns at line k: 1/(jω−λ_r), 1/(jω−λ_r*), then 1/(jω)² and 1 with the residuals.
    fn basis(&self, k: usize) -> Vec<c64> {
        let jw = c64::new(0.0, 2.0 * std::f64::consts::PI * self.freq_hz[k]);
        let mut row: Vec<c64> = self.poles.iter().map(|p| (jw - p).inv()).collect();
        row.extend(self.poles.iter().map(|p| (jw - p.conj()).inv()));
        if self.residuals {
            row.push((jw * jw).inv());
            row.push(c64::new(1.0, 0.0));
        }
        row
    }

    /// Weight of line k.
    fn weight(&self, k: usize) -> f64 {
        self.weights.map_or(1.0, |w| w[k])
    }

    /// The least-squares solution of `a x = rhs` with the columns of `a` scaled to unit norm (the basis of a
    /// pole spans many decades over a wide grid, the lower residual's 1/ω² more), refused when the basis is not
    /// finite (a line where 1/(jω)² overflows, or jω on an undamped pole) or numerically rank-deficient (the lines
    /// cannot tell the poles and residuals apart: the residues would be arbitrary, e.g. huge and opposite).
    fn solve<T: faer::traits::ComplexField + Copy>(
        &self,
        mut a: Mat<T>,
        rhs: &Mat<T>,
        abs: impl Fn(T) -> f64,
        scale: impl Fn(T, f64) -> T,
    ) -> Result<Mat<T>> {
        let per_line = a.nrows() / self.lines.len().max(1);
        for i in 0..a.nrows() {
            if (0..a.ncols()).any(|j| !abs(a[(i, j)]).is_finite()) {
                let f = self.freq_hz[self.lines[i / per_line.max(1)]];
                return Err(Error::arg(
                    "freq_hz",
                    format!(
                        "the model's basis is not finite at the line {f:e} Hz (1/(jω)² of the lower residual \
                         overflows below about 1e-150 Hz, 1/(jω − λ) on an undamped pole's frequency): drop that \
                         line, or fit without residuals"
                    ),
                ));
            }
        }
        let mut norms = vec![0.0f64; a.ncols()];
        for (j, n) in norms.iter_mut().enumerate() {
            // The largest entry first, so that the sum of squares cannot overflow or underflow.
            let big = (0..a.nrows()).map(|i| abs(a[(i, j)])).fold(0.0f64, f64::max);
            let ss: f64 = (0..a.nrows()).map(|i| (abs(a[(i, j)]) / big).powi(2)).sum();
            *n = big * ss.sqrt();
            if !(*n > 0.0 && n.is_finite()) {
                return Err(self.unresolved(f64::INFINITY));
            }
            for i in 0..a.nrows() {
                a[(i, j)] = scale(a[(i, j)], 1.0 / *n);
            }
        }
        let qr = a.col_piv_qr();
        let r = qr.R();
        let diag: Vec<f64> = (0..r.nrows().min(r.ncols())).map(|k| abs(r[(k, k)])).collect();
        let (hi, lo) = diag
            .iter()
            .fold((0.0f64, f64::INFINITY), |(h, l), &v| (h.max(v), l.min(v)));
        if lo <= hi / MAX_CONDITION {
            return Err(self.unresolved(hi / lo));
        }
        let mut x = qr.solve_lstsq(rhs);
        for (j, n) in norms.iter().enumerate() {
            for c in 0..x.ncols() {
                x[(j, c)] = scale(x[(j, c)], 1.0 / n);
            }
        }
        Ok(x)
    }

    /// The refusal of a basis whose condition (of its unit-norm columns) is `cond`.
    fn unresolved(&self, cond: f64) -> Error {
        let (lo, hi) = (
            self.freq_hz[self.lines[0]],
            self.freq_hz[*self.lines.last().expect("lines checked")],
        );
        let (plo, phi) = self
            .poles
            .iter()
            .map(|p| p.norm() / (2.0 * std::f64::consts::PI))
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        Error::arg(
            "freq_hz",
            format!(
                "the lines {lo:.4e}–{hi:.4e} Hz do not resolve the poles (|λ|/2π {plo:.4e}–{phi:.4e} Hz): the \
                 least-squares basis is numerically rank-deficient (condition {cond:.1e} > {MAX_CONDITION:.0e}), so \
                 the residues would be arbitrary; give lines around the poles' frequencies"
            ),
        )
    }

    fn zeros(&self) -> Residues {
        let (nm, rows) = (self.poles.len(), self.n_rows);
        Residues {
            a: vec![c64::new(0.0, 0.0); rows * nm],
            b: vec![c64::new(0.0, 0.0); rows * nm],
            lower: vec![c64::new(0.0, 0.0); rows],
            upper: vec![c64::new(0.0, 0.0); rows],
        }
    }

    /// B_r = A_r*, real residuals: unknowns Re A_r, Im A_r, LR, UR; equations Re and Im of each line.
    fn fit_real(&self) -> Result<Residues> {
        let (nm, n_res, nf) = (self.poles.len(), self.n_res(), self.freq_hz.len());
        let nu = 2 * nm + n_res;
        let ne = 2 * self.lines.len();
        if ne < nu {
            return Err(Error::arg(
                "poles",
                format!("{nm} modes need {nu} unknowns but the data give {ne} equations"),
            ));
        }
        let mut a = Mat::<f64>::zeros(ne, nu);
        for (q, &k) in self.lines.iter().enumerate() {
            let b = self.basis(k);
            let w = self.weight(k);
            for r in 0..nm {
                // A/(jω−λ) + A*/(jω−λ*) = Re A·(b₁ + b₂) + Im A·j(b₁ − b₂).
                let (c_re, c_im) = (b[r] + b[nm + r], c64::new(0.0, 1.0) * (b[r] - b[nm + r]));
                a[(2 * q, r)] = w * c_re.re;
                a[(2 * q + 1, r)] = w * c_re.im;
                a[(2 * q, nm + r)] = w * c_im.re;
                a[(2 * q + 1, nm + r)] = w * c_im.im;
            }
            for s in 0..n_res {
                a[(2 * q, 2 * nm + s)] = w * b[2 * nm + s].re;
                a[(2 * q + 1, 2 * nm + s)] = w * b[2 * nm + s].im;
            }
        }
        let mut rhs = Mat::<f64>::zeros(ne, self.n_rows);
        for row in 0..self.n_rows {
            for (q, &k) in self.lines.iter().enumerate() {
                let v = self.data[row * nf + k] * self.weight(k);
                rhs[(2 * q, row)] = v.re;
                rhs[(2 * q + 1, row)] = v.im;
            }
        }
        let x = self.solve(a, &rhs, |v| v.abs(), |v, s| v * s)?;
        let mut out = self.zeros();
        for row in 0..self.n_rows {
            for r in 0..nm {
                let ar = c64::new(x[(r, row)], x[(nm + r, row)]);
                out.a[row * nm + r] = ar;
                out.b[row * nm + r] = ar.conj();
            }
            if self.residuals {
                out.lower[row] = c64::new(x[(2 * nm, row)], 0.0);
                out.upper[row] = c64::new(x[(2 * nm + 1, row)], 0.0);
            }
        }
        Ok(out)
    }

    /// A_r, B_r and the residuals independent complex unknowns; one complex equation per line.
    fn fit_independent(&self) -> Result<Residues> {
        let (nm, n_res, nf) = (self.poles.len(), self.n_res(), self.freq_hz.len());
        let nu = 2 * nm + n_res;
        let ne = self.lines.len();
        if ne < nu {
            return Err(Error::arg(
                "poles",
                format!("{nm} modes need {nu} complex unknowns but the data give {ne} lines"),
            ));
        }
        let mut a = Mat::<c64>::zeros(ne, nu);
        for (q, &k) in self.lines.iter().enumerate() {
            for (c, v) in self.basis(k).into_iter().enumerate() {
                a[(q, c)] = v * self.weight(k);
            }
        }
        let mut rhs = Mat::<c64>::zeros(ne, self.n_rows);
        for row in 0..self.n_rows {
            for (q, &k) in self.lines.iter().enumerate() {
                rhs[(q, row)] = self.data[row * nf + k] * self.weight(k);
            }
        }
        let x = self.solve(a, &rhs, |v| v.norm(), |v, s| v * s)?;
        let mut out = self.zeros();
        for row in 0..self.n_rows {
            for r in 0..nm {
                out.a[row * nm + r] = x[(r, row)];
                out.b[row * nm + r] = x[(nm + r, row)];
            }
            if self.residuals {
                out.lower[row] = x[(2 * nm, row)];
                out.upper[row] = x[(2 * nm + 1, row)];
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn recovers_the_residues_of_a_two_mode_synthesis() {
        let poles = [
            c64::new(-3.0, 2.0 * std::f64::consts::PI * 50.0),
            c64::new(-9.0, 2.0 * std::f64::consts::PI * 120.0),
        ];
        let a = [c64::new(0.3, -1.2), c64::new(-0.7, 0.4)];
        let b = [c64::new(2.0, 0.5), c64::new(0.1, -0.9)];
        let f: Vec<f64> = (1..400).map(|k| k as f64 * 0.5).collect();
        let synth = |k: usize, indep: bool| {
            let jw = c64::new(0.0, 2.0 * std::f64::consts::PI * f[k]);
            (0..2)
                .map(|r| a[r] / (jw - poles[r]) + if indep { b[r] } else { a[r].conj() } / (jw - poles[r].conj()))
                .sum::<c64>()
                + c64::new(0.02, 0.0)
        };
        for (conj, indep) in [(Conjugate::Real, false), (Conjugate::Independent, true)] {
            let data: Vec<c64> = (0..f.len()).map(|k| synth(k, indep)).collect();
            let res = lsfd(&f, &data, 1, &poles, conj, true, None).unwrap();
            for r in 0..2 {
                assert!((res.a[r] - a[r]).norm() < 1e-9 * a[r].norm(), "{:?}", res.a);
                let want = if indep { b[r] } else { a[r].conj() };
                assert!((res.b[r] - want).norm() < 1e-9 * want.norm());
            }
            assert!((res.upper[0] - c64::new(0.02, 0.0)).norm() < 1e-9);
        }
    }

    /// Three rows on 0…200 Hz (the 0 Hz line included) of two modes plus LR/(jω)² + UR; for `indep` the
    /// conjugate residues and the residuals are free complex numbers, else B = A* and real residuals.
    fn synthesis(f: &[f64], indep: bool, residuals: bool) -> (Vec<c64>, Vec<c64>, [Vec<c64>; 4]) {
        let poles = vec![
            c64::new(-0.02 * 2.0 * PI * 40.0, 2.0 * PI * 40.0),
            c64::new(-0.05 * 2.0 * PI * 95.0, 2.0 * PI * 95.0),
        ];
        let a: Vec<c64> = (0..6)
            .map(|i| c64::new(1.0 + 0.3 * i as f64, 0.7 - 0.5 * i as f64))
            .collect();
        let b: Vec<c64> = if indep {
            (0..6)
                .map(|i| c64::new(-0.4 + 0.2 * i as f64, 0.9 * (i % 3) as f64))
                .collect()
        } else {
            a.iter().map(|v| v.conj()).collect()
        };
        let (lower, upper): (Vec<c64>, Vec<c64>) = if !residuals {
            (vec![c64::new(0.0, 0.0); 3], vec![c64::new(0.0, 0.0); 3])
        } else if indep {
            (
                (0..3).map(|r| c64::new(-4e3 * (r + 1) as f64, 1e3)).collect(),
                (0..3).map(|r| c64::new(0.01, -0.02 * r as f64)).collect(),
            )
        } else {
            (
                (0..3).map(|r| c64::new(-4e3 * (r + 1) as f64, 0.0)).collect(),
                (0..3).map(|r| c64::new(0.01 * (r + 1) as f64, 0.0)).collect(),
            )
        };
        let mut data = Vec::new();
        for row in 0..3 {
            for fk in f {
                let jw = c64::new(0.0, 2.0 * PI * fk);
                let mut v = upper[row]
                    + if *fk > 0.0 {
                        lower[row] / (jw * jw)
                    } else {
                        c64::new(0.0, 0.0)
                    };
                for (r, p) in poles.iter().enumerate() {
                    v += a[row * 2 + r] / (jw - p) + b[row * 2 + r] / (jw - p.conj());
                }
                data.push(v);
            }
        }
        (poles, data, [a, b, lower, upper])
    }

    #[test]
    fn recovers_residues_and_both_residuals_in_either_form_with_weights() {
        let f: Vec<f64> = (0..=400).map(|k| k as f64 * 0.5).collect();
        let weights: Vec<f64> = (0..f.len()).map(|k| 0.5 + (k % 7) as f64).collect();
        for (conj, indep) in [(Conjugate::Real, false), (Conjugate::Independent, true)] {
            for residuals in [true, false] {
                // The 0 Hz line holds no finite lower residual term: it must be left out when LR is fitted.
                let (poles, data, [a, b, lower, upper]) = synthesis(&f, indep, residuals);
                for w in [None, Some(weights.as_slice())] {
                    let res = lsfd(&f, &data, 3, &poles, conj, residuals, w).unwrap();
                    let close = |got: &[c64], want: &[c64], what: &str| {
                        for (g, t) in got.iter().zip(want) {
                            let tol = 1e-8 * t.norm().max(1e-3);
                            assert!(
                                (g - t).norm() < tol,
                                "{conj:?} residuals={residuals} {what}: {g} vs {t}"
                            );
                        }
                    };
                    close(&res.a, &a, "A");
                    close(&res.b, &b, "B");
                    close(&res.lower, &lower, "LR");
                    close(&res.upper, &upper, "UR");
                }
            }
        }
    }

    #[test]
    fn too_few_lines_or_bad_poles_are_refused_naming_the_argument() {
        let f = [1.0, 2.0, 3.0];
        let data = [c64::new(1.0, 0.0); 3];
        let poles = [c64::new(-1.0, 10.0), c64::new(-1.0, 20.0)];
        let msg = |r: Result<Residues>| r.unwrap_err().to_string();
        // Independent: 2 modes and 2 residuals are 6 complex unknowns for 3 lines.
        assert!(msg(lsfd(&f, &data, 1, &poles, Conjugate::Independent, true, None)).starts_with("poles: "));
        assert!(msg(lsfd(
            &f,
            &data,
            1,
            &[c64::new(-1.0, -10.0)],
            Conjugate::Real,
            false,
            None
        ))
        .starts_with("poles: "));
        assert!(msg(lsfd(&f, &data[..2], 1, &poles[..1], Conjugate::Real, false, None)).starts_with("frf: "));
        assert!(msg(lsfd(
            &[1.0, 1.0, 3.0],
            &data,
            1,
            &poles[..1],
            Conjugate::Real,
            false,
            None
        ))
        .starts_with("freq_hz: "));
        assert!(msg(lsfd(&f, &data, 1, &poles[..1], Conjugate::Real, false, Some(&[1.0; 2]))).starts_with("weights: "));
        assert!(msg(lsfd(
            &f,
            &data,
            1,
            &poles[..1],
            Conjugate::Real,
            false,
            Some(&[1.0, -1.0, 1.0])
        ))
        .starts_with("weights: "));
    }

    #[test]
    fn growing_poles_and_grids_that_do_not_resolve_the_poles_are_refused() {
        let f: Vec<f64> = (1..=400).map(|k| k as f64 * 0.5).collect();
        let (poles, data, _) = synthesis(&f, false, true);
        let unstable = [poles[0], -poles[1].conj()];
        let e = lsfd(&f, &data, 3, &unstable, Conjugate::Real, true, None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("poles: pole 1 = ") && e.contains("Re λ > 0"), "{e}");
        for (scale, residuals) in [(1e-300, true), (1e-300, false), (1e150, true), (1e150, false)] {
            let g: Vec<f64> = f.iter().map(|v| v * scale).collect();
            for conj in [Conjugate::Real, Conjugate::Independent] {
                let e = lsfd(&g, &data, 3, &poles, conj, residuals, None)
                    .unwrap_err()
                    .to_string();
                assert!(e.starts_with("freq_hz: "), "{scale} {residuals} {conj:?}: {e}");
            }
        }
    }

    #[test]
    fn repeated_poles_are_refused_not_fitted_to_huge_opposite_residues() {
        let f: Vec<f64> = (1..=400).map(|k| k as f64 * 0.5).collect();
        let (poles, data, _) = synthesis(&f, false, true);
        for conj in [Conjugate::Real, Conjugate::Independent] {
            // The same pole twice, and two poles 1e-11 apart (distinct numbers, but no line separates them).
            for twin in [poles[0], poles[0] * c64::new(1.0 + 1e-11, 0.0)] {
                let e = lsfd(&f, &data, 3, &[poles[0], poles[1], twin], conj, true, None)
                    .unwrap_err()
                    .to_string();
                assert!(e.starts_with("poles: poles 0 and 2 coincide"), "{e}");
            }
        }
    }
}
