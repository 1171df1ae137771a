//! Ctrl-C. The command layer installs a handler that sets one process-wide flag; the run loop and the
//! sweep driver look at it between steps and between runs, so that a sweep stops within milliseconds,
//! keeps every run that finished (the journal is whole lines) and can be resumed. A second Ctrl-C ends
//! the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Whether Ctrl-C was pressed (or [`request`] called).
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Asks every run in progress to stop. Returns whether a stop had already been asked for.
pub fn request() -> bool {
    REQUESTED.swap(true, Ordering::Relaxed)
}

/// Forgets a request, so that a library user (or a test) can run again after an interruption.
pub fn clear() {
    REQUESTED.store(false, Ordering::Relaxed);
}

/// Installs the Ctrl-C handler: the first press asks runs to stop, the second exits with status 130.
/// Failing to install it (no signal support) leaves Ctrl-C with its default effect, a kill, which a
/// sweep survives too.
pub fn install_handler() {
    let _ = ctrlc::set_handler(|| {
        if request() {
            eprintln!("\nrgoal: second Ctrl-C, exiting now; runs in flight are lost");
            std::process::exit(130);
        }
        eprintln!("\nrgoal: Ctrl-C: stopping; finished runs are kept, runs in flight dropped (Ctrl-C again: exit now)");
    });
}
