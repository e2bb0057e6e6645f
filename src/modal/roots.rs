//! Roots of the monic matrix polynomial P(x) = I xⁿ + Σ_{m<n} C_m x^m (n_ref × n_ref real blocks): the
//! eigenvalues of its block companion matrix.
//!
//! A stabilization diagram needs them at every order, and the companion QR (O((n·n_ref)³) per order) was
//! 90 % of the diagram's time. Order n's roots are order n − 1's, moved a little, plus n_ref new ones, so the
//! Ehrlich–Aberth simultaneous Newton iteration on det P(x) started there converges in a few sweeps of
//! O((n·n_ref)²) each. Where it does not converge, the companion QR answers.

use crate::error::Result;
use crate::modal::linalg::eigenvalues;
use faer::{c64, Mat};

/// Sweeps before giving up on the iteration.
const MAX_SWEEPS: usize = 60;
/// Relative distance from the real axis under which a starting root is taken as real…
const REAL_TOL: f64 = 1e-12;
/// …and under which an iterated pair splits into two roots that move on their own; so does a pair still moving
/// after `SPLIT_SWEEPS` (most roots are final by then; a pair whose roots must become real circles instead).
const SPLIT_TOL: f64 = 1e-7;
const SPLIT_SWEEPS: usize = 8;
/// A root is final once its Newton–Aberth correction w is below this fraction of its modulus (what is left
/// after it is O(|w|²), under the rounding floor)…
const ROOT_TOL: f64 = 1e-10;
/// …or below this one and no longer shrinking (at least halving per sweep): the rounding floor of evaluating
/// det P near clustered roots, 1e-12 to 1e-11 at order 40 of the benchmark case, where the companion QR's
/// forward error is of the same size. (Expanding det P into scalar coefficients first raised it to 1e-8.)
const FLOOR_TOL: f64 = 1e-9;

/// Eigenvalues of the block companion of P; `c` holds C_0…C_{n−1}, each row-major.
pub fn companion_roots(c: &[f64], n: usize, ni: usize) -> Result<Vec<c64>> {
    let nn = n * ni;
    let mut comp = vec![0.0; nn * nn];
    for r in 0..nn - ni {
        comp[r * nn + r + ni] = 1.0;
    }
    for blk in 0..n {
        for i in 0..ni {
            for i2 in 0..ni {
                comp[(nn - ni + i) * nn + blk * ni + i2] = -c[(blk * ni + i) * ni + i2];
            }
        }
    }
    eigenvalues(&comp, nn)
}

/// Roots of P, warm-started from `previous` (the roots of the polynomial one degree lower, or none).
pub fn roots(c: &[f64], n: usize, ni: usize, previous: Option<&[c64]>) -> Result<Vec<c64>> {
    if let Some(prev) = previous.filter(|p| p.len() + ni == n * ni) {
        // The new roots start on a circle of the old roots' typical modulus, off the real axis and apart.
        let scale = (prev.iter().map(|x| x.norm().max(1e-300).ln()).sum::<f64>() / prev.len().max(1) as f64).exp();
        let fresh = |k: usize| {
            let phi = 0.7 + 2.0 * std::f64::consts::PI * k as f64 / ni as f64;
            c64::new(phi.cos(), phi.sin()) * scale
        };
        // P is real: its roots are real or conjugate pairs. Iterating one root of each pair halves the work.
        let mut start = symmetric_start(prev).unwrap_or_else(|| prev.iter().map(|x| (*x, Kind::Free)).collect());
        start.extend((0..ni / 2).map(|k| (fresh(k), Kind::Pair)));
        if ni % 2 == 1 {
            start.push((c64::new(-scale, 0.0), Kind::Free));
        }
        if let Some(found) = aberth(c, n, ni, start) {
            return Ok(found);
        }
    } else if let Some(found) = aberth(c, n, ni, cold_start(c, n, ni)) {
        return Ok(found);
    }
    companion_roots(c, n, ni)
}

