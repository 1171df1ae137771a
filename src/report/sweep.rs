//! One sweep directory's section of a report: the question it asks, where it came from, its grid and
//! runs, its figures (curves, and the final score and the effect of each axis), its metrics by grid
//! point, the comparison of each axis, its intervals' coverage, its best possible scores, and its config
//! as it ran. Every number is read from the directory's files by the analysis layer, as `rgoal plot`
//! and `rgoal compare` read them.

use std::path::Path;

use super::comparisons::{comparisons, interval_coverage};
use super::document::{Block, Inline, Section, heading, paragraph, table, text};
use super::extremes::{SHOWN, highest_and_lowest};
use super::figures::figure;
use super::history::provenance;
use super::verdict::{Comparisons, FairMetrics, ReportChoice, comparisons_of, fair_metrics, verdict};
use crate::analysis::StudyError;
use crate::analysis::metric::Metric;
use crate::analysis::select::{distinct, follows, steps_follow_pretrain};
use crate::base::ConfigError;
use crate::base::FileError;
use crate::export::sweep::{MetricsRow, StatusRow};
use crate::figures::figure::{Kind, PlotOptions};
use crate::sweep::dir::manifest::Manifest;
use crate::sweep::dir::read::{open_input, read_metrics, read_status};
use crate::sweep::{ReportSpec, SweepSpec};

/// What a section says beyond the directory's files.
#[derive(Clone, Debug, Default)]
pub struct SectionOptions {
    /// The section's title, instead of the config's `[plot] title` (else the directory's name).
    pub title: Option<String>,
    /// What comes first: the question and what the figures show (a study's notes).
    pub notes: Vec<Block>,
    /// The section's main figure, instead of the learning curves.
    pub figure: Option<PlotOptions>,
    /// What it compares, instead of the config's `[report]` table (`rgoal report`'s flags).
    pub choice: ReportChoice,
}

/// The section of the sweep directory `dir`, anchored at `id`.
pub(super) fn section(dir: &Path, id: &str, opts: &SectionOptions) -> Result<Section, StudyError> {
    let manifest =
        open_input(dir)?.ok_or_else(|| FileError::unusable(dir, "no manifest.toml here: not a sweep directory"))?;
    let spec = manifest.spec(dir)?;
    let title = opts
        .title
        .clone()
        .or_else(|| spec.plot.as_ref().and_then(|p| p.title.clone()))
        .unwrap_or_else(|| {
            dir.file_name()
                .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into())
        });
    let runs = read_metrics(dir)?;
    let axes = factors(&runs);
    let (choice, fair) = chosen(&opts.choice, spec.report.as_ref(), &runs, &axes)?;
    let compared = if runs.is_empty() {
        Comparisons::default()
    } else {
        comparisons_of(
            dir,
            &choice.by,
            &choice.metrics,
            &choice.within,
            choice.contrast.as_deref(),
        )?
    };
    // The verdict first, then the reading, then what it rests on.
    let (mut blocks, headline) = if runs.is_empty() {
        (Vec::new(), None)
    } else {
        let prefer = opts.figure.as_ref().and_then(|f| f.by.as_deref());
        let v = verdict(&runs, &fair, &compared, prefer);
        (v.blocks, v.headline)
    };
    blocks.extend(opts.notes.clone());
    blocks.extend(grid(&spec, &manifest));
    blocks.extend(status(dir, &manifest)?);
    if runs.is_empty() {
        blocks.push(Block::Paragraph(vec![Inline::Warning(
            "No run finished: there is nothing to draw or compare yet.".into(),
        )]));
    } else {
        let facets: Vec<&str> = axes.iter().map(String::as_str).collect();
        blocks.extend(curve_figures(dir, &spec, opts, &axes, &facets)?);
        let legend = spec.plot.as_ref().and_then(|p| p.legend.as_deref());
        blocks.extend(axis_figures(dir, &runs, &axes, &facets, &fair, legend)?);
        blocks.extend(metrics_table(&runs));
        blocks.extend(comparisons(&compared));
    }
    blocks.extend(interval_coverage(spec.interval, spec.seeds as usize));
    blocks.extend(best(&manifest));
    let mut history = provenance(dir, &manifest);
    if !history.is_empty() {
        let head = history.remove(0);
        blocks.push(head);
        blocks.push(Block::Details {
            summary: format!(
                "The invocations that made these runs ({}), their builds, machines and times",
                manifest.invocations.len().max(1)
            ),
            blocks: history,
        });
    }
    blocks.push(heading("The config as it ran"));
    let config = toml::to_string(&manifest.config).unwrap_or_default();
    blocks.push(Block::Details {
        summary: format!("The config, {} lines", config.lines().count()),
        blocks: vec![Block::Preformatted(config)],
    });
    Ok(Section {
        id: id.to_string(),
        title,
        blocks,
        headline,
    })
}

