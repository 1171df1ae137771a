//! Learning-curve figures as data: one line per setting (the mean over seeds) with its shaded 95% band,
//! and dashed lines for the best scores possible; the axes' ranges and the type sizes they are drawn
//! with. `super::chart` draws them.

use plotters::prelude::*;

use super::Colour;

/// One setting's curve: (step, mean, ci_low, ci_high) per window.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend label.
    pub label: String,
    /// (x, mean, interval low, interval high), in order of x.
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Its colour, when it must be the same in every panel of a figure; else its place in the palette.
    pub colour: Option<Colour>,
    /// Its style (colour and dash, one of 32), when it must be the same in every panel of a grid (a
    /// series of one label); else its place among the chart's series.
    pub style: Option<usize>,
}

impl Series {
    /// How the series is drawn as the chart's `i`-th: its colour, else its style, else the `i`-th style.
    pub(crate) fn style_at(&self, i: usize) -> (RGBColor, super::style::Dash) {
        match (self.colour, self.style) {
            (Some(c), _) => (c.into(), super::style::Dash::Solid),
            (None, Some(k)) => super::style::line_style(k),
            (None, None) => super::style::line_style(i),
        }
    }
}

/// A learning-curve figure.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveFigure {
    /// The figure's title.
    pub title: String,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Thin lines beneath the series, each (the index of its series, its points): the units a series
    /// pools (each layout under a curve over layouts), drawn in its colour, faint, with no band or legend.
    pub units: Vec<(usize, Vec<(f64, f64)>)>,
    /// Dashed horizontal reference lines and their legend labels (the best scores possible).
    pub references: Vec<(f64, String)>,
    /// A line under the title, in smaller grey type: a caveat about the figure.
    pub note: Option<String>,
    /// Whether x is a count of real steps (drawn in millions, or thousands for short runs); otherwise
    /// it is drawn as it is (a parameter's value).
    pub x_is_steps: bool,
    /// Whether each point is marked (on a parameter's axis, where the measured values are few).
    pub markers: bool,
    /// Put the legend in the lower right corner instead of the upper left.
    pub legend_lower_right: bool,
    /// Whether the y axis starts at 0 (scores, counts); otherwise it spans the data and the reference
    /// lines (an effect, which may be negative or lie around 1).
    pub y_from_zero: bool,
    /// Ticks of the x axis at these positions with these labels (a parameter's values), instead of
    /// evenly spaced ones.
    pub x_ticks: Option<Vec<(f64, String)>>,
    /// Logarithmic axes (every value drawn on them must be positive).
    pub log_x: bool,
    /// A logarithmic y axis.
    pub log_y: bool,
    /// Whether the chart draws its own legend; a panel of a grid does not (the grid draws one for all,
    /// and each reference line is labelled where it is drawn).
    pub legend: bool,
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
}

impl CurveFigure {
    /// A figure of `series` titled `title`, at the default size and with default axes.
    pub fn new(title: impl Into<String>, series: Vec<Series>) -> CurveFigure {
        CurveFigure {
            title: title.into(),
            x_label: "real steps (millions)".into(),
            y_label: "episodes per step (mean over seeds, 95% CI)".into(),
            series,
            units: Vec::new(),
            references: Vec::new(),
            note: None,
            x_is_steps: true,
            markers: false,
            legend_lower_right: false,
            y_from_zero: true,
            x_ticks: None,
            log_x: false,
            log_y: false,
            legend: true,
            width: 1600,
            height: 1000,
        }
    }
}

/// The axes' ranges of one or more figures drawn with shared axes, in the data's units: x in real steps
/// (or a parameter's value), y from 0 unless the figures say otherwise.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Ranges {
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) y0: f64,
    pub(crate) y1: f64,
}

impl Ranges {
    pub(crate) fn of(figs: &[CurveFigure]) -> Ranges {
        let log_x = figs.iter().any(|f| f.log_x);
        let log_y = figs.iter().any(|f| f.log_y);
        let from_zero = figs.iter().all(|f| f.y_from_zero) && !log_y;
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut lo, mut y1) = (f64::INFINITY, if from_zero { 0.0f64 } else { f64::NEG_INFINITY });
        let usable = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
        for fig in figs {
            for &(x, m, l, hi) in fig.series.iter().flat_map(|s| s.points.iter()) {
                if usable(x, log_x) {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                }
                for v in [m, l, hi] {
                    if usable(v, log_y) {
                        lo = lo.min(v);
                        y1 = y1.max(v);
                    }
                }
            }
            for (best, _) in &fig.references {
                if usable(*best, log_y) {
                    lo = lo.min(*best);
                    y1 = y1.max(*best);
                }
            }
            for (x, _) in fig.x_ticks.iter().flatten() {
                if usable(*x, log_x) {
                    x0 = x0.min(*x);
                    x1 = x1.max(*x);
                }
            }
        }
        if !x0.is_finite() {
            (x0, x1) = if log_x { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if !from_zero {
            return Ranges::spanning(x0, x1, lo, y1, log_x, log_y);
        }
        // Curves of steps start at step 0 unless the figure shows only a later part of the runs; a
        // parameter's axis spans its values.
        let steps = figs.iter().all(|f| f.x_is_steps) && !log_x;
        let x0 = if steps && x0 <= (x1 - x0) * 0.05 + 1.0 { 0.0 } else { x0 };
        let (x0, x1) = match (x1 > x0, log_x) {
            (true, _) => (x0, x1),
            (false, true) => (x0 / 2.0, x1 * 2.0),
            (false, false) => (x0 - 0.5, x1 + 0.5),
        };
        let y1 = if y1 > 0.0 { y1 * 1.1 } else { 1.0 };
        Ranges { x0, x1, y0: 0.0, y1 }
    }

    /// Ranges that span the data with a margin of 5% (in log units on a log axis).
    fn spanning(x0: f64, x1: f64, y0: f64, y1: f64, log_x: bool, log_y: bool) -> Ranges {
        let pad = |a: f64, b: f64, log: bool| -> (f64, f64) {
            let (a, b) = if a.is_finite() {
                (a, b)
            } else if log {
                (1.0, 10.0)
            } else {
                (0.0, 1.0)
            };
            if log {
                let (la, lb) = (a.log10(), b.log10());
                let m = if lb > la { (lb - la) * 0.05 } else { 0.25 };
                (10f64.powf(la - m), 10f64.powf(lb + m))
            } else {
                let m = if b > a { (b - a) * 0.05 } else { a.abs().max(1e-9) * 0.1 };
                (a - m, b + m)
            }
        };
        let (x0, x1) = pad(x0, x1, log_x);
        let (y0, y1) = pad(y0, y1, log_y);
        Ranges { x0, x1, y0, y1 }
    }
}

/// Type sizes, a whole figure's or a panel's.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Sizes {
    pub(crate) caption: u32,
    pub(crate) axis: u32,
    pub(crate) labels: u32,
    pub(crate) legend: u32,
    pub(crate) margin: u32,
    pub(crate) x_area: u32,
    pub(crate) y_area: u32,
}

