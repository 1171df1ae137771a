//! The thread pool a command runs its work on: one definition, so that every command sizes it and
//! reports a failure to start it the same way.

use super::ConfigError;

/// A rayon pool of `threads` threads (all the machine's logical CPUs for `None` or 0). It fails only when
/// the system cannot start the threads, and then says so under the key `threads`.
pub(crate) fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, ConfigError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| ConfigError::new("threads", format!("the thread pool could not be started: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pool_has_the_threads_asked_for() {
        assert_eq!(thread_pool(Some(2)).unwrap().current_num_threads(), 2);
        assert!(thread_pool(None).unwrap().current_num_threads() >= 1);
    }
}
