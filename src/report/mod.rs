//! `rgoal report`: one self-contained page of one or more sweep directories, to send a colleague instead
//! of a zip of CSV files. A report is first a [`Document`] (`sweep.rs` builds a section per directory
//! from its files through the analysis layer, as `rgoal plot` and `rgoal compare` read them); then HTML
//! (figures inline as SVG, the style inline, nothing loaded from anywhere: it opens from a file with no
//! server and no network) or Markdown with its figures as files beside it. Nothing in a report depends on
//! when or where it was made, or on the commit that made it, so two reports of the same files are
//! identical and `results/report.html` can be committed.

mod comparisons;
mod document;
mod extremes;
mod figures;
mod history;
mod html;
mod markdown;
mod reproduction;
mod sweep;
mod verdict;

use std::path::PathBuf;

pub use document::{Block, Document, Inline, Section, from_markdown};
pub use html::{escape, render as html};
pub use markdown::{Markdown, render as markdown};
pub use reproduction::reproduction;
pub use sweep::SectionOptions;
pub use verdict::ReportChoice;

use crate::analysis::StudyError;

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
    once_per_page(&mut sections);
    let mut blocks = intro;
    blocks.extend(at_a_glance(&sections));
    blocks.extend(glossary());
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

/// The page's summary, first: each section's headline finding, where it has one (a report of one
/// section has its verdict on top already).
fn at_a_glance(sections: &[Section]) -> Vec<Block> {
    if sections.len() < 2 {
        return Vec::new();
    }
    let rows: Vec<Vec<String>> = sections
        .iter()
        .filter_map(|s| {
            s.headline
                .as_ref()
                .map(|(reading, finding)| vec![s.title.clone(), reading.clone(), finding.clone()])
        })
        .collect();
    if rows.is_empty() {
        return Vec::new();
    }
    vec![
        Block::Heading(3, "At a glance".into()),
        Block::Note(vec![document::text(
            "Each section's largest clear effect on its headline metric (the final score, or the first \
             main-phase window's where runs pre-train), from its verdict; each section's verdict has the rest.",
        )]),
        document::table(&["section", "reading", "finding (95% intervals)"], rows),
    ]
}

/// Each coverage table once: a section whose interval method and seed count an earlier section already
/// measured points to it instead of repeating the table (the same table stood 18 times on one page).
fn once_per_page(sections: &mut [Section]) {
    let mut seen: Vec<(String, String)> = Vec::new();
    for s in sections.iter_mut() {
        for b in s.blocks.iter_mut() {
            let Block::Details { summary, .. } = b else { continue };
            if !summary.starts_with(comparisons::COVERAGE) {
                continue;
            }
            match seen.iter().find(|(t, _)| t == summary) {
                Some((_, title)) => {
                    *b = Block::Note(vec![document::text(format!(
                        "{summary}: in the section \u{201c}{title}\u{201d} above."
                    ))]);
                }
                None => seen.push((summary.clone(), s.title.clone())),
            }
        }
    }
}

/// What the page's numbers are: the metrics, half of what, what a difference and a ratio are of, what
/// P(A > B) is, and the intervals.
fn glossary() -> Vec<Block> {
    let item = |term: &str, what: &str| vec![document::Inline::Strong(term.into()), document::text(what)];
    vec![Block::Details {
        summary: "What the numbers are: a glossary of the metrics and statistics".into(),
        blocks: vec![Block::List(vec![
            item(
                "score",
                ": episodes completed per real step (a step of the agent in the maze; thought-mode's virtual \
                 steps are not counted), over a window of steps. The best possible is the score of always taking an \
                 optimal route.",
            ),
            item(
                "main phase",
                ": the run after pre-training (on near landmark pairs) ends, on every landmark pair. Main-phase \
                 steps count from its first step.",
            ),
            item("final", ": the score over the last 10% of the main phase."),
            item(
                "auc",
                ": the score over the whole main phase (the area under the curve over its length).",
            ),
            item(
                "mean:A-B",
                ": the score over main-phase steps A to B, the same span for every run (a fair comparison where \
                 main phases differ in length).",
            ),
            item(
                "steps to half (steps_to_half_main)",
                ": the real steps after pre-training until a window first scores half the best possible score \
                 (steps_to_half counts from the run's start, pre-training included). A run that never does is \
                 censored at its length; lower is better.",
            ),
            item(
                "difference and ratio",
                ": of the two values' means (A's mean minus, or over, the baseline's), over the strata both ran; \
                 with layouts as replicates, the ratio is the geometric mean of the layouts' ratios.",
            ),
            item(
                "IQM",
                ": the interquartile mean, the mean of the middle half of the runs (robust to a few outliers).",
            ),
            item(
                "P(A > B)",
                ": the probability that a run of A beats a run of B (a higher score, or fewer steps), averaged \
                 over the strata; 0.5 is no difference.",
            ),
            item(
                "[95%]",
                ": a 95% interval. Where a sample is too small for an interval to hold its level, the verdict \
                 says so, and each section's Intervals part gives its measured coverage.",
            ),
        ])],
    }]
}
