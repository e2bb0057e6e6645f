//! Schmitt-trigger levels that follow a tacho's slow baseline.
//!
//! A pulse train sits at a low and a high state with brief transitions between them. When its baseline drifts (a
//! DC-coupled sensor warming up, a ground loop), global levels miss every pulse at one end of the record. Here the
//! record is cut into blocks of `L` samples; in each block the samples below and above its mid level
//! ½(p₂ + p₉₈) give the low and high states as their medians (for a baseline drifting linearly across the block,
//! the states at the block's centre), and the trigger levels lie at 30 % and 70 % between them. The levels are
//! linear in time between block centres and continue along the same lines beyond the first and last centre.
//!
//! A block shorter than a pulse period may hold one state only; its two "states" are then the two halves of the
//! noise, closer together than half the largest separation of any block, and the block takes the levels of its
//! nearest block that sees both.

use crate::error::{Error, Result};

/// Fraction of the low-to-high separation at which the trigger arms (low) and fires (high).
const ARM: f64 = 0.3;
const FIRE: f64 = 0.7;

/// Trigger levels along a record: fixed, or tracking the baseline block by block.
#[derive(Debug, Clone)]
pub enum Levels {
    Fixed(f64, f64),
    /// Block centres (sample index) and the (low, high) levels at each.
    Tracking {
        centre: Vec<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
    },
}

impl Levels {
    /// The (low, high) levels at sample `i`.
    pub fn at(&self, i: usize) -> (f64, f64) {
        match self {
            Levels::Fixed(lo, hi) => (*lo, *hi),
            Levels::Tracking { centre, .. } => {
                let n = centre.len();
                if n == 1 {
                    return self.between(0, i);
                }
                // Linear between the two nearest centres, and beyond the first and last centre along the line
                // through the two there (a drift goes on to the record's ends).
                let k = centre.partition_point(|&c| c <= i as f64).clamp(1, n - 1);
                self.between(k, i)
            }
        }
    }

    /// The record's samples 0..n cut where [`Levels::at`] changes line: (end of the stretch, its line), in order.
    /// On each stretch [`Line::at`] gives the same values as `at`, bit for bit, without a search.
    pub fn lines(&self, n: usize) -> Vec<(usize, Line)> {
        match self {
            Levels::Fixed(lo, hi) => vec![(n, Line::constant(*lo, *hi))],
            Levels::Tracking { centre, lo, hi } => {
                let m = centre.len();
                if m == 1 {
                    return vec![(n, Line::constant(lo[0], hi[0]))];
                }
                // Sample i is on the line through centres k − 1 and k for k = partition_point(c <= i) clamped to
                // [1, m − 1]: from the first i >= centre[k − 1] (0 for k = 1) to the first i >= centre[k] (n for
                // k = m − 1).
                (1..m)
                    .map(|k| {
                        let end = if k == m - 1 {
                            n
                        } else {
                            (centre[k].max(0.0).ceil() as usize).min(n)
                        };
                        let line = Line {
                            constant: false,
                            c0: centre[k - 1],
                            c1: centre[k],
                            lo: (lo[k - 1], lo[k]),
                            hi: (hi[k - 1], hi[k]),
                        };
                        (end, line)
                    })
                    .collect()
            }
        }
    }

    /// The levels at sample `i` on the line through centres k − 1 and k (k = 0: the one block's levels).
    #[inline(always)]
    fn between(&self, k: usize, i: usize) -> (f64, f64) {
        match self {
            Levels::Fixed(lo, hi) => (*lo, *hi),
            Levels::Tracking { centre, lo, hi } => {
                if k == 0 {
                    return (lo[0], hi[0]);
                }
                let w = (i as f64 - centre[k - 1]) / (centre[k] - centre[k - 1]);
                (lo[k - 1] + w * (lo[k] - lo[k - 1]), hi[k - 1] + w * (hi[k] - hi[k - 1]))
            }
        }
    }

