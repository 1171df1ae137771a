//! The report of a `reproduce` output directory (`results/report.html`): a section for every experiment
//! directory it holds, in the registry's order (the paper's figures, the variants, the studies), each
//! opening with its notes (`scripts/sweeps/NAME.md`: the paper's claim and what the curves show) and
//! drawn with the figure `reproduce` draws of it. Experiments not run there are left out, so the page
//! covers what the directory holds whichever `--only` made it.

use std::path::{Path, PathBuf};

use super::document::{Block, Document, code, from_markdown, text};
use super::sweep::SectionOptions;
use crate::base::fs::read_input_if_any;
use crate::study::StudyError;
use crate::study::experiments::{LANDMARK_USE, VARIANTS, experiments};
use crate::study::figure::PlotOptions;
use crate::study::studies::STUDIES;
use crate::sweep::manifest;

/// The largest notes file read.
const MAX_NOTES_BYTES: u64 = 1 << 20;

/// The report of the reproduce output `out`, with the notes found in `configs`.
pub fn reproduction(out: &Path, configs: &Path) -> Result<Document, StudyError> {
    let mut dirs: Vec<(PathBuf, SectionOptions)> = Vec::new();
    let is_sweep = |dir: &Path| dir.join(manifest::FILE).is_file();
    for name in experiments() {
        if is_sweep(&out.join(name)) {
            // The paper's figures keep their configs' titles ("Experiment 1 (Fig. 5): ...").
            dirs.push((out.join(name), options(configs, name, None, None)?));
        }
    }
    for (k, variant) in variant_dirs(&out.join(VARIANTS))?.into_iter().enumerate() {
        let notes = if k == 0 { VARIANTS } else { "" };
        let title = format!("{VARIANTS}: {variant}");
        dirs.push((
            out.join(VARIANTS).join(&variant),
            options(configs, notes, Some(&title), None)?,
        ));
    }
    for study in STUDIES {
        if is_sweep(&out.join(study.name)) {
            let title = format!("{}: {}", study.name, study.question);
            let opts = options(configs, study.name, Some(&title), Some(study.plot_options()))?;
            dirs.push((out.join(study.name), opts));
        }
    }
    let mut others: Vec<&str> = vec!["maze.png", "route.png"];
    let heat_map = format!("{LANDMARK_USE}.png");
    if out.join(&heat_map).is_file() {
        others.push(&heat_map);
    }
    let intro = vec![
        Block::Paragraph(vec![
            text("The paper's experiments (Ichisugi et al., ICANN 2019) and rgoal's studies beyond it, as "),
            code("rgoal reproduce"),
            text(
                " ran them: each section opens with what the paper claims and what the curves show, then every \
                 figure and table of its sweep.",
            ),
        ]),
        Block::Note(vec![text(format!(
            "The pictures that are not sweeps ({}) are PNG files beside this page.",
            others.join(", ")
        ))]),
    ];
    let mut doc = super::report(&dirs, Some("RGoal reproduced: the paper's figures and beyond"), intro)?;
    // Anchors by name (`#fig5`), so that a link to a figure stays good when experiments are added.
    for (section, (dir, _)) in doc.sections.iter_mut().zip(&dirs) {
        let name = dir.strip_prefix(out).unwrap_or(dir).to_string_lossy().replace('/', "-");
        section.id = name;
    }
    Ok(doc)
}

/// The section options of an experiment: its title, its notes (`configs/NOTES.md`, if there), its
/// main figure.
fn options(
    configs: &Path,
    notes: &str,
    title: Option<&str>,
    figure: Option<PlotOptions>,
) -> Result<SectionOptions, StudyError> {
    let notes = match notes {
        "" => Vec::new(),
        name => {
            let path = configs.join(format!("{name}.md"));
            match read_input_if_any(&path, MAX_NOTES_BYTES, "an experiment's notes")? {
                Some(bytes) => from_markdown(&String::from_utf8_lossy(&bytes)),
                None => Vec::new(),
            }
        }
    };
    Ok(SectionOptions {
        title: title.map(str::to_string),
        notes,
        figure,
    })
}

/// The variant sweeps under `dir`: the paper's agent first, then the others by name.
fn variant_dirs(dir: &Path) -> Result<Vec<String>, StudyError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut names: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().join(manifest::FILE).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort_by_key(|n| (n != "paper", n.clone()));
    Ok(names)
}
