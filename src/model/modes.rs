//! Eigen-analysis at mean mesh stiffness (docs/model.md §5.9, §8): K̄φ = ω²Mφ, classified by symmetry.
//!
//! Spur meshes at mid-face leave the in-plane DOFs (x, y, θz) and the out-of-plane DOFs (z, θx, θy) exactly
//! uncoupled, so each family is solved on its own: M is diagonal, so the generalized problem is the symmetric
//! M^{-1/2} K̄ M^{-1/2} (the Cholesky route with a diagonal factor). Frequencies are Rayleigh quotients of the
//! element energies — sums of squares, so the near-rigid drive-line mode keeps its accuracy next to 1e13 rad²/s²
//! tilt modes. Modes within a relative tolerance form a multiplet; inside a multiplet the basis is rotated so each
//! vector belongs to one symmetry class and one stage where it can.

use super::assembly::{in_plane, Assembly};
use super::elements::EnergyForm;
use super::symmetry::{Class, ClassBasis, Harmonic};
use crate::error::{Error, Result};
use crate::named::Named;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::f64::consts::PI;

/// Options of the eigen-analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalOptions {
    /// Modes below this frequency are rigid-body modes, reported apart (docs/model.md §5.9: 1 Hz).
    pub rigid_below_hz: f64,
    /// Relative frequency gap below which neighbouring modes of one family form a multiplet.
    pub multiplicity_tol: f64,
}

impl Default for ModalOptions {
    fn default() -> Self {
        ModalOptions {
            rigid_below_hz: 1.0,
            multiplicity_tol: 1e-7,
        }
    }
}

impl ModalOptions {
    pub fn validate(&self) -> Result<()> {
        if !(self.rigid_below_hz.is_finite() && self.rigid_below_hz >= 0.0) {
            return Err(Error::arg(
                "rigid_below_hz",
                format!("must be finite and >= 0, got {}", self.rigid_below_hz),
            ));
        }
        if !(self.multiplicity_tol.is_finite() && self.multiplicity_tol >= 0.0 && self.multiplicity_tol < 1.0) {
            return Err(Error::arg(
                "multiplicity_tol",
                format!("must be in [0, 1), got {}", self.multiplicity_tol),
            ));
        }
        Ok(())
    }
}

/// Symmetry class of a mode (Lin & Parker 1999 in plane; axial/tilting out of plane).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    Rotational,
    Translational,
    Planet,
    Axial,
    Tilting,
}

impl Named for ModeKind {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("rotational", ModeKind::Rotational),
        ("translational", ModeKind::Translational),
        ("planet", ModeKind::Planet),
        ("axial", ModeKind::Axial),
        ("tilting", ModeKind::Tilting),
    ];
}

impl ModeKind {
    fn of(in_plane: bool, h: Harmonic) -> Self {
        match (in_plane, h) {
            (_, Harmonic::Other) => ModeKind::Planet,
            (true, Harmonic::Zero) => ModeKind::Rotational,
            (true, Harmonic::One) => ModeKind::Translational,
            (false, Harmonic::Zero) => ModeKind::Axial,
            (false, Harmonic::One) => ModeKind::Tilting,
        }
    }
}

/// Result of the eigen-analysis. Columns of the matrices are modes, in ascending frequency.
#[derive(Debug, Clone)]
pub struct Modes {
    pub dof_labels: Vec<String>,
    pub freq_hz: Vec<f64>,
    /// Mass-normalised shapes (φᵀMφ = 1), n_dof × n_modes, largest component positive.
    pub shapes: DMatrix<f64>,
    pub kind: Vec<ModeKind>,
    pub in_plane: Vec<bool>,
    /// Size of the multiplet a mode belongs to, and the multiplet's index (0, 1, ... in frequency order).
    pub multiplicity: Vec<usize>,
    pub multiplet: Vec<usize>,
    /// Share of the modal strain energy per element group (rows; names in `strain_energy_names`).
    pub strain_energy: DMatrix<f64>,
    pub strain_energy_names: Vec<String>,
    /// Share of the modal kinetic energy per body (rows; names in `kinetic_energy_names`).
    pub kinetic_energy: DMatrix<f64>,
    pub kinetic_energy_names: Vec<String>,
    pub rigid_freq_hz: Vec<f64>,
    pub rigid_shapes: DMatrix<f64>,
}

