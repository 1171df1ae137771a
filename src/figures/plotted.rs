//! What `rgoal plot` makes: a figure of one of three kinds and the numbers it draws, and the log axes'
//! checks that every kind of curve figure shares.

use super::drawn::Drawn;
use crate::analysis::StudyError;
use crate::analysis::compare::MapsAs;
use crate::analysis::metric::Metric;
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::plot::{
    CurveFigure, Format, PanelFigure, PlotError, ScoreGridFigure, render_curves_as, render_grid, render_panels_as,
};
use crate::stats::MeanInterval;

pub use crate::plot::MAX_SERIES;

/// What an effect is: the value's mean over the baseline's, or minus it.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Effect {
    /// The value's mean over the baseline's (no effect: 1).
    #[default]
    Ratio,
    /// The value's mean minus the baseline's (no effect: 0).
    Difference,
}

impl Effect {
    /// The value of no effect, where the reference line is drawn.
    pub fn none(self) -> f64 {
        match self {
            Effect::Ratio => 1.0,
            Effect::Difference => 0.0,
        }
    }

    /// Its name, as figures and the command line write it.
    pub fn name(self) -> &'static str {
        match self {
            Effect::Ratio => "ratio",
            Effect::Difference => "difference",
        }
    }
}

crate::base::display_by_name!(Effect);

/// A figure of a sweep directory, and the numbers it draws (`plot --data`).
/// What `rgoal plot` draws of a sweep: only the rows that match every filter, in one chart or in a
/// panel per value of the facet key.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlotOptions {
    /// (key, value as written in the CSV columns).
    pub filters: Vec<(String, String)>,
    /// A panel per value of this key, on shared axes.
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
    /// The value of `by` the others are compared with (default: the first in numeric order).
    pub baseline: Option<String>,
    /// The effect's form: a ratio or a difference.
    pub effect: Effect,
    /// Whether generated maps are replicates (what the intervals of pooled maps resample).
    pub maps: MapsAs,
    /// Logarithmic axes.
    pub log_x: bool,
    /// A logarithmic y axis (a logarithmic x axis is `log_x`).
    pub log_y: bool,
    /// The interval of the mean to draw instead of the sweep's (curves are recomputed from `runs.csv`).
    pub interval: Option<MeanInterval>,
    /// Under learning curves over layouts, each layout's own curve, thin (the layout key, `map_seed`).
    pub units: Option<String>,
    /// The x axis of kind final and effect: by default categorical where its values are not evenly
    /// spaced (each value a tick, evenly apart), else linear; `log_x` is [`XScale::Log`].
    pub x_scale: Option<XScale>,
    /// The key whose value gives a series its colour (the same value, the same colour, in every panel).
    pub hue: Option<String>,
    /// The key whose value gives a series its dash pattern.
    pub style: Option<String>,
    /// A row of panels per value of this key (with `col`, a grid).
    pub row: Option<String>,
    /// A column of panels per value of this key.
    pub col: Option<String>,
}

/// The panels of a figure: one per value of `--facet` (laid out in rows of up to three), or a grid of a
/// row per value of `--row` and a column per value of `--col`.
pub(crate) struct Facets {
    /// The keys, row's before col's.
    pub(crate) keys: Vec<String>,
    /// The grid's columns, where `--row` or `--col` lays it out.
    pub(crate) columns: Option<usize>,
}

/// One panel: its title and the (key, value) its runs hold.
pub(crate) type FacetPanel = (String, Vec<(String, String)>);

impl Facets {
    /// The panels `opts` asks for (none for one chart); `--facet` beside `--row` or `--col` is refused.
    pub(crate) fn of(opts: &PlotOptions) -> Result<Facets, ConfigError> {
        if opts.facet.is_some() && (opts.row.is_some() || opts.col.is_some()) {
            return Err(ConfigError::option(
                "facet",
                "is a one-key row of panels: give it, or row and col, not both",
            ));
        }
        if opts.row.is_some() && opts.row == opts.col {
            return Err(ConfigError::option("col", "is the key of row: give another key"));
        }
        let keys: Vec<String> = [&opts.facet, &opts.row, &opts.col]
            .into_iter()
            .flatten()
            .cloned()
            .collect();
        Ok(Facets { keys, columns: None })
    }

