//! Pairing identified modes with model modes (docs/calibration.md §2).
//!
//! Model modes are counted by multiplet: a translational pair is one mode, as an identification sees it. Three
//! rules pair n targets with the multiplets at or above the band's low edge:
//! - `order`: the k-th target with the k-th multiplet, a complete spectrum. A NaN target holds its place (a mode
//!   that is there but was not observed). Multiplets left inside the band after the n-th are *unused*; the
//!   objective pushes them out of the band (docs/calibration.md §3).
//! - `nearest`: the assignment minimising Σ (ln f_model − ln f_target)² (Hungarian algorithm).
//! - `mac`: the assignment minimising Σ [(1 − MAC) + (ln f_model − ln f_target)²], MAC between the target's shape
//!   and the multiplet's subspace at the sensor DOFs. The frequency term keeps shapes that a few sensors cannot tell
//!   apart (a rotational mode at 80 Hz and one at 5 kHz move the planets alike) from being confused.
//!
//! `nearest` and `mac` choose among all the model's multiplets, so that a mode the data place in the band is found
//! while the model still has it outside. With `order`, while the model has fewer than n multiplets in the band (a
//! start far from the data), the missing ones are the next multiplets above it; fewer than n multiplets above the
//! low edge at all make the pairing impossible (with `nearest` and `mac`, fewer than n multiplets at all).

use crate::error::{Error, Result};
use crate::model::Modes;
use crate::named::Named;

/// The pairing rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    Order,
    Nearest,
    Mac,
}

impl Named for Pairing {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("order", Pairing::Order),
        ("nearest", Pairing::Nearest),
        ("mac", Pairing::Mac),
    ];
}

/// Which model modes take part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Every mode.
    All,
    /// Modes in (x, y, θz), the ones tangential and radial sensors on the rings see.
    InPlane,
    /// Modes in (z, θx, θy).
    OutOfPlane,
}

impl Named for Family {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("all", Family::All),
        ("in_plane", Family::InPlane),
        ("out_of_plane", Family::OutOfPlane),
    ];
}

/// One model multiplet: its members (indices into `Modes`) and the mean of their ln f.
#[derive(Debug, Clone, PartialEq)]
pub struct Multiplet {
    pub members: Vec<usize>,
    pub log_freq: f64,
}

impl Multiplet {
    pub fn freq_hz(&self) -> f64 {
        self.log_freq.exp()
    }
}

/// The multiplets of `modes` in `family`, ascending.
pub fn multiplets(modes: &Modes, family: Family) -> Vec<Multiplet> {
    let n = modes.multiplet.iter().max().map_or(0, |m| m + 1);
    let mut out: Vec<Multiplet> = vec![
        Multiplet {
            members: vec![],
            log_freq: 0.0
        };
        n
    ];
    for (k, &j) in modes.multiplet.iter().enumerate() {
        out[j].members.push(k);
    }
    out.retain(|m| {
        let plane = modes.in_plane[m.members[0]];
        match family {
            Family::All => true,
            Family::InPlane => plane,
            Family::OutOfPlane => !plane,
        }
    });
    for m in &mut out {
        m.log_freq = m.members.iter().map(|&k| modes.freq_hz[k].ln()).sum::<f64>() / m.members.len() as f64;
    }
    out
}

/// A pairing: for each target its multiplet (index into the multiplet list; none for an unobserved target under
/// `nearest` and `mac`), and the unused multiplets that lie inside the band.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    pub multiplet: Vec<Option<usize>>,
    pub unused_in_band: Vec<usize>,
}

/// Shapes of the targets at sensor DOFs, for the `mac` rule: (DOF indices, real and imaginary parts, each
/// n_dofs × n_targets in column order).
#[derive(Debug, Clone, PartialEq)]
pub struct TargetShapes {
    pub dofs: Vec<usize>,
    pub re: Vec<Vec<f64>>,
    pub im: Vec<Vec<f64>>,
}