/// The section's main figure (a study's, else the learning curves), the learning curves beside a study's
/// figure, and the curves on the main clock where pre-training varies.
fn curve_figures(
    dir: &Path,
    spec: &SweepSpec,
    opts: &SectionOptions,
    axes: &[String],
    facets: &[&str],
) -> Result<Vec<Block>, StudyError> {
    let mut blocks = Vec::new();
    let main = opts.figure.clone().unwrap_or_default();
    let main_heading = match main.kind {
        Kind::Curves => "Learning curves".to_string(),
        _ => "The study's figure".to_string(),
    };
    blocks.extend(figure(dir, "main", &main_heading, &main, facets)?);
    if main.kind != Kind::Curves {
        blocks.extend(figure(
            dir,
            "curves",
            "Learning curves",
            &PlotOptions::default(),
            facets,
        )?);
    }
    // Where pre-training varies, the main phases start at different steps of the run: the curves on
    // the main clock put them side by side (unless the config draws only the main phase already).
    let main_only = spec.plot.as_ref().is_some_and(|p| p.after_pretrain);
    if axes.iter().any(|a| a == "pretrain") && !main_only {
        let opts = PlotOptions {
            x: Some("main".into()),
            ..PlotOptions::default()
        };
        blocks.extend(figure(
            dir,
            "curves-main",
            "Learning curves on the main clock",
            &opts,
            facets,
        )?);
    }
    Ok(blocks)
}

/// What a section compares: each field of the flags' `choice`, else of the config's `[report]` table,
/// else the default (every factor, by [`fair_metrics`]); and the fair metrics with the reason for
/// them, or a warning where the metrics chosen average over main phases of different lengths.
fn chosen(
    flags: &ReportChoice,
    config: Option<&ReportSpec>,
    runs: &[MetricsRow],
    axes: &[String],
) -> Result<(ReportChoice, FairMetrics), StudyError> {
    let mut fair = fair_metrics(runs);
    let config = config.cloned().unwrap_or_default();
    let metrics = match (flags.metrics.is_empty(), config.metrics.is_empty()) {
        (false, _) => flags.metrics.clone(),
        (true, false) => config
            .metrics
            .iter()
            .map(|m| {
                m.parse::<Metric>()
                    .map_err(|e| ConfigError::new("report.metrics", e).into())
            })
            .collect::<Result<Vec<Metric>, StudyError>>()?,
        (true, true) => fair.metrics.clone(),
    };
    if metrics != fair.metrics {
        let whole = metrics.iter().any(|m| {
            matches!(
                m,
                Metric::Final | Metric::Auc | Metric::NormalizedFinal | Metric::Greedy
            )
        });
        fair.why = match (fair.why.take(), whole) {
            (Some(_), true) => Some(
                "The main phases differ in length here, and final, auc, normalized_final and greedy are each \
                 over (or at the end of) a run's own main phase: a comparison by them is not over equal spans. \
                 Compare mean:A-B over a span every run has instead."
                    .into(),
            ),
            _ => None,
        };
        fair.metrics = metrics;
    }
    let pick = |flag: &[String], config: &[String], default: &[String]| match (flag.is_empty(), config.is_empty()) {
        (false, _) => flag.to_vec(),
        (true, false) => config.to_vec(),
        (true, true) => default.to_vec(),
    };
    let choice = ReportChoice {
        metrics: fair.metrics.clone(),
        by: pick(&flags.by, &config.by, axes),
        within: pick(&flags.within, &config.within, &[]),
        contrast: flags.contrast.clone().or(config.contrast),
    };
    Ok((choice, fair))
}

/// The columns that vary among the runs as factors of the design: not the map's name or seed (a map's
/// generator settings stand for it), not `steps` where it only follows pre-training, not a generator
/// setting where map files (which have none) are beside the generated maps, and one of any two columns
/// that determine each other (a map's height beside its width).
fn factors(runs: &[MetricsRow]) -> Vec<String> {
    let rows: Vec<&MetricsRow> = runs.iter().collect();
    let varying = crate::export::ParamColumns::varying(runs.iter().map(|r| &r.params));
    let mut out: Vec<String> = Vec::new();
    for key in varying {
        let twin = out.iter().any(|k| follows(&rows, k, key) && follows(&rows, key, k));
        // A generator's setting in a sweep of map files beside generated maps is empty on the files: it
        // would compare the generated maps with "no setting", the files, which the maps' names tell
        // apart already (the study's own figures compare such maps).
        let one_setting = crate::export::ParamColumns::is_map_key(key)
            && runs.iter().any(|r| r.params.get(key).is_some_and(str::is_empty));
        let skip = matches!(key, "map" | "map_seed") || (key == "steps" && steps_follow_pretrain(&rows)) || one_setting;
        if !twin && !skip {
            out.push(key.to_string());
        }
    }
    out
}