    /// Whether there is more than one chart.
    pub(crate) fn any(&self) -> bool {
        !self.keys.is_empty()
    }

    /// The panels of `rows`: every combination of the keys' values (each in numeric order, the row key
    /// slowest), titled `key = value, ...`, and the grid's columns. A combination with no row is refused:
    /// a grid cell would be empty.
    pub(crate) fn panels<T>(
        &mut self,
        rows: &[T],
        params: impl Fn(&T) -> &ParamColumns,
        opts: &PlotOptions,
    ) -> Result<Vec<FacetPanel>, ConfigError> {
        let values: Vec<Vec<String>> = self
            .keys
            .iter()
            .map(|k| {
                crate::analysis::select::numeric_order(crate::analysis::select::distinct(
                    rows.iter().filter_map(|r| params(r).get(k)),
                ))
            })
            .collect();
        let mut panels: Vec<FacetPanel> = vec![(String::new(), Vec::new())];
        for (k, vs) in self.keys.iter().zip(&values) {
            panels = panels
                .into_iter()
                .flat_map(|(_, kv)| {
                    vs.iter().map(move |v| {
                        let mut kv = kv.clone();
                        kv.push((k.clone(), v.clone()));
                        let title = kv
                            .iter()
                            .map(|(k, v)| format!("{k} = {v}"))
                            .collect::<Vec<_>>()
                            .join(", ");
                        (title, kv)
                    })
                })
                .collect();
        }
        if opts.row.is_some() || opts.col.is_some() {
            for (title, kv) in &panels {
                if !rows
                    .iter()
                    .any(|r| kv.iter().all(|(k, v)| params(r).get(k) == Some(v.as_str())))
                {
                    return Err(ConfigError::option(
                        "filter",
                        format!(
                            "no run has {title}: a cell of the grid would be empty; filter the rows or columns to values that ran together"
                        ),
                    ));
                }
            }
            self.columns = Some(match (&opts.row, &opts.col) {
                (Some(_), None) => 1,
                _ => values.last().map_or(1, Vec::len),
            });
        }
        Ok(panels)
    }
}

/// Ties each series' colour to its value of `hue` and its dash to its value of `style` (each key's values
/// in numeric order; a series' value is the one its numbers hold all along it): the same value looks the
/// same in every panel. A key a series holds several values of is refused by name.
pub(crate) fn tie_styles(plotted: &mut Plotted, hue: Option<&str>, style: Option<&str>) -> Result<(), ConfigError> {
    if hue.is_none() && style.is_none() {
        return Ok(());
    }
    let value_of = |label: &str, key: &str| -> Result<String, ConfigError> {
        let rows: Vec<&Drawn> = plotted.data.iter().filter(|d| d.series == label).collect();
        let first = rows
            .first()
            .and_then(|r| r.keys.iter().find(|(k, _)| k == key))
            .map(|(_, v)| v.clone());
        match first {
            Some(v) if rows.iter().all(|r| r.keys.iter().any(|(k, w)| k == key && *w == v)) => Ok(v),
            _ => Err(ConfigError::option(
                if Some(key) == hue { "hue" } else { "style" },
                format!(
                    "{key} is not one value along each series (it is x, or not a key of these series): give a key that tells the series apart"
                ),
            )),
        }
    };
    let figures: Vec<&mut CurveFigure> = match &mut plotted.figure {
        Figure::Curves(f) => vec![f],
        Figure::Panels(p) => p.panels.iter_mut().collect(),
        Figure::Grid(_) => return Err(ConfigError::option("hue", "a heat map's cells have no lines to colour")),
    };
    let mut values: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    let mut assigned: Vec<(usize, usize, Option<String>, Option<String>)> = Vec::new();
    for (f, fig) in figures.iter().enumerate() {
        for (i, s) in fig.series.iter().enumerate() {
            let h = hue.map(|k| value_of(&s.label, k)).transpose()?;
            let st = style.map(|k| value_of(&s.label, k)).transpose()?;
            for (k, v) in [&h, &st].into_iter().enumerate() {
                if let Some(v) = v
                    && !values[k].contains(v)
                {
                    values[k].push(v.clone());
                }
            }
            assigned.push((f, i, h, st));
        }
    }
    let ordered: Vec<Vec<String>> = values.into_iter().map(crate::analysis::select::numeric_order).collect();
    let mut figures = figures;
    for (f, i, h, st) in assigned {
        let c = match &h {
            Some(v) => ordered[0].iter().position(|x| x == v).unwrap_or(0),
            None => i,
        };
        let d = st
            .as_ref()
            .map_or(0, |v| ordered[1].iter().position(|x| x == v).unwrap_or(0));
        let s = &mut figures[f].series[i];
        s.colour = None;
        s.style = Some(d * crate::plot::PALETTE.len() + c % crate::plot::PALETTE.len());
    }
    Ok(())
}

