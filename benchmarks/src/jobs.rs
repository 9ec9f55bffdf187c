//! Local rayon thread pools sized by `--jobs` (the global pool is never used implicitly,
//! so a library caller's own rayon configuration is left alone).

use crate::error::{Error, Result};

/// Number of worker threads when `--jobs` is not given: the available cores.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Builds a pool of `jobs` threads (default: [`default_jobs`]). Run parallel work inside
/// it with `pool.install(|| ...)`.
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let n = jobs.unwrap_or_else(default_jobs);
    if n == 0 {
        return Err(Error::arg("--jobs", "must be at least 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("hugbench-{i}"))
        .build()
        .map_err(|e| Error::arg("--jobs", format!("cannot start {n} threads: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pool_has_requested_threads() {
        assert_eq!(pool(Some(3)).unwrap().current_num_threads(), 3);
        assert_eq!(pool(None).unwrap().current_num_threads(), default_jobs());
        assert!(pool(Some(0)).is_err());
    }
}
