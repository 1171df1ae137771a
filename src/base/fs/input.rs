//! Inputs are bounded regular files: a directory, a FIFO, a device or a socket is refused before it is
//! opened, and a file over its limit is refused, also when it grows while it is read.

use std::io::Read;
use std::path::Path;

use super::{FileError, not_a_file};

/// Reads an input file of at most `limit` bytes. A directory, a FIFO, a device or a socket is refused
/// before it is opened, so that reading can neither block nor grow without end; `what` names the
/// input in the message ("the sweep config").
pub(crate) fn read_input(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, FileError> {
    let meta = check_input(path, limit, what)?;
    let refuse = |m: String| FileError::unusable(path, m);
    let file = std::fs::File::open(path).map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow after the check: read one byte past the limit to see it.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, bytes.len() as u64, limit, what));
    }
    Ok(bytes)
}

/// Refuses an input that [`read_input`] would refuse before reading it (not a regular file, or over
/// `limit` bytes), for a reader that reads it as a stream; returns what it found of the file.
pub(crate) fn check_input(path: &Path, limit: u64, what: &str) -> Result<std::fs::Metadata, FileError> {
    let meta = regular_file(path, std::fs::metadata(path), what)?;
    if meta.len() > limit {
        return Err(too_large(path, meta.len(), limit, what));
    }
    Ok(meta)
}

/// Opens an input that is read as a stream (a journal, read line by line): refused as [`read_input`]
/// refuses one that is not a regular file, before it is opened; `None` when there is none.
pub(crate) fn open_input_if_any(path: &Path, what: &str) -> Result<Option<std::fs::File>, FileError> {
    let meta = std::fs::metadata(path);
    if meta.as_ref().is_err_and(|e| e.kind() == std::io::ErrorKind::NotFound) {
        return Ok(None);
    }
    regular_file(path, meta, what)?;
    std::fs::File::open(path)
        .map(Some)
        .map_err(|e| FileError::unusable(path, format!("cannot read {what}: {e}")))
}

/// The metadata of an input, refused unless it is of a regular file.
fn regular_file(
    path: &Path,
    meta: std::io::Result<std::fs::Metadata>,
    what: &str,
) -> Result<std::fs::Metadata, FileError> {
    let refuse = |m: String| FileError::unusable(path, m);
    let meta = meta.map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    match not_a_file(&meta) {
        Some(kind) => Err(refuse(format!("this is {kind}; {what} must be a regular file"))),
        None => Ok(meta),
    }
}

fn too_large(path: &Path, n: u64, limit: u64, what: &str) -> FileError {
    FileError::unusable(
        path,
        format!("{what} has {n} bytes, more than the limit of {limit}; is this the right file?"),
    )
}

/// [`read_input`] of a file that may be absent: `None` when there is none.
pub(crate) fn read_input_if_any(path: &Path, limit: u64, what: &str) -> Result<Option<Vec<u8>>, FileError> {
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        _ => read_input(path, limit, what).map(Some),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_must_be_bounded_regular_files() {
        let e = read_input(Path::new("/dev/zero"), 1000, "the map")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a device; the map must be a regular file"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = read_input(dir.path(), 1000, "the map").unwrap_err().to_string();
        assert!(e.contains("a directory"), "{e}");
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Refused at once: opening a FIFO without a writer would block.
            let e = read_input(&fifo, 1000, "the map").unwrap_err().to_string();
            assert!(e.contains("a FIFO"), "{e}");
        }
        let big = dir.path().join("big");
        std::fs::write(&big, vec![b'#'; 2000]).unwrap();
        let e = read_input(&big, 1000, "the map").unwrap_err().to_string();
        assert!(e.contains("2000 bytes, more than the limit of 1000"), "{e}");
        assert_eq!(read_input_if_any(&dir.path().join("none"), 10, "x").unwrap(), None);
    }
}
