//! The report of a `reproduce` output directory (`results/report.html`): a section for every experiment
//! directory it holds, in the registry's order (the paper's figures, the variants, the studies), each
//! opening with its notes (`scripts/sweeps/NAME.md`: the paper's claim and what the curves show) and
//! drawn with the figure `reproduce` draws of it. Experiments not run there are left out, so the page
//! covers what the directory holds whichever `--only` made it.

use std::path::{Path, PathBuf};

use super::document::{Block, Document, Section, code, from_markdown, text};
use super::sweep::SectionOptions;
use crate::analysis::StudyError;
use crate::base::fs::read_input_if_any;
use crate::experiments::baselines::{BASELINES, RGOAL};
use crate::experiments::registry::studies;
use crate::experiments::registry::{LANDMARK_USE, VARIANTS, experiments};
use crate::figures::figure::PlotOptions;
use crate::sweep::dir::manifest;

/// The largest notes file read.
const MAX_NOTES_BYTES: u64 = 1 << 20;

/// The report of the reproduce output `out`, with the notes found in `configs`: each marked as the
/// authors' hand-written reading of the full run, and left out of a `quick` run's page, whose numbers
/// are not those it quotes.
pub fn reproduction(out: &Path, configs: &Path, quick: bool) -> Result<Document, StudyError> {
    let mut dirs: Vec<(PathBuf, SectionOptions)> = Vec::new();
    let is_sweep = |dir: &Path| dir.join(manifest::FILE).is_file();
    for name in experiments() {
        if is_sweep(&out.join(name)) {
            // The paper's figures keep their configs' titles ("Experiment 1 (Fig. 5): ...").
            dirs.push((out.join(name), options(configs, name, None, None, quick)?));
        }
    }
    for (k, variant) in variant_dirs(&out.join(VARIANTS))?.into_iter().enumerate() {
        let notes = if k == 0 { VARIANTS } else { "" };
        let title = format!("{VARIANTS}: {variant}");
        dirs.push((
            out.join(VARIANTS).join(&variant),
            options(configs, notes, Some(&title), None, quick)?,
        ));
    }
    for study in studies() {
        if is_sweep(&out.join(&study.name)) {
            let title = format!("{}: {}", study.name, study.question);
            let opts = options(configs, &study.name, Some(&title), Some(study.plot_options()), quick)?;
            dirs.push((out.join(&study.name), opts));
        }
    }
    for (k, method) in member_dirs(&out.join(BASELINES), RGOAL)?.into_iter().enumerate() {
        let notes = if k == 0 { BASELINES } else { "" };
        let title = format!("{BASELINES}: {method}");
        dirs.push((
            out.join(BASELINES).join(&method),
            options(configs, notes, Some(&title), None, quick)?,
        ));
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
            "The pictures that are not sweeps ({}) are in the last section, and PNG files beside this page.",
            others.join(", ")
        ))]),
    ];
    let mut doc = super::report(&dirs, Some("RGoal reproduced: the paper's figures and beyond"), intro)?;
    // Anchors by name (`#fig5`), so that a link to a figure stays good when experiments are added.
    for (section, (dir, _)) in doc.sections.iter_mut().zip(&dirs) {
        let name = dir.strip_prefix(out).unwrap_or(dir).to_string_lossy().replace('/', "-");
        section.id = name;
    }
    // The variants' panels in the first variant's section, and the baselines' figures in the first
    // method's section (RGoal's), each before its grid.
    insert_before_grid(&mut doc, VARIANTS, variant_panels(out)?);
    insert_before_grid(&mut doc, BASELINES, baseline_figures(out)?);
    let pictures = pictures(out, &heat_map)?;
    if !pictures.is_empty() {
        doc.sections.push(Section {
            id: "pictures".into(),
            title: "The maze, a learned route and the landmark use".into(),
            blocks: pictures,
            headline: None,
        });
    }
    Ok(doc)
}

/// Puts `blocks` into the first section whose id starts with `prefix`, before its grid (at its end if it
/// has none); nothing when no section has the prefix.
fn insert_before_grid(doc: &mut Document, prefix: &str, blocks: Vec<Block>) {
    if let Some(section) = doc.sections.iter_mut().find(|s| s.id.starts_with(prefix)) {
        let at = section
            .blocks
            .iter()
            .position(|b| matches!(b, Block::Heading(3, h) if h == "Grid"))
            .unwrap_or(section.blocks.len());
        section.blocks.splice(at..at, blocks);
    }
}