/// The headline metric (the verdict's first: the final score, or the first main-phase window's where runs
/// pre-train) against each numeric axis, and the effect of each axis (its first value the baseline)
/// against a numeric other. Where two or more axes remain beside those drawn, a panel per value of the
/// one with the most values keeps each panel's lines few.
fn axis_figures(
    dir: &Path,
    runs: &[MetricsRow],
    axes: &[String],
    facets: &[&str],
    fair: &FairMetrics,
    legend: Option<&str>,
) -> Result<Vec<Block>, StudyError> {
    let metric = fair.metrics.first().copied().unwrap_or_default();
    // The config's legend template where it can name these series, else the default labels: a template
    // of the x axis's key ("S = {depth}" on a figure against depth) names no series.
    let legend_along = |x: &str| match legend {
        Some(t) if t.contains(&format!("{{{x}}}")) => Some(String::new()),
        _ => None,
    };
    let numeric = |key: &String| runs.iter().all(|r| r.params.parsed::<f64>(key).is_some());
    let values = |key: &String| distinct(runs.iter().map(|r| r.params.get(key).unwrap_or(""))).len();
    let facet_beside = |drawn: &[&String]| {
        let rest: Vec<&String> = axes.iter().filter(|a| !drawn.contains(a)).collect();
        match rest.len() {
            0 | 1 => None,
            _ => rest.into_iter().max_by_key(|a| values(a)).cloned(),
        }
    };
    let mut blocks = Vec::new();
    for axis in axes.iter().filter(|a| numeric(a)) {
        let opts = PlotOptions {
            kind: Kind::Final,
            x: Some(axis.clone()),
            facet: facet_beside(&[axis]),
            metric,
            legend: legend_along(axis),
            ..PlotOptions::default()
        };
        let what = metric.short();
        blocks.extend(figure(
            dir,
            &format!("final-{axis}"),
            &format!("{}{} by {axis}", what[..1].to_uppercase(), &what[1..]),
            &opts,
            facets,
        )?);
    }
    for by in axes {
        let Some(x) = axes.iter().find(|a| *a != by && numeric(a)) else {
            continue;
        };
        let opts = PlotOptions {
            kind: Kind::Effect,
            x: Some(x.clone()),
            by: Some(by.clone()),
            facet: facet_beside(&[x, by]),
            metric,
            legend: legend_along(x),
            ..PlotOptions::default()
        };
        let heading = format!("The effect of {by} on the {}, by {x}", metric.short());
        blocks.extend(figure(dir, &format!("effect-{by}"), &heading, &opts, facets)?);
    }
    Ok(blocks)
}

/// The grid: each axis with its values, the seeds, the runs.
fn grid(spec: &SweepSpec, m: &Manifest) -> Vec<Block> {
    let columns: Vec<_> = spec.points().map(|p| spec.columns(&p)).collect();
    let rows: Vec<Vec<String>> = spec
        .axes()
        .iter()
        .map(|a| {
            let values = distinct(columns.iter().map(|c| c.get(a).unwrap_or("")));
            vec![a.to_string(), values.len().to_string(), values.join(", ")]
        })
        .collect();
    let mut blocks = vec![
        heading("Grid"),
        paragraph(format!(
            "{} grid points x {} seeds = {} runs (base seed {}).",
            spec.n_points(),
            spec.seeds,
            m.runs_total,
            spec.base_seed
        )),
    ];
    if !rows.is_empty() {
        blocks.push(table(&["axis", "count", "values"], rows));
    }
    blocks
}

/// The runs' status: done, failed (each with its error), missing.
fn status(dir: &Path, m: &Manifest) -> Result<Vec<Block>, StudyError> {
    let rows = read_status(dir, m)?;
    let failed: Vec<&StatusRow> = rows.iter().filter(|r| !r.ok).collect();
    let done = rows.len() - failed.len();
    let missing = m.runs_in_shard.saturating_sub(rows.len() as u64);
    let mut line = vec![text(format!("{done} done, "))];
    let failures = format!("{} failed", failed.len());
    line.push(if failed.is_empty() {
        text(failures)
    } else {
        Inline::Warning(failures)
    });
    line.push(text(format!(", {missing} not run")));
    if m.runs_in_shard < m.runs_total {
        line.push(text(format!(
            " (of the {} runs of shard {}; the sweep has {}: ",
            m.runs_in_shard, m.shard, m.runs_total
        )));
        line.push(super::document::code("rgoal merge"));
        line.push(text(" its shards for the whole sweep)"));
    }
    if !m.complete {
        line.push(Inline::Warning(
            " (the sweep is not complete: run its command again to resume)".into(),
        ));
    }
    line.push(text("."));
    let mut blocks = vec![heading("Runs"), Block::Paragraph(line)];
    if !failed.is_empty() {
        let rows: Vec<Vec<String>> = failed
            .iter()
            .map(|r| vec![r.run_id.to_string(), r.seed.to_string(), r.error.clone()])
            .collect();
        blocks.push(table(&["run", "seed", "error"], rows));
    }
    Ok(blocks)
}