/// One eigenpair with its family.
#[derive(Debug, Clone)]
pub(crate) struct Eigenpair {
    pub freq_hz: f64,
    /// Full-length (all 6 DOFs per body) mass-normalised shape.
    pub shape: DVector<f64>,
    pub in_plane: bool,
}

/// Strain and kinetic energies of shapes, from the element forms of an assembly.
pub(crate) struct Energies<'a> {
    s: &'a Assembly,
    forms: Vec<EnergyForm>,
}

impl<'a> Energies<'a> {
    pub fn new(s: &'a Assembly) -> Self {
        Energies {
            s,
            forms: s.energy_forms(),
        }
    }

    /// Strain energy per element group, meshes at k̄.
    pub fn strain(&self, q: &[f64]) -> Vec<f64> {
        let mut e = vec![0.0; self.s.groups.len()];
        for f in &self.forms {
            e[f.group] += f.value(q);
        }
        e
    }

    /// ω from element energies: ω² = Σ strain / Σ kinetic (per unit ω²), both sums of squares.
    pub fn rayleigh_hz(&self, q: &DVector<f64>) -> f64 {
        let se: f64 = self.forms.iter().map(|f| f.value(q.as_slice())).sum();
        let ke: f64 = self.s.kinetic_energies(q.as_slice()).iter().sum();
        (se / ke).max(0.0).sqrt() / (2.0 * PI)
    }
}

/// The DOFs of `dofs` that K couples, directly or through others (connected components of its non-zeros), each
/// ascending. Exact zeros are structural here (a zero stiffness, an uncoupled direction), so every component is
/// an independent eigenproblem; identical uncoupled subsystems give exactly equal frequencies.
fn components(k: &DMatrix<f64>, dofs: &[usize]) -> Vec<Vec<usize>> {
    let mut seen = vec![false; dofs.len()];
    let mut out = vec![];
    for start in 0..dofs.len() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let (mut stack, mut comp) = (vec![start], vec![]);
        while let Some(i) = stack.pop() {
            comp.push(dofs[i]);
            for j in 0..dofs.len() {
                if !seen[j] && k[(dofs[i], dofs[j])] != 0.0 {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        comp.sort_unstable();
        out.push(comp);
    }
    out
}

/// Every eigenpair of K̄ (in-plane family, then out-of-plane unless `planar`), each family ascending.
pub(crate) fn eigenpairs(s: &Assembly, energies: &Energies, planar: bool) -> Result<Vec<Vec<Eigenpair>>> {
    let k = s.k_mean();
    if k.iter().any(|x| !x.is_finite()) {
        return Err(Error::numerical("the stiffness matrix has non-finite entries"));
    }
    let m = s.mass_diagonal();
    let families: &[bool] = if planar { &[true] } else { &[true, false] };
    let mut out = Vec::with_capacity(families.len());
    for &family in families {
        let dofs: Vec<usize> = (0..s.n_dof()).filter(|g| in_plane(g % 6) == family).collect();
        let mut pairs: Vec<Eigenpair> = vec![];
        for comp in components(&k, &dofs) {
            let inv_sqrt: Vec<f64> = comp.iter().map(|&g| 1.0 / m[g].sqrt()).collect();
            let a = DMatrix::from_fn(comp.len(), comp.len(), |i, j| {
                k[(comp[i], comp[j])] * inv_sqrt[i] * inv_sqrt[j]
            });
            let eig = SymmetricEigen::new(a);
            pairs.extend((0..comp.len()).map(|c| {
                let mut shape = DVector::zeros(s.n_dof());
                for (i, &g) in comp.iter().enumerate() {
                    shape[g] = eig.eigenvectors[(i, c)] * inv_sqrt[i];
                }
                Eigenpair {
                    freq_hz: energies.rayleigh_hz(&shape),
                    shape,
                    in_plane: family,
                }
            }));
        }
        // A mass or inertia many orders of magnitude below the others (1e-300 kg·m²) overflows M^-1/2 K M^-1/2:
        // its modes come out non-finite, which is refused rather than returned.
        if pairs
            .iter()
            .any(|p| !p.freq_hz.is_finite() || p.shape.iter().any(|v| !v.is_finite()))
        {
            let (lo, hi) = dofs
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), &g| (lo.min(m[g]), hi.max(m[g])));
            return Err(Error::numerical(format!(
                "the eigen-analysis gave non-finite modes: the masses and inertias span {lo:e} to {hi:e} (kg, \
                 kg·m²), too far apart for double precision"
            )));
        }
        pairs.sort_by(|x, y| x.freq_hz.total_cmp(&y.freq_hz));
        out.push(pairs);
    }
    Ok(out)
}