    /// Whether the low and the high levels each span less than `fraction` of the median pulse height (high − low)
    /// over the blocks; fixed levels are flat.
    pub fn flat_within(&self, fraction: f64) -> bool {
        match self {
            Levels::Fixed(..) => true,
            Levels::Tracking { lo, hi, .. } => {
                let span = |v: &[f64]| {
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                        - v.iter().copied().fold(f64::INFINITY, f64::min)
                };
                let mut height: Vec<f64> = hi.iter().zip(lo).map(|(h, l)| h - l).collect();
                let limit = fraction * median(&mut height);
                span(lo) < limit && span(hi) < limit
            }
        }
    }

    /// The median (low, high) levels over the blocks and the span of the low level (max − min) over a record of
    /// `n` samples, tacho unit.
    pub fn summary(&self, n: usize) -> ((f64, f64), f64) {
        match self {
            Levels::Fixed(lo, hi) => ((*lo, *hi), 0.0),
            Levels::Tracking { lo, hi, .. } => {
                let ends = [self.at(0).0, self.at(n.saturating_sub(1)).0];
                let all = || lo.iter().chain(&ends).copied();
                let span = all().fold(f64::NEG_INFINITY, f64::max) - all().fold(f64::INFINITY, f64::min);
                ((median(&mut lo.clone()), median(&mut hi.clone())), span)
            }
        }
    }
}

