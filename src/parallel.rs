//! Thread control for the core's parallel work (rayon). By default rayon's global pool (one thread per core,
//! or `RAYON_NUM_THREADS`) is used; [`set_num_threads`] switches to a dedicated pool of a chosen size, so a
//! caller can compare one and two cores in one process.
//!
//! Results never depend on the pool's size (docs/api.md, "Threads"): parallel work is cut into pieces whose
//! bounds depend on the data alone (fixed chunk lengths, one piece per frame, block, channel or model order),
//! and every reduction adds the pieces' partial results in their index order.

use crate::error::{Error, Result};
use std::sync::{Arc, RwLock};

static POOL: RwLock<Option<Arc<rayon::ThreadPool>>> = RwLock::new(None);

/// The largest pool [`set_num_threads`] builds: far above any core count the work scales to, and small enough that
/// starting it takes milliseconds.
pub const MAX_THREADS: usize = 1024;

/// Use `n` worker threads for subsequent calls (`n = 0` returns to the global default pool; at most
/// [`MAX_THREADS`]). On an error the pool in use stays.
pub fn set_num_threads(n: usize) -> Result<()> {
    if n > MAX_THREADS {
        return Err(Error::arg(
            "n",
            format!("must be in 0..={MAX_THREADS} threads, got {n}"),
        ));
    }
    let pool = if n == 0 {
        None
    } else {
        let p = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::arg("n", format!("cannot start {n} threads: {e}")))?;
        Some(Arc::new(p))
    };
    *POOL.write().unwrap_or_else(|e| e.into_inner()) = pool;
    Ok(())
}

/// Number of threads the next parallel call will use.
pub fn num_threads() -> usize {
    match POOL.read().unwrap_or_else(|e| e.into_inner()).as_ref() {
        Some(p) => p.current_num_threads(),
        None => rayon::current_num_threads(),
    }
}

/// Run `f` inside the configured pool (or the global one).
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let pool = POOL.read().unwrap_or_else(|e| e.into_inner()).clone();
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dedicated_pool_has_the_requested_size() {
        set_num_threads(1).unwrap();
        assert_eq!(install(rayon::current_num_threads), 1);
        assert_eq!(num_threads(), 1);
        set_num_threads(0).unwrap();
        assert_eq!(num_threads(), rayon::current_num_threads());
        // Too many threads is refused before any is started, and the pool in use stays.
        let e = set_num_threads(MAX_THREADS + 1).unwrap_err().to_string();
        assert!(e.starts_with("n: must be in 0..=1024"), "{e}");
        assert_eq!(num_threads(), rayon::current_num_threads());
    }
}
