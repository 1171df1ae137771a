//! What a sweep tells as it goes, for whoever shows it: the library draws nothing, and the command line
//! draws its progress bar from these calls (`cli::progress`).

/// The observer of a work queue of sweeps' progress. Its methods are called from the queue's worker
/// threads (hence `Sync`), and each does nothing unless implemented. `()` shows nothing.
pub trait Progress: Sync {
    /// The queue starts, with `runs` runs to do in all.
    fn start(&self, runs: u64) {
        let _ = runs;
    }
    /// One more run is over and in its sweep's journal.
    fn run_done(&self) {}
    /// After each batch of runs: the queue's real steps per second so far.
    fn rate(&self, steps_per_second: f64) {
        let _ = steps_per_second;
    }
    /// Every run of the queue is over (or stopped).
    fn finish(&self) {}
}

/// Shows nothing.
impl Progress for () {}
