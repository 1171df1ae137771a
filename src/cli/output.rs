//! What the commands print: results on stdout, notes and warnings on stderr. A failed write is an
//! error (a full disk, a device that refuses it) and gives a non-zero exit, never a panic; a reader that
//! went away (`rgoal run --json | head -c 10`, a broken pipe) is not one, and the command ends normally.
//!
//! A *closed* stdout (`>&-`) cannot be told from `>/dev/null`: the Rust runtime reopens closed standard
//! descriptors on `/dev/null` before `main` runs, so the text is discarded as it would be there.

use std::io::Write;

use super::error::Error;

/// Writes `text` to stdout.
pub(crate) fn print_stdout(text: &str) -> Result<(), Error> {
    let mut stdout = std::io::stdout().lock();
    ignore_broken_pipe(stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()))
}

/// Writes a command's result to stdout: under `--json` exactly one JSON object and a newline, else the
/// text for people that `human` gives.
pub(crate) fn print_result(
    json: bool,
    result: &impl serde::Serialize,
    human: impl FnOnce() -> String,
) -> Result<(), Error> {
    if json {
        print_json(result)
    } else {
        print_stdout(&human())
    }
}

/// Writes `value` to stdout as exactly one JSON object and a newline (what `--json` prints).
pub(crate) fn print_json(value: &impl serde::Serialize) -> Result<(), Error> {
    print_stdout(&format!(
        "{}\n",
        serde_json::to_string(value).expect("a command's result serialises")
    ))
}

/// Writes `text` and a newline to stderr.
pub(crate) fn print_note(text: &str) -> Result<(), Error> {
    let mut stderr = std::io::stderr().lock();
    ignore_broken_pipe(writeln!(stderr, "{text}"))
}

fn ignore_broken_pipe(written: std::io::Result<()>) -> Result<(), Error> {
    match written {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.map_err(Error::Output),
    }
}
