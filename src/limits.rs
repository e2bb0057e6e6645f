//! The resource limits of the core (docs/api.md, "Limits"): the largest array an input may make the core allocate,
//! and the largest thread pool [`crate::parallel::set_num_threads`] builds.
//!
//! Every size that an input drives (samples per revolution × revolutions, orders × blocks, steps × outputs, model
//! order², ...) goes through [`check_alloc`] before the allocation, so an absurd argument is a `ValueError` that
//! names it and says how much memory it would take, never an abort of the interpreter. The size is counted in
//! `f64`: a product of huge integers or a duration of 1e300 s saturates to a large or infinite count instead of
//! wrapping around.

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// Default memory limit per array, bytes (16 GiB).
pub const DEFAULT_MEMORY_LIMIT: u64 = 16 << 30;
/// Smallest limit [`set_memory_limit`] accepts, bytes (1 MiB): below it ordinary calls would fail.
pub const MIN_MEMORY_LIMIT: u64 = 1 << 20;

static MEMORY_LIMIT: AtomicU64 = AtomicU64::new(DEFAULT_MEMORY_LIMIT);

/// Set the memory limit per array to `bytes` (≥ [`MIN_MEMORY_LIMIT`]); it applies to every later call.
pub fn set_memory_limit(bytes: u64) -> Result<()> {
    if bytes < MIN_MEMORY_LIMIT {
        return Err(Error::arg(
            "bytes",
            format!("must be >= {MIN_MEMORY_LIMIT} (1 MiB), got {bytes}"),
        ));
    }
    MEMORY_LIMIT.store(bytes, Ordering::Relaxed);
    Ok(())
}

/// The memory limit per array, bytes.
pub fn memory_limit() -> u64 {
    MEMORY_LIMIT.load(Ordering::Relaxed)
}

/// `bytes` for people: "3.2 GiB", "512.0 MiB".
fn human(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    if !bytes.is_finite() {
        return "an unbounded amount".into();
    }
    let mut v = bytes;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u + 1 == UNITS.len() && v >= 1024.0 {
        return format!("{bytes:.3e} B");
    }
    format!("{v:.1} {}", UNITS[u])
}

/// `n_elements` (counted in f64, so products cannot overflow) of `elem_bytes` bytes each as a `usize`, if the
/// array fits the memory limit; else an error naming the argument `name` that drives the size, with the size it
/// would need.
pub fn check_alloc(name: &str, n_elements: f64, elem_bytes: usize) -> Result<usize> {
    let bytes = n_elements * elem_bytes as f64;
    let limit = memory_limit();
    if n_elements.is_nan() || n_elements < 0.0 {
        return Err(Error::arg(name, format!("gives an invalid array size ({n_elements})")));
    }
    if bytes > limit as f64 || n_elements >= usize::MAX as f64 {
        return Err(Error::arg(
            name,
            format!(
                "needs an array of {n_elements:.4e} values ({}), above the memory limit of {} per array (gearoma.set_memory_limit)",
                human(bytes),
                human(limit as f64)
            ),
        ));
    }
    Ok(n_elements as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_within_the_limit_pass_and_others_name_the_argument() {
        assert_eq!(check_alloc("n", 1000.0, 8).unwrap(), 1000);
        let e = check_alloc("samples_per_rev", 2f64.powi(31) * 36.0, 8)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("samples_per_rev: needs an array of"), "{e}");
        assert!(e.contains("576.0 GiB") && e.contains("16.0 GiB per array"), "{e}");
        // Products that would wrap around a usize, infinite and invalid counts.
        for n in [(u64::MAX as f64) * 4.0, f64::INFINITY] {
            assert!(check_alloc("duration", n, 8)
                .unwrap_err()
                .to_string()
                .starts_with("duration:"));
        }
        assert!(check_alloc("x", f64::NAN, 8).is_err());
    }

    #[test]
    fn the_limit_is_settable_but_not_below_a_mebibyte() {
        assert!(set_memory_limit(1000).unwrap_err().to_string().starts_with("bytes:"));
        assert_eq!(memory_limit(), DEFAULT_MEMORY_LIMIT);
        assert_eq!(human(3.0 * 1024.0 * 1024.0), "3.0 MiB");
    }
}