/// Pairs spread evenly round the circle whose radius is the roots' geometric mean, |det C_0|^{1/(n·n_ref)},
/// off the real axis (and one real root for an odd degree).
fn cold_start(c: &[f64], n: usize, ni: usize) -> Vec<(c64, Kind)> {
    let deg = n * ni;
    let c0 = Mat::from_fn(ni, ni, |i, j| c[i * ni + j]);
    let det = c0.determinant().abs();
    let r = if det > 0.0 && det.is_finite() {
        det.powf(1.0 / deg as f64)
    } else {
        1.0
    };
    let pairs = deg / 2;
    let mut start: Vec<(c64, Kind)> = (0..pairs)
        .map(|k| {
            let phi = std::f64::consts::PI * (k as f64 + 0.5) / pairs as f64;
            (c64::new(phi.cos(), phi.sin()) * r, Kind::Pair)
        })
        .collect();
    if deg % 2 == 1 {
        start.push((c64::new(-r, 0.0), Kind::Free));
    }
    start
}

/// How an entry of the iteration's list of roots moves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Iterated, kept in the upper half plane, with its conjugate as a `Mirror` entry.
    Pair,
    /// The conjugate of a `Pair`, not iterated.
    Mirror,
    /// Iterated on its own (real roots, and pairs that drew near the real axis and split).
    Free,
}

/// One root per conjugate pair (Im > 0) and the real roots (within `REAL_TOL` of the axis) of `roots`, if as
/// many lie above the axis as below (exactly so for a companion QR's and a symmetric iteration's output, to
/// rounding for a free iteration's); None otherwise.
fn symmetric_start(roots: &[c64]) -> Option<Vec<(c64, Kind)>> {
    let side = |x: &c64| {
        if x.im.abs() <= REAL_TOL * x.norm() {
            0
        } else {
            x.im.signum() as i32
        }
    };
    let upper = roots.iter().filter(|x| side(x) > 0).count();
    let lower = roots.iter().filter(|x| side(x) < 0).count();
    (upper == lower).then(|| {
        roots
            .iter()
            .filter(|x| side(x) >= 0)
            .map(|x| match side(x) {
                0 => (*x, Kind::Free),
                _ => (*x, Kind::Pair),
            })
            .collect()
    })
}

/// Ehrlich–Aberth iteration (Gauss–Seidel order) from `start` (`Pair`s and `Free` roots); every root of P, or
/// None if it does not converge. The list holds all roots of P: the starting ones, then the pairs' mirrors.
fn aberth(c: &[f64], n: usize, ni: usize, start: Vec<(c64, Kind)>) -> Option<Vec<c64>> {
    let mut kinds: Vec<Kind> = start.iter().map(|(_, k)| *k).collect();
    let mut mirror = vec![usize::MAX; start.len()];
    for i in 0..start.len() {
        if kinds[i] == Kind::Pair {
            mirror[i] = kinds.len();
            kinds.push(Kind::Mirror);
        }
    }
    let full = kinds.len();
    if full != n * ni {
        return None;
    }
    mirror.resize(full, usize::MAX);
    let (mut xr, mut xi) = (vec![0.0; full], vec![0.0; full]);
    let put = |xr: &mut [f64], xi: &mut [f64], kinds: &[Kind], i: usize, v: c64| {
        (xr[i], xi[i]) = (v.re, v.im);
        if kinds[i] == Kind::Pair {
            (xr[mirror[i]], xi[mirror[i]]) = (v.re, -v.im);
        }
    };
    for (i, (v, _)) in start.iter().enumerate() {
        put(&mut xr, &mut xi, &kinds, i, *v);
    }
    let mut done = vec![false; full];
    let mut last = vec![f64::INFINITY; full];
    let mut work = Newton::new(c, n, ni);
    let mut ratios = vec![c64::new(0.0, 0.0); full];
    for sweep in 0..MAX_SWEEPS {
        // A root's Newton ratio depends on that root only, so taking them all before the updates is still the
        // Gauss–Seidel sweep, and lets Horner run on several roots at once.
        let moving: Vec<usize> = (0..full).filter(|&i| !done[i] && kinds[i] != Kind::Mirror).collect();
        work.ratios(&moving, &xr, &xi, &mut ratios);
        let mut all = true;
        for &i in &moving {
            let ratio = ratios[i];
            let w = if ratio.norm() == 0.0 {
                ratio
            } else {
                let (sr, si) = reciprocal_sum(&xr, &xi, i);
                ratio / (c64::new(1.0, 0.0) - ratio * c64::new(sr, si))
            };
            if !(w.re.is_finite() && w.im.is_finite()) {
                return None;
            }
            let mut x = c64::new(xr[i], xi[i]) - w;
            if kinds[i] == Kind::Pair {
                if x.im < 0.0 {
                    x = x.conj(); // the same pair, named by its other root
                }
                if x.im <= SPLIT_TOL * x.norm() || sweep >= SPLIT_SWEEPS {
                    // Near the axis, or still moving after a few sweeps, the pair may have to become two real
                    // roots: both iterate on their own.
                    let k = mirror[i];
                    (kinds[i], kinds[k], done[k]) = (Kind::Free, Kind::Free, false);
                    (xr[k], xi[k]) = (x.re * (1.0 + SPLIT_TOL), -x.im);
                    all = false;
                }
            }
            put(&mut xr, &mut xi, &kinds, i, x);
            let rel = w.norm() / xr[i].hypot(xi[i]);
            if rel <= ROOT_TOL || (rel <= FLOOR_TOL && rel > 0.5 * last[i]) {
                done[i] = true;
            } else {
                all = false;
            }
            last[i] = rel;
        }
        if all {
            return Some(xr.into_iter().zip(xi).map(|(a, b)| c64::new(a, b)).collect());
        }
    }
    None
}

