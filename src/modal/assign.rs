//! Linear assignment (the Hungarian problem): pair rows with columns of a cost matrix at the least total cost, each
//! row and column at most once. Used to track modes across loads (docs/algorithms.md §3.8).
//!
//! Shortest augmenting paths with row and column potentials (Kuhn–Munkres in the form of Jonker and Volgenant):
//! rows are added one at a time, each by a Dijkstra search over reduced costs c_ij − u_i − v_j ≥ 0 from the new
//! row to a free column, then the path is flipped; O(n²m) for n ≤ m rows and columns. A non-finite cost forbids a
//! pair: such pairs cost more than every allowed assignment together, so the result has the most allowed pairs
//! there can be and, among those, the least total cost; forbidden pairs are then dropped from it.

use crate::error::{Error, Result};

/// For each row of the row-major `n_rows × n_cols` matrix `cost`, its column (None when unpaired).
pub fn linear_assignment(cost: &[f64], n_rows: usize, n_cols: usize) -> Result<Vec<Option<usize>>> {
    if cost.len() != n_rows * n_cols {
        return Err(Error::arg(
            "cost",
            format!("has {} values for {n_rows} × {n_cols}", cost.len()),
        ));
    }
    if cost.iter().any(|c| c.is_nan()) {
        return Err(Error::arg("cost", "contains NaN (use inf to forbid a pair)"));
    }
    if n_rows == 0 || n_cols == 0 {
        return Ok(vec![None; n_rows]);
    }
    // Forbidden pairs: a cost above any sum of allowed ones (finite costs shifted to be ≥ 0).
    let finite: Vec<f64> = cost.iter().copied().filter(|c| c.is_finite()).collect();
    let lo = finite.iter().copied().fold(0.0, f64::min);
    let span = finite.iter().map(|c| c - lo).fold(0.0, f64::max);
    let big = (span + 1.0) * (n_rows.min(n_cols) + 1) as f64;
    let at = |i: usize, j: usize| {
        let c = cost[i * n_cols + j];
        if c.is_finite() {
            c - lo
        } else {
            big
        }
    };
    // Solve with rows ≤ columns (transpose otherwise).
    let pairs = if n_rows <= n_cols {
        solve(n_rows, n_cols, at)
    } else {
        let col_of_row = solve(n_cols, n_rows, |i, j| at(j, i));
        let mut out = vec![None; n_rows];
        for (j, r) in col_of_row.into_iter().enumerate() {
            out[r] = Some(j);
        }
        return Ok(drop_forbidden(out, cost, n_cols));
    };
    Ok(drop_forbidden(pairs.into_iter().map(Some).collect(), cost, n_cols))
}

fn drop_forbidden(pairs: Vec<Option<usize>>, cost: &[f64], n_cols: usize) -> Vec<Option<usize>> {
    pairs
        .into_iter()
        .enumerate()
        .map(|(i, j)| j.filter(|&j| cost[i * n_cols + j].is_finite()))
        .collect()
}

/// The column of each of `n ≤ m` rows in a least-cost complete assignment of the costs `c(i, j)` ≥ 0.
fn solve(n: usize, m: usize, c: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based with a virtual column 0, as the textbook formulation: p[j] is the row paired with column j.
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut p, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let (mut delta, mut j1) = (f64::INFINITY, 0);
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let cur = c(i0 - 1, j - 1) - u[i0] - v[j];
                if cur < minv[j] {
                    minv[j] = cur;
                    way[j] = j0;
                }
                if minv[j] < delta {
                    delta = minv[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        // Flip the augmenting path.
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut col = vec![0; n];
    for j in 1..=m {
        if p[j] > 0 {
            col[p[j] - 1] = j - 1;
        }
    }
    col
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (number of allowed pairs, their total cost) of an assignment.
    fn score(cost: &[f64], m: usize, a: &[Option<usize>]) -> (usize, f64) {
        let pairs: Vec<(usize, usize)> = a.iter().enumerate().filter_map(|(i, j)| j.map(|j| (i, j))).collect();
        (pairs.len(), pairs.iter().map(|(i, j)| cost[i * m + j]).sum())
    }

    /// The best (most allowed pairs, then least cost) over every injective map of rows to columns or none.
    fn brute(cost: &[f64], n: usize, m: usize) -> (usize, f64) {
        fn go(cost: &[f64], n: usize, m: usize, i: usize, used: &mut Vec<bool>, acc: (usize, f64)) -> (usize, f64) {
            if i == n {
                return acc;
            }
            let mut best = go(cost, n, m, i + 1, used, acc);
            for j in 0..m {
                let c = cost[i * m + j];
                if !used[j] && c.is_finite() {
                    used[j] = true;
                    let r = go(cost, n, m, i + 1, used, (acc.0 + 1, acc.1 + c));
                    used[j] = false;
                    if r.0 > best.0 || (r.0 == best.0 && r.1 < best.1 - 1e-12) {
                        best = r;
                    }
                }
            }
            best
        }
        go(cost, n, m, 0, &mut vec![false; m], (0, 0.0))
    }

    #[test]
    fn agrees_with_brute_force_on_random_rectangular_gated_matrices() {
        // A small linear congruential generator: reproducible without a dependency.
        let mut s: u64 = 12345;
        let mut rand = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..300 {
            let (n, m) = (1 + case % 5, 1 + (case / 5) % 6);
            let cost: Vec<f64> = (0..n * m)
                .map(|_| {
                    let x = rand();
                    if x < 0.2 {
                        f64::INFINITY
                    } else {
                        10.0 * rand() - 3.0
                    }
                })
                .collect();
            let a = linear_assignment(&cost, n, m).unwrap();
            let mut seen = vec![false; m];
            for j in a.iter().flatten() {
                assert!(!seen[*j], "column {j} used twice");
                seen[*j] = true;
            }
            let (got, want) = (score(&cost, m, &a), brute(&cost, n, m));
            assert_eq!(got.0, want.0, "case {case}: {n}×{m} pairs");
            assert!(
                (got.1 - want.1).abs() < 1e-9,
                "case {case}: cost {} vs {}",
                got.1,
                want.1
            );
        }
    }

    #[test]
    fn bad_costs_are_refused_and_empty_sides_pair_nothing() {
        assert!(linear_assignment(&[1.0, f64::NAN], 1, 2)
            .unwrap_err()
            .to_string()
            .starts_with("cost:"));
        assert!(linear_assignment(&[1.0], 1, 2)
            .unwrap_err()
            .to_string()
            .starts_with("cost:"));
        assert_eq!(linear_assignment(&[], 3, 0).unwrap(), vec![None; 3]);
        assert_eq!(linear_assignment(&[f64::INFINITY; 4], 2, 2).unwrap(), vec![None, None]);
    }
}
