//! `rgoal plot`'s figures of sweep directories: the options checked against the sweep, the rows read
//! (`summary.csv` for learning curves, drawn in `sweep_curves.rs`; `metrics.csv` for the per-run kinds),
//! a panel per facet value, and the grid's series checked. Reads sweep directories; runs nothing.

use std::path::Path;

use super::drawn::Drawn;
use super::effect::{EffectOptions, effect_panel};
use super::final_score::final_figure;
use super::heatmap::heatmap_figure;
use super::labels::{over_layouts_labels, relabel};
use super::layout_curves::{LAYOUT_KEYS, over_layouts, pools_layouts};
use super::plotted::{Facets, check_log, place_x, style_by_label, tie_styles, with_logs};
pub use super::plotted::{Figure, Kind, MAX_SERIES, PlotOptions, Plotted, XScale};
use super::sweep_curves::{curves, joined_summary, main_clock_curves, manifest_interval};
pub use super::sweep_curves::{point_label, sweep_figure};
use crate::analysis::StudyError;
use crate::analysis::compare::RESAMPLES;
use crate::analysis::select::distinct;

use crate::analysis::select::read_joined;
use crate::base::{ConfigError, FileError};
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, Format, PanelFigure};
use crate::sweep::SweepSpec;
use crate::sweep::dir::manifest::Manifest;

/// The figure `opts` asks for of the sweep directory `dir`, as the bytes of a PNG or an SVG file.
pub(crate) fn render_sweep_dir(dir: &Path, format: Format, opts: &PlotOptions) -> Result<Vec<u8>, StudyError> {
    Ok(plot_sweep_dir(dir, opts)?.figure.render(format)?)
}

/// The figure `opts` asks for of the sweep directory `dir` (its manifest and `summary.csv`, or
/// `metrics.csv` for a figure of a per-run metric), and the numbers it draws.
pub(crate) fn plot_sweep_dir(dir: &Path, opts: &PlotOptions) -> Result<Plotted, StudyError> {
    plot_sweep_dirs(&[dir.to_path_buf()], opts)
}

/// `plot_sweep_dir` of several directories of one study, drawn as one: their grids joined (their
/// columns the same and no run in two, as `compare` joins them); the first directory's manifest gives
/// the figure's settings, and every column that varies across them is an axis of the figure.
pub fn plot_sweep_dirs(dirs: &[std::path::PathBuf], opts: &PlotOptions) -> Result<Plotted, StudyError> {
    check_series(plot_titled(dirs, opts)?)
}

/// The figure of `plot_unchecked`, with `--title` (every kind's, as given) and the legend template (the
/// flag's, else the config's: every `{key}` filled from the series' own values) applied.
fn plot_titled(dirs: &[std::path::PathBuf], opts: &PlotOptions) -> Result<Plotted, StudyError> {
    let mut plotted = plot_unchecked(dirs, opts)?;
    tie_styles(&mut plotted, opts.hue.as_deref(), opts.style.as_deref())?;
    if opts.kind != Kind::Curves
        && let Some(template) = opts.legend.clone().or_else(|| config_legend(dirs))
        // An empty template (`--legend ""`) keeps the default labels.
        && !template.is_empty()
    {
        relabel(&mut plotted, &template);
    }
    // A curves figure's title is the config's (or the flag's) with its count added, as it always was.
    if let (Some(title), false) = (&opts.title, opts.kind == Kind::Curves) {
        match &mut plotted.figure {
            Figure::Curves(f) => f.title = title.clone(),
            Figure::Panels(p) => p.title = title.clone(),
            Figure::Grid(g) => g.title = title.clone(),
        }
    }
    Ok(plotted)
}

/// The `[plot] legend` of the first directory's config, if it has one.
fn config_legend(dirs: &[std::path::PathBuf]) -> Option<String> {
    let dir = dirs.first()?;
    let spec = Manifest::read(dir).ok()??.spec(dir).ok()?;
    spec.plot?.legend
}

