//! How rgoal touches files, under four rules, so that nothing a user has is ever clobbered:
//!
//! - **Outputs replace only regular files.** An output path that exists and is a directory, a device, a
//!   FIFO or a socket is refused before any work ([`check_output`]). A symlink is written *through*: its
//!   target is replaced atomically and the link stays a link.
//! - **An output is never an input.** [`check_output`] refuses an output that is the same file (device
//!   and inode, through links) as one of the command's inputs.
//! - **Whole files appear at once.** [`write_atomic`] writes a temporary file beside the target, named
//!   for this process, and renames it over the target; growing files ([`RecordAppender`]) grow by whole
//!   records only.
//! - **Inputs are bounded regular files.** [`read_input`] refuses a directory, a FIFO or a device before
//!   opening it (so `/dev/zero` or a FIFO cannot hang or grow memory) and a file over its size limit.
//!
//! [`DirLock`] gives a directory one writer at a time. Failures carry the path, as a [`FileError`].
//!
//! The files: `output.rs` checks an output path, `links.rs` finds where a write through links lands,
//! `atomic.rs` writes whole files atomically and clears the temporary files a kill left, `input.rs`
//! reads bounded inputs, `append.rs` grows a file by whole records, `lock.rs` is the directory lock.

mod append;
mod atomic;
mod input;
mod links;
mod lock;
mod output;
mod owned;

use std::path::{Path, PathBuf};

pub(crate) use append::RecordAppender;
pub use atomic::write_file;
pub(crate) use atomic::{AtomicFile, is_stale_temp, remove_stale_temps, write_atomic};
pub(crate) use input::{check_input, open_input_if_any, read_input, read_input_if_any};
pub use lock::LOCK_FILE;
pub(crate) use lock::{DirLock, writer_of};
pub(crate) use output::check_plain_name;
pub use output::{check_output, same_output};
pub use owned::{OWNED_MARKER, OwnedDir};

/// A file or directory that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// An input or output path that is unusable before any work starts: bad input.
    #[error("{}: {message}", path.display())]
    Unusable {
        /// The path.
        path: PathBuf,
        /// What is wrong with it and how to fix it.
        message: String,
    },
    /// Writing results failed after work was done.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file that could not be written.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

impl FileError {
    /// A path that cannot be used as it is, with `message` saying why and how to fix it.
    pub fn unusable(path: &Path, message: impl Into<String>) -> FileError {
        FileError::Unusable {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// What is wrong, without the path (for an error of another layer that names the path itself).
    pub fn reason(&self) -> String {
        match self {
            FileError::Unusable { message, .. } => message.clone(),
            FileError::Write { source, .. } => source.to_string(),
        }
    }

    /// A function that makes a write failure of `path`, for `map_err`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + use<> {
        let path = path.to_path_buf();
        move |source| FileError::Write { path, source }
    }
}

/// What a path that is not a regular file is, in words, or `None` for a regular file.
pub(super) fn not_a_file(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if t.is_socket() {
        Some("a socket")
    } else if t.is_block_device() || t.is_char_device() {
        Some("a device")
    } else {
        Some("not a regular file")
    }
}

/// The longest file name the file systems rgoal runs on accept (Linux's `NAME_MAX`), in bytes.
pub(super) const NAME_MAX: usize = 255;

/// Adds a hint to the errors of a full disk or a file-size limit, which otherwise read as riddles.
pub(super) fn explain_full_disk(e: std::io::Error) -> std::io::Error {
    match e.raw_os_error() {
        // ENOSPC, EDQUOT, EFBIG on Linux.
        Some(28) | Some(122) | Some(27) => std::io::Error::new(
            e.kind(),
            format!("{e}: the disk is full or a size limit is reached; free space, then run the same command again"),
        ),
        _ => e,
    }
}