impl Sizes {
    pub(crate) const FULL: Sizes = Sizes {
        caption: 40,
        axis: 28,
        labels: 24,
        legend: 26,
        margin: 30,
        x_area: 80,
        y_area: 120,
    };
    pub(crate) const PANEL: Sizes = Sizes {
        caption: 28,
        axis: 22,
        labels: 19,
        legend: 19,
        margin: 14,
        x_area: 60,
        y_area: 95,
    };
}

/// The axes of a chart: the ranges in drawn units, and how x and y are scaled and named.
pub(crate) struct Axes {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
    /// Real steps are drawn divided by this (1e6 or 1e3); a parameter's value as it is (1).
    pub scale: f64,
    /// y is drawn divided by this: 1 for scores, 1e3 or 1e6 for counts of steps.
    pub y_scale: f64,
    /// Whether x and y are drawn as their base-10 logarithms (and labelled with their values).
    pub log_x: bool,
    pub log_y: bool,
    pub x_label: String,
    pub y_label: String,
    /// Whether the measured points are marked (on a parameter's axis).
    pub markers: bool,
    /// The type size of the axes' descriptions.
    pub y_desc_size: u32,
}

impl Axes {
    pub(crate) fn of(fig: &CurveFigure, r: Ranges) -> Axes {
        // Steps in millions, or in thousands for a run shorter than a million steps, so that the ticks
        // read 10, 20, 30 rather than 0.0, 0.0, 0.0.
        let (scale, x_label) = if fig.log_x {
            (1.0, fig.x_label.replace(" (millions)", ""))
        } else if !fig.x_is_steps {
            (1.0, fig.x_label.clone())
        } else if r.x1 < 1e6 {
            (1e3, fig.x_label.replace("(millions)", "(thousands)"))
        } else {
            (1e6, fig.x_label.clone())
        };
        // Large values (steps) in millions or thousands, named in the label, so that ticks stay short.
        let (y_scale, y_label) = match r.y1 {
            _ if fig.log_y => (1.0, fig.y_label.clone()),
            y if y >= 1e6 => (1e6, unit(&fig.y_label, "millions")),
            y if y >= 1e4 => (1e3, unit(&fig.y_label, "thousands")),
            _ => (1.0, fig.y_label.clone()),
        };
        let mut a = Axes {
            x0: 0.0,
            x1: 0.0,
            y0: 0.0,
            y1: 0.0,
            scale,
            y_scale,
            log_x: fig.log_x,
            log_y: fig.log_y,
            x_label,
            y_label,
            markers: fig.markers,
            y_desc_size: 28,
        };
        (a.x0, a.x1, a.y0, a.y1) = (a.tx(r.x0), a.tx(r.x1), a.ty(r.y0), a.ty(r.y1));
        // A range that is not finite (the log of 0) would send plotters' tick search spinning: never.
        if !(a.x0.is_finite() && a.x1.is_finite() && a.x0 < a.x1) {
            (a.x0, a.x1) = (0.0, 1.0);
        }
        if !(a.y0.is_finite() && a.y1.is_finite() && a.y0 < a.y1) {
            (a.y0, a.y1) = (0.0, 1.0);
        }
        a
    }

    /// An x value of the data in drawn units.
    pub(crate) fn tx(&self, x: f64) -> f64 {
        if self.log_x { x.log10() } else { x / self.scale }
    }

    /// A y value of the data in drawn units.
    pub(crate) fn ty(&self, y: f64) -> f64 {
        if self.log_y { y.log10() } else { y / self.y_scale }
    }
}

/// An axis label with its unit: "steps (95% t-interval)" and "millions" give "steps, millions (95%
/// t-interval)".
fn unit(label: &str, unit: &str) -> String {
    match label.find(" (") {
        Some(i) => format!("{}, {unit}{}", &label[..i], &label[i..]),
        None => format!("{label}, {unit}"),
    }
}

/// A chart of learning curves: real numbers on both axes.
pub(crate) type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// The radius of a marker, in pixels.
pub(crate) const MARKER: i32 = 6;
