//! How files are written safely: whole files by write-temp-then-rename, growing files by whole records.
//! The failures carry the path, as a [`FileError`].

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file or directory that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// An input or output path that is unusable before any work starts: bad input.
    #[error("{}: {message}", path.display())]
    Unusable { path: PathBuf, message: String },
    /// Writing results failed after work was done.
    #[error("writing {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl FileError {
    pub fn unusable(path: &Path, message: impl Into<String>) -> FileError {
        FileError::Unusable {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// A function that makes a write failure of `path`, for `map_err`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + use<> {
        let path = path.to_path_buf();
        move |source| FileError::Write { path, source }
    }
}

/// Writes `bytes` to `path` by writing a temporary file beside it and renaming it over `path`, so that a
/// reader never sees a half-written file. If anything fails (a full disk), the temporary file is removed
/// and `path` keeps its old contents.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_path(path);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(explain_full_disk)
}

/// [`write_atomic`], with a failure that names the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    write_atomic(path, bytes).map_err(|source| FileError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Checks, before any work starts, that an output file can be written (see [`check_writable`]).
pub fn check_output(path: &Path) -> Result<(), FileError> {
    check_writable(path).map_err(|e| FileError::unusable(path, format!("cannot create the output file: {e}")))
}

/// Checks, before any work starts, that `path` can be written the way [`write_atomic`] will write it,
/// without touching `path` itself (an existing file keeps its contents until the new one is complete).
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let tmp = temp_path(path);
    std::fs::File::create(&tmp)?;
    std::fs::remove_file(&tmp)
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Adds a hint to the errors of a full disk or a file-size limit, which otherwise read as riddles.
fn explain_full_disk(e: std::io::Error) -> std::io::Error {
    match e.raw_os_error() {
        // ENOSPC, EDQUOT, EFBIG on Linux.
        Some(28) | Some(122) | Some(27) => std::io::Error::new(
            e.kind(),
            format!("{e}: the disk is full or a size limit is reached; free space, then run the same command again"),
        ),
        _ => e,
    }
}

/// A file that grows by whole records only: each record is one `write`, and a record that could not be
/// written whole (a full disk) is cut off again, so that the file always ends at a record boundary.
pub(crate) struct RecordAppender {
    file: std::fs::File,
    len: u64,
}

impl RecordAppender {
    /// Opens `path` for appending after cutting it to `valid_len` bytes (dropping a torn last record).
    pub fn open(path: &Path, valid_len: u64) -> std::io::Result<RecordAppender> {
        let file = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
        if file.metadata()?.len() != valid_len {
            file.set_len(valid_len)?;
        }
        Ok(RecordAppender { file, len: valid_len })
    }

    pub fn append(&mut self, record: &[u8]) -> std::io::Result<()> {
        match self.file.write_all(record) {
            Ok(()) => {
                self.len += record.len() as u64;
                Ok(())
            }
            Err(e) => {
                let _ = self.file.set_len(self.len);
                Err(explain_full_disk(e))
            }
        }
    }

    pub fn sync(&self) -> std::io::Result<()> {
        self.file.sync_data()
    }
}