/// How the x axis of a figure of a parameter (kind final and effect) places its values.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum XScale {
    /// Each value that ran at its own tick, evenly apart, in numeric order: no line suggests values
    /// between them (depth 4 and 100 side by side, not 96 apart).
    Categorical,
    /// Values at their numbers.
    Linear,
    /// Values at their logarithms.
    Log,
}

impl XScale {
    /// Its name, as the command line writes it.
    pub fn name(self) -> &'static str {
        match self {
            XScale::Categorical => "categorical",
            XScale::Linear => "linear",
            XScale::Log => "log",
        }
    }

    /// The scale of values `xs` (sorted, distinct) when none is asked for: linear where they are evenly
    /// spaced (or fewer than 3), else categorical.
    pub fn for_values(xs: &[f64]) -> XScale {
        let gaps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let (lo, hi) = gaps
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), g| (l.min(*g), h.max(*g)));
        match gaps.len() < 2 || hi <= lo * (1.0 + 1e-6) {
            true => XScale::Linear,
            false => XScale::Categorical,
        }
    }
}

crate::base::display_by_name!(XScale);

/// Places the x values of `figs` (panels of one figure, on shared axes) by `scale` (or the one their
/// values call for): categorical moves each value to its rank among all the figures' values, each a
/// tick; linear keeps the ticks at the values while they are few (12), else lets the axis choose; log
/// sets the axis so. The figures' ticks must hold every value with its text.
pub(crate) fn place_x(figs: &mut [&mut CurveFigure], scale: Option<XScale>) {
    let mut values: Vec<(f64, String)> = Vec::new();
    for f in figs.iter() {
        for t in f.x_ticks.iter().flatten() {
            if !values.iter().any(|(x, _)| *x == t.0) {
                values.push(t.clone());
            }
        }
    }
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let xs: Vec<f64> = values.iter().map(|v| v.0).collect();
    match scale.unwrap_or_else(|| XScale::for_values(&xs)) {
        XScale::Categorical => {
            let rank = |x: f64| xs.iter().position(|v| *v == x).map_or(x, |i| i as f64);
            for f in figs.iter_mut() {
                for s in &mut f.series {
                    for p in &mut s.points {
                        p.0 = rank(p.0);
                    }
                }
                f.x_ticks = Some(
                    values
                        .iter()
                        .enumerate()
                        .map(|(i, (_, t))| (i as f64, t.clone()))
                        .collect(),
                );
                f.log_x = false;
            }
        }
        XScale::Linear => {
            for f in figs.iter_mut() {
                if values.len() > 12 {
                    f.x_ticks = None;
                }
            }
        }
        XScale::Log => {
            for f in figs.iter_mut() {
                f.log_x = true;
            }
        }
    }
}

/// What a sweep's figure draws (`rgoal plot --kind`).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Kind {
    /// Learning curves: episodes per step against real steps (`summary.csv`).
    #[default]
    Curves,
    /// Each run's metric (`metrics.csv`) against the parameter `x` of the options: the mean over seeds
    /// and its interval per value, a line per value of the other axes.
    Final,
    /// The mean metric over seeds in a cell per pair of values of `x` and `y`, annotated; a panel per
    /// value of `facet`.
    Heatmap,
    /// The effect of the axis `by` (each value against `baseline`: a ratio or a difference of means) on
    /// the metric against `x`, a line per value of the other axes, with 95% intervals and a line at no
    /// effect.
    Effect,
}

/// A drawn figure and every number it draws (for `--data`).
#[derive(Clone, Debug)]
pub struct Plotted {
    /// The figure.
    pub figure: Figure,
    /// Every number it draws.
    pub data: Vec<Drawn>,
}

