//! The lowest layer: what every other layer may use and that knows nothing of RGoal. Seeded random
//! streams and stable hashes (so that a result is a pure function of its inputs), files written safely,
//! what the operating system reports, the Ctrl-C flag, and the error of a bad named value.

pub(crate) mod counter;
mod error;
pub(crate) mod fs;
pub(crate) mod hash;
pub mod interrupt;
pub(crate) mod os;
pub(crate) mod pool;
pub mod rng;

pub use error::ConfigError;

/// Implements `Display` for each type by its `name()`, so that a value prints as configs, flags and
/// files spell it.
macro_rules! display_by_name {
    ($($ty:ty),+ $(,)?) => {$(
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    )+};
}
pub(crate) use display_by_name;
pub use fs::{FileError, LOCK_FILE, OWNED_MARKER, OwnedDir, check_output, same_output, write_file};
pub use os::available_memory_bytes;
