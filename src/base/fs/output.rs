//! Where an output may go: not a directory, a device or an open descriptor, not one of the command's
//! inputs, and a plain name under an output directory.

use std::path::Path;

use super::atomic::temp_path;
use super::links::{descriptor_hop, write_target};
use super::{FileError, NAME_MAX, not_a_file};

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

/// Whether writes to `a` and to `b` would land on one file, for a command with two outputs (a figure and
/// its numbers): the same path once links are followed (a dangling link's target, which a write would
/// create, included), or one existing file by device and inode.
pub fn same_output(a: &Path, b: &Path) -> bool {
    let landing = |p: &Path| -> Option<std::path::PathBuf> {
        let target = write_target(p);
        let name = target.file_name()?.to_owned();
        let parent = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => Path::new(".").to_path_buf(),
        };
        Some(parent.canonicalize().ok()?.join(name))
    };
    same_file(a, b) || landing(a).is_some_and(|x| landing(b) == Some(x))
}

/// Whether two paths name the same file (device and inode, through links). A path that does not exist
/// is no file.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::fs::write_atomic;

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
}
