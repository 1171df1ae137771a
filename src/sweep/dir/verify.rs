//! Whether the files of a sweep directory are the ones its journal made. The journal is the record of
//! truth, and every other file is made from it; the manifest, written after them, lists each with its
//! checksum ([`Manifest::files`]) and says whether they are whole ([`Manifest::files_made`]). So a reader
//! (the analysis commands, the report) knows before it computes a number whether the file it reads is
//! the one rgoal made, and `sweep`, opening a complete directory, knows which files to make again.
//!
//! The rules a reader follows, as sqlite's readers do: a directory a writer holds is not read (its files
//! change under the reader); a directory whose last invocation stopped before it made its files, or whose
//! growth stopped after its commit, is not read (its files are another sweep's, or half of this one's);
//! and a file whose length or checksum is not the manifest's, or that the manifest does not list, is
//! refused. Each refusal says what to run to mend it. A directory without a manifest is not a sweep rgoal
//! made: its files are checked for what they hold only (see `read`).

use std::path::Path;

use super::files::FILES_FORMAT;
use super::journal;
use super::journal::GROWN_FILE;
use super::manifest::{self, Manifest};
use crate::base::FileError;
use crate::base::fs::{check_input, read_input, writer_of};
use crate::base::hash::FileSum;

/// Refuses to read `dir` (whose manifest is `manifest`) unless its files are whole and made from the
/// journal now there: no writer holds it, its last invocation made its files, and the journal has the
/// length it had when they were made.
pub(crate) fn check_readable(dir: &Path, manifest: &Manifest) -> Result<(), FileError> {
    if let Some(pid) = writer_of(dir) {
        return Err(FileError::unusable(
            dir,
            format!(
                "a sweep (rgoal process {pid}) is writing this directory, and its files are not whole until it \
                 ends; wait for it to finish (or stop it: it keeps every finished run), then run this command again"
            ),
        ));
    }
    let again = rerun(manifest, dir);
    match manifest.files_made {
        Some(true) => {}
        Some(false) if dir.join(GROWN_FILE).exists() => {
            return Err(FileError::unusable(
                dir,
                format!(
                    "the growth of this sweep was stopped after its commit ({GROWN_FILE} is still here): its files \
                     are the old grid's; run the `rgoal sweep` that grew it again ({again}) to finish the growth, \
                     then this command"
                ),
            ));
        }
        Some(false) => {
            return Err(FileError::unusable(
                dir,
                format!(
                    "the last invocation on this directory stopped before it made its files from the journal \
                     (it was killed); run it again ({again}): it keeps every finished run and makes the files"
                ),
            ));
        }
        None => {
            return Err(FileError::unusable(
                dir,
                format!(
                    "an older rgoal made this sweep, without the checksums that tie its files to its journal; \
                     run its command again ({again}) to check them and record their checksums (no run runs)"
                ),
            ));
        }
    }
    // The journal's length, not its checksum: a reader reads the files made from it, each checked in
    // full ([`read_made`]); a journal cut or grown since is not the one they were made from. (Its lines
    // carry their own checksums, which `sweep` checks when it opens the directory.)
    let path = dir.join(journal::FILE);
    let want = manifest.files.get(journal::FILE).map(|s| s.bytes);
    match (want, std::fs::metadata(&path).map(|m| m.len())) {
        (Some(want), Ok(got)) if want == got => Ok(()),
        (Some(want), Ok(got)) => Err(FileError::unusable(
            &path,
            format!(
                "this is not the journal the directory's files were made from ({got} bytes; the manifest says \
                 {want}): it was changed, cut or replaced; run {again} to check it line by line and make the files \
                 from it"
            ),
        )),
        (_, Err(e)) => Err(FileError::unusable(
            &path,
            format!("cannot read the journal ({e}): the record of the sweep's runs is gone or unreadable"),
        )),
        (None, Ok(_)) => Err(FileError::unusable(
            &dir.join(manifest::FILE),
            format!("lists no checksum of the journal: it was edited; run {again} to write it anew"),
        )),
    }
}

/// Reads the file `name` of `dir` (already checked by [`check_readable`]), at most `limit` bytes,
/// refusing it unless it is the file the manifest lists: present, of its length and checksum.
pub(crate) fn read_made(
    dir: &Path,
    manifest: &Manifest,
    name: &str,
    limit: u64,
    what: &str,
) -> Result<Vec<u8>, FileError> {
    let want = listed(dir, manifest, name)?;
    let bytes = read_input(&dir.join(name), limit, what)?;
    same_sum(dir, manifest, name, &FileSum::of_bytes(&bytes), want)?;
    Ok(bytes)
}