/// Σ_{j≠i} 1/(x_i − x_j) over roots stored as real and imaginary parts (contiguous, so the loops vectorize).
fn reciprocal_sum(xr: &[f64], xi: &[f64], i: usize) -> (f64, f64) {
    let (ar, ai) = (xr[i], xi[i]);
    let part = |r: &[f64], im: &[f64]| {
        r.iter().zip(im).fold((0.0, 0.0), |(sr, si), (br, bi)| {
            let (dr, di) = (ar - br, ai - bi);
            let q = 1.0 / (dr * dr + di * di);
            (sr + dr * q, si - di * q)
        })
    };
    let (a, b) = part(&xr[..i], &xi[..i]);
    let (c, e) = part(&xr[i + 1..], &xi[i + 1..]);
    (a + c, b + e)
}

/// The Newton ratio det P / (det P)′ = 1 / tr(P⁻¹P′) of one polynomial, with its coefficient blocks in the
/// two orders Horner needs and a work space.
struct Newton {
    n: usize,
    ni: usize,
    /// C_n = I, C_{n−1}, …, C_0 (Horner in x).
    down: Vec<f64>,
    /// C_0, …, C_n (Horner in y = 1/x on yⁿ P(1/y)).
    up: Vec<f64>,
    p: Vec<c64>,
    dp: Vec<c64>,
    /// Re P, Im P, Re P′, Im P′ per entry, one lane per root of a batch.
    lanes: Vec<[[f64; LANES]; 4]>,
}

/// Roots evaluated side by side.
const LANES: usize = 4;

impl Newton {
    fn new(c: &[f64], n: usize, ni: usize) -> Self {
        let k2 = ni * ni;
        let mut up = c[..n * k2].to_vec();
        up.extend((0..k2).map(|k| f64::from(u8::from(k % (ni + 1) == 0))));
        let down = up.chunks(k2).rev().flatten().copied().collect();
        Newton {
            n,
            ni,
            down,
            up,
            p: vec![c64::new(0.0, 0.0); k2],
            dp: vec![c64::new(0.0, 0.0); k2],
            lanes: Vec::with_capacity(k2),
        }
    }

