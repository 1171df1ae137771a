//! A sweep's learning-curve figure from its `summary.csv`: one line per grid point, labelled by the
//! config's `[plot]` table or by its axes, and the dashed line of the best score possible. Reads a sweep
//! directory; runs nothing.

use std::path::Path;

use super::StudyError;
use super::best::{Best, best_of_map};
use super::compare::{MapsAs, RESAMPLES};
use super::drawn::Drawn;
use super::effect::{Effect, EffectOptions, effect_panel};
use super::final_score::{final_figure, heatmap_figure};
use super::select::{distinct, numeric_order};
use std::collections::{BTreeMap, HashMap};

use super::compare::read_joined;
use super::inputs::{read_runs, read_summary};
use super::metric::Metric;
use crate::base::{ConfigError, FileError};
use crate::export::ParamColumns;
use crate::export::sweep::{MetricsRow, SummaryRow};
use crate::plot::{
    CurveFigure, Format, GridFigure, PanelFigure, PlotError, Series, render_curves_as, render_grid, render_panels_as,
};
use crate::run::{Phase, Window};
use crate::stats::MeanInterval;
use crate::sweep::files::window_summary;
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
    sweep_figure_drawn(spec, rows, best, None, "").0
}

/// [`sweep_figure`] with legend labels that leave out the key `skip` (a facet's) and every axis that
/// takes one value in `rows` (a filtered one's), and the numbers drawn (in the panel titled `panel`).
fn sweep_figure_drawn(
    spec: &SweepSpec,
    rows: &[SummaryRow],
    best: Option<Best>,
    skip: Option<&str>,
    panel: &str,
) -> (CurveFigure, Vec<Drawn>) {
    let mut drawn = Vec::new();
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
                style: None,
                points: Vec::new(),
            });
            last = Some(&row.params);
        }
        seeds = seeds.max(row.n);
        fewest = fewest.min(row.n);
        let line = series.last_mut().expect("pushed above");
        line.points.push((row.step as f64, row.mean, row.ci_low, row.ci_high));
        drawn.push(Drawn {
            panel: panel.to_string(),
            series: line.label.clone(),
            x: row.step.to_string(),
            estimate: row.mean,
            low: Some(row.ci_low),
            high: Some(row.ci_high),
            n: row.n as usize,
        });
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

/// What `rgoal plot` draws of a sweep: only the rows that match every filter, in one chart or in a
/// panel per value of the facet key.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotOptions {
    /// (key, value as written in the CSV columns).
    pub filters: Vec<(String, String)>,
    pub facet: Option<String>,
    /// What is drawn.
    pub kind: Kind,
    /// The x axis of [`Kind::Final`], [`Kind::Heatmap`] and [`Kind::Effect`].
    pub x: Option<String>,
    /// The y axis of [`Kind::Heatmap`].
    pub y: Option<String>,
    /// The per-run metric of [`Kind::Final`], [`Kind::Heatmap`] and [`Kind::Effect`].
    pub metric: Metric,
    /// The figure's title, instead of the `[plot]` table's (the seed count is added to it).
    pub title: Option<String>,
    /// The legend template, instead of the `[plot]` table's: `{key}` becomes the series' value of key.
    pub legend: Option<String>,
    /// The axis whose effect [`Kind::Effect`] draws, its baseline value, and the effect's form.
    pub by: Option<String>,
    pub baseline: Option<String>,
    pub effect: Effect,
    /// Whether generated maps are replicates (what the intervals of pooled maps resample).
    pub maps: MapsAs,
    /// Logarithmic axes.
    pub log_x: bool,
    pub log_y: bool,
    /// The interval of the mean to draw instead of the sweep's (curves are recomputed from `runs.csv`).
    pub interval: Option<MeanInterval>,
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
    /// The effect of `--by` (each value against `--baseline`: a ratio or a difference of means) on the
    /// metric against `--x`, a line per value of the other axes, with 95% intervals and a line at no
    /// effect.
    Effect,
}

/// A figure of a sweep directory, and the numbers it draws (`plot --data`).
#[derive(Clone, Debug)]
pub struct Plotted {
    pub figure: Figure,
    pub data: Vec<Drawn>,
}

/// The figures `rgoal plot` draws.
#[derive(Clone, Debug)]
pub enum Figure {
    Curves(CurveFigure),
    Panels(PanelFigure),
    Grid(GridFigure),
}

impl Figure {
    /// The figure as the bytes of a PNG or an SVG file.
    pub fn render(&self, format: Format) -> Result<Vec<u8>, PlotError> {
        match self {
            Figure::Curves(f) => render_curves_as(f, format),
            Figure::Panels(f) => render_panels_as(f, format),
            Figure::Grid(f) => render_grid(f, format),
        }
    }
}

