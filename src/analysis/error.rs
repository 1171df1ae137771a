//! What can stop a study: the errors of the layers below, and Ctrl-C.

use crate::base::{ConfigError, FileError};
use crate::plot::PlotError;
use crate::run::{MemoryError, RunError};
use crate::sweep::SweepError;
use crate::world::MapError;

/// What stopped a study; every variant but `Interrupted` and `TooManySeries` wraps a lower layer's error, whose
/// message it says once.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A map that cannot be used.
    #[error(transparent)]
    Map(#[from] MapError),
    /// A value that cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A map too large for memory.
    #[error(transparent)]
    Memory(#[from] MemoryError),
    /// A file that cannot be read or written.
    #[error(transparent)]
    File(#[from] FileError),
    /// A run that could not finish (its learning diverged).
    #[error(transparent)]
    Run(RunError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A figure would draw more series than there are distinct styles ([`crate::plot::MAX_SERIES`]).
    #[error(
        "the figure would draw {0} series, more than the {max} that stay distinct; draw fewer (a filter), or \
         spread them over panels (a facet)",
        max = crate::plot::MAX_SERIES
    )]
    TooManySeries(usize),
    /// Ctrl-C stopped the study; the message says what was kept and how to go on.
    #[error("interrupted: {0}")]
    Interrupted(String),
}

impl From<SweepError> for StudyError {
    fn from(e: SweepError) -> StudyError {
        match e {
            SweepError::Map(e) => StudyError::Map(e),
            SweepError::Config(e) => StudyError::Config(e),
            SweepError::Memory(e) => StudyError::Memory(e),
            SweepError::File(e) => StudyError::File(e),
        }
    }
}

impl From<RunError> for StudyError {
    /// A bad value is bad input; Ctrl-C keeps nothing of a study's runs that are not in a sweep.
    fn from(e: RunError) -> StudyError {
        match e {
            RunError::Config(e) => StudyError::Config(e),
            RunError::Interrupted { step } => StudyError::Interrupted(format!(
                "the run stopped after {step} real steps; nothing of it is kept"
            )),
            other => StudyError::Run(other),
        }
    }
}
