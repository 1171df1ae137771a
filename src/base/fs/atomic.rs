//! Whole files at once: a file is written beside its target under a name of this process and renamed
//! over it, so a reader sees the old file or the new, never a torn one; and the temporary files a kill
//! left are recognised by their dead process and removed.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::links::{descriptor_hop, write_target};
use super::{FileError, NAME_MAX, explain_full_disk, not_a_file};
use crate::base::hash::{FileSum, Summer};

/// Writes `bytes` to `path` by writing a temporary file beside it and renaming it over `path`, so that a
/// reader never sees a half-written file. A symlink at `path` is written through: its target is
/// replaced. A path that is not a regular file is refused, never replaced. If anything fails (a full
/// disk), the temporary file is removed and `path` keeps its old contents.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes).map_err(explain_full_disk)?;
    file.commit().map(drop)
}

/// A file written as [`write_atomic`] writes one, but a piece at a time: its bytes go to a temporary
/// file beside `path` (buffered), and [`AtomicFile::commit`] renames it over `path`. Dropped without a
/// commit, it removes the temporary file and `path` keeps its old contents. What a sweep writes from a
/// journal too large to hold as bytes goes through one. It sums what it writes as it writes it, so that
/// the checksum of a file it made costs no second read ([`AtomicFile::commit`] returns it).
pub(crate) struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
    sum: Summer,
}

impl AtomicFile {
    /// Opens the temporary file of `path`, refusing a path that is not a regular file or names an open
    /// descriptor (see [`write_atomic`]).
    pub(crate) fn create(path: &Path) -> std::io::Result<AtomicFile> {
        let target = write_target(path);
        if let Ok(meta) = std::fs::metadata(&target)
            && let Some(what) = not_a_file(&meta)
        {
            return Err(std::io::Error::other(format!(
                "this is {what}, not a file; it was not replaced"
            )));
        }
        if let Some(hop) = descriptor_hop(path) {
            return Err(std::io::Error::other(format!(
                "{} is an open file descriptor; it was not replaced",
                hop.display()
            )));
        }
        let old = std::fs::metadata(&target).ok();
        let tmp = temp_path(&target);
        let f = std::fs::File::create(&tmp).map_err(explain_full_disk)?;
        let file = AtomicFile {
            target,
            tmp,
            file: Some(std::io::BufWriter::with_capacity(1 << 16, f)),
            sum: Summer::new(),
        };
        if let (Some(old), Some(f)) = (&old, &file.file) {
            keep_mode_and_owner(f.get_ref(), old)?;
        }
        Ok(file)
    }

    /// Flushes and syncs the file and renames it over its path; the rename is made durable by syncing
    /// the directory (as sqlite syncs a journal's directory). Returns the checksum of what was written.
    pub(crate) fn commit(mut self) -> std::io::Result<FileSum> {
        let written = (|| {
            let f = self.file.take().expect("a file is committed once");
            let f = f.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            drop(f);
            std::fs::rename(&self.tmp, &self.target)?;
            // A file system that cannot sync a directory still keeps the old file or the new, never a torn one.
            if let Some(dir) = self.target.parent().filter(|d| !d.as_os_str().is_empty()) {
                let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
            }
            Ok(())
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        written.map(|()| self.sum.finish()).map_err(explain_full_disk)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.as_mut().expect("not committed").write(buf)?;
        self.sum.update(&buf[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Gives the replacement of a file the old file's permission bits and, where this process may (as
/// root, or for a group it is in), its owner and group: replacing a file must not widen who may read it
/// (a 0600 file stays 0600).
fn keep_mode_and_owner(new: &std::fs::File, old: &std::fs::Metadata) -> std::io::Result<()> {
    use std::os::unix::fs::MetadataExt;
    new.set_permissions(old.permissions())?;
    // Changing the owner is allowed only to root; a user keeps the group where it is one of theirs.
    // Failing to is no reason to fail the write: the permission bits already hold.
    let _ = std::os::unix::fs::fchown(new, Some(old.uid()), Some(old.gid()));
    let _ = std::os::unix::fs::fchown(new, None, Some(old.gid()));
    Ok(())
}

/// `write_atomic`, with a failure that names the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    write_atomic(path, bytes).map_err(FileError::write(path))
}

/// The temporary file beside `path`, named for this process, so that two processes never share one:
/// `.NAME.PID.tmp`. A name too long for that to fit (a 250-byte name is a valid file name) is cut, and a
/// hash of the whole name keeps two such names apart: `.PREFIX~HASH.PID.tmp`.
pub(super) fn temp_path(path: &Path) -> PathBuf {
    use std::os::unix::ffi::{OsStrExt, OsStringExt};
    let name = path.file_name().map(|n| n.as_bytes().to_vec()).unwrap_or_default();
    let suffix = format!(".{}{TEMP_SUFFIX}", std::process::id());
    let mut temp = vec![b'.'];
    if 1 + name.len() + suffix.len() <= NAME_MAX {
        temp.extend_from_slice(&name);
    } else {
        let mut h = crate::base::hash::Fnv1a::new();
        h.write(&name);
        let hash = format!("~{:016x}", h.finish());
        let keep = NAME_MAX - 1 - suffix.len() - hash.len();
        temp.extend_from_slice(&name[..keep]);
        temp.extend_from_slice(hash.as_bytes());
    }
    temp.extend_from_slice(suffix.as_bytes());
    path.with_file_name(std::ffi::OsString::from_vec(temp))
}

/// How every temporary file of [`write_atomic`] ends.
const TEMP_SUFFIX: &str = ".tmp";

/// Removes the temporary files that [`write_atomic`] left in `dir` when its process was killed between
/// writing and renaming: the `.NAME.PID.tmp` files whose process is gone. A file of a process that
/// still runs (or of this one) is left alone, and so is anything rgoal did not name. Returns how many
/// were removed. Call it while holding the directory's [`DirLock`](super::DirLock), when the directory is opened.
pub(crate) fn remove_stale_temps(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.filter_map(Result::ok) {
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && is_stale_temp(&entry.file_name().to_string_lossy()) && std::fs::remove_file(entry.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// Whether `name` is a temporary file of [`write_atomic`] whose process is gone (a write that a kill cut
/// short): rgoal's own leftover, which [`remove_stale_temps`] removes.
pub(crate) fn is_stale_temp(name: &str) -> bool {
    temp_owner(name).is_some_and(|pid| pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists())
}

/// The process id in the name of a temporary file of [`write_atomic`] (`.NAME.PID.tmp`), if it is one.
fn temp_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(TEMP_SUFFIX)?;
    let (stem, pid) = rest.rsplit_once('.')?;
    if stem.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}
