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
        // A reader's probe ([`writer_of`]) holds a shared lock for an instant: try again for a moment
        // before calling the lock another writer's.
        let mut tries = 0;
        let locked = loop {
            match file.try_lock() {
                Err(std::fs::TryLockError::WouldBlock) if tries < 20 => {
                    tries += 1;
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                other => break other,
            }
        };
        match locked {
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

/// The process id of the rgoal that holds `dir`'s lock (a sweep, a merge or a reproduce writing it), if
/// another process does: what a reader asks before it reads the directory's files. (This process's own
/// lock is no other writer's: `reproduce` draws a sweep's figures once it has written its files, still
/// holding it.) It creates nothing: a directory without a lock file has no writer. The probe takes a
/// shared lock for an instant, and a writer starting in that instant waits it out ([`DirLock::acquire`]).
pub(crate) fn writer_of(dir: &Path) -> Option<String> {
    let mut file = std::fs::File::open(dir.join(LOCK_FILE)).ok()?;
    match file.try_lock_shared() {
        Ok(()) => None,
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            match holder.trim() {
                "" => Some("unknown".to_string()),
                h if h == std::process::id().to_string() => None,
                h => Some(h.to_string()),
            }
        }
        // A lock that cannot even be asked about (a file system without locks) is no writer's.
        Err(std::fs::TryLockError::Error(_)) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_has_one_writer() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(writer_of(dir.path()), None);
        let first = DirLock::acquire(dir.path()).unwrap();
        // This process's own lock is no other writer's; another's pid is named.
        assert_eq!(writer_of(dir.path()), None);
        std::fs::write(dir.path().join(LOCK_FILE), "41532\n").unwrap();
        assert_eq!(writer_of(dir.path()), Some("41532".to_string()));
        std::fs::write(dir.path().join(LOCK_FILE), format!("{}\n", std::process::id())).unwrap();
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
