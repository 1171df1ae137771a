//! What can stop a sweep or a merge before its runs are recorded. A run that fails does not stop a
//! sweep: it is recorded as failed (see `status.csv`).

use crate::base::{ConfigError, FileError};
use crate::run::MemoryError;
use crate::world::MapError;

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{0}")]
    Map(#[from] MapError),
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error("{0}")]
    Memory(#[from] MemoryError),
    #[error("{0}")]
    File(#[from] FileError),
}
