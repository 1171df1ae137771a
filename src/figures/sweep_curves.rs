//! A sweep's learning curves from its `summary.csv` (or recomputed from `runs.csv` with another
//! interval): one line per grid point, labelled by the config's `[plot]` table or by its axes, the dashed
//! lines of the best scores possible, a panel per value of a facet key, and the main phase's clock.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use super::best::{Best, best_of_map};
use super::drawn::Drawn;
use super::layout_curves::UnitCurve;
use super::plotted::{Facets, Figure, PlotOptions, Plotted, style_by_label};
use crate::analysis::StudyError;
use crate::analysis::select::distinct;
use crate::base::{ConfigError, FileError};
use crate::export::ParamColumns;
use crate::export::sweep::SummaryRow;
use crate::plot::{CurveFigure, PanelFigure, Series};
use crate::run::{Phase, RunId, Window};
use crate::stats::MeanInterval;
use crate::sweep::dir::manifest::Manifest;
use crate::sweep::dir::read::read_summary;
use crate::sweep::dir::runs::fold_runs;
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

/// Adds to each label that several series share the keys among `keys` whose values tell those series
/// apart, as `, key=value` (leaving out a key that follows from one added already, a map's height from its
/// width). Returns whether any label changed.
fn tell_apart(series: &mut [Series], params: &[&ParamColumns], keys: &[&str]) -> bool {
    let mut changed = false;
    let labels: Vec<String> = series.iter().map(|s| s.label.clone()).collect();
    for label in distinct(labels.iter().map(String::as_str)) {
        let group: Vec<usize> = (0..series.len()).filter(|&k| labels[k] == label).collect();
        if group.len() < 2 {
            continue;
        }
        let value = |m: usize, key: &str| params[group[m]].get(key).unwrap_or("").to_string();
        for key in crate::analysis::select::telling_keys(group.len(), keys, value) {
            for (m, &k) in group.iter().enumerate() {
                series[k].label.push_str(&format!(", {key}={}", value(m, key)));
                changed = true;
            }
        }
    }
    changed
}

/// The keys that are columns of a figure's data: every axis of the sweep and every generator setting of
/// its maps, but those blank in `params` (a layout's keys where the curves pool layouts).
pub(crate) fn data_keys(spec: &SweepSpec, params: Option<&ParamColumns>) -> Vec<&'static str> {
    let mut keys = spec.axes();
    for k in crate::world::source::GENERATED_COLUMNS {
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .filter(|k| params.is_some_and(|p| p.get(k).is_some_and(|v| !v.is_empty())))
        .collect()
}

/// The legend label of one grid point of `spec`, as the sweep's figure labels it.
pub fn point_label(spec: &SweepSpec, point: &GridPoint) -> String {
    label(spec, &spec.columns(point))
}

/// The figure of a sweep. `best` holds the best scores possible (drawn dashed unless the `[plot]` table
/// says `no_best`; the pre-training one only where pre-training is drawn).
pub fn sweep_figure(spec: &SweepSpec, rows: &[SummaryRow], best: Option<Best>) -> CurveFigure {
    sweep_figure_drawn(spec, rows, best, None, "").0
}