/// The learning curves of `dirs`: each grid point's, or over its layouts where the maps are replicates,
/// on the run's clock or the main phase's.
fn learning_curves(
    dirs: &[std::path::PathBuf],
    mut spec: SweepSpec,
    manifest: &Manifest,
    opts: &PlotOptions,
    main_clock: bool,
) -> Result<Plotted, StudyError> {
    let mut rows = joined_summary(
        dirs,
        &spec,
        opts.interval.is_some_and(|m| Some(m) != manifest_interval(manifest)),
    )?;
    mark_axes(&mut spec, rows.iter().map(|r| &r.params));
    keep_filtered(&mut rows, &opts.filters, |r| &r.params)?;
    // Maps as replicates: a curve per grid point of the other axes, over its layouts.
    let pooled = match pools_layouts(&rows, opts.maps) {
        true => over_layouts(&rows)?,
        false => None,
    };
    let layouts = match pooled {
        Some((pooled, units)) => {
            let seeds = rows.iter().map(|r| r.n).max().unwrap_or(0);
            rows = pooled;
            Some((seeds, units))
        }
        None if opts.units.is_some() => {
            return Err(ConfigError::option(
                "units",
                "is for learning curves over layouts, where the maps are replicates (generated maps, or \
                 maps = replicates) and several: here each map's curve is drawn already",
            )
            .into());
        }
        None => None,
    };
    let units = match (&opts.units, &layouts) {
        (Some(_), Some((_, units))) => Some(units.as_slice()),
        _ => None,
    };
    let mut plotted = match main_clock {
        true => main_clock_curves(&spec, rows.clone(), opts, units)?,
        false => curves(&spec, &rows, opts, units)?,
    };
    if let Some((seeds, _)) = &layouts {
        over_layouts_labels(&mut plotted, &rows, *seeds);
    }
    with_logs(plotted, opts)
}

fn plot_unchecked(dirs: &[std::path::PathBuf], opts: &PlotOptions) -> Result<Plotted, StudyError> {
    let dir = dirs.first().map(|d| d.as_path()).unwrap_or(Path::new("."));
    let manifest =
        Manifest::read(dir)?.ok_or_else(|| FileError::unusable(dir, "no manifest.toml here: not a sweep directory"))?;
    let mut spec = manifest.spec(dir)?;
    let main_clock = apply_options(&mut spec, opts)?;
    if opts.kind == Kind::Curves {
        return learning_curves(dirs, spec, &manifest, opts, main_clock);
    }
    let needs = |option: &str, what: &str| ConfigError::option(option, what.to_string());
    let x = opts.x.as_deref().ok_or_else(|| {
        needs(
            "x",
            "kind final, heatmap and effect need the parameter to draw along, e.g. x = depth",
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
                .ok_or_else(|| needs("y", "kind heatmap needs two parameters, e.g. x = alpha and y = beta"))?;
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
                    "by",
                    "kind effect needs the axis whose effect it draws, e.g. by = depth",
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
                // The legend template is applied to every kind alike, once the figure is made.
                legend: None,
            };
            if opts.facet.as_deref().is_some_and(|f| f == x || f == by) {
                return Err(needs("facet", "is the key of x or by: give another key").into());
            }
            faceted(&runs, opts, |these, panel| effect_panel(these, &e, panel))
        }
        _ => {
            if opts.facet.as_deref() == Some(x) {
                return Err(needs("facet", "is the key of x: give another key").into());
            }
            faceted(&runs, opts, |these, panel| {
                Ok(final_figure(&spec, these, x, opts.metric, opts.maps, panel)?)
            })
        }
    }
}

/// Applies the flags that replace a sweep's settings (`--title`, `--legend`, `--interval`) to `spec`, and
/// checks every key and flag against the sweep and the kind drawn; whether curves are on the main
/// phase's clock (`--x main`).
fn apply_options(spec: &mut SweepSpec, opts: &PlotOptions) -> Result<bool, ConfigError> {
    if opts.title.is_some() || opts.legend.is_some() {
        // The flags replace the directory's `[plot]` table's title and legend, checked as a config's.
        let mut plot = spec.plot.clone().unwrap_or_default();
        plot.title = opts.title.clone().or(plot.title);
        plot.legend = opts.legend.clone().or(plot.legend);
        plot.check()
            .map_err(|e| ConfigError::option(e.key.trim_start_matches("plot."), e.message))?;
        spec.plot = Some(plot);
    }
    let keys = ParamColumns::header(spec.layout().in_memory());
    let known = |option: &str, key: Option<&str>| -> Result<(), ConfigError> {
        match key {
            Some(key) if !keys.contains(&key) => Err(ConfigError::option(
                option,
                format!("unknown key {key:?}; the keys are {}", keys.join(", ")),
            )),
            _ => Ok(()),
        }
    };
    for (key, _) in &opts.filters {
        known("filter", Some(key))?;
    }
    known("facet", opts.facet.as_deref())?;
    for (option, key) in [
        ("hue", &opts.hue),
        ("style", &opts.style),
        ("row", &opts.row),
        ("col", &opts.col),
    ] {
        known(option, key.as_deref())?;
    }
    if opts.kind == Kind::Heatmap
        && (opts.row.is_some() || opts.col.is_some() || opts.hue.is_some() || opts.style.is_some())
    {
        return Err(ConfigError::option(
            if opts.hue.is_some() || opts.style.is_some() {
                "hue"
            } else {
                "row"
            },
            "a heat map has no lines to colour and takes its panels from facet alone",
        ));
    }
    let main_clock = opts.kind == Kind::Curves && opts.x.as_deref() == Some("main");
    if opts.kind == Kind::Curves && opts.x.is_some() && !main_clock {
        return Err(ConfigError::option(
            "x",
            "learning curves are drawn against real steps, or with x = main against steps since pre-training \
             ended; another x is for kind final, heatmap or effect",
        ));
    }
    if !main_clock {
        known("x", opts.x.as_deref())?;
    }
    known("y", opts.y.as_deref())?;
    known("by", opts.by.as_deref())?;
    if opts.kind == Kind::Heatmap && (opts.log_x || opts.log_y) {
        return Err(ConfigError::option(
            if opts.log_x { "log_x" } else { "log_y" },
            "a heat map's axes are its values, one cell each: there is no scale to take the log of",
        ));
    }
    if let Some(unit) = opts.units.as_deref() {
        if opts.kind != Kind::Curves {
            return Err(ConfigError::option("units", "is for learning curves (kind curves)"));
        }
        if !LAYOUT_KEYS.contains(&unit) {
            return Err(ConfigError::option(
                "units",
                format!("{unit:?}: the units drawn are layouts, by their key map_seed (or map)"),
            ));
        }
    }
    if let Some(method) = opts.interval {
        if matches!(opts.kind, Kind::Effect | Kind::Heatmap) {
            return Err(ConfigError::option(
                "interval",
                "is for kind curves and final: an effect's intervals are the bootstrap's of compare, and a \
                 heat map draws none",
            ));
        }
        spec.interval = method;
    }
    Ok(main_clock)
}

