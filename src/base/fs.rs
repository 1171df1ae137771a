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

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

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
fn not_a_file(meta: &std::fs::Metadata) -> Option<&'static str> {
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

/// The file a write to `path` replaces: `path` itself, or the final target of the symlink at `path`
/// (links are written through). A dangling link's target is created.
pub(crate) fn write_target(path: &Path) -> PathBuf {
    let mut target = path.to_path_buf();
    // A chain of links, followed a bounded number of times (the kernel's own limit is 40).
    for _ in 0..40 {
        match std::fs::read_link(&target) {
            Ok(next) => {
                target = match target.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                }
            }
            Err(_) => break,
        }
    }
    target
}

/// Checks, before any work starts, that `path` can be written as `write_atomic` will write it: it is
/// not a directory, a device, a FIFO or a socket, it is none of `inputs` (the files the command reads),
/// and a file can be created beside it. An existing file keeps its contents until its replacement is
/// complete.
pub fn check_output(path: &Path, inputs: &[&Path]) -> Result<(), FileError> {
    let refuse = |m: String| Err(FileError::unusable(path, m));
    if let Some(hop) = descriptor_hop(path) {
        return refuse(format!(
            "this names an open file descriptor ({}), and rgoal writes a file by renaming a whole new file \
             into place, which would replace the file behind the descriptor instead of writing to it: give \
             the path of the file itself",
            hop.display()
        ));
    }
    if let Ok(meta) = std::fs::metadata(path) {
        if let Some(what) = not_a_file(&meta) {
            return refuse(format!(
                "this is {what}, and an output must be a file: give the path of a file to write"
            ));
        }
        for input in inputs {
            if same_file(path, input) {
                return refuse(format!(
                    "this is also an input of the command ({}); writing it would destroy the input: give \
                     another output path",
                    input.display()
                ));
            }
        }
    }
    let tmp = temp_path(&write_target(path));
    let created = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp);
    match created {
        Ok(_) => {
            let _ = std::fs::remove_file(&tmp);
            Ok(())
        }
        Err(e) => refuse(format!("cannot create the output file: {e}")),
    }
}

/// Whether two paths name the same file (device and inode, through links). A path that does not exist
/// is no file.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Writes `bytes` to `path` by writing a temporary file beside it and renaming it over `path`, so that a
/// reader never sees a half-written file. A symlink at `path` is written through: its target is
/// replaced. A path that is not a regular file is refused, never replaced. If anything fails (a full
/// disk), the temporary file is removed and `path` keeps its old contents.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes).map_err(explain_full_disk)?;
    file.commit()
}

/// A file written as [`write_atomic`] writes one, but a piece at a time: its bytes go to a temporary
/// file beside `path` (buffered), and [`AtomicFile::commit`] renames it over `path`. Dropped without a
/// commit, it removes the temporary file and `path` keeps its old contents. What a sweep writes from a
/// journal too large to hold as bytes goes through one.
pub(crate) struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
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
        };
        if let (Some(old), Some(f)) = (&old, &file.file) {
            keep_mode_and_owner(f.get_ref(), old)?;
        }
        Ok(file)
    }

    /// Flushes and syncs the file and renames it over its path; the rename is made durable by syncing
    /// the directory (as sqlite syncs a journal's directory).
    pub(crate) fn commit(mut self) -> std::io::Result<()> {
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
        written.map_err(explain_full_disk)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("not committed").write(buf)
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

/// The first hop of `path` or of its chain of symlinks that names an open file descriptor
/// (`/dev/stdout`, `/dev/fd/N`, `/proc/self/fd/N`), if any. Renaming a file over such a path would not
/// write to the descriptor: it would replace whatever file the descriptor's owner opened.
fn descriptor_hop(path: &Path) -> Option<PathBuf> {
    let names_descriptor = |p: &Path| {
        let text = p.to_string_lossy();
        let parts: Vec<&str> = text.split('/').collect();
        matches!(text.as_ref(), "/dev/stdin" | "/dev/stdout" | "/dev/stderr")
            || text.starts_with("/dev/fd/")
            || (parts.len() >= 4 && parts[0].is_empty() && parts[1] == "proc" && parts[3] == "fd")
    };
    let mut hop = path.to_path_buf();
    for _ in 0..40 {
        if names_descriptor(&hop) {
            return Some(hop);
        }
        match std::fs::read_link(&hop) {
            Ok(next) => {
                hop = match hop.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                }
            }
            Err(_) => return None,
        }
    }
    None
}

