//! The command line's error and its exit status: the one place an error becomes a number.

use rgoal::analysis::StudyError;
use rgoal::base::{ConfigError, FileError};
use rgoal::plot::PlotError;
use rgoal::run::{MemoryError, RunError};
use rgoal::sweep::SweepError;
use rgoal::world::MapError;

/// The exit status of a command that did what was asked.
pub(super) const EXIT_OK: u8 = 0;
/// The exit status of a failure after work started: a run diverged, a figure or a file could not be
/// written, `--fail-fast` stopped a sweep.
pub(super) const EXIT_FAILURE: u8 = 1;
/// The exit status of bad input: a flag, a map, a config value, a path, a map too large for memory.
/// clap uses it too for the flags it refuses itself.
pub(super) const EXIT_BAD_INPUT: u8 = 2;
/// The exit status after Ctrl-C: 128 + SIGINT, as a shell reports a process that Ctrl-C ended. After
/// SIGTERM it is 143 and after SIGHUP 129, by the same rule.
pub(super) const EXIT_INTERRUPTED: u8 = 130;

/// Everything that can stop a command.
#[derive(Debug, thiserror::Error)]
pub(super) enum Error {
    #[error(transparent)]
    Map(#[from] MapError),
    /// A bad value, named by its flag where it is an option of the command (see `From<ConfigError>`).
    #[error(transparent)]
    Config(ConfigError),
    #[error(transparent)]
    Memory(#[from] MemoryError),
    #[error(transparent)]
    File(#[from] FileError),
    /// A run that could not finish (its learning diverged).
    #[error(transparent)]
    Run(RunError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Ctrl-C stopped the command; the message says what was kept and how to go on.
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// Printing a result or a note failed (a full disk, a closed descriptor; a broken pipe is not an
    /// error).
    #[error("cannot write the output: {0}")]
    Output(std::io::Error),
    /// A merge found runs missing and wrote nothing (see `--allow-partial`).
    #[error("{0}")]
    Incomplete(String),
    /// `--fail-fast` stopped a sweep at its first failed run.
    #[error("stopped at the first failure (--fail-fast): {0}")]
    FailFast(String),
    /// `rgoal agree` found two sweeps that differ beyond chance.
    #[error("{0}")]
    Disagree(String),
}

impl Error {
    /// The process exit status for this error.
    pub(super) fn exit_code(&self) -> u8 {
        match self {
            Error::Map(_) | Error::Config(_) | Error::Memory(_) | Error::File(FileError::Unusable { .. }) => {
                EXIT_BAD_INPUT
            }
            Error::File(FileError::Write { .. })
            | Error::Run(_)
            | Error::Plot(_)
            | Error::Output(_)
            | Error::Incomplete(_)
            | Error::FailFast(_)
            | Error::Disagree(_) => EXIT_FAILURE,
            // 128 + the signal, as a shell reports a process the signal ended.
            Error::Interrupted(_) => match rgoal::base::interrupt::signal() {
                0 => EXIT_INTERRUPTED,
                signal => (128 + signal) as u8,
            },
        }
    }
}

impl From<ConfigError> for Error {
    /// The library names an option of a call by its name (`x`); the user typed its flag (`--x`).
    fn from(e: ConfigError) -> Error {
        Error::Config(e.options_as_flags())
    }
}

impl From<RunError> for Error {
    /// A run's bad value is named by the flag the user typed.
    fn from(e: RunError) -> Error {
        match e {
            RunError::Config(e) => Error::Config(e.as_flag()),
            RunError::Interrupted { step } => Error::Interrupted(format!("the run stopped after {step} real steps")),
            other => Error::Run(other),
        }
    }
}

impl From<SweepError> for Error {
    fn from(e: SweepError) -> Error {
        match e {
            SweepError::Map(e) => Error::Map(e),
            SweepError::Config(e) => Error::from(e),
            SweepError::Memory(e) => Error::Memory(e),
            SweepError::File(e) => Error::File(e),
        }
    }
}

impl From<StudyError> for Error {
    fn from(e: StudyError) -> Error {
        match e {
            StudyError::Map(e) => Error::Map(e),
            StudyError::Config(e) => Error::from(e),
            StudyError::Memory(e) => Error::Memory(e),
            StudyError::File(e) => Error::File(e),
            StudyError::Run(e) => Error::Run(e),
            StudyError::Plot(e) => Error::Plot(e),
            StudyError::Interrupted(m) => Error::Interrupted(m),
            StudyError::TooManySeries(n) => Error::Config(ConfigError::new(
                "--filter",
                format!(
                    "the figure would draw {n} series, more than the {} that stay distinct; draw fewer with \
                     --filter KEY=VALUE, or spread them over panels with --facet KEY",
                    rgoal::plot::MAX_SERIES
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages of an error and of its causes, outermost first.
    fn chain(e: &dyn std::error::Error) -> Vec<String> {
        std::iter::successors(Some(e), |e| e.source())
            .map(|e| e.to_string())
            .collect()
    }

    /// A wrapper that printed "{0}" and also gave the wrapped error as its source made every cause
    /// chain say the same message twice; a wrapper is transparent now, at every layer.
    #[test]
    fn a_wrapped_error_says_its_message_once_in_its_cause_chain() {
        let config = || ConfigError::new("sweep.toml: alpha[1]", "must be in (0, 1], got 1.5");
        let study = rgoal::analysis::StudyError::from(rgoal::sweep::SweepError::from(config()));
        for e in [Error::from(config()), Error::from(study)] {
            let messages = chain(&e);
            assert_eq!(messages, ["sweep.toml: alpha[1]: must be in (0, 1], got 1.5"], "{e:?}");
        }
    }
}
