//! A sweep's learning-curve figure from its `summary.csv`: one line per grid point, labelled by the
//! config's `[plot]` table or by its axes, and the dashed line of the best score possible. Reads a sweep
//! directory; runs nothing.

use std::path::Path;

use super::StudyError;
use super::best::{Best, best_of_map};
use super::final_score::{distinct, final_figure, heatmap_figure};
use super::inputs::{read_metrics, read_summary};
use super::metric::Metric;
use crate::base::{ConfigError, FileError};
use crate::export::ParamColumns;
use crate::export::sweep::SummaryRow;
use crate::plot::{CurveFigure, Format, PanelFigure, Series, render_curves_as, render_grid, render_panels_as};
use crate::run::Phase;
use crate::sweep::manifest::Manifest;
use crate::sweep::{GridPoint, SweepSpec};
use crate::world::source::short_name;

/// The legend label of a grid point: the `[plot]` legend template with `{key}` replaced by the point's
/// columns, or the axes as `key=value`. A map is named short: a file by its stem (`paper-fig4`), a
/// generated map by its label.
fn label(spec: &SweepSpec, params: &ParamColumns) -> String {
    label_without(spec, params, &[])
}

/// [`label`], leaving out the keys `skip` (a facet's, which the panel's title names, and axes that
/// take one value in the figure).
fn label_without(spec: &SweepSpec, params: &ParamColumns, skip: &[&str]) -> String {
    let value = |key: &str| {
        params
            .get(key)
            .map(|v| if key == "map" { short_name(v) } else { v }.to_string())
    };
    if let Some(template) = spec.plot.as_ref().and_then(|p| p.legend.clone()) {
        let mut out = template;
        for key in params.keys() {
            out = out.replace(&format!("{{{key}}}"), &value(key).unwrap_or_default());
        }
        return out;
    }
    let axes: Vec<&str> = spec.axes().into_iter().filter(|a| !skip.contains(a)).collect();
    if axes.is_empty() {
        return "all runs".into();
    }
    axes.iter()
        .map(|k| format!("{k}={}", value(k).unwrap_or_default()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The legend label of one grid point of `spec`, as the sweep's figure labels it.
pub fn point_label(spec: &SweepSpec, point: &GridPoint) -> String {
    label(spec, &spec.columns(point))
}

/// The figure of a sweep. `best` holds the best scores possible (drawn dashed unless the `[plot]` table
/// says `no_best`; the pre-training one only where pre-training is drawn).
pub fn sweep_figure(spec: &SweepSpec, rows: &[SummaryRow], best: Option<Best>) -> CurveFigure {
    sweep_figure_without(spec, rows, best, None)
}

/// [`sweep_figure`] with legend labels that leave out the key `skip` (a facet's) and every axis that
/// takes one value in `rows` (a filtered one's).
fn sweep_figure_without(spec: &SweepSpec, rows: &[SummaryRow], best: Option<Best>, skip: Option<&str>) -> CurveFigure {
    let plot = spec.plot.clone().unwrap_or_default();
    let mut skip: Vec<&str> = skip.into_iter().collect();
    for axis in spec.axes() {
        if distinct(rows.iter().filter_map(|r| r.params.get(axis))).len() == 1 {
            skip.push(axis);
        }
    }
    let mut series: Vec<Series> = Vec::new();
    let mut last: Option<&ParamColumns> = None;
    let (mut seeds, mut fewest) = (0, u64::MAX);
    for row in rows.iter().filter(|r| r.phase == Phase::Main || !plot.after_pretrain) {
        if last != Some(&row.params) {
            series.push(Series {
                label: label_without(spec, &row.params, &skip),
                colour: None,
                points: Vec::new(),
            });
            last = Some(&row.params);
        }
        seeds = seeds.max(row.n);
        fewest = fewest.min(row.n);
        series
            .last_mut()
            .expect("pushed above")
            .points
            .push((row.step as f64, row.mean, row.ci_low, row.ci_high));
    }
    let title = plot.title.clone().unwrap_or_else(|| "RGoal learning curves".into());
    // Below the seed count at which the interval was measured to hold its level, the figure says so
    // rather than draw a band that claims more than it has (see `MeanInterval::holds_from`).
    let mut fig = CurveFigure::new(format!("{title} ({seeds} seeds)"), series);
    if fewest < spec.interval.holds_from() as u64 {
        fig.note = Some(format!(
            "n = {fewest}: the bands are indicative only (a {} holds its level from {} seeds on; see the README)",
            spec.interval.label(),
            spec.interval.holds_from()
        ));
    }
    fig.y_label = format!("episodes per step (mean over seeds, {})", spec.interval.label());
    if plot.after_pretrain {
        fig.x_label = "real steps (millions), main phase only: pre-training not shown".into();
        fig.legend_lower_right = true;
    }
    if let (false, Some(b)) = (plot.no_best, best) {
        fig.references.push((
            b.main,
            format!("best possible: {:.4} (optimal routes, all pairs)", b.main),
        ));
        let pretrain_drawn = !plot.after_pretrain && rows.iter().any(|r| r.phase == Phase::Pretrain);
        for &(near, p) in b.pretrain.iter().filter(|_| pretrain_drawn) {
            let label = match b.pretrain.len() {
                1 => format!("best possible in pre-training: {p:.4} (near pairs)"),
                _ => format!("best possible in pre-training, near_distance = {near}: {p:.4}"),
            };
            fig.references.push((p, label));
        }
    }
    fig
}

/// The learning-curve figure of a sweep directory, from its manifest and `summary.csv`, with the best
/// score possible when the sweep has one map and it can be loaded.
pub fn render_sweep_dir(dir: &Path) -> Result<Vec<u8>, StudyError> {
    render_sweep_dir_as(dir, Format::Png)
}

/// [`render_sweep_dir`] as a PNG or an SVG file.
pub fn render_sweep_dir_as(dir: &Path, format: Format) -> Result<Vec<u8>, StudyError> {
    render_sweep_dir_with(dir, format, &PlotOptions::default())
}

/// What `rgoal plot` draws of a sweep: only the rows that match every filter, in one chart or in a
/// panel per value of the facet key.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotOptions {
    /// (key, value as written in the CSV columns).
    pub filters: Vec<(String, String)>,
    pub facet: Option<String>,
    /// What is drawn.
    pub kind: Kind,
    /// The x axis of [`Kind::Final`] and [`Kind::Heatmap`].
    pub x: Option<String>,
    /// The y axis of [`Kind::Heatmap`].
    pub y: Option<String>,
    /// The per-run metric of [`Kind::Final`] and [`Kind::Heatmap`].
    pub metric: Metric,
    /// The figure's title, instead of the `[plot]` table's (the seed count is added to it).
    pub title: Option<String>,
    /// The legend template, instead of the `[plot]` table's: `{key}` becomes the series' value of key.
    pub legend: Option<String>,
}

/// What `rgoal plot` draws.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Learning curves: episodes per step against real steps (`summary.csv`).
    #[default]
    Curves,
    /// Each run's metric (`metrics.csv`; the final score unless `--metric` says otherwise) against the
    /// parameter `--x`: the mean over seeds and its interval per value, a line per value of the other
    /// axes.
    Final,
    /// The mean metric over seeds in a cell per pair of values of `--x` and `--y`, annotated; a panel
    /// per value of `--facet`.
    Heatmap,
}

/// [`render_sweep_dir_as`] with filters and a facet.
pub fn render_sweep_dir_with(dir: &Path, format: Format, opts: &PlotOptions) -> Result<Vec<u8>, StudyError> {
    let manifest =
        Manifest::read(dir)?.ok_or_else(|| FileError::unusable(dir, "no manifest.toml here: not a sweep directory"))?;
    let mut spec = manifest.spec(dir)?;
    if opts.title.is_some() || opts.legend.is_some() {
        // The flags replace the directory's `[plot]` table's title and legend, checked as a config's.
        let mut plot = spec.plot.clone().unwrap_or_default();
        plot.title = opts.title.clone().or(plot.title);
        plot.legend = opts.legend.clone().or(plot.legend);
        plot.check()
            .map_err(|e| ConfigError::new(format!("--{}", e.key.trim_start_matches("plot.")), e.message))?;
        spec.plot = Some(plot);
    }
    let rows = read_summary(dir, Some(&spec))?;
    // The best scores need the map; a sweep over several maps, or whose map is gone, is drawn without.
    let keys = ParamColumns::header(spec.map_columns());
    let known = |flag: &str, key: &str| -> Result<(), ConfigError> {
        if keys.contains(&key) {
            Ok(())
        } else {
            Err(ConfigError::new(
                flag,
                format!("unknown key {key:?}; the keys are {}", keys.join(", ")),
            ))
        }
    };
    let mut rows = rows;
    for (key, value) in &opts.filters {
        known("--filter", key)?;
        let values: Vec<String> = distinct(rows.iter().filter_map(|r| r.params.get(key)));
        rows.retain(|r| r.params.get(key) == Some(value.as_str()));
        if rows.is_empty() {
            return Err(ConfigError::new(
                "--filter",
                format!("no row has {key} = {value}; its values are {}", values.join(", ")),
            )
            .into());
        }
    }
    if opts.kind != Kind::Curves {
        if opts.kind == Kind::Final && opts.facet.is_some() {
            return Err(ConfigError::new(
                "--facet",
                "--kind final draws one chart: filter instead (--filter KEY=VALUE)",
            )
            .into());
        }
        let x = opts
            .x
            .as_deref()
            .ok_or_else(|| ConfigError::new("--x", "--kind final needs the parameter to draw along, e.g. --x depth"))?;
        known("--x", x)?;
        let mut runs = read_metrics(dir)?;
        for (key, value) in &opts.filters {
            runs.retain(|r| r.params.get(key) == Some(value.as_str()));
        }
        if opts.kind == Kind::Heatmap {
            let y = opts.y.as_deref().ok_or_else(|| {
                ConfigError::new("--y", "--kind heatmap needs two parameters, e.g. --x alpha --y beta")
            })?;
            known("--y", y)?;
            if let Some(f) = &opts.facet {
                known("--facet", f)?;
            }
            let fig = heatmap_figure(&spec, &runs, (x, y), opts.metric, opts.facet.as_deref())?;
            return Ok(render_grid(&fig, format)?);
        }
        return Ok(render_curves_as(&final_figure(&spec, &runs, x, opts.metric)?, format)?);
    }
    let Some(facet) = &opts.facet else {
        let best = best_of_rows(&spec, &rows);
        return Ok(render_curves_as(&sweep_figure(&spec, &rows, best), format)?);
    };
    known("--facet", facet)?;
    let values = distinct(rows.iter().filter_map(|r| r.params.get(facet)));
    let panels: Vec<CurveFigure> = values
        .iter()
        .map(|v| {
            let these: Vec<SummaryRow> = rows
                .iter()
                .filter(|r| r.params.get(facet) == Some(v.as_str()))
                .cloned()
                .collect();
            let best = best_of_rows(&spec, &these);
            let mut panel = sweep_figure_without(&spec, &these, best, Some(facet));
            panel.title = format!("{facet} = {v}");
            panel
        })
        .collect();
    let first = panels.first().expect("a filtered sweep keeps a row");
    let columns = match panels.len() {
        1 => 1,
        2 | 4 => 2,
        _ => 3,
    };
    let fig = PanelFigure {
        title: format!(
            "{} by {facet}",
            spec.plot
                .as_ref()
                .and_then(|p| p.title.clone())
                .unwrap_or_else(|| "RGoal learning curves".into())
        ),
        note: first.note.clone(),
        columns,
        width: 1800,
        height: if panels.len() > columns { 1150 } else { 700 },
        panels,
    };
    Ok(render_panels_as(&fig, format)?)
}

/// The best scores of the one map of `rows`, for its dashed line (pre-training's for each near distance
/// of `rows`, not the first grid point's); `None` when they hold several maps (no one line is right for
/// all) or the map cannot be loaded.
fn best_of_rows(spec: &SweepSpec, rows: &[SummaryRow]) -> Option<Best> {
    let mut nears: Vec<f64> = distinct(rows.iter().filter_map(|r| r.params.get("near_distance")))
        .iter()
        .filter_map(|d| d.parse().ok())
        .collect();
    nears.sort_by(f64::total_cmp);
    match distinct(rows.iter().filter_map(|r| r.params.get("map"))).as_slice() {
        [one] => spec
            .maps
            .iter()
            .position(|m| m == one)
            .and_then(|i| best_of_map(spec, i, &nears)),
        _ => None,
    }
}