/// Checks that `name`, which becomes a file or directory name under an output directory, is one plain
/// file-name component: not empty, not `.` or `..`, no `/`, no control character, and short enough for
/// its temporary file. Anything else could write outside the output (`../../victim`), into it
/// (`""`), or nest (`a/b`). The error says what is wrong.
pub(crate) fn check_plain_name(name: &str) -> Result<(), String> {
    let why = if name.is_empty() {
        "is empty"
    } else if name == "." || name == ".." {
        "is a directory's own name"
    } else if name.contains('/') {
        "holds a '/'"
    } else if name.chars().any(char::is_control) {
        "holds a control character"
    } else if name.len() > NAME_MAX - 32 {
        "is too long for a file name"
    } else {
        return Ok(());
    };
    Err(format!(
        "the name {name:?} becomes a directory name, and it {why}: use letters, digits, '-', '_' and '.' only"
    ))
}

/// `write_atomic`, with a failure that names the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    write_atomic(path, bytes).map_err(FileError::write(path))
}

/// The longest file name the file systems rgoal runs on accept (Linux's `NAME_MAX`), in bytes.
const NAME_MAX: usize = 255;

/// The temporary file beside `path`, named for this process, so that two processes never share one:
/// `.NAME.PID.tmp`. A name too long for that to fit (a 250-byte name is a valid file name) is cut, and a
/// hash of the whole name keeps two such names apart: `.PREFIX~HASH.PID.tmp`.
fn temp_path(path: &Path) -> PathBuf {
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
/// were removed. Call it while holding the directory's [`DirLock`], when the directory is opened.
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

/// Reads an input file of at most `limit` bytes. A directory, a FIFO, a device or a socket is refused
/// before it is opened, so that reading can neither block nor grow without end; `what` names the
/// input in the message ("the sweep config").
pub(crate) fn read_input(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, FileError> {
    let refuse = |m: String| FileError::unusable(path, m);
    let meta = std::fs::metadata(path).map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    if let Some(kind) = not_a_file(&meta) {
        return Err(refuse(format!("this is {kind}; {what} must be a regular file")));
    }
    let too_large = |n: u64| {
        refuse(format!(
            "{what} has {n} bytes, more than the limit of {limit}; is this the right file?"
        ))
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow after the check: read one byte past the limit to see it.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| refuse(format!("cannot read {what}: {e}")))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read_input`] of a file that may be absent: `None` when there is none.
pub(crate) fn read_input_if_any(path: &Path, limit: u64, what: &str) -> Result<Option<Vec<u8>>, FileError> {
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        _ => read_input(path, limit, what).map(Some),
    }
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
    pub(crate) fn open(path: &Path, valid_len: u64) -> std::io::Result<RecordAppender> {
        let file = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
        if file.metadata()?.len() != valid_len {
            file.set_len(valid_len)?;
        }
        Ok(RecordAppender { file, len: valid_len })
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
    fn outputs_that_are_not_files_are_refused_and_never_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let e = check_output(&sub, &[]).unwrap_err().to_string();
        assert!(e.contains("a directory, and an output must be a file"), "{e}");
        assert!(write_atomic(&sub, b"x").is_err());
        assert!(sub.is_dir());
        let e = check_output(Path::new("/dev/null"), &[]).unwrap_err().to_string();
        assert!(e.contains("a device"), "{e}");
        assert!(write_atomic(Path::new("/dev/full"), b"x").is_err());
    }

    #[test]
    fn symlinks_are_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.txt");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("target.txt", &link).unwrap();
        check_output(&link, &[]).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    }

    #[test]
    fn an_output_that_is_an_input_is_refused_through_links() {
        let dir = tempfile::tempdir().unwrap();
        let map = dir.path().join("victim.txt");
        std::fs::write(&map, "#m.m#").unwrap();
        let e = check_output(&map, &[&map]).unwrap_err().to_string();
        assert!(e.contains("also an input"), "{e}");
        let link = dir.path().join("alias");
        std::os::unix::fs::symlink(&map, &link).unwrap();
        assert!(check_output(&link, &[&map]).is_err());
        let hard = dir.path().join("hard");
        std::fs::hard_link(&map, &hard).unwrap();
        assert!(check_output(&hard, &[&map]).is_err());
        assert_eq!(std::fs::read_to_string(&map).unwrap(), "#m.m#");
    }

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
