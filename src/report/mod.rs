//! `rgoal report`: one self-contained HTML page of one or more sweep directories, to send a colleague
//! instead of a zip of CSV files. Figures are inline SVG (text stays text), the style is inline, and
//! nothing is loaded from anywhere: the page opens from a file with no server and no network. Every
//! number comes from the directories' files through the analysis layer (`study`), and nothing in the
//! page depends on when or where it was made, so two reports of the same files are identical.

mod html;
mod sweep;

use std::path::PathBuf;

pub use html::escape;

use crate::study::StudyError;

/// The report of the sweep directories `dirs`, as HTML: a section each, and a table of contents for
/// several.
pub fn report(dirs: &[PathBuf]) -> Result<String, StudyError> {
    let mut sections = Vec::new();
    for (k, dir) in dirs.iter().enumerate() {
        let (title, body) = sweep::section(dir)?;
        sections.push((format!("sweep-{}", k + 1), title, body));
    }
    let title = match sections.as_slice() {
        [(_, t, _)] => format!("rgoal report: {t}"),
        _ => format!("rgoal report: {} sweeps", sections.len()),
    };
    let provenance = format!(
        "<p class=\"meta\">Made by rgoal {} (commit {}) from the directories' files.</p>",
        env!("CARGO_PKG_VERSION"),
        html::escape(crate::sweep::manifest::git_commit().as_deref().unwrap_or("unknown"))
    );
    Ok(html::page(&title, &provenance, &sections))
}