/// Pair `targets` (Hz; NaN not observed) with `list` (the multiplets of `modes`) under `rule` in `band` (Hz).
pub fn pair(
    rule: Pairing,
    targets: &[f64],
    list: &[Multiplet],
    modes: &Modes,
    band: (f64, f64),
    shapes: Option<&TargetShapes>,
) -> Result<Paired> {
    let in_band_from = list.iter().position(|m| m.freq_hz() >= band.0).unwrap_or(list.len());
    let first = if rule == Pairing::Order { in_band_from } else { 0 };
    let above = &list[first..];
    let n = targets.len();
    if above.len() < n {
        return Err(Error::numerical(format!(
            "pairing: {n} targets but the model has only {} multiplets{}",
            above.len(),
            if rule == Pairing::Order {
                format!(" above {:.1} Hz", band.0)
            } else {
                String::new()
            }
        )));
    }
    let in_band = list[in_band_from..]
        .iter()
        .take_while(|m| m.freq_hz() <= band.1)
        .count();
    let candidates = above.len();
    let multiplet: Vec<Option<usize>> = match rule {
        Pairing::Order => (first..first + n).map(Some).collect(),
        Pairing::Nearest | Pairing::Mac => {
            let observed: Vec<usize> = (0..n).filter(|&i| targets[i].is_finite()).collect();
            let cost: Vec<Vec<f64>> = observed
                .iter()
                .map(|&i| {
                    (0..candidates)
                        .map(|c| match (rule, shapes) {
                            (Pairing::Mac, Some(s)) => {
                                1.0 - mac(s, i, &above[c], modes) + (above[c].log_freq - targets[i].ln()).powi(2)
                            }
                            _ => (above[c].log_freq - targets[i].ln()).powi(2),
                        })
                        .collect()
                })
                .collect();
            let assigned = hungarian(&cost);
            let mut out = vec![None; n];
            for (row, &i) in observed.iter().enumerate() {
                out[i] = Some(first + assigned[row]);
            }
            out
        }
    };
    let unused_in_band = (in_band_from..in_band_from + in_band)
        .filter(|j| !multiplet.contains(&Some(*j)))
        .collect();
    Ok(Paired {
        multiplet,
        unused_in_band,
    })
}

/// MAC between target `i`'s shape and the subspace of multiplet `m` at the sensor DOFs: ‖P ψ‖²/‖ψ‖² with P the
/// orthogonal projector onto the span of the members' (real) shapes there.
fn mac(s: &TargetShapes, i: usize, m: &Multiplet, modes: &Modes) -> f64 {
    let rows = s.dofs.len();
    let basis = nalgebra::DMatrix::from_fn(rows, m.members.len(), |r, c| modes.shapes[(s.dofs[r], m.members[c])]);
    let q = basis.qr().q();
    let norm2: f64 = (0..rows).map(|r| s.re[i][r].powi(2) + s.im[i][r].powi(2)).sum();
    if norm2 == 0.0 {
        return 0.0;
    }
    let mut projected = 0.0;
    for c in 0..q.ncols() {
        let (a, b) = (0..rows).fold((0.0, 0.0), |(a, b), r| {
            (a + q[(r, c)] * s.re[i][r], b + q[(r, c)] * s.im[i][r])
        });
        projected += a * a + b * b;
    }
    (projected / norm2).clamp(0.0, 1.0)
}

/// Minimum-cost assignment of every row to a distinct column (rows ≤ columns), by shortest augmenting paths with
/// potentials (the O(n²m) Hungarian algorithm). Returns the column of each row.
pub(crate) fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    if n == 0 {
        return vec![];
    }
    let m = cost[0].len();
    debug_assert!(m >= n);
    // 1-based with a virtual column 0; u, v potentials, way[] the augmenting path, owner[j] the row of column j.
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut owner, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=m {
                if !used[j] {
                    let reduced = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if reduced < min_to[j] {
                        min_to[j] = reduced;
                        way[j] = j0;
                    }
                    if min_to[j] < delta {
                        delta = min_to[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![0; n];
    for j in 1..=m {
        if owner[j] > 0 {
            out[owner[j] - 1] = j - 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every assignment of rows to distinct columns, by brute force.
    fn best(cost: &[Vec<f64>]) -> f64 {
        fn go(cost: &[Vec<f64>], row: usize, used: &mut Vec<bool>) -> f64 {
            if row == cost.len() {
                return 0.0;
            }
            let mut b = f64::INFINITY;
            for j in 0..used.len() {
                if !used[j] {
                    used[j] = true;
                    b = b.min(cost[row][j] + go(cost, row + 1, used));
                    used[j] = false;
                }
            }
            b
        }
        go(cost, 0, &mut vec![false; cost[0].len()])
    }

    #[test]
    fn hungarian_finds_the_optimal_assignment() {
        // Deterministic pseudo-random costs, square and rectangular.
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (n, m) in [(1, 1), (3, 3), (4, 6), (6, 6), (5, 8)] {
            for _ in 0..20 {
                let cost: Vec<Vec<f64>> = (0..n).map(|_| (0..m).map(|_| next()).collect()).collect();
                let cols = hungarian(&cost);
                let mut seen = cols.clone();
                seen.sort_unstable();
                seen.dedup();
                assert_eq!(seen.len(), n, "columns are distinct");
                let total: f64 = cols.iter().enumerate().map(|(i, &j)| cost[i][j]).sum();
                assert!(
                    (total - best(&cost)).abs() < 1e-12,
                    "{n}x{m}: {total} vs {}",
                    best(&cost)
                );
            }
        }
    }
}
