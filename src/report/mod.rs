//! `rgoal report`: one self-contained page of one or more sweep directories, to send a colleague instead
//! of a zip of CSV files. A report is first a [`Document`] (`sweep.rs` builds a section per directory
//! from its files through the analysis layer, as `rgoal plot` and `rgoal compare` read them); then HTML
//! (figures inline as SVG, the style inline, nothing loaded from anywhere: it opens from a file with no
//! server and no network) or Markdown with its figures as files beside it. Nothing in a report depends on
//! when or where it was made, or on the commit that made it, so two reports of the same files are
//! identical and `results/report.html` can be committed.

mod comparisons;
mod document;
mod figures;
mod history;
mod html;
mod markdown;
mod reproduction;
mod sweep;

use std::path::PathBuf;

pub use document::{Block, Document, Inline, Section, from_markdown};
pub use html::{escape, render as html};
pub use markdown::{Markdown, render as markdown};
pub use reproduction::reproduction;
pub use sweep::SectionOptions;

use crate::study::StudyError;

/// The report of the sweep directories `dirs`: a section each (and a table of contents for several),
/// under `title` (else one made from the sections') and `intro`.
pub fn report(
    dirs: &[(PathBuf, SectionOptions)],
    title: Option<&str>,
    intro: Vec<Block>,
) -> Result<Document, StudyError> {
    let mut sections = Vec::with_capacity(dirs.len());
    for (k, (dir, opts)) in dirs.iter().enumerate() {
        sections.push(sweep::section(dir, &format!("sweep-{}", k + 1), opts)?);
    }
    let title = match (title, sections.as_slice()) {
        (Some(t), _) => t.to_string(),
        (None, [s]) => format!("rgoal report: {}", s.title),
        (None, _) => format!("rgoal report: {} sweeps", sections.len()),
    };
    let mut blocks = intro;
    blocks.push(Block::Note(vec![document::text(format!(
        "Made by rgoal {} from the directories' files; each section says which build and command made its runs.",
        env!("CARGO_PKG_VERSION")
    ))]));
    Ok(Document {
        title,
        intro: blocks,
        sections,
    })
}
