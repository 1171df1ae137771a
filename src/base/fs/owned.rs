//! A folder of rgoal's own: the files a command wrote into it, and nothing else, are its to replace or
//! remove. A marker file in it lists them. A folder rgoal did not make (no marker, and not empty), a
//! link to a folder, a file in it that the marker does not list, a link in it, or a file that is one of
//! the command's inputs is refused before anything is written: a figure never follows a link out of its
//! folder and never replaces a file rgoal did not write. What an earlier, larger write left (a figure
//! the new report no longer has) is removed.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::output::{check_output, check_plain_name};
use super::{FileError, write_atomic};

/// The marker's name in an owned folder.
pub const OWNED_MARKER: &str = ".rgoal-files";

/// An owned folder, checked ([`OwnedDir::check`]) and not yet written.
#[derive(Debug)]
pub struct OwnedDir {
    path: PathBuf,
    /// The files the marker lists (none for a folder not yet made, or empty).
    listed: BTreeSet<String>,
}

impl OwnedDir {
    /// Checks that `path` can be rgoal's own folder and its files `names` written into it: it does not
    /// exist, or it is a directory (not a link) that is empty or holds a marker, every entry of which is
    /// a regular file the marker lists; and none of `names` is one of `inputs`. `what` names the folder.
    pub fn check(path: &Path, what: &str, names: &[&str], inputs: &[&Path]) -> Result<OwnedDir, FileError> {
        let refuse = |p: &Path, m: String| FileError::unusable(p, m);
        let another = "remove it or move it away, or give the report another name";
        let mut dir = OwnedDir {
            path: path.to_path_buf(),
            listed: BTreeSet::new(),
        };
        let meta = match std::fs::symlink_metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(dir),
            Err(e) => return Err(refuse(path, format!("cannot read {what}: {e}"))),
            Ok(meta) => meta,
        };
        if meta.file_type().is_symlink() {
            return Err(refuse(
                path,
                format!(
                    "{what} is a symbolic link; rgoal writes it only as a folder of its own, never through a link: {another}"
                ),
            ));
        }
        if !meta.is_dir() {
            return Err(refuse(
                path,
                format!("{what} must be a folder, and this is a file: {another}"),
            ));
        }
        let entries: Vec<std::fs::DirEntry> = std::fs::read_dir(path)
            .and_then(|d| d.collect())
            .map_err(|e| refuse(path, format!("cannot read {what}: {e}")))?;
        let marker = path.join(OWNED_MARKER);
        match std::fs::symlink_metadata(&marker) {
            Ok(m) if m.is_file() => {
                let text =
                    std::fs::read_to_string(&marker).map_err(|e| refuse(&marker, format!("cannot read: {e}")))?;
                dir.listed = text
                    .lines()
                    .skip(1)
                    .filter(|l| !l.is_empty())
                    .map(str::to_string)
                    .collect();
                // A name that is not one plain file name (`../x`) would reach out of the folder when a
                // stale file is removed.
                if let Some((name, why)) = dir
                    .listed
                    .iter()
                    .find_map(|n| check_plain_name(n).err().map(|e| (n, e)))
                {
                    return Err(refuse(
                        &marker,
                        format!(
                            "lists {name:?}, which is not a file of this folder ({why}): {what} is not rgoal's; {another}"
                        ),
                    ));
                }
            }
            Ok(_) => {
                return Err(refuse(
                    &marker,
                    format!("is not a file: {what} is not rgoal's; {another}"),
                ));
            }
            Err(_) if entries.is_empty() => {}
            Err(_) => {
                return Err(refuse(
                    path,
                    format!(
                        "{what} holds files rgoal did not write (it has no {OWNED_MARKER}), which it would replace: {another}"
                    ),
                ));
            }
        }
        for entry in &entries {
            let name = entry.file_name().to_string_lossy().into_owned();
            let p = entry.path();
            let kind = std::fs::symlink_metadata(&p).map_err(|e| refuse(&p, format!("cannot read: {e}")))?;
            if kind.file_type().is_symlink() {
                return Err(refuse(
                    &p,
                    format!(
                        "a symbolic link in {what}: rgoal never writes through a link out of its folder; remove it"
                    ),
                ));
            }
            if name == OWNED_MARKER {
                continue;
            }
            if !kind.is_file() || !dir.listed.contains(&name) {
                return Err(refuse(
                    &p,
                    format!(
                        "not a file rgoal wrote into {what} (its {OWNED_MARKER} does not list it), and rgoal replaces only its own: move it out, or give the report another name"
                    ),
                ));
            }
        }
        for name in names {
            check_output(&path.join(name), inputs)?;
        }
        Ok(dir)
    }

    /// Writes `files` (name and bytes) into the folder, made if needed: the marker first, listing these
    /// and the files already there (so that a kill at any moment leaves every file listed), then each
    /// file atomically, then the files of the earlier write that these do not include are removed, and
    /// the marker lists these alone.
    pub fn write(&self, heading: &str, files: &[(String, Vec<u8>)]) -> Result<(), FileError> {
        let path = &self.path;
        if !path.is_dir() {
            std::fs::create_dir(path).map_err(FileError::write(path))?;
        }
        let new: BTreeSet<String> = files.iter().map(|(n, _)| n.clone()).collect();
        let marker = path.join(OWNED_MARKER);
        let list = |names: &BTreeSet<String>| -> String {
            let mut text = format!("{heading}; rgoal replaces and removes the files listed here, and no other\n");
            for n in names {
                text.push_str(n);
                text.push('\n');
            }
            text
        };
        let both: BTreeSet<String> = new.union(&self.listed).cloned().collect();
        write_atomic(&marker, list(&both).as_bytes()).map_err(FileError::write(&marker))?;
        for (name, bytes) in files {
            let p = path.join(name);
            write_atomic(&p, bytes).map_err(FileError::write(&p))?;
        }
        for stale in self.listed.difference(&new) {
            let p = path.join(stale);
            match std::fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(FileError::write(&p)(e)),
                _ => {}
            }
        }
        write_atomic(&marker, list(&new).as_bytes()).map_err(FileError::write(&marker))
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