/// The variants' panel figures (every variant against the paper's agent, at S = 4 and at S = 100).
fn variant_panels(out: &Path) -> Result<Vec<Block>, StudyError> {
    Ok([4, 100]
        .iter()
        .map(|s| {
            picture(
                out,
                &format!("{VARIANTS}-s{s}.png"),
                &format!("The variants against the paper's agent at S = {s}"),
                &format!(
                    "Learning curves of every variant beside the paper's agent, a panel each, at S = {s}: \
                     episodes per step against real steps, 10 seeds, 95% bands."
                ),
                None,
            )
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .flatten()
        .flatten()
        .collect())
}

/// The baselines' figures: each method's final score over RGoal's, and the learning curves.
fn baseline_figures(out: &Path) -> Result<Vec<Block>, StudyError> {
    Ok([
        picture(
            out,
            &format!("{BASELINES}.png"),
            "RGoal against the baselines",
            "Each baseline's final score and its steps to half the best score, each a ratio against RGoal's \
             (log scale; 1 = as RGoal) at its best beta, by map, a panel per metric, kind of map and \
             pre-training setting, with 95% intervals.",
            Some(&format!("{BASELINES}.csv")),
        )?,
        picture(
            out,
            &format!("{BASELINES}-curves.png"),
            "The learning curves of RGoal and the baselines",
            "Each method's learning curve at its best beta: the fraction of the map's best possible score \
             against real steps of the main phase, a panel per map and pre-training setting (a generated size \
             pools its layouts), with 95% bands.",
            Some(&format!("{BASELINES}-curves.csv")),
        )?,
    ]
    .into_iter()
    .flatten()
    .flatten()
    .collect())
}

/// The pictures that are not sweeps: the maze, a learned route, and the landmark use (`heat_map`) with
/// its numbers.
fn pictures(out: &Path, heat_map: &str) -> Result<Vec<Block>, StudyError> {
    Ok([
        picture(
            out,
            "maze.png",
            "The maze of the paper's Fig. 4",
            "The paper's maze, 20 landmarks: walls dark, the floor light, each landmark a numbered yellow cell.",
            None,
        )?,
        picture(
            out,
            "route.png",
            "A learned route",
            "One agent's greedy route (S = 4, 3M steps of learning) between the two landmarks farthest apart, \
             drawn on the maze with the sub-goals it calls.",
            None,
        )?,
        picture(
            out,
            heat_map,
            "Landmark use",
            "How often each landmark is called as a sub-goal: a heat map of its calls per 10,000 real steps \
             (mean over seeds) against real steps, a row per landmark and a panel per stack depth.",
            Some(&format!("{LANDMARK_USE}.csv")),
        )?,
    ]
    .into_iter()
    .flatten()
    .flatten()
    .collect())
}

/// The largest picture embedded.
const MAX_PICTURE_BYTES: u64 = 16 << 20;

/// The PNG file `name` of `out` as a figure under a level-3 heading (an SVG that holds the PNG as a
/// `data:` URL, so that the page still loads nothing), with the CSV file `csv` of `out` as its numbers;
/// nothing where `out` has no such file.
fn picture(out: &Path, name: &str, alt: &str, desc: &str, csv: Option<&str>) -> Result<Option<Vec<Block>>, StudyError> {
    use base64::Engine;
    let Some(png) = read_input_if_any(&out.join(name), MAX_PICTURE_BYTES, "a picture of the report")? else {
        return Ok(None);
    };
    // A PNG's size is in its IHDR chunk, the first: width and height, big-endian, at bytes 16 and 20.
    let size = |at: usize| {
        png.get(at..at + 4)
            .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(w), Some(h)) = (size(16), size(20)) else {
        return Err(crate::base::FileError::unusable(&out.join(name), "not a PNG file (no header)").into());
    };
    let svg = format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\"><image width=\"{w}\" \
         height=\"{h}\" href=\"data:image/png;base64,{}\"/></svg>",
        base64::engine::general_purpose::STANDARD.encode(&png)
    );
    let data = match csv {
        Some(file) => read_input_if_any(&out.join(file), MAX_PICTURE_BYTES, "a picture's numbers")?.unwrap_or_default(),
        None => Vec::new(),
    };
    let stem = name.trim_end_matches(".png").to_string();
    Ok(Some(vec![
        Block::Heading(3, alt.to_string()),
        Block::Figure {
            name: stem,
            svg,
            alt: alt.to_string(),
            desc: desc.to_string(),
            data,
        },
        Block::Note(vec![text("The file "), code(name), text(" beside this page.")]),
    ]))
}

/// The section options of an experiment: its title, its notes (`configs/NOTES.md`, if there: the
/// authors' reading, marked so, or for a `quick` run a line saying why it is left out), its main figure.
fn options(
    configs: &Path,
    notes: &str,
    title: Option<&str>,
    figure: Option<PlotOptions>,
    quick: bool,
) -> Result<SectionOptions, StudyError> {
    let notes = match notes {
        "" => Vec::new(),
        name => {
            let path = configs.join(format!("{name}.md"));
            match read_input_if_any(&path, MAX_NOTES_BYTES, "an experiment's notes")? {
                Some(_) if quick => vec![Block::Note(vec![
                    text("This is a "),
                    code("--quick"),
                    text(" run: the authors' reading of the full run ("),
                    code(format!("scripts/sweeps/{name}.md")),
                    text(") is left out, because its numbers are not this run's. The verdict above is this run's."),
                ])],
                Some(bytes) => {
                    let mut blocks = vec![
                        Block::Heading(3, "The authors' reading".into()),
                        Block::Note(vec![
                            text("Written by hand about the full run ("),
                            code(format!("scripts/sweeps/{name}.md")),
                            text(
                                "); the verdict above and every table below are computed from this directory's files.",
                            ),
                        ]),
                    ];
                    blocks.extend(from_markdown(&String::from_utf8_lossy(&bytes)));
                    blocks
                }
                None => Vec::new(),
            }
        }
    };
    Ok(SectionOptions {
        title: title.map(str::to_string),
        notes,
        figure,
        ..SectionOptions::default()
    })
}

/// The variant sweeps under `dir`: the paper's agent first, then the others by name.
fn variant_dirs(dir: &Path) -> Result<Vec<String>, StudyError> {
    member_dirs(dir, "paper")
}

/// The sweeps of a family under `dir`: `first` first, then the others by name.
fn member_dirs(dir: &Path, first: &str) -> Result<Vec<String>, StudyError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut names: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().join(manifest::FILE).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort_by_key(|n| (n != first, n.clone()));
    Ok(names)
}
