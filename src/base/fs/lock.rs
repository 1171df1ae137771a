//! One writer per directory: an advisory lock on a file in it, released by the kernel however the
//! holder dies.

use std::io::{Read, Write};
use std::path::Path;

use super::FileError;

/// An exclusive lock on a directory, held while it lives: one writer per directory. It is an advisory
/// `flock` on `DIR/.lock`, so the kernel releases it when the process dies, however it dies; the file
/// holds the holder's process id, for the message a second writer gets.
#[derive(Debug)]
pub(crate) struct DirLock {
    _file: std::fs::File,
}

/// The lock file's name in a locked directory.
pub const LOCK_FILE: &str = ".lock";

impl DirLock {
    /// Takes the lock of `dir` (which must exist), or says who holds it.
    pub(crate) fn acquire(dir: &Path) -> Result<DirLock, FileError> {
        let path = dir.join(LOCK_FILE);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| FileError::unusable(dir, format!("cannot create the lock file {LOCK_FILE}: {e}")))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let who = if holder.is_empty() {
                    "another rgoal process".to_string()
                } else {
                    format!("rgoal process {holder}")
                };
                return Err(FileError::unusable(
                    dir,
                    format!(
                        "{who} is writing to this directory; wait for it to finish (or stop it), or use another \
                         directory"
                    ),
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(FileError::unusable(dir, format!("cannot lock the directory: {e}")));
            }
        }
        // The holder's pid, for a second writer's message. A failure here only loses that detail.
        let _ = file.set_len(0);
        let _ = file.write_all(format!("{}\n", std::process::id()).as_bytes());
        Ok(DirLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_has_one_writer() {
        let dir = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(dir.path()).unwrap();
        let e = DirLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(e.contains(&format!("rgoal process {}", std::process::id())), "{e}");
        drop(first);
        // Other tests of this process spawn children (`mkfifo`). A child forked while `first` was open
        // holds a copy of its descriptor, and with it the `flock`, until it execs (the descriptor is
        // close-on-exec); so the lock may outlive the drop by that instant. Retry for a bounded time.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        loop {
            match DirLock::acquire(dir.path()) {
                Ok(_) => break,
                Err(_) if std::time::Instant::now() < deadline => {
                    std::thread::sleep(std::time::Duration::from_millis(10));
                }
                Err(e) => panic!("the lock was not released after the drop: {e}"),
            }
        }
    }
}
