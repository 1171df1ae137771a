//! The sweep directories a command reads: each checked to be a directory before anything else is said
//! of it, and the files in it that no output may overwrite.

use std::path::{Path, PathBuf};

use rgoal::base::FileError;

/// Refuses a path given as a sweep directory that is not a directory, before anything else is said of
/// it (an output beside it, say).
pub(super) fn sweep_dir(dir: &Path) -> Result<(), FileError> {
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => Ok(()),
        Ok(_) => Err(FileError::unusable(
            dir,
            "this is a file, not a sweep directory: give the directory that `rgoal sweep --out` wrote",
        )),
        Err(e) => Err(FileError::unusable(
            dir,
            format!("not a sweep directory ({e}): give the directory that `rgoal sweep --out` wrote"),
        )),
    }
}

/// Checks every directory of `dirs` ([`sweep_dir`]) and returns their files ([`sweep_files`]): what a
/// command reading them takes as its inputs, which no output of it may be.
pub(super) fn sweep_inputs(dirs: &[PathBuf]) -> Result<Vec<PathBuf>, FileError> {
    for dir in dirs {
        sweep_dir(dir)?;
    }
    Ok(dirs.iter().flat_map(|d| sweep_files(d)).collect())
}

/// The files of a sweep directory that rgoal reads or keeps there.
pub(super) fn sweep_files(dir: &Path) -> Vec<PathBuf> {
    rgoal::sweep::DIRECTORY_FILES.iter().map(|f| dir.join(f)).collect()
}
