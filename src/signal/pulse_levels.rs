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

    /// A reader of the levels at sample indices that change by a few samples from call to call (the edge scan):
    /// the same values as [`Levels::at`], its segment found by stepping from the previous one.
    pub fn cursor(&self) -> LevelCursor<'_> {
        LevelCursor { levels: self, k: 1 }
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

/// See [`Levels::cursor`].
pub struct LevelCursor<'a> {
    levels: &'a Levels,
    /// The segment of the last call: the clamped partition point of its sample among the centres.
    k: usize,
}

impl LevelCursor<'_> {
    /// The (low, high) levels at sample `i`, equal to `Levels::at(i)`.
    #[inline(always)]
    pub fn at(&mut self, i: usize) -> (f64, f64) {
        let centre = match self.levels {
            Levels::Fixed(lo, hi) => return (*lo, *hi),
            Levels::Tracking { centre, .. } => centre,
        };
        let n = centre.len();
        if n == 1 {
            return self.levels.between(0, i);
        }
        // The centres increase: step to the k in [1, n − 1] with centre[k − 1] <= x < centre[k] (clamped at both
        // ends), which is partition_point(c <= x) clamped.
        let x = i as f64;
        let mut k = self.k.clamp(1, n - 1);
        while k < n - 1 && centre[k] <= x {
            k += 1;
        }
        while k > 1 && centre[k - 1] > x {
            k -= 1;
        }
        self.k = k;
        self.levels.between(k, i)
    }
}

/// The 1st and 99th percentiles of the whole record must differ: a flat record holds no pulses.
pub fn check_not_flat(tacho: &[f64]) -> Result<()> {
    let (p1, p99) = percentiles(&mut tacho.to_vec(), 0.01, 0.99);
    if p99 <= p1 {
        return Err(Error::arg(
            "tacho",
            format!("is flat between its 1st and 99th percentiles ({p1}): no pulses, or pulses high for under 1 % of the record (then pass levels=(low, high))"),
        ));
    }
    Ok(())
}

/// Levels tracking the baseline with blocks of `block` samples (at least 8; the whole record if longer).
pub fn tracking_levels(tacho: &[f64], block: usize) -> Levels {
    let n = tacho.len();
    let block = block.clamp(8, n.max(8));
    let n_blocks = n.div_ceil(block).max(1);
    let mut centre = Vec::with_capacity(n_blocks);
    let mut states = Vec::with_capacity(n_blocks);
    let mut buf = Vec::with_capacity(block);
    for b in 0..n_blocks {
        let r = b * n / n_blocks..(b + 1) * n / n_blocks;
        centre.push(0.5 * (r.start + r.end - 1) as f64);
        buf.clear();
        buf.extend_from_slice(&tacho[r]);
        let (p2, p98) = percentiles(&mut buf, 0.02, 0.98);
        let mid = 0.5 * (p2 + p98);
        // The samples below mid first, those at or above it after (a median does not depend on the order).
        let mut m = 0;
        for i in 0..buf.len() {
            if buf[i] < mid {
                buf.swap(i, m);
                m += 1;
            }
        }
        let (low, high) = buf.split_at_mut(m);
        states.push(if low.is_empty() || high.is_empty() {
            None
        } else {
            Some((median(low), median(high)))
        });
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

/// Two quantiles (fractions a <= b in [0, 1]) of `v`, by selection (reorders `v`).
fn percentiles(v: &mut [f64], a: f64, b: f64) -> (f64, f64) {
    let n = v.len();
    let ka = ((n - 1) as f64 * a).round() as usize;
    let kb = ((n - 1) as f64 * b).round() as usize;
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
    fn the_cursor_reads_the_levels_at_does_in_either_direction() {
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|i| 10.0 * (i as f64 / n as f64).powi(2) + if i % 100 < 25 { 5.0 } else { 0.0 })
            .collect();
        for block in [400, n / 8, n] {
            let lv = tracking_levels(&x, block);
            let mut cursor = lv.cursor();
            // Forward, a jump back, forward again, beyond both ends (the cursor extrapolates as `at` does).
            let walk = (0..n)
                .step_by(7)
                .chain((0..n).rev().step_by(13))
                .chain([0, n + 500, 3, n - 1]);
            for i in walk {
                let (a, b) = (lv.at(i), cursor.at(i));
                assert!(
                    a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits(),
                    "{block} {i}"
                );
            }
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