/// Rigid-body modes in ascending frequency with the sign of [`fix_sign`].
fn ordered(mut rigid: Vec<Eigenpair>) -> Vec<Eigenpair> {
    rigid.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    rigid.iter_mut().for_each(|p| fix_sign(&mut p.shape));
    rigid
}

/// The rigid-body modes (below `below_hz`) of the full assembly.
pub(crate) fn rigid_modes(s: &Assembly, below_hz: f64) -> Result<Vec<Eigenpair>> {
    Ok(ordered(
        eigenpairs(s, &Energies::new(s), false)?
            .into_iter()
            .flatten()
            .filter(|p| p.freq_hz < below_hz)
            .collect(),
    ))
}

/// Index ranges of runs of modes whose consecutive relative gaps are within `tol`.
fn multiplets(freq: &[f64], tol: f64) -> Vec<std::ops::Range<usize>> {
    let mut runs = vec![];
    let mut start = 0;
    for i in 1..=freq.len() {
        if i == freq.len() || freq[i] - freq[i - 1] > tol * freq[i - 1] {
            runs.push(start..i);
            start = i;
        }
    }
    runs
}

/// Rotate a multiplet's basis so that each vector lies in one (harmonic, stage) class where the multiplet is a
/// direct sum of such pieces: the class projectors commute, so the eigenvectors of Σ w_c P_c (distinct weights)
/// inside the multiplet are class-pure. Any orthonormal rotation of a degenerate eigenspace is an eigenbasis.
fn align(basis: &ClassBasis, shapes: &mut [DVector<f64>]) {
    let coords: Vec<DVector<f64>> = shapes.iter().map(|q| basis.coordinates(q)).collect();
    let weight = |c: &Class| 1.0 + c.harmonic as usize as f64 + 3.0 * c.stage as f64;
    let n = shapes.len();
    let w: Vec<f64> = basis.classes().iter().map(weight).collect();
    let g: DMatrix<f64> = DMatrix::from_fn(n, n, |i, j| {
        coords[i]
            .iter()
            .zip(coords[j].iter())
            .zip(&w)
            .map(|((a, b), w)| w * a * b)
            .sum()
    });
    let eig = SymmetricEigen::new(g);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let rotated: Vec<DVector<f64>> = order
        .iter()
        .map(|&c| {
            shapes
                .iter()
                .enumerate()
                .fold(DVector::zeros(shapes[0].len()), |acc, (i, q)| {
                    acc + q * eig.eigenvectors[(i, c)]
                })
        })
        .collect();
    shapes.clone_from_slice(&rotated);
}

/// Kinetic-energy share of each harmonic class (summed over stages) of a mass-normalised shape.
fn harmonic_shares(basis: &ClassBasis, q: &DVector<f64>) -> [f64; 3] {
    let mut e = [0.0; 3];
    for (c, x) in basis.classes().iter().zip(basis.coordinates(q).iter()) {
        e[c.harmonic as usize] += x * x;
    }
    e
}

/// Deterministic sign: the largest-magnitude component is positive.
fn fix_sign(q: &mut DVector<f64>) {
    let i = q.iamax();
    if q[i] < 0.0 {
        q.neg_mut();
    }
}

/// Columns `cols` as a matrix restricted to `rows`.
fn matrix(cols: &[DVector<f64>], rows: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| cols[j][rows[i]])
}

/// Energy shares (rows: groups or bodies) of each shape.
fn shares(cols: &[DVector<f64>], f: impl Fn(&[f64]) -> Vec<f64>, n_rows: usize) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n_rows, cols.len());
    for (j, q) in cols.iter().enumerate() {
        let e = f(q.as_slice());
        let total: f64 = e.iter().sum();
        for (i, x) in e.iter().enumerate() {
            out[(i, j)] = if total > 0.0 { x / total } else { 0.0 };
        }
    }
    out
}