/// The figure `opts` asks for of the sweep directory `dir`, as the bytes of a PNG or an SVG file.
pub fn render_sweep_dir_with(dir: &Path, format: Format, opts: &PlotOptions) -> Result<Vec<u8>, StudyError> {
    Ok(plot_sweep_dir(dir, opts)?.figure.render(format)?)
}

/// The figure `opts` asks for of the sweep directory `dir` (its manifest and `summary.csv`, or
/// `metrics.csv` for a figure of a per-run metric), and the numbers it draws.
pub fn plot_sweep_dir(dir: &Path, opts: &PlotOptions) -> Result<Plotted, StudyError> {
    plot_sweep_dirs(&[dir.to_path_buf()], opts)
}

/// [`plot_sweep_dir`] of several directories of one study, drawn as one: their grids joined (their
/// columns the same and no run in two, as `compare` joins them); the first directory's manifest gives
/// the figure's settings, and every column that varies across them is an axis of the figure.
pub fn plot_sweep_dirs(dirs: &[std::path::PathBuf], opts: &PlotOptions) -> Result<Plotted, StudyError> {
    Ok(check_series(plot_unchecked(dirs, opts)?)?)
}

fn plot_unchecked(dirs: &[std::path::PathBuf], opts: &PlotOptions) -> Result<Plotted, StudyError> {
    let dir = dirs.first().map(|d| d.as_path()).unwrap_or(Path::new("."));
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
    let keys = ParamColumns::header(spec.map_columns());
    let known = |flag: &str, key: Option<&str>| -> Result<(), ConfigError> {
        match key {
            Some(key) if !keys.contains(&key) => Err(ConfigError::new(
                flag,
                format!("unknown key {key:?}; the keys are {}", keys.join(", ")),
            )),
            _ => Ok(()),
        }
    };
    for (key, _) in &opts.filters {
        known("--filter", Some(key))?;
    }
    known("--facet", opts.facet.as_deref())?;
    let main_clock = opts.kind == Kind::Curves && opts.x.as_deref() == Some("main");
    if opts.kind == Kind::Curves && opts.x.is_some() && !main_clock {
        return Err(ConfigError::new(
            "--x",
            "learning curves are drawn against real steps, or with --x main against steps since pre-training \
             ended; another --x is for --kind final, heatmap or effect",
        )
        .into());
    }
    if !main_clock {
        known("--x", opts.x.as_deref())?;
    }
    known("--y", opts.y.as_deref())?;
    known("--by", opts.by.as_deref())?;
    if opts.kind == Kind::Heatmap && (opts.log_x || opts.log_y) {
        return Err(ConfigError::new(
            if opts.log_x { "--log-x" } else { "--log-y" },
            "a heat map's axes are its values, one cell each: there is no scale to take the log of",
        )
        .into());
    }
    if let Some(method) = opts.interval {
        if matches!(opts.kind, Kind::Effect | Kind::Heatmap) {
            return Err(ConfigError::new(
                "--interval",
                "is for --kind curves and final: an effect's intervals are the bootstrap's of compare, and a \
                 heat map draws none",
            )
            .into());
        }
        spec.interval = method;
    }
    if opts.kind == Kind::Curves {
        let recompute = opts.interval.is_some_and(|m| Some(m) != manifest_interval(&manifest));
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
                read_summary(d, Some(&spec))?
            };
            if let (Some(a), Some(b)) = (rows.first(), these.first())
                && a.params.map_columns() != b.params.map_columns()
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
        mark_axes(&mut spec, rows.iter().map(|r| &r.params));
        keep_filtered(&mut rows, &opts.filters, |r| &r.params)?;
        if main_clock {
            // The main phase's clock: steps since pre-training's budget (P x 1000 real steps) ran out, so
            // that runs of different P line up where their main phases begin.
            rows.retain(|r| r.phase == Phase::Main);
            for r in &mut rows {
                let p: u64 = r.params.get("pretrain").and_then(|p| p.parse().ok()).unwrap_or(0);
                r.step = r.step.saturating_sub(p * 1000);
            }
            let mut plotted = with_logs(curves(&spec, &rows, opts), opts)?;
            let label = "real steps after pre-training (millions)";
            match &mut plotted.figure {
                Figure::Curves(f) => f.x_label = label.into(),
                Figure::Panels(f) => f.panels.iter_mut().for_each(|p| p.x_label = label.into()),
                Figure::Grid(_) => {}
            }
            return Ok(plotted);
        }
        return with_logs(curves(&spec, &rows, opts), opts);
    }
    let needs = |flag: &str, what: &str| ConfigError::new(flag, what.to_string());
    let x = opts.x.as_deref().ok_or_else(|| {
        needs(
            "--x",
            "--kind final, heatmap and effect need the parameter to draw along, e.g. --x depth",
        )
    })?;
    let mut runs = read_joined(dirs, opts.metric)?;
    mark_axes(&mut spec, runs.iter().map(|r| &r.params));
    keep_filtered(&mut runs, &opts.filters, |r| &r.params)?;
    let runs: Vec<&MetricsRow> = runs.iter().collect();
    match opts.kind {
        Kind::Heatmap => {
            let y = opts
                .y
                .as_deref()
                .ok_or_else(|| needs("--y", "--kind heatmap needs two parameters, e.g. --x alpha --y beta"))?;
            let owned: Vec<MetricsRow> = runs.iter().map(|r| (*r).clone()).collect();
            let (fig, data) = heatmap_figure(&spec, &owned, (x, y), opts.metric, opts.facet.as_deref())?;
            Ok(Plotted {
                figure: Figure::Grid(fig),
                data,
            })
        }
        Kind::Effect => {
            let by = opts.by.as_deref().ok_or_else(|| {
                needs(
                    "--by",
                    "--kind effect needs the axis whose effect it draws, e.g. --by depth",
                )
            })?;
            let e = EffectOptions {
                x,
                by,
                baseline: opts.baseline.clone(),
                metric: opts.metric,
                effect: opts.effect,
                maps: opts.maps,
                resamples: RESAMPLES,
                legend: spec.plot.as_ref().and_then(|p| p.legend.clone()),
            };
            if opts.facet.as_deref().is_some_and(|f| f == x || f == by) {
                return Err(needs("--facet", "is --x or --by: give another key").into());
            }
            faceted(&runs, opts, |these, panel| effect_panel(these, &e, panel))
        }
        _ => {
            if opts.facet.as_deref() == Some(x) {
                return Err(needs("--facet", "is --x: give another key").into());
            }
            faceted(&runs, opts, |these, panel| {
                Ok(final_figure(&spec, these, x, opts.metric, opts.maps, panel)?)
            })
        }
    }
}