/// A row per grid point: its varying columns, the runs, and the mean of each metric (steps to half over
/// the runs that reached it, with the count of those that did not).
fn metrics_table(runs: &[MetricsRow]) -> Vec<Block> {
    let axes = crate::export::ParamColumns::varying(runs.iter().map(|r| &r.params));
    // Grouped through an index, in order of first appearance: linear in the runs (a search of the points
    // for each run took seconds at 3,000 points).
    let mut points: Vec<(&crate::export::ParamColumns, Vec<&MetricsRow>)> = Vec::new();
    let mut at: std::collections::HashMap<&crate::export::ParamColumns, usize> = std::collections::HashMap::new();
    for r in runs {
        match at.get(&r.params) {
            Some(&i) => points[i].1.push(r),
            None => {
                at.insert(&r.params, points.len());
                points.push((&r.params, vec![r]));
            }
        }
    }
    let mean = |xs: &[f64]| match xs {
        [] => String::new(),
        xs => crate::plot::human(xs.iter().sum::<f64>() / xs.len() as f64),
    };
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|(p, rs)| {
            let mut row: Vec<String> = axes.iter().map(|a| p.get(a).unwrap_or("").to_string()).collect();
            // Half the best possible score, on the main phase's clock (after any pre-training).
            let reached: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.metrics.steps_to_half_main.map(|s| s as f64))
                .collect();
            row.push(rs.len().to_string());
            row.push(mean(&rs.iter().map(|r| r.metrics.final_).collect::<Vec<_>>()));
            row.push(mean(&rs.iter().map(|r| r.metrics.auc).collect::<Vec<_>>()));
            row.push(mean(
                &rs.iter().filter_map(|r| r.metrics.normalized_final).collect::<Vec<_>>(),
            ));
            row.push(mean(&reached));
            row.push((rs.len() - reached.len()).to_string());
            row
        })
        .collect();
    let mut headers: Vec<&str> = axes.clone();
    headers.extend([
        "runs",
        "final",
        "auc",
        "final / best possible",
        "steps after pre-training to half the best (runs that reached it)",
        "never reached half",
    ]);
    // Rows cut to their extremes by the mean final score, carried unrounded in a last cell meanwhile.
    let rows: Vec<Vec<String>> = rows
        .into_iter()
        .zip(&points)
        .map(|(mut row, (_, rs))| {
            row.push((rs.iter().map(|r| r.metrics.final_).sum::<f64>() / rs.len() as f64).to_string());
            row
        })
        .collect();
    let (mut rows, left_out) = highest_and_lowest(rows, |r| r.last().and_then(|m| m.parse().ok()).unwrap_or(f64::NAN));
    for r in &mut rows {
        r.pop();
    }
    let mut note = vec![
        text("Means over each point's runs, from "),
        super::document::code("metrics.csv"),
        text("."),
    ];
    if left_out > 0 {
        note.push(text(format!(
            " Of its {} grid points, the {SHOWN} with the highest mean final score and the {SHOWN} with the lowest; \
             every point is in ",
            left_out + 2 * SHOWN
        )));
        note.push(super::document::code("metrics.csv"));
        note.push(text(", and "));
        note.push(super::document::code("rgoal compare DIR --by KEY"));
        note.push(text(" compares them along each axis."));
    }
    vec![
        heading("Metrics by grid point"),
        Block::Note(note),
        table(&headers, rows),
    ]
}

/// The best score possible on each map (optimal routes), from the manifest.
fn best(m: &Manifest) -> Vec<Block> {
    if m.best_possible.is_empty() {
        return Vec::new();
    }
    let rows: Vec<Vec<String>> = m
        .best_possible
        .iter()
        .map(|(map, b)| vec![map.clone(), format!("{b:.5}")])
        .collect();
    vec![
        heading("Best possible scores"),
        table(&["map", "episodes per step (optimal routes, all pairs)"], rows),
    ]
}
