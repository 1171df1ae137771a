//! Stopping on a signal: Ctrl-C (SIGINT), SIGTERM (Slurm's `scancel` and time limit, `kill`) and SIGHUP
//! (a closed terminal) all ask the same thing. The command layer installs a handler thread.
//!
//! While runs are in flight (a `RunsInFlight` guard is alive), the first signal sets one process-wide
//! flag; the run driver looks at it before every episode and the sweep driver between runs, so that a
//! sweep stops within milliseconds, keeps every run that finished (the journal is whole lines), rebuilds
//! its files and can be resumed. With no run in flight (an analysis command, map generation, a figure,
//! the files written after the runs) there is nothing to keep by waiting, so the first signal ends the
//! process at once; every file rgoal writes appears whole by a rename, so an exit leaves no torn file.
//! A second signal always ends the process at once.

use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};

/// The signal that asked runs to stop, or 0.
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// How many [`RunsInFlight`] guards are alive.
static IN_FLIGHT: AtomicUsize = AtomicUsize::new(0);

/// Says, while it lives, that runs are in flight: a first signal then asks them to stop (and their
/// driver to keep what finished) instead of ending the process. Guards nest.
#[must_use = "the guard says runs are in flight only while it lives"]
pub(crate) struct RunsInFlight(());

impl RunsInFlight {
    pub(crate) fn enter() -> RunsInFlight {
        IN_FLIGHT.fetch_add(1, Ordering::SeqCst);
        RunsInFlight(())
    }
}

impl Drop for RunsInFlight {
    fn drop(&mut self) {
        IN_FLIGHT.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Whether any runs are in flight (a [`RunsInFlight`] guard is alive).
pub(crate) fn runs_in_flight() -> bool {
    IN_FLIGHT.load(Ordering::SeqCst) > 0
}

/// Ctrl-C's signal number, for [`request`] by hand.
pub const SIGINT: i32 = signal_hook::consts::SIGINT;

/// Whether a stop was asked for (a signal, or [`request`]).
#[inline]
pub(crate) fn requested() -> bool {
    SIGNAL.load(Ordering::Relaxed) != 0
}

/// The signal that asked for the stop (0 if none): the exit status is 128 plus it, as a shell reports a
/// process that the signal ended (130 after Ctrl-C, 143 after SIGTERM, 129 after SIGHUP).
pub fn signal() -> i32 {
    SIGNAL.load(Ordering::Relaxed)
}

/// The signal's name, for messages.
pub(crate) fn signal_name(signal: i32) -> &'static str {
    match signal {
        signal_hook::consts::SIGTERM => "SIGTERM",
        signal_hook::consts::SIGHUP => "SIGHUP",
        _ => "Ctrl-C",
    }
}

/// Asks every run in progress to stop, as `signal` would. Returns whether a stop had already been asked
/// for.
pub fn request(signal: i32) -> bool {
    SIGNAL.swap(signal, Ordering::Relaxed) != 0
}

/// Forgets a request, so that a library user (or a test) can run again after an interruption.
pub fn clear() {
    SIGNAL.store(0, Ordering::Relaxed);
}

/// Installs the handler of SIGINT, SIGTERM and SIGHUP: while runs are in flight the first asks them to
/// stop; with none in flight, or at the second, the process exits with status 128 + the signal. Failing to install it leaves the signals their default effect, a kill,
/// which a sweep survives too.
pub fn install_handler() {
    use signal_hook::consts::{SIGHUP, SIGTERM};
    use std::io::Write;
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            let name = signal_name(sig);
            // stderr may be gone (a closed terminal): the stop goes on without the message.
            let mut err = std::io::stderr();
            if request(sig) {
                let _ = writeln!(
                    err,
                    "\nrgoal: second signal ({name}), exiting now; runs in flight are lost"
                );
                std::process::exit(128 + sig);
            }
            if !runs_in_flight() {
                let _ = writeln!(err, "\nrgoal: {name}: stopped");
                std::process::exit(128 + sig);
            }
            let _ = writeln!(
                err,
                "\nrgoal: {name}: stopping; finished runs are kept, runs in flight dropped (again: exit now)"
            );
        }
    });
}