/// [`read_made`] without keeping the bytes: the file is summed as it is read, a piece at a time, for a
/// reader that then reads it as a stream; returns its checksum, which that reader checks again.
pub(crate) fn check_made(
    dir: &Path,
    manifest: &Manifest,
    name: &str,
    limit: u64,
    what: &str,
) -> Result<FileSum, FileError> {
    let path = dir.join(name);
    let want = listed(dir, manifest, name)?;
    check_input(&path, limit, what)?;
    let got = FileSum::of_file(&path).map_err(|e| FileError::unusable(&path, format!("cannot read {what}: {e}")))?;
    same_sum(dir, manifest, name, &got, want)?;
    Ok(got)
}

/// What the manifest lists of its file `name`, if it lists it and the file is there.
fn listed<'m>(dir: &Path, manifest: &'m Manifest, name: &str) -> Result<&'m FileSum, FileError> {
    let path = dir.join(name);
    let Some(want) = manifest.files.get(name) else {
        let listed: Vec<&str> = manifest.files.keys().map(String::as_str).collect();
        return Err(FileError::unusable(
            &path,
            format!(
                "not a file of this sweep: its manifest lists {} (a sweep removes the files it does not make, so \
                 this one was put here since); move it out of the directory",
                listed.join(", ")
            ),
        ));
    };
    if !path.exists() {
        let again = rerun(manifest, dir);
        return Err(FileError::unusable(
            &path,
            format!("missing: run {again} to make it again from the journal (no run runs)"),
        ));
    }
    Ok(want)
}

/// Refuses a file whose checksum `got` is not the one its manifest lists, `want`.
fn same_sum(dir: &Path, manifest: &Manifest, name: &str, got: &FileSum, want: &FileSum) -> Result<(), FileError> {
    if got == want {
        return Ok(());
    }
    let again = rerun(manifest, dir);
    Err(FileError::unusable(
        &dir.join(name),
        format!(
            "not the file rgoal made from the journal ({got}; the manifest says {want}): it was changed, cut \
             or replaced; run {again} to make it again from the journal (no run runs)"
        ),
    ))
}

/// Why the files of a complete directory must be made again, if they must.
pub(crate) enum Stale {
    /// Every file is the one the manifest lists.
    No,
    /// The first file (in the manifest's order) missing or not the one listed, or that an older rgoal,
    /// or an invocation stopped before its end, left them unlisted: `why` says which. `only_missing`
    /// when the only files that differ are missing ones (none changed, the format this rgoal's):
    /// remaking them restores the directory its manifest describes, so the manifest is kept as it is
    /// when the remade files are the ones it lists.
    Yes { why: String, only_missing: bool },
}

/// Whether the files of a complete directory are the ones its manifest lists, each file read once.
pub(crate) fn stale_files(dir: &Path, manifest: &Manifest, runs_file: &str) -> Stale {
    let stale = |why: String| Stale::Yes {
        why,
        only_missing: false,
    };
    match manifest.files_made {
        None => return stale("an older rgoal made its files, without checksums".into()),
        Some(false) => return stale("the invocation that was making its files stopped before it ended".into()),
        Some(true) => {}
    }
    if manifest.files_format != Some(FILES_FORMAT) {
        return stale(format!(
            "its files are of an older format than this rgoal's ({}; {FILES_FORMAT} adds metrics.csv's greedy columns)",
            manifest.files_format.map_or("1".to_string(), |f| f.to_string())
        ));
    }
    if !manifest.files.contains_key(runs_file) {
        return stale(format!("its manifest lists no {runs_file}"));
    }
    let mut first = None;
    let mut only_missing = true;
    for (name, want) in &manifest.files {
        let why = match FileSum::of_file(&dir.join(name)) {
            Ok(got) if got == *want => continue,
            Ok(_) => {
                only_missing = false;
                format!("{name} is not the file rgoal made (changed, cut or replaced)")
            }
            Err(_) => {
                only_missing &= !dir.join(name).exists();
                format!("{name} is missing")
            }
        };
        first.get_or_insert(why);
        if !only_missing {
            break;
        }
    }
    match first {
        None => Stale::No,
        Some(why) => Stale::Yes { why, only_missing },
    }
}

/// The command that mends a directory: the one its manifest says made it last, with its `--out` the
/// directory as the reader was given it when it was a `sweep` or a `merge` (so that the advice still
/// works on a directory that was moved or copied since; a relative `--config` is the one thing it cannot
/// know).
fn rerun(manifest: &Manifest, dir: &Path) -> String {
    let words: Vec<&str> = manifest.command.split_whitespace().collect();
    if words.is_empty() {
        return "the sweep's command".to_string();
    }
    let own_out = words.iter().any(|w| *w == "sweep" || *w == "merge");
    let out = words.iter().position(|w| *w == "--out");
    let command = match (own_out, out) {
        (true, Some(k)) if k + 1 < words.len() && !manifest.command.contains('"') => {
            let here = dir.to_string_lossy();
            let mut w: Vec<String> = words.iter().map(|w| w.to_string()).collect();
            w[k + 1] = if here.contains(char::is_whitespace) {
                format!("{here:?}")
            } else {
                here.into_owned()
            };
            w.join(" ")
        }
        _ => manifest.command.trim().to_string(),
    };
    format!("`{command}`")
}