/// The figures `rgoal plot` draws.
#[derive(Clone, Debug)]
pub enum Figure {
    /// Learning curves, or any one-panel figure.
    Curves(CurveFigure),
    /// A figure of several panels.
    Panels(PanelFigure),
    /// A grid of values (a heat map).
    Grid(ScoreGridFigure),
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

    /// What the figure shows, in words, for a reader who cannot see it (an SVG's `<desc>`): its title and
    /// note, its axes, and its lines or panels.
    pub fn describe(&self) -> String {
        let lines = |f: &CurveFigure| {
            let labels: Vec<&str> = f.series.iter().map(|s| s.label.as_str()).collect();
            let mut d = format!("{} against {}", f.y_label, f.x_label);
            if !labels.is_empty() {
                d.push_str(&format!(", {} line(s): {}", labels.len(), labels.join(", ")));
            }
            d
        };
        let (title, note, body) = match self {
            Figure::Curves(f) => (&f.title, &f.note, lines(f)),
            Figure::Panels(p) => {
                let panels: Vec<String> = p.panels.iter().map(|f| format!("{}: {}", f.title, lines(f))).collect();
                (
                    &p.title,
                    &p.note,
                    format!("{} panels. {}", p.panels.len(), panels.join(". ")),
                )
            }
            Figure::Grid(g) => (
                &g.title,
                &g.note,
                format!(
                    "a heat map of {} panel(s), {} ({}) across by {} ({}) down",
                    g.panels.len(),
                    g.x_label,
                    g.x_values.join(", "),
                    g.y_label,
                    g.y_values.join(", ")
                ),
            ),
        };
        match note {
            Some(n) => format!("{title} ({n}). {body}."),
            None => format!("{title}. {body}."),
        }
    }
}

/// The learning curves with the log axes `opts` asks for, refused where a value drawn is not positive
/// (a score of 0, the first windows' usually).
pub(crate) fn with_logs(mut plotted: Plotted, opts: &PlotOptions) -> Result<Plotted, StudyError> {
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

/// Refuses a logarithmic axis where a value drawn on it is not positive.
pub(crate) fn check_log(fig: &CurveFigure, opts: &PlotOptions) -> Result<(), ConfigError> {
    let points = || fig.series.iter().flat_map(|s| s.points.iter());
    if opts.log_x && points().any(|p| p.0 <= 0.0) {
        return Err(ConfigError::option(
            "log_x",
            "the x axis has a value at or below 0, which a log axis cannot show",
        ));
    }
    // A ratio's interval may be unbounded (a layout whose mean is 0 has no log ratio): drawn to the axis's
    // edge. Only a value drawn at or below 0 cannot be.
    let ends_count = !(opts.kind == Kind::Effect && opts.effect == Effect::Ratio);
    if opts.log_y
        && (points().any(|p| p.1 <= 0.0 || (ends_count && p.2 <= 0.0)) || fig.references.iter().any(|r| r.0 <= 0.0))
    {
        // What can be at or below 0 depends on what is drawn, and so does the way out.
        let why = match (opts.kind, opts.effect) {
            (Kind::Effect, Effect::Difference) => {
                "a difference can be below 0: draw the effect as a ratio (effect = ratio)"
            }
            (Kind::Curves, _) => {
                "a window in which no episode ended scores 0, and an interval's low end is cut at 0: draw the \
                 curves on a linear axis"
            }
            _ => "a run's metric (or an interval's end) is 0 there: draw it on a linear axis, or filter those runs out",
        };
        return Err(ConfigError::option(
            "log_y",
            format!(
                "a value or an interval's end drawn on the y axis is at or below 0, which a log axis cannot show ({why})"
            ),
        ));
    }
    Ok(())
}

/// Gives every series of `panels` the style of its label, in order of first appearance: the same label
/// looks the same in every panel, so that one legend under the grid names them all.
pub(crate) fn style_by_label(panels: &mut [CurveFigure]) {
    let mut labels: Vec<String> = Vec::new();
    for s in panels.iter_mut().flat_map(|p| p.series.iter_mut()) {
        s.style = Some(match labels.iter().position(|l| *l == s.label) {
            Some(i) => i,
            None => {
                labels.push(s.label.clone());
                labels.len() - 1
            }
        });
    }
}