/// The levels along one stretch of [`Levels::lines`]: linear in the sample index through two block centres.
#[derive(Debug, Clone, Copy)]
pub struct Line {
    /// The levels are (lo.0, hi.0) everywhere (fixed levels, or one block).
    constant: bool,
    c0: f64,
    c1: f64,
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Line {
    fn constant(lo: f64, hi: f64) -> Self {
        Line {
            constant: true,
            c0: 0.0,
            c1: 1.0,
            lo: (lo, lo),
            hi: (hi, hi),
        }
    }

    /// The largest magnitude among the line's knot values (the scale of its rounding).
    pub fn scale(&self) -> f64 {
        self.lo
            .0
            .abs()
            .max(self.lo.1.abs())
            .max(self.hi.0.abs())
            .max(self.hi.1.abs())
    }

    /// The (low, high) levels at sample `i` (the arithmetic of [`Levels::at`]).
    #[inline(always)]
    pub fn at(&self, i: usize) -> (f64, f64) {
        if self.constant {
            return (self.lo.0, self.hi.0);
        }
        let w = (i as f64 - self.c0) / (self.c1 - self.c0);
        (
            self.lo.0 + w * (self.lo.1 - self.lo.0),
            self.hi.0 + w * (self.hi.1 - self.hi.0),
        )
    }
}

/// The 1st and 99th percentiles of the whole record must differ: a flat record holds no pulses.
///
/// Without sorting: p₁ = p₉₉ only if one value fills every rank between them, over 98 % of the record (more than
/// half of it for any length), so it is the majority, which one pass of the Boyer–Moore vote finds; the record is
/// then flat iff at most k₁ samples lie below that value and at most n − 1 − k₉₉ above it.
pub fn check_not_flat(tacho: &[f64]) -> Result<()> {
    let n = tacho.len();
    if n == 0 {
        return Ok(());
    }
    let (mut candidate, mut votes) = (tacho[0], 0usize);
    for &v in tacho {
        if votes == 0 {
            candidate = v;
            votes = 1;
        } else if v == candidate {
            votes += 1;
        } else {
            votes -= 1;
        }
    }
    let (below, above) = tacho.iter().fold((0usize, 0usize), |(b, a), &v| {
        (b + (v < candidate) as usize, a + (v > candidate) as usize)
    });
    if below <= rank(n, 0.01) && above <= n - 1 - rank(n, 0.99) {
        return Err(Error::arg(
            "tacho",
            format!("is flat between its 1st and 99th percentiles ({candidate}): no pulses, or pulses high for under 1 % of the record (then pass levels=(low, high))"),
        ));
    }
    Ok(())
}

/// The rank (0-based, in ascending order) of quantile `q` in [0, 1] among `n` values.
fn rank(n: usize, q: f64) -> usize {
    ((n - 1) as f64 * q).round() as usize
}

/// Levels tracking the baseline with blocks of `block` samples (at least 8; the whole record if longer).
pub fn tracking_levels(tacho: &[f64], block: usize) -> Levels {
    let n = tacho.len();
    let block = block.clamp(8, n.max(8));
    let n_blocks = n.div_ceil(block).max(1);
    let mut centre = Vec::with_capacity(n_blocks);
    let mut states = Vec::with_capacity(n_blocks);
    let mut scratch = Scratch::default();
    for b in 0..n_blocks {
        let r = b * n / n_blocks..(b + 1) * n / n_blocks;
        centre.push(0.5 * (r.start + r.end - 1) as f64);
        states.push(block_states(&tacho[r], &mut scratch));
    }
    let reference = states.iter().flatten().map(|(l, h)| h - l).fold(0.0, f64::max);
    let sees_both = |s: &Option<(f64, f64)>| s.is_some_and(|(l, h)| h - l >= 0.5 * reference && h > l);
    let good: Vec<usize> = (0..n_blocks).filter(|&b| sees_both(&states[b])).collect();
    if good.is_empty() {
        let (p1, p99) = percentiles(&mut tacho.to_vec(), 0.01, 0.99);
        return Levels::Fixed(p1 + ARM * (p99 - p1), p1 + FIRE * (p99 - p1));
    }
    let (mut lo, mut hi) = (Vec::with_capacity(n_blocks), Vec::with_capacity(n_blocks));
    for b in 0..n_blocks {
        // The nearest block that sees both states (itself if it does).
        let p = good.partition_point(|&g| g < b);
        let g = match (p.checked_sub(1).map(|q| good[q]), good.get(p)) {
            (Some(a), Some(&c)) if b - a < c - b => a,
            (_, Some(&c)) => c,
            (Some(a), None) => a,
            (None, None) => unreachable!("good is not empty"),
        };
        let (l, h) = states[g].expect("a good block has both states");
        lo.push(l + ARM * (h - l));
        hi.push(l + FIRE * (h - l));
    }
    Levels::Tracking { centre, lo, hi }
}

/// Buffers reused from block to block by [`block_states`].
#[derive(Default)]
struct Scratch {
    sample: Vec<f64>,
    cand: [Vec<f64>; 2],
    copy: Vec<f64>,
}

/// Blocks shorter than this take their order statistics by selection on a copy (no sample).
const MIN_SAMPLED_BLOCK: usize = 1024;
/// One sample per this many block samples (one at a pseudo-random place in each stretch of this length).
const SAMPLE_STRIDE: usize = 16;

/// The low and high states of one block (module notes): the medians of its samples below and at or above its
/// mid level ½(p₂ + p₉₈), or None if one side is empty.
///
/// All four are order statistics of the block (the samples below the mid level are its m smallest), found
/// exactly, as a sort would, but without one: a sorted sample of the block brackets each wanted rank between two
/// values; one pass counts the samples below the bracket and collects those inside it, and a selection among
/// the few collected gives the value. A bracket that misses its rank (rare; certain only for adversarial data)
/// falls back to selection on a copy of the block.
fn block_states(v: &[f64], s: &mut Scratch) -> Option<(f64, f64)> {
    let n = v.len();
    let (ka, kb) = (rank(n, 0.02), rank(n, 0.98));
    s.sample.clear();
    if n >= MIN_SAMPLED_BLOCK {
        // A fixed multiplicative hash picks the place in each stretch: deterministic, and no alias with a period.
        s.sample.extend((0..n / SAMPLE_STRIDE).map(|j| {
            let h = (j as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 60;
            v[j * SAMPLE_STRIDE + h as usize % SAMPLE_STRIDE]
        }));
        s.sample.sort_unstable_by(f64::total_cmp);
    }
    let mut p = [0.0; 4];
    order_stats(v, [(ka, ka), (kb, kb)], s, &mut p);
    let mid = 0.5 * (p[1] + p[3]);
    let m = v.iter().filter(|&&x| x < mid).count();
    if m == 0 || m == n {
        return None;
    }
    // The medians of the m smallest and of the n − m largest (the mean of the two middle ones for an even count).
    let middle = |first: usize, count: usize| (first + (count - 1) / 2, first + count / 2);
    let groups = [middle(0, m), middle(m, n - m)];
    order_stats(v, groups, s, &mut p);
    let median = |g: usize| {
        if groups[g].0 == groups[g].1 {
            p[2 * g + 1]
        } else {
            0.5 * (p[2 * g] + p[2 * g + 1])
        }
    };
    Some((median(0), median(1)))
}

/// The values of ranks (a₀, b₀) and (a₁, b₁) (each a <= b <= a + 1) of `v` into `out` (a₀, b₀, a₁, b₁): see
/// [`block_states`]. Equal ranks give the value twice.
fn order_stats(v: &[f64], groups: [(usize, usize); 2], s: &mut Scratch, out: &mut [f64; 4]) {
    let n = v.len();
    let ns = s.sample.len();
    // The bracket of each group: sample values a few standard deviations of a sample rank below and above.
    let mut bracket = [(f64::NEG_INFINITY, f64::INFINITY); 2];
    if ns > 0 {
        for (g, &(a, b)) in groups.iter().enumerate() {
            let q = (a as f64 + 0.5) / n as f64;
            let spread = 4.0 * (ns as f64 * q * (1.0 - q)).sqrt() + 3.0;
            let lo = (a as f64 * ns as f64 / n as f64 - spread).floor();
            let hi = (b as f64 * ns as f64 / n as f64 + spread).ceil();
            bracket[g] = (
                if lo < 1.0 {
                    f64::NEG_INFINITY
                } else {
                    s.sample[lo as usize]
                },
                if hi > (ns - 2) as f64 {
                    f64::INFINITY
                } else {
                    s.sample[hi as usize]
                },
            );
        }
    }
    // One pass, without branches (a sample below a bracket's low end is as likely as not for the medians' brackets,
    // so branches would be mispredicted): each value is written to the next free place of each group's candidates
    // and kept there (the place advances) only if it lies in the bracket; the place never passes the count of
    // values read, so n places suffice.
    let mut below = [0usize; 2];
    let mut kept = [0usize; 2];
    if ns > 0 {
        let [c0, c1] = &mut s.cand;
        for c in [&mut *c0, &mut *c1] {
            if c.len() < n {
                c.resize(n, 0.0);
            }
        }
        let [(lo0, hi0), (lo1, hi1)] = bracket;
        for &x in v {
            below[0] += (x < lo0) as usize;
            c0[kept[0]] = x;
            kept[0] += (x >= lo0 && x <= hi0) as usize;
            below[1] += (x < lo1) as usize;
            c1[kept[1]] = x;
            kept[1] += (x >= lo1 && x <= hi1) as usize;
        }
    }
    for (g, &(a, b)) in groups.iter().enumerate() {
        let cand = &mut s.cand[g][..kept[g]];
        let found = ns > 0 && below[g] <= a && b < below[g] + cand.len();
        let pool = if found {
            (&mut cand[..], below[g])
        } else {
            s.copy.clear();
            s.copy.extend_from_slice(v);
            (&mut s.copy[..], 0)
        };
        let (vals, offset) = pool;
        let j = b - offset;
        let (left, &mut vb, _) = vals.select_nth_unstable_by(j, f64::total_cmp);
        let va = if a == b {
            vb
        } else {
            left.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        };
        out[2 * g] = va;
        out[2 * g + 1] = vb;
    }
}

/// Two quantiles (fractions a <= b in [0, 1]) of `v`, by selection (reorders `v`).
fn percentiles(v: &mut [f64], a: f64, b: f64) -> (f64, f64) {
    let n = v.len();
    let (ka, kb) = (rank(n, a), rank(n, b));
    let (_, &mut pa, above) = v.select_nth_unstable_by(ka, f64::total_cmp);
    // Everything after position ka is >= pa: the kb-th smallest (kb > ka) is the (kb − ka − 1)-th of those.
    let pb = if kb > ka {
        *above.select_nth_unstable_by(kb - ka - 1, f64::total_cmp).1
    } else {
        pa
    };
    (pa, pb)
}

pub(crate) fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let k = n / 2;
    let upper = *v.select_nth_unstable_by(k, f64::total_cmp).1;
    if n % 2 == 1 {
        upper
    } else {
        let lower = v[..k].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_levels_follow_a_drifting_baseline() {
        // 5 V pulses, 25 % duty, period 100 samples, on a baseline rising from 0 to 10 V over 20 000 samples.
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|i| 10.0 * i as f64 / n as f64 + if i % 100 < 25 { 5.0 } else { 0.0 })
            .collect();
        let lv = tracking_levels(&x, 400);
        for i in (0..n).step_by(997) {
            let (lo, hi) = lv.at(i);
            let base = 10.0 * i as f64 / n as f64;
            // Within a block's drift (0.2 V) of 30 % and 70 % of the way from the baseline to the top.
            assert!(
                (lo - base - 1.5).abs() < 0.25 && (hi - base - 3.5).abs() < 0.25,
                "{i}: {lo} {hi}"
            );
        }
    }

    #[test]
    fn blocks_shorter_than_a_period_borrow_the_levels_of_a_block_that_sees_both_states() {
        // Period 1000 samples, blocks of 100: most blocks hold one state only (plus a little noise).
        let n = 10_000;
        let x: Vec<f64> = (0..n)
            .map(|i| if i % 1000 < 250 { 5.0 } else { 0.0 } + 0.01 * ((i * 7919 % 13) as f64 - 6.0))
            .collect();
        let lv = tracking_levels(&x, 100);
        for i in (0..n).step_by(101) {
            let (lo, hi) = lv.at(i);
            assert!((lo - 1.5).abs() < 0.1 && (hi - 3.5).abs() < 0.1, "{i}: {lo} {hi}");
        }
    }

    #[test]
    fn flat_levels_are_told_from_drifting_ones() {
        let n = 20_000;
        let pulses = |drift: f64| -> Vec<f64> {
            (0..n)
                .map(|i| drift * i as f64 / n as f64 + if i % 100 < 25 { 5.0 } else { 0.0 })
                .collect()
        };
        assert!(tracking_levels(&pulses(0.0), n / 8).flat_within(0.005));
        // 0.1 V over the record: the low levels of the eighths span nearly all of it, about 2 % of the 5 V pulses.
        assert!(!tracking_levels(&pulses(0.1), n / 8).flat_within(0.005));
        assert!(tracking_levels(&pulses(0.1), n / 8).flat_within(0.05));
        assert!(Levels::Fixed(0.0, 1.0).flat_within(0.005));
    }

    #[test]
    fn the_lines_give_the_levels_at_gives_bit_for_bit() {
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|i| 10.0 * (i as f64 / n as f64).powi(2) + if i % 100 < 25 { 5.0 } else { 0.0 })
            .collect();
        let mut all: Vec<Levels> = [400, 1234, n / 8, n].iter().map(|&b| tracking_levels(&x, b)).collect();
        all.push(Levels::Fixed(1.0, 2.0));
        for lv in &all {
            let lines = lv.lines(n);
            assert_eq!(lines.last().map(|l| l.0), Some(n));
            let mut start = 0;
            for (end, line) in &lines {
                for i in start..*end {
                    let (a, b) = (lv.at(i), line.at(i));
                    assert!(a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits(), "{i}");
                }
                start = start.max(*end);
            }
        }
    }

