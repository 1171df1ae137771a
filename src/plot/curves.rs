//! Learning curves: x = real steps, y = episodes per step, one line per setting (the mean over seeds)
//! with its shaded 95% band, and a dashed line for the best score possible.

use plotters::prelude::*;

use super::format::{Draw, Format, render};
use super::{FONT, PlotError, colour};

/// One setting's curve: (step, mean, ci_low, ci_high) per window.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Its colour, when it must be the same in every panel of a figure; else its place in the palette.
    pub colour: Option<RGBColor>,
}

/// A learning-curve figure.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Dashed horizontal reference lines and their legend labels (the best scores possible).
    pub references: Vec<(f64, String)>,
    /// A line under the title, in smaller grey type: a caveat about the figure.
    pub note: Option<String>,
    /// Whether x is a count of real steps (drawn in millions, or thousands for short runs); otherwise
    /// it is drawn as it is (a parameter's value).
    pub x_is_steps: bool,
    /// Put the legend in the lower right corner instead of the upper left.
    pub legend_lower_right: bool,
    pub width: u32,
    pub height: u32,
}

impl CurveFigure {
    pub fn new(title: impl Into<String>, series: Vec<Series>) -> CurveFigure {
        CurveFigure {
            title: title.into(),
            x_label: "real steps (millions)".into(),
            y_label: "episodes per step (mean over seeds, 95% CI)".into(),
            series,
            references: Vec::new(),
            note: None,
            x_is_steps: true,
            legend_lower_right: false,
            width: 1600,
            height: 1000,
        }
    }
}

/// Draws a learning-curve figure as PNG bytes.
pub fn render_curves(fig: &CurveFigure) -> Result<Vec<u8>, PlotError> {
    render_curves_as(fig, Format::Png)
}

/// Draws a learning-curve figure as the bytes of a PNG or an SVG file.
pub fn render_curves_as(fig: &CurveFigure, format: Format) -> Result<Vec<u8>, PlotError> {
    render(fig, format)
}

impl Draw for CurveFigure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw_figure(root, self)
    }
}

/// The whole figure on `root`: the title (with the note under it, if any) and the chart.
fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &CurveFigure,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let ranges = Ranges::of(std::slice::from_ref(fig));
    // With a note, the title and the note are drawn above the chart; without, the title is the chart's
    // caption.
    match &fig.note {
        Some(note) => {
            let below_title = root.margin(16, 0, 0, 0).titled(&fig.title, (FONT, 40).into_font())?;
            let grey = (FONT, 26).into_font().color(&RGBColor(90, 90, 90));
            draw_chart(&below_title.titled(note, grey)?, fig, ranges, Sizes::FULL, None)
        }
        None => draw_chart(root, fig, ranges, Sizes::FULL, Some(&fig.title)),
    }
}

/// The axes' ranges of one or more figures drawn with shared axes: x in real steps, y from 0.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Ranges {
    x0: f64,
    x1: f64,
    y1: f64,
}

impl Ranges {
    pub(crate) fn of(figs: &[CurveFigure]) -> Ranges {
        let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for fig in figs {
            for &(x, m, _, hi) in fig.series.iter().flat_map(|s| s.points.iter()) {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y1 = y1.max(hi).max(m);
            }
            for (best, _) in &fig.references {
                y1 = y1.max(*best);
            }
        }
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        // Curves of steps start at step 0 unless the figure shows only a later part of the runs; a
        // parameter's axis spans its values.
        let steps = figs.iter().all(|f| f.x_is_steps);
        let x0 = if steps && x0 <= (x1 - x0) * 0.05 + 1.0 { 0.0 } else { x0 };
        let (x0, x1) = if x1 > x0 { (x0, x1) } else { (x0 - 0.5, x1 + 0.5) };
        let y1 = if y1 > 0.0 { y1 * 1.1 } else { 1.0 };
        Ranges { x0, x1, y1 }
    }
}

/// Type sizes, a whole figure's or a panel's.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Sizes {
    caption: u32,
    axis: u32,
    labels: u32,
    legend: u32,
    margin: u32,
    x_area: u32,
    y_area: u32,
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

/// Draws `fig`'s chart (bands, curves, reference lines, legend) on `area` with the given ranges.
pub(crate) fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &CurveFigure,
    r: Ranges,
    z: Sizes,
    caption: Option<&str>,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    // Steps in millions, or in thousands for a run shorter than a million steps, so that the ticks
    // read 10, 20, 30 rather than 0.0, 0.0, 0.0.
    let (scale, x_label) = if !fig.x_is_steps {
        (1.0, fig.x_label.clone())
    } else if r.x1 < 1e6 {
        (1e3, fig.x_label.replace("(millions)", "(thousands)"))
    } else {
        (1e6, fig.x_label.clone())
    };
    let (x0, x1, y1) = (r.x0 / scale, r.x1 / scale, r.y1);
    let mut builder = ChartBuilder::on(area);
    if let Some(title) = caption {
        builder.caption(title, (FONT, z.caption).into_font());
    }
    let mut chart = builder
        .margin(z.margin)
        .x_label_area_size(z.x_area)
        .y_label_area_size(z.y_area)
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&x_label)
        .y_desc(&fig.y_label)
        .axis_desc_style((FONT, z.axis))
        .label_style((FONT, z.labels))
        .x_label_formatter(&|x| {
            if scale == 1e6 {
                format!("{x:.1}")
            } else if scale == 1e3 {
                format!("{x:.0}")
            } else {
                format!("{x}")
            }
        })
        .y_label_formatter(&|y| format!("{y:.3}"))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()?;

    for (i, s) in fig.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| colour(i));
        let mut band: Vec<(f64, f64)> = s.points.iter().map(|&(x, _, _, hi)| (x / scale, hi)).collect();
        band.extend(s.points.iter().rev().map(|&(x, _, lo, _)| (x / scale, lo)));
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
    }
    for (i, s) in fig.series.iter().enumerate() {
        let c = s.colour.unwrap_or_else(|| colour(i));
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|&(x, m, _, _)| (x / scale, m)),
                c.stroke_width(3),
            ))?
            .label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 40, y)], c.stroke_width(5)));
        // On a parameter's axis the measured values are few: mark them.
        if !fig.x_is_steps {
            chart.draw_series(
                s.points
                    .iter()
                    .map(|&(x, m, _, _)| Circle::new((x / scale, m), 6, c.filled())),
            )?;
        }
    }
    for (k, (best, label)) in fig.references.iter().enumerate() {
        // The first line black with long dashes, the next grey with short ones.
        let (style, dash) = if k == 0 {
            (BLACK.stroke_width(2), 14)
        } else {
            (RGBColor(110, 110, 110).stroke_width(2), 5)
        };
        chart
            .draw_series(DashedLineSeries::new(vec![(x0, *best), (x1, *best)], dash, 8, style))?
            .label(label)
            .legend(move |(x, y)| {
                plotters::element::DashedPathElement::new(vec![(x, y), (x + 40, y)], dash.min(10), 5, style)
            });
    }
    chart
        .configure_series_labels()
        .position(if fig.legend_lower_right {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperLeft
        })
        .label_font((FONT, z.legend))
        .legend_area_size(z.legend * 2 + 4)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .margin(z.margin.min(16))
        .draw()?;
    Ok(())
}