/// The most series a figure (or a facet grid) draws: past the 32 styles of `plot::style`, two series
/// would look alike.
pub const MAX_SERIES: usize = 32;

/// Refuses a figure with more series than there are distinct styles, and makes repeated labels
/// unique (a legend template that leaves out a key that varies), saying so in the note.
fn check_series(mut plotted: Plotted) -> Result<Plotted, ConfigError> {
    let figures: Vec<&mut CurveFigure> = match &mut plotted.figure {
        Figure::Curves(f) => vec![f],
        Figure::Panels(p) => p.panels.iter_mut().collect(),
        Figure::Grid(_) => return Ok(plotted),
    };
    let mut labels: Vec<String> = Vec::new();
    let mut repeated = false;
    for fig in figures {
        let mut seen: Vec<String> = Vec::new();
        for s in &mut fig.series {
            let base = s.label.clone();
            let mut k = 1;
            while seen.contains(&s.label) {
                k += 1;
                s.label = format!("{base} ({k})");
                repeated = true;
            }
            seen.push(s.label.clone());
            if !labels.contains(&s.label) {
                labels.push(s.label.clone());
            }
        }
    }
    if labels.len() > MAX_SERIES {
        return Err(ConfigError::new(
            "--filter",
            format!(
                "the figure would draw {} series, more than the {MAX_SERIES} that stay distinct; draw fewer with \
                 --filter KEY=VALUE, or spread them over panels with --facet KEY",
                labels.len()
            ),
        ));
    }
    if repeated {
        // The numbered labels are series of their own: a style each, the same in every panel.
        if let Figure::Panels(p) = &mut plotted.figure {
            let mut labels: Vec<String> = Vec::new();
            for s in p.panels.iter_mut().flat_map(|f| f.series.iter_mut()) {
                if !labels.contains(&s.label) {
                    labels.push(s.label.clone());
                }
                s.style = labels.iter().position(|l| *l == s.label);
            }
        }
        let warning = "some series had the same label (the legend leaves out a key that varies): numbered (2), (3)";
        match &mut plotted.figure {
            Figure::Curves(f) => f.note = Some(f.note.take().map_or(warning.into(), |n| format!("{n}; {warning}"))),
            Figure::Panels(p) => p.note = Some(p.note.take().map_or(warning.into(), |n| format!("{n}; {warning}"))),
            Figure::Grid(_) => {}
        }
    }
    Ok(plotted)
}