    /// The states of a block as the module notes define them, by selection on a copy (the plain reading).
    fn states_by_selection(v: &[f64]) -> Option<(f64, f64)> {
        let mut buf = v.to_vec();
        let (p2, p98) = percentiles(&mut buf, 0.02, 0.98);
        let mid = 0.5 * (p2 + p98);
        let (mut low, mut high): (Vec<f64>, Vec<f64>) = v.iter().partition(|&&x| x < mid);
        (!low.is_empty() && !high.is_empty()).then(|| (median(&mut low), median(&mut high)))
    }

    #[test]
    fn the_block_states_are_those_of_the_plain_selection_bit_for_bit() {
        // Pulse trains with noise, drift, ties (quantised values), signed zeros, and orders that defeat a sample.
        let mut state = 7u64;
        let mut rnd = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut cases: Vec<Vec<f64>> = Vec::new();
        for &(n, period, duty, noise) in &[
            (30_000usize, 700usize, 0.25, 0.02),
            (5_000, 97, 0.5, 0.3),
            (1_500, 3_000, 0.1, 0.01),
            (1_023, 50, 0.25, 0.0),
            (4_096, 16, 0.125, 0.0),
            (200, 40, 0.25, 0.05),
        ] {
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let pulse = if ((i % period) as f64) < duty * period as f64 {
                        5.0
                    } else {
                        0.0
                    };
                    pulse + noise * (rnd() - 0.5) + 0.5 * i as f64 / n as f64
                })
                .collect();
            cases.push(x.clone());
            cases.push(x.iter().map(|v| (v * 4.0).round() / 4.0).collect());
            cases.push(x.iter().map(|v| if v.abs() < 0.3 { -0.0 } else { *v }).collect());
            let mut sorted = x.clone();
            sorted.sort_by(f64::total_cmp);
            cases.push(sorted.iter().rev().copied().collect());
            cases.push(sorted);
        }
        cases.push(vec![1.0; 3000]);
        cases.push((0..3000).map(|i| if i % 2 == 0 { 0.0 } else { -0.0 }).collect());
        let mut s = Scratch::default();
        for (c, x) in cases.iter().enumerate() {
            let (a, b) = (block_states(x, &mut s), states_by_selection(x));
            let bits = |v: Option<(f64, f64)>| v.map(|(l, h)| (l.to_bits(), h.to_bits()));
            assert_eq!(bits(a), bits(b), "case {c}: {a:?} vs {b:?}");
        }
    }

    #[test]
    fn the_flatness_vote_agrees_with_the_percentiles() {
        // Flat iff p1 == p99 of the sorted record; around the 1 % boundary, at tiny lengths and with signed zeros.
        let mut cases: Vec<Vec<f64>> = vec![vec![3.0], vec![1.0, 2.0], vec![2.0, 2.0], vec![0.0, -0.0, 0.0]];
        for n in [10usize, 100, 101, 1000, 5000] {
            for outliers in [0usize, 1, n / 100, n / 100 + 1, n / 50, n / 2] {
                let mut x = vec![1.5; n];
                // Outliers on both sides, spread through the record.
                for k in 0..outliers.min(n) {
                    x[k * n / outliers.max(1)] = if k % 2 == 0 { 9.0 } else { -4.0 };
                }
                cases.push(x.clone());
                x.iter_mut().take(outliers).for_each(|v| *v = 9.0);
                cases.push(x);
            }
        }
        for x in &cases {
            let (p1, p99) = percentiles(&mut x.clone(), 0.01, 0.99);
            assert_eq!(check_not_flat(x).is_err(), p99 <= p1, "{} samples: {p1} {p99}", x.len());
        }
    }

    #[test]
    fn the_two_percentiles_are_those_of_the_sorted_record() {
        let v: Vec<f64> = (0..1001)
            .map(|i| ((i * 7919) % 1009) as f64 - 0.5 * (i % 3) as f64)
            .collect();
        let mut sorted = v.clone();
        sorted.sort_by(f64::total_cmp);
        for (a, b) in [(0.01, 0.99), (0.02, 0.98), (0.5, 0.5), (0.0, 1.0), (0.3, 0.3001)] {
            let k = |q: f64| ((v.len() - 1) as f64 * q).round() as usize;
            assert_eq!(
                percentiles(&mut v.clone(), a, b),
                (sorted[k(a)], sorted[k(b)]),
                "{a} {b}"
            );
        }
    }
}