/// Modes of `s` (in-plane only when `planar`; shapes then have 3 DOFs per body).
pub(crate) fn analyse(s: &Assembly, planar: bool, opts: &ModalOptions) -> Result<Modes> {
    opts.validate()?;
    let basis = ClassBasis::new(s);
    let energies = Energies::new(s);
    /// An elastic mode before the two families are merged; `key` names its multiplet.
    struct Elastic {
        freq_hz: f64,
        shape: DVector<f64>,
        in_plane: bool,
        kind: ModeKind,
        key: usize,
    }
    let mut rigid: Vec<Eigenpair> = vec![];
    let mut elastic: Vec<Elastic> = vec![];
    let mut keys: Vec<(f64, usize)> = vec![];
    for family in eigenpairs(s, &energies, planar)? {
        let (low, high): (Vec<Eigenpair>, Vec<Eigenpair>) =
            family.into_iter().partition(|p| p.freq_hz < opts.rigid_below_hz);
        rigid.extend(low);
        let freq: Vec<f64> = high.iter().map(|p| p.freq_hz).collect();
        for run in multiplets(&freq, opts.multiplicity_tol) {
            let mut shapes: Vec<DVector<f64>> = high[run.clone()].iter().map(|p| p.shape.clone()).collect();
            let rotated = shapes.len() > 1;
            if rotated {
                align(&basis, &mut shapes);
            }
            let key = keys.len();
            keys.push((freq[run.start], key));
            let plane = high[run.start].in_plane;
            for (i, mut shape) in shapes.into_iter().enumerate() {
                fix_sign(&mut shape);
                let e = harmonic_shares(&basis, &shape);
                let h = [Harmonic::Zero, Harmonic::One, Harmonic::Other]
                    [(0..3).max_by(|&a, &b| e[a].total_cmp(&e[b])).expect("three classes")];
                let freq_hz = if rotated {
                    energies.rayleigh_hz(&shape)
                } else {
                    freq[run.start + i]
                };
                elastic.push(Elastic {
                    freq_hz,
                    shape,
                    in_plane: plane,
                    kind: ModeKind::of(plane, h),
                    key,
                });
            }
        }
    }
    // Merge the families by multiplet frequency, keeping each multiplet together.
    keys.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut rank = vec![0; keys.len()];
    for (pos, (_, key)) in keys.iter().enumerate() {
        rank[*key] = pos;
    }
    elastic.sort_by_key(|m| rank[m.key]);
    let size = |key: usize| elastic.iter().filter(|m| m.key == key).count();

    let rows: Vec<usize> = (0..s.n_dof()).filter(|g| !planar || in_plane(g % 6)).collect();
    let all_labels = s.dof_labels();
    let shapes: Vec<DVector<f64>> = elastic.iter().map(|m| m.shape.clone()).collect();
    let rigid = ordered(rigid);
    Ok(Modes {
        dof_labels: rows.iter().map(|&g| all_labels[g].clone()).collect(),
        freq_hz: elastic.iter().map(|m| m.freq_hz).collect(),
        shapes: matrix(&shapes, &rows),
        kind: elastic.iter().map(|m| m.kind).collect(),
        in_plane: elastic.iter().map(|m| m.in_plane).collect(),
        multiplicity: elastic.iter().map(|m| size(m.key)).collect(),
        multiplet: elastic.iter().map(|m| rank[m.key]).collect(),
        strain_energy: shares(&shapes, |q| energies.strain(q), s.groups.len()),
        strain_energy_names: s.groups.clone(),
        kinetic_energy: shares(&shapes, |q| s.kinetic_energies(q), s.body_names.len()),
        kinetic_energy_names: s.body_names.clone(),
        rigid_freq_hz: rigid.iter().map(|p| p.freq_hz).collect(),
        rigid_shapes: matrix(&rigid.iter().map(|p| p.shape.clone()).collect::<Vec<_>>(), &rows),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multiplets_split_at_relative_gaps() {
        let f = [1.0, 1.0 + 1e-9, 2.0, 3.0, 3.0, 3.0 * (1.0 + 5e-8)];
        let runs = multiplets(&f, 1e-7);
        assert_eq!(runs, vec![0..2, 2..3, 3..6]);
    }
}