    /// det P / (det P)′ at the roots `idx` of (xr, xi), into `out[idx]`; 0 where P is singular (an exact
    /// root). Outside the unit circle Horner runs on Q(y) = yⁿ P(1/y) so that no power overflows:
    /// tr(P⁻¹P′) = n·n_ref/x − y² tr(Q⁻¹Q′).
    fn ratios(&mut self, idx: &[usize], xr: &[f64], xi: &[f64], out: &mut [c64]) {
        let outer: Vec<usize> = idx.iter().copied().filter(|&i| xr[i].hypot(xi[i]) > 1.0).collect();
        let inner: Vec<usize> = idx.iter().copied().filter(|&i| xr[i].hypot(xi[i]) <= 1.0).collect();
        for (rev, set) in [(false, inner), (true, outer)] {
            for batch in set.chunks(LANES) {
                self.batch(rev, batch, xr, xi, out);
            }
        }
    }

    /// Horner on up to `LANES` roots side by side (independent chains: the loops over lanes vectorize).
    fn batch(&mut self, rev: bool, batch: &[usize], xr: &[f64], xi: &[f64], out: &mut [c64]) {
        let (n, ni, k2) = (self.n, self.ni, self.ni * self.ni);
        let (mut yr, mut yi) = ([0.0; LANES], [0.0; LANES]);
        for (l, &i) in batch.iter().enumerate() {
            let y = if rev {
                c64::new(xr[i], xi[i]).inv()
            } else {
                c64::new(xr[i], xi[i])
            };
            (yr[l], yi[l]) = (y.re, y.im);
        }
        let zero = [[0.0; LANES]; 4];
        self.lanes.clear();
        self.lanes.resize(k2, zero);
        let seq = if rev { &self.up } else { &self.down };
        for block in seq.chunks_exact(k2) {
            for ([pr, pi, dr, di], coef) in self.lanes.iter_mut().zip(block) {
                for l in 0..LANES {
                    let (a, b) = (
                        dr[l] * yr[l] - di[l] * yi[l] + pr[l],
                        dr[l] * yi[l] + di[l] * yr[l] + pi[l],
                    );
                    (dr[l], di[l]) = (a, b);
                    let (a, b) = (pr[l] * yr[l] - pi[l] * yi[l] + coef, pr[l] * yi[l] + pi[l] * yr[l]);
                    (pr[l], pi[l]) = (a, b);
                }
            }
        }
        for (l, &i) in batch.iter().enumerate() {
            for (k, [pr, pi, dr, di]) in self.lanes.iter().enumerate() {
                self.p[k] = c64::new(pr[l], pi[l]);
                self.dp[k] = c64::new(dr[l], di[l]);
            }
            out[i] = match trace_of_solve(&mut self.p, &mut self.dp, ni) {
                None => c64::new(0.0, 0.0),
                Some(t) => {
                    let x = c64::new(xr[i], xi[i]);
                    let y = c64::new(yr[l], yi[l]);
                    let g = if rev { x.inv() * (n * ni) as f64 - t * y * y } else { t };
                    g.inv()
                }
            };
        }
    }
}