/// [`sweep_figure`] with legend labels that leave out the key `skip` (a facet's) and every axis that
/// takes one value in `rows` (a filtered one's), and the numbers drawn (in the panel titled `panel`).
fn sweep_figure_drawn(
    spec: &SweepSpec,
    rows: &[SummaryRow],
    best: Option<Best>,
    skip: Option<&[String]>,
    panel: &str,
) -> (CurveFigure, Vec<Drawn>) {
    let mut drawn = Vec::new();
    let plot = spec.plot.clone().unwrap_or_default();
    let mut skip: Vec<&str> = skip.into_iter().flatten().map(String::as_str).collect();
    for axis in spec.axes() {
        if distinct(rows.iter().filter_map(|r| r.params.get(axis))).len() == 1 {
            skip.push(axis);
        }
    }
    // The data's columns: every axis of the sweep (a facet's and a filtered one's too), but a layout's
    // keys where the curves pool layouts (they are blank there).
    let varying: Vec<&str> = data_keys(spec, rows.first().map(|r| &r.params));
    let mut series: Vec<Series> = Vec::new();
    // Each series' columns, and each drawn number's series.
    let mut params_of: Vec<&ParamColumns> = Vec::new();
    let mut series_of: Vec<usize> = Vec::new();
    let mut last: Option<&ParamColumns> = None;
    let (mut seeds, mut fewest) = (0, u64::MAX);
    for row in rows.iter().filter(|r| r.phase == Phase::Main || !plot.after_pretrain) {
        if last != Some(&row.params) {
            series.push(Series {
                label: label_without(spec, &row.params, &skip),
                colour: None,
                style: None,
                points: Vec::new(),
            });
            params_of.push(&row.params);
            last = Some(&row.params);
        }
        seeds = seeds.max(row.n);
        fewest = fewest.min(row.n);
        let line = series.last_mut().expect("pushed above");
        line.points.push((row.step as f64, row.mean, row.ci_low, row.ci_high));
        let mut d = Drawn::mean(
            panel,
            &line.label,
            &row.step.to_string(),
            row.mean,
            Some((row.ci_low, row.ci_high)),
            row.n as usize,
        );
        // Every axis that varies among the figure's rows is a column, and the window's step.
        d.keys = varying
            .iter()
            .map(|a| (a.to_string(), row.params.get(a).unwrap_or("").to_string()))
            .chain(std::iter::once(("step".to_string(), row.step.to_string())))
            .collect();
        d.metric = "episodes_per_step".into();
        d.method = spec.interval.label().to_string();
        drawn.push(d);
        series_of.push(series.len() - 1);
    }
    // Lines whose labels read alike (a template that leaves out a varying key) are told apart by it.
    if tell_apart(&mut series, &params_of, &varying) {
        for (d, &k) in drawn.iter_mut().zip(&series_of) {
            d.series = series[k].label.clone();
        }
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
    (fig, drawn)
}

/// The interval method a sweep's `summary.csv` was written with.
pub(crate) fn manifest_interval(manifest: &Manifest) -> Option<MeanInterval> {
    let name = manifest
        .config
        .get("interval")
        .and_then(|v| v.as_str())
        .unwrap_or(MeanInterval::CHOSEN.name());
    MeanInterval::ALL.into_iter().find(|m| m.name() == name)
}

/// The summary of every grid point and window, recomputed from `runs.csv` with `spec`'s interval
/// (`plot --interval`): the rows `summary.csv` would hold had the sweep been run with it.
pub(crate) fn summary_from_runs(dir: &Path, spec: &SweepSpec) -> Result<Vec<SummaryRow>, StudyError> {
    let mut by_point: HashMap<ParamColumns, BTreeMap<RunId, Vec<Window>>> = HashMap::new();
    fold_runs(dir, |r| {
        by_point
            .entry(r.params)
            .or_default()
            .entry(r.run_id)
            .or_default()
            .push(r.window);
    })?;
    let mut rows = Vec::new();
    for point in spec.points() {
        let params = spec.columns(&point);
        let Some(runs) = by_point.get(&params) else {
            continue;
        };
        let windows = runs.values().map(Vec::len).min().unwrap_or(0);
        for k in 0..windows {
            let at: Vec<&Window> = runs.values().map(|w| &w[k]).collect();
            rows.push(SummaryRow::of(
                &params,
                &at,
                spec.interval,
                spec.bootstrap,
                point.index,
                k,
            ));
        }
    }
    Ok(rows)
}

/// Gives `fig`, the curves of `rows`, the units beneath its series: each unit under the series of its
/// pooled grid point (the series are the distinct points of `rows`, in order).
fn attach_units(fig: &mut CurveFigure, rows: &[SummaryRow], units: &[UnitCurve]) {
    let mut order: Vec<&ParamColumns> = Vec::new();
    for r in rows {
        if order.last() != Some(&&r.params) && !order.contains(&&r.params) {
            order.push(&r.params);
        }
    }
    fig.units = units
        .iter()
        .filter_map(|u| Some((order.iter().position(|p| **p == u.pooled)?, u.points.clone())))
        .collect();
}

/// The learning curves of `rows` (filtered), in one chart or in a panel per value of the facet key;
/// with `units`, each unit's thin line beneath its curve.
pub(crate) fn curves(
    spec: &SweepSpec,
    rows: &[SummaryRow],
    opts: &PlotOptions,
    units: Option<&[UnitCurve]>,
) -> Result<Plotted, ConfigError> {
    let mut facets = Facets::of(opts)?;
    if !facets.any() {
        let best = best_of_rows(spec, rows);
        let (mut fig, data) = sweep_figure_drawn(spec, rows, best, None, "");
        if let Some(units) = units {
            attach_units(&mut fig, rows, units);
        }
        return Ok(Plotted {
            figure: Figure::Curves(fig),
            data,
        });
    }
    let mut data = Vec::new();
    let mut panels: Vec<CurveFigure> = Vec::new();
    for (title, kv) in facets.panels(rows, |r| &r.params, opts)? {
        let these: Vec<SummaryRow> = rows
            .iter()
            .filter(|r| kv.iter().all(|(k, v)| r.params.get(k) == Some(v.as_str())))
            .cloned()
            .collect();
        if these.is_empty() {
            continue;
        }
        let best = best_of_rows(spec, &these);
        let (mut panel, d) = sweep_figure_drawn(spec, &these, best, Some(&facets.keys), &title);
        if let Some(units) = units {
            attach_units(&mut panel, &these, units);
        }
        data.extend(d);
        panel.title = title;
        panels.push(panel);
    }
    style_by_label(&mut panels);
    let first = panels.first().expect("a filtered sweep keeps a row");
    let columns = facets.columns.unwrap_or(match panels.len() {
        1 => 1,
        2 | 4 => 2,
        _ => 3,
    });
    // The config's (or --title's) title as it is; the default one says what the panels are by.
    let title = match spec.plot.as_ref().and_then(|p| p.title.clone()) {
        Some(t) => t,
        None => format!("RGoal learning curves by {}", facets.keys.join(" and ")),
    };
    let rows_of_panels = panels.len().div_ceil(columns) as u32;
    let fig = PanelFigure {
        title,
        note: first.note.clone(),
        columns,
        width: 1800,
        height: if rows_of_panels > 1 {
            150 + 520 * rows_of_panels
        } else {
            700
        },
        panels,
    };
    Ok(Plotted {
        figure: Figure::Panels(fig),
        data,
    })
}

/// The best scores of the one map of `rows`, for its dashed line (pre-training's for each near distance
/// of `rows`, not the first grid point's); `None` when they hold several maps (no one line is right for
/// all) or the map cannot be loaded.
pub(crate) fn best_of_rows(spec: &SweepSpec, rows: &[SummaryRow]) -> Option<Best> {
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

/// The summary rows of every directory of one study, joined: from `summary.csv`, or recomputed from
/// `runs.csv` with `spec`'s interval (`recompute`); every directory read with its own grid. A directory
/// whose columns differ from the first's, or that holds a grid point of an earlier one, is refused.
pub(crate) fn joined_summary(
    dirs: &[PathBuf],
    spec: &SweepSpec,
    recompute: bool,
) -> Result<Vec<SummaryRow>, StudyError> {
    let dir = dirs.first().map_or(Path::new("."), |d| d.as_path());
    let mut rows: Vec<SummaryRow> = Vec::new();
    for d in dirs {
        let these = if recompute || dirs.len() > 1 {
            let manifest = Manifest::read(d)?
                .ok_or_else(|| FileError::unusable(d, "no manifest.toml here: not a sweep directory"))?;
            let mut own = manifest.spec(d)?;
            own.interval = spec.interval;
            if recompute {
                summary_from_runs(d, &own)?
            } else {
                read_summary(d, Some(&own))?
            }
        } else {
            read_summary(d, Some(spec))?
        };
        if let (Some(a), Some(b)) = (rows.first(), these.first())
            && a.params.layout() != b.params.layout()
        {
            return Err(ConfigError::new(
                d.display().to_string(),
                format!(
                    "its summary.csv has other columns than {}'s: these are not one study",
                    dir.display()
                ),
            )
            .into());
        }
        if let Some(r) = these.iter().find(|r| rows.iter().any(|o| o.params == r.params)) {
            return Err(ConfigError::new(
                d.display().to_string(),
                format!(
                    "the grid point {} is also in an earlier directory: a point may be in one directory only",
                    r.params.0.join(",")
                ),
            )
            .into());
        }
        rows.extend(these);
    }
    Ok(rows)
}

/// The learning curves on the main phase's clock: steps since pre-training's budget (P x 1000 real
/// steps) ran out, so that runs of different P line up where their main phases begin.
pub(crate) fn main_clock_curves(
    spec: &SweepSpec,
    mut rows: Vec<SummaryRow>,
    opts: &PlotOptions,
    units: Option<&[UnitCurve]>,
) -> Result<Plotted, ConfigError> {
    rows.retain(|r| r.phase == Phase::Main);
    let pretrain = |p: &ParamColumns| -> u64 { p.parsed("pretrain").unwrap_or(0) * 1000 };
    for r in &mut rows {
        r.step = r.step.saturating_sub(pretrain(&r.params));
    }
    // The units on the same clock, their pre-training's windows left out.
    let shifted: Option<Vec<UnitCurve>> = units.map(|us| {
        us.iter()
            .map(|u| {
                let p = pretrain(&u.pooled) as f64;
                UnitCurve {
                    pooled: u.pooled.clone(),
                    points: u
                        .points
                        .iter()
                        .filter(|(x, _)| *x > p)
                        .map(|(x, y)| (x - p, *y))
                        .collect(),
                }
            })
            .collect()
    });
    let mut plotted = curves(spec, &rows, opts, shifted.as_deref())?;
    let label = "real steps after pre-training (millions)";
    match &mut plotted.figure {
        Figure::Curves(f) => f.x_label = label.into(),
        Figure::Panels(f) => f.panels.iter_mut().for_each(|p| p.x_label = label.into()),
        Figure::Grid(_) => {}
    }
    Ok(plotted)
}
