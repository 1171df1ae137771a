//! What `rgoal plot` makes: a figure of one of three kinds and the numbers it draws, and the log axes'
//! checks that every kind of curve figure shares.

use super::StudyError;
use super::compare::MapsAs;
use super::drawn::Drawn;
use super::effect::Effect;
use super::metric::Metric;
use crate::base::ConfigError;
use crate::plot::{
    CurveFigure, Format, PanelFigure, PlotError, ScoreGridFigure, render_curves_as, render_grid, render_panels_as,
};
use crate::stats::MeanInterval;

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
    if opts.log_y && (points().any(|p| p.1 <= 0.0 || p.2 <= 0.0) || fig.references.iter().any(|r| r.0 <= 0.0)) {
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