/// tr(A⁻¹B) for complex ni×ni row-major A, B (both overwritten); None if A is singular.
fn trace_of_solve(a: &mut [c64], b: &mut [c64], ni: usize) -> Option<c64> {
    for k in 0..ni {
        let piv = (k..ni).max_by(|&i, &j| a[i * ni + k].norm().total_cmp(&a[j * ni + k].norm()))?;
        if a[piv * ni + k].norm() == 0.0 {
            return None;
        }
        for j in 0..ni {
            a.swap(k * ni + j, piv * ni + j);
            b.swap(k * ni + j, piv * ni + j);
        }
        for i in k + 1..ni {
            let f = a[i * ni + k] / a[k * ni + k];
            for j in 0..ni {
                let (ak, bk) = (a[k * ni + j], b[k * ni + j]);
                a[i * ni + j] -= f * ak;
                b[i * ni + j] -= f * bk;
            }
        }
    }
    // Back substitution column by column; only the diagonal of X = A⁻¹B is needed.
    let mut tr = c64::new(0.0, 0.0);
    let mut col = vec![c64::new(0.0, 0.0); ni];
    for j in 0..ni {
        for i in (0..ni).rev() {
            let s: c64 = (i + 1..ni).map(|k| a[i * ni + k] * col[k]).sum();
            col[i] = (b[i * ni + j] - s) / a[i * ni + i];
        }
        tr += col[j];
    }
    Some(tr)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2×2 matrix polynomial of degree n with pseudo-random coefficients.
    fn poly(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n * 4)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4
            })
            .collect()
    }

    #[test]
    fn warm_started_roots_match_the_companion_eigenvalues() {
        // Degree n from the roots of degree n − 1 whose coefficients differ a little (as between model orders).
        let n = 30;
        let lower = poly(n - 1, 3);
        let mut c = lower.clone();
        c.extend(poly(1, 9));
        c.iter_mut()
            .enumerate()
            .for_each(|(k, v)| *v += 1e-3 * (k as f64).sin());
        let prev = companion_roots(&lower, n - 1, 2).unwrap();
        let warm = roots(&c, n, 2, Some(&prev)).unwrap();
        let truth = companion_roots(&c, n, 2).unwrap();
        assert_eq!(warm.len(), truth.len());
        let mut used = vec![false; truth.len()];
        for w in &warm {
            let (k, d) = truth
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, t)| (k, (t - w).norm() / t.norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            used[k] = true;
            assert!(d < 1e-9, "root {w} off by {d}");
        }
    }

    /// x·∏(x − r) over the roots `r` (conjugates added for complex ones): monic coefficients C_0…C_{n−1}.
    fn scalar_from_roots(r: &[c64]) -> Vec<f64> {
        let mut p = vec![c64::new(1.0, 0.0)];
        for x in r
            .iter()
            .flat_map(|x| if x.im == 0.0 { vec![*x] } else { vec![*x, x.conj()] })
        {
            let mut q = vec![c64::new(0.0, 0.0); p.len() + 1];
            for (k, v) in p.iter().enumerate() {
                q[k + 1] += v;
                q[k] -= v * x;
            }
            p = q;
        }
        p[..p.len() - 1].iter().map(|v| v.re).collect()
    }

    #[test]
    fn cold_and_warm_roots_of_a_scalar_polynomial_with_real_and_close_roots() {
        // Real roots (two of them close), pairs, one pair near the real axis: a cold start, and a warm start
        // from the polynomial one degree lower where the pair 0.3 ± 0.4j is a single real root.
        let truth = [
            c64::new(0.5, 0.0),
            c64::new(0.5001, 0.0),
            c64::new(-1.2, 0.0),
            c64::new(0.9, 0.3),
            c64::new(-0.2, 1.1),
            c64::new(2.5, 1e-6),
            c64::new(0.3, 0.4),
        ];
        let c = scalar_from_roots(&truth);
        let n = c.len();
        let before = scalar_from_roots(&[
            truth[0],
            truth[1],
            truth[2],
            truth[3],
            truth[4],
            truth[5],
            c64::new(0.28, 0.0),
        ]);
        let prev = companion_roots(&before, n - 1, 1).unwrap();
        let expect = companion_roots(&c, n, 1).unwrap();
        for previous in [None, Some(prev.as_slice())] {
            let found = roots(&c, n, 1, previous).unwrap();
            assert_eq!(found.len(), n);
            for e in &expect {
                let d = found.iter().map(|x| (x - e).norm()).fold(f64::INFINITY, f64::min);
                assert!(d < 1e-6 * e.norm(), "{previous:?}: root {e} missed by {d}");
            }
        }
    }

    #[test]
    fn newton_ratio_of_a_scalar_polynomial() {
        // P(x) = x² − 3x + 2 = (x − 1)(x − 2): P/P′ at 3 is 2/3; at 10 (reversed evaluation) 72/17.
        let c = [2.0, -3.0];
        let mut w = Newton::new(&c, 2, 1);
        let mut out = [c64::new(0.0, 0.0); 2];
        w.ratios(&[0, 1], &[0.5, 10.0], &[0.0, 0.0], &mut out);
        assert!((out[0] - c64::new(0.75 / -2.0, 0.0)).norm() < 1e-15);
        assert!((out[1] - c64::new(72.0 / 17.0, 0.0)).norm() < 1e-14);
    }
}
