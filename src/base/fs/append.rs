//! A file that grows by whole records: the journal of a sweep.

use std::io::Write;
use std::path::Path;

use super::explain_full_disk;

/// A file that grows by whole records only: each record is one `write`, and a record that could not be
/// written whole (a full disk) is cut off again, so that the file always ends at a record boundary.
pub(crate) struct RecordAppender {
    file: std::fs::File,
    len: u64,
}

impl RecordAppender {
    /// Opens `path` for appending after cutting it to `valid_len` bytes (dropping a torn last record).
    pub(crate) fn open(path: &Path, valid_len: u64) -> std::io::Result<RecordAppender> {
        let file = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
        if file.metadata()?.len() != valid_len {
            file.set_len(valid_len)?;
        }
        Ok(RecordAppender { file, len: valid_len })
    }

    /// The file's length: where the next record goes.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    pub(crate) fn append(&mut self, record: &[u8]) -> std::io::Result<()> {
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

    pub(crate) fn sync(&self) -> std::io::Result<()> {
        self.file.sync_data()
    }
}