/// Refuses a figure with more series than there are distinct styles, and makes repeated labels
/// unique (a legend template that leaves out a key that varies), saying so in the note.
fn check_series(mut plotted: Plotted) -> Result<Plotted, StudyError> {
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
        return Err(StudyError::TooManySeries(labels.len()));
    }
    if repeated {
        // The numbered labels are series of their own: a style each, the same in every panel.
        if let Figure::Panels(p) = &mut plotted.figure {
            style_by_label(&mut p.panels);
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
            return Err(ConfigError::option(
                "filter",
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
    let scale = match opts.log_x {
        true => Some(XScale::Log),
        false => opts.x_scale,
    };
    let logs = |mut f: CurveFigure| {
        f.log_y = opts.log_y;
        f
    };
    let mut facets = Facets::of(opts)?;
    if !facets.any() {
        let (mut fig, data) = panel(runs, "")?;
        place_x(&mut [&mut fig], scale);
        check_log(&fig, opts)?;
        return Ok(Plotted {
            figure: Figure::Curves(logs(fig)),
            data,
        });
    }
    let mut panels = Vec::new();
    let mut data = Vec::new();
    let mut title = String::new();
    for (label, kv) in facets.panels(runs, |r| &r.params, opts)? {
        let these: Vec<&MetricsRow> = runs
            .iter()
            .copied()
            .filter(|r| kv.iter().all(|(k, v)| r.params.get(k) == Some(v.as_str())))
            .collect();
        if these.is_empty() {
            continue;
        }
        // Drawn once: the figure's title is the first panel's own, "by" the facets.
        let (mut fig, mut d) = panel(&these, "")?;
        if title.is_empty() {
            title = format!("{} by {}", fig.title, facets.keys.join(" and "));
        }
        fig.title = label.clone();
        panels.push(logs(fig));
        // The panel's facets are columns of its numbers too.
        for p in &mut d {
            p.panel = label.clone();
            p.keys.retain(|(k, _)| !facets.keys.contains(k));
            for (i, (k, v)) in kv.iter().enumerate() {
                p.keys.insert(i, (k.clone(), v.clone()));
            }
        }
        data.extend(d);
    }
    // One x scale for every panel, on shared axes.
    place_x(&mut panels.iter_mut().collect::<Vec<_>>(), scale);
    for p in &panels {
        check_log(p, opts)?;
    }
    Ok(Plotted {
        figure: Figure::Panels(panel_grid(title, panels, facets.columns)),
        data,
    })
}

/// Panels in a grid under one title: one legend for the grid (the first panel's, whose series every panel
/// shares, coloured alike), the panels in rows of up to three.
fn panel_grid(title: String, mut panels: Vec<CurveFigure>, columns: Option<usize>) -> PanelFigure {
    style_by_label(&mut panels);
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
    let columns = columns.unwrap_or(match panels.len() {
        1 => 1,
        2 | 4 => 2,
        _ => 3,
    });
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