/// Makes every column that varies among `rows` an axis of `spec` (directories joined: a key fixed in
/// each, T = 0 in one and T = 10 in the other, varies in the figure), so that labels name it.
fn mark_axes<'a>(spec: &mut SweepSpec, rows: impl Iterator<Item = &'a ParamColumns> + Clone) {
    let varying = ParamColumns::varying(rows);
    spec.map_is_axis |= varying.contains(&"map");
    for ((_, axis), p) in spec.values.iter_mut().zip(crate::run::PARAMS.iter()) {
        *axis |= varying.contains(&p.name);
    }
}

/// The interval method a sweep's `summary.csv` was written with.
fn manifest_interval(manifest: &Manifest) -> Option<MeanInterval> {
    let name = manifest
        .config
        .get("interval")
        .and_then(|v| v.as_str())
        .unwrap_or(MeanInterval::CHOSEN.name());
    MeanInterval::ALL.into_iter().find(|m| m.name() == name)
}

/// The summary of every grid point and window, recomputed from `runs.csv` with `spec`'s interval
/// (`plot --interval`): the rows `summary.csv` would hold had the sweep been run with it.
fn summary_from_runs(dir: &Path, spec: &SweepSpec) -> Result<Vec<SummaryRow>, StudyError> {
    let mut by_point: HashMap<ParamColumns, BTreeMap<u64, Vec<Window>>> = HashMap::new();
    for r in read_runs(dir)? {
        by_point
            .entry(r.params)
            .or_default()
            .entry(r.run_id)
            .or_default()
            .push(r.window);
    }
    let mut rows = Vec::new();
    for point in spec.points() {
        let params = spec.columns(&point);
        let Some(runs) = by_point.get(&params) else {
            continue;
        };
        let windows = runs.values().map(Vec::len).min().unwrap_or(0);
        for k in 0..windows {
            let at: Vec<&Window> = runs.values().map(|w| &w[k]).collect();
            rows.push(window_summary(spec, point.index, k, &params, &at));
        }
    }
    Ok(rows)
}

/// The learning curves with the log axes `opts` asks for, refused where a value drawn is not positive
/// (a score of 0, the first windows' usually).
fn with_logs(mut plotted: Plotted, opts: &PlotOptions) -> Result<Plotted, StudyError> {
    let figures: Vec<&mut CurveFigure> = match &mut plotted.figure {
        Figure::Curves(f) => vec![f],
        Figure::Panels(p) => p.panels.iter_mut().collect(),
        Figure::Grid(_) => Vec::new(),
    };
    for f in figures {
        check_log(f, opts)?;
        (f.log_x, f.log_y) = (opts.log_x, opts.log_y);
    }
    Ok(plotted)
}

/// Keeps the rows that pass every filter; a filter no row passes is refused with the values there are.
fn keep_filtered<T>(
    rows: &mut Vec<T>,
    filters: &[(String, String)],
    params: impl Fn(&T) -> &ParamColumns,
) -> Result<(), ConfigError> {
    for (key, value) in filters {
        let values: Vec<String> = distinct(rows.iter().filter_map(|r| params(r).get(key)));
        rows.retain(|r| params(r).get(key) == Some(value.as_str()));
        if rows.is_empty() {
            return Err(ConfigError::new(
                "--filter",
                format!("no row has {key} = {value}; its values are {}", values.join(", ")),
            ));
        }
    }
    Ok(())
}

/// A figure of a per-run metric in one chart, or in a panel per value of the facet key (in numeric
/// order) on shared axes, each series in the same colour in every panel.
fn faceted(
    runs: &[&MetricsRow],
    opts: &PlotOptions,
    panel: impl Fn(&[&MetricsRow], &str) -> Result<(CurveFigure, Vec<Drawn>), StudyError>,
) -> Result<Plotted, StudyError> {
    let logs = |mut f: CurveFigure| {
        (f.log_x, f.log_y) = (opts.log_x, opts.log_y);
        f
    };
    let Some(facet) = &opts.facet else {
        let (fig, data) = panel(runs, "")?;
        check_log(&fig, opts)?;
        return Ok(Plotted {
            figure: Figure::Curves(logs(fig)),
            data,
        });
    };
    let values = numeric_order(distinct(runs.iter().filter_map(|r| r.params.get(facet))));
    let mut panels = Vec::new();
    let mut data = Vec::new();
    let mut title = String::new();
    for v in &values {
        let these: Vec<&MetricsRow> = runs
            .iter()
            .copied()
            .filter(|r| r.params.get(facet) == Some(v.as_str()))
            .collect();
        let whole = panel(&these, "")?.0;
        title = format!("{} by {facet}", whole.title);
        let (fig, d) = panel(&these, &format!("{facet} = {v}"))?;
        check_log(&fig, opts)?;
        panels.push(logs(fig));
        data.extend(d);
    }
    Ok(Plotted {
        figure: Figure::Panels(panel_grid(title, panels)),
        data,
    })
}

