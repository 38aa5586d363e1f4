//! The thread pools the decompositions run in, the same for the CLI and the window.
//!
//! A decomposition runs inside a rayon pool of its own ([`pool`]) rather than being handed
//! to the global pool from a thread outside it: inside `install` the calling thread is one
//! of the pool's workers and joins the work, where a thread outside a pool hands every
//! parallel call over and sleeps until it comes back. The CLI gives each `--jobs` worker a
//! pool of its share of the cores; the window gives each job a pool of all of them, so the
//! two run their kernels alike.

/// A rayon pool of `threads` workers (at least one), named after `what`.
pub fn pool(threads: usize, what: &str) -> Result<rayon::ThreadPool, String> {
    let what = what.to_owned();
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(move |i| format!("meshseg {what} {i}"))
        .build()
        .map_err(|e| format!("cannot start {} worker threads: {e}", threads.max(1)))
}

/// The cores this process may use (1 when the system does not say).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_runs_on_the_pools_own_threads() {
        let pool = pool(2, "test").expect("a pool");
        assert_eq!(pool.current_num_threads(), 2);
        let name = pool.install(|| std::thread::current().name().map(str::to_owned));
        assert_eq!(
            name.as_deref().map(|n| n.starts_with("meshseg test ")),
            Some(true)
        );
        assert_eq!(self::pool(0, "one").map(|p| p.current_num_threads()), Ok(1));
        assert!(cores() >= 1);
    }
}
