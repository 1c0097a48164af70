//! The number of threads of a simulation or an ensemble, as an argument (``threads=``) as
//! well as from the environment (``RAYON_NUM_THREADS``, read by rayon's global pool). A
//! given number gets its own rayon pool, and the core's parallel loops run on it
//! (``install``); results are bitwise the same for any number of threads.
use crate::errors::{extract_arg, to_py};
use driftcore::Error;
use pyo3::prelude::*;
use std::sync::Arc;

/// The thread pool of `threads` threads (None: rayon's global pool, sized by
/// `RAYON_NUM_THREADS` or the number of cores).
pub fn thread_pool(threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Arc<rayon::ThreadPool>>> {
    let Some(t) = threads.filter(|t| !t.is_none()) else {
        return Ok(None);
    };
    const ALLOWED: &str = "None (RAYON_NUM_THREADS, or one per core) or a number of threads ≥ 1";
    let n: usize = extract_arg(t, "threads", ALLOWED)?;
    if n == 0 {
        return Err(to_py(Error::arg("threads", 0, ALLOWED)));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map(|p| Some(Arc::new(p)))
        .map_err(|e| {
            to_py(Error::arg(
                "threads",
                n,
                &format!("a thread pool that can be started: {e}"),
            ))
        })
}

/// Runs `f` on `pool` (its parallel loops on its threads), or as it is without one.
pub fn on_pool<T: Send>(pool: &Option<Arc<rayon::ThreadPool>>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}