/// Refuses a logarithmic axis where a value drawn on it is not positive.
fn check_log(fig: &CurveFigure, opts: &PlotOptions) -> Result<(), ConfigError> {
    let points = || fig.series.iter().flat_map(|s| s.points.iter());
    if opts.log_x && points().any(|p| p.0 <= 0.0) {
        return Err(ConfigError::new(
            "--log-x",
            "the x axis has a value at or below 0, which a log axis cannot show",
        ));
    }
    if opts.log_y && (points().any(|p| p.1 <= 0.0 || p.2 <= 0.0) || fig.references.iter().any(|r| r.0 <= 0.0)) {
        return Err(ConfigError::new(
            "--log-y",
            "a value or an interval's end drawn on the y axis is at or below 0, which a log axis cannot show \
             (a difference can be: draw --effect ratio)",
        ));
    }
    Ok(())
}

/// Panels in a grid under one title: one legend for the grid (the first panel's, whose series every panel
/// shares, coloured alike), the panels in rows of up to three.
fn panel_grid(title: String, mut panels: Vec<CurveFigure>) -> PanelFigure {
    // The same label gets the same colour in every panel.
    let mut labels: Vec<String> = Vec::new();
    for p in &panels {
        for s in &p.series {
            if !labels.contains(&s.label) {
                labels.push(s.label.clone());
            }
        }
    }
    for p in &mut panels {
        for s in &mut p.series {
            s.style = labels.iter().position(|l| *l == s.label);
        }
    }
    // The panels' notes under the grid's title: once if they agree, else each by its panel.
    let notes: Vec<(String, String)> = panels
        .iter()
        .filter_map(|p| p.note.clone().map(|n| (p.title.clone(), n)))
        .collect();
    let note = match notes.as_slice() {
        [] => None,
        [(_, first), ..] if notes.iter().all(|(_, n)| n == first) => Some(first.clone()),
        _ => Some(
            notes
                .iter()
                .map(|(t, n)| format!("{t}: {n}"))
                .collect::<Vec<_>>()
                .join("; "),
        ),
    };
    for p in &mut panels {
        p.note = None;
    }
    let columns = match panels.len() {
        1 => 1,
        2 | 4 => 2,
        _ => 3,
    };
    let rows = panels.len().div_ceil(columns);
    PanelFigure {
        title,
        note,
        columns,
        width: 1800,
        height: 150 + 600 * rows as u32,
        panels,
    }
}

/// The learning curves of `rows` (filtered), in one chart or in a panel per value of the facet key.
fn curves(spec: &SweepSpec, rows: &[SummaryRow], opts: &PlotOptions) -> Plotted {
    let Some(facet) = &opts.facet else {
        let best = best_of_rows(spec, rows);
        let (fig, data) = sweep_figure_drawn(spec, rows, best, None, "");
        return Plotted {
            figure: Figure::Curves(fig),
            data,
        };
    };
    let values = numeric_order(distinct(rows.iter().filter_map(|r| r.params.get(facet))));
    let mut data = Vec::new();
    let panels: Vec<CurveFigure> = values
        .iter()
        .map(|v| {
            let these: Vec<SummaryRow> = rows
                .iter()
                .filter(|r| r.params.get(facet) == Some(v.as_str()))
                .cloned()
                .collect();
            let best = best_of_rows(spec, &these);
            let title = format!("{facet} = {v}");
            let (mut panel, d) = sweep_figure_drawn(spec, &these, best, Some(facet), &title);
            data.extend(d);
            panel.title = title;
            panel
        })
        .collect();
    // The same label gets the same style in every panel, so that one legend names them all.
    let mut panels = panels;
    let mut labels: Vec<String> = Vec::new();
    for s in panels.iter_mut().flat_map(|p| p.series.iter_mut()) {
        if !labels.contains(&s.label) {
            labels.push(s.label.clone());
        }
        s.style = labels.iter().position(|l| *l == s.label);
    }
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
    Plotted {
        figure: Figure::Panels(fig),
        data,
    }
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
