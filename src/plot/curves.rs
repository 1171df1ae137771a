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
    /// Whether each point is marked (on a parameter's axis, where the measured values are few).
    pub markers: bool,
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
            markers: false,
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
///
/// The legend goes in the figure's preferred corner, or the first other corner where it covers no
/// data (no point of a mean curve or of a band's edge, no marker); where every corner would, it goes
/// outside the plot area, on its right.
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
    let axes = Axes::of(fig, r);
    let legend = legend_size(fig, z)?;
    let (w, h) = area.dim_in_pixel();
    let corner = {
        // The chart's geometry, from the same chart built on a scratch image of the same size.
        let mut scratch = vec![255u8; (w as usize) * (h as usize) * 3];
        let probe = BitMapBackend::with_buffer(&mut scratch, (w, h)).into_drawing_area();
        let chart = build_chart(&probe, &axes, z, caption)?;
        legend_corner(&chart, fig, &axes, legend)
    };
    match corner {
        Some(position) => {
            let mut chart = build_chart(area, &axes, z, caption)?;
            draw_data(&mut chart, fig, &axes, z)?;
            draw_legend(&mut chart, position, z)
        }
        None => {
            let gap = z.margin.min(16);
            let (left, _) = area.split_horizontally(w.saturating_sub(legend.0 as u32 + gap));
            let mut chart = build_chart(&left, &axes, z, caption)?;
            draw_data(&mut chart, fig, &axes, z)?;
            // Plotters clips its legend to the plot area, so this one is drawn by hand, level with
            // the plot area's top.
            let top = chart.plotting_area().get_base_pixel().1 - area.get_base_pixel().1;
            draw_outside_legend(area, fig, z, (w as i32 - legend.0 - 2, top), legend)
        }
    }
}

/// The axes of a chart: the ranges in drawn units, and how x is scaled and named.
struct Axes {
    x0: f64,
    x1: f64,
    y1: f64,
    /// Real steps are drawn divided by this (1e6 or 1e3); a parameter's value as it is (1).
    scale: f64,
    x_label: String,
    y_label: String,
    /// Whether the measured points are marked (on a parameter's axis).
    markers: bool,
}

impl Axes {
    fn of(fig: &CurveFigure, r: Ranges) -> Axes {
        // Steps in millions, or in thousands for a run shorter than a million steps, so that the ticks
        // read 10, 20, 30 rather than 0.0, 0.0, 0.0.
        let (scale, x_label) = if !fig.x_is_steps {
            (1.0, fig.x_label.clone())
        } else if r.x1 < 1e6 {
            (1e3, fig.x_label.replace("(millions)", "(thousands)"))
        } else {
            (1e6, fig.x_label.clone())
        };
        Axes {
            x0: r.x0 / scale,
            x1: r.x1 / scale,
            y1: r.y1,
            scale,
            x_label,
            y_label: fig.y_label.clone(),
            markers: fig.markers,
        }
    }
}

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

fn build_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    a: &Axes,
    z: Sizes,
    caption: Option<&str>,
) -> Result<Chart<'a, DB>, PlotError>
where
    DB::ErrorType: 'static,
{
    let mut builder = ChartBuilder::on(area);
    if let Some(title) = caption {
        builder.caption(title, (FONT, z.caption).into_font());
    }
    Ok(builder
        .margin(z.margin)
        .x_label_area_size(z.x_area)
        .y_label_area_size(z.y_area)
        .build_cartesian_2d(a.x0..a.x1, 0.0..a.y1)?)
}

/// How series `i` is drawn when it has no colour of its own: the palette's colours first as solid
/// lines, then again dashed, then with short dashes, then dotted, so that up to 32 series differ.
fn line_style(i: usize) -> (RGBColor, Dash) {
    const DASHES: [Dash; 4] = [Dash::Solid, Dash::Long, Dash::Short, Dash::Dotted];
    (colour(i), DASHES[(i / super::PALETTE.len()) % DASHES.len()])
}

/// A line's dash pattern.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Dash {
    Solid,
    Long,
    Short,
    Dotted,
}

impl Dash {
    /// The dash length and the gap in pixels, for a dashed pattern.
    fn pattern(self) -> Option<(u32, u32)> {
        match self {
            Dash::Solid => None,
            Dash::Long => Some((16, 8)),
            Dash::Short => Some((7, 6)),
            Dash::Dotted => Some((3, 5)),
        }
    }
}

/// The bands, the curves (with markers on a parameter's axis) and the reference lines.
fn draw_data<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    fig: &CurveFigure,
    a: &Axes,
    z: Sizes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let scale = a.scale;
    chart
        .configure_mesh()
        .x_desc(&a.x_label)
        .y_desc(&a.y_label)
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

    let style_of = |i: usize, s: &Series| match s.colour {
        Some(c) => (c, Dash::Solid),
        None => line_style(i),
    };
    for (i, s) in fig.series.iter().enumerate() {
        let (c, _) = style_of(i, s);
        let mut band: Vec<(f64, f64)> = s.points.iter().map(|&(x, _, _, hi)| (x / scale, hi)).collect();
        band.extend(s.points.iter().rev().map(|&(x, _, lo, _)| (x / scale, lo)));
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
    }
    for (i, s) in fig.series.iter().enumerate() {
        let (c, dash) = style_of(i, s);
        let points = s.points.iter().map(|&(x, m, _, _)| (x / scale, m));
        let drawn = match dash.pattern() {
            None => chart.draw_series(LineSeries::new(points, c.stroke_width(3)))?,
            Some((size, gap)) => chart.draw_series(DashedLineSeries::new(points, size, gap, c.stroke_width(3)))?,
        };
        drawn.label(&s.label).legend(move |(x, y)| match dash.pattern() {
            None => PathElement::new(vec![(x, y), (x + 40, y)], c.stroke_width(5)).into_dyn(),
            Some((size, gap)) => {
                plotters::element::DashedPathElement::new(vec![(x, y), (x + 40, y)], size, gap, c.stroke_width(5))
                    .into_dyn()
            }
        });
        if a.markers {
            chart.draw_series(
                s.points
                    .iter()
                    .map(|&(x, m, _, _)| Circle::new((x / scale, m), MARKER, c.filled())),
            )?;
        }
    }
    for (k, (best, label)) in fig.references.iter().enumerate() {
        let (style, dash) = reference_style(k);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(a.x0, *best), (a.x1, *best)],
                dash,
                8,
                style,
            ))?
            .label(label)
            .legend(move |(x, y)| {
                plotters::element::DashedPathElement::new(vec![(x, y), (x + 40, y)], dash.min(10), 5, style)
            });
    }
    Ok(())
}

/// The radius of a marker, in pixels.
const MARKER: i32 = 6;

fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    z: Sizes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, z.legend))
        .legend_area_size(legend_area(z))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .margin(legend_margin(z))
        .draw()?;
    Ok(())
}

/// The legend drawn on `area` at `(x, y)` (its top left corner, in `area`'s pixels), looking as
/// plotters draws it inside a chart.
fn draw_outside_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &CurveFigure,
    z: Sizes,
    (x, y): (i32, i32),
    (w, h): (i32, i32),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let m = legend_margin(z) as i32;
    area.draw(&Rectangle::new([(x, y), (x + w, y + h)], WHITE.mix(0.9).filled()))?;
    area.draw(&Rectangle::new([(x, y), (x + w, y + h)], RGBColor(160, 160, 160)))?;
    let row = (f64::from(z.legend) * 1.25).round() as i32;
    let font = (FONT, z.legend).into_font();
    let entries = fig
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (c, dash) = match s.colour {
                Some(c) => (c, Dash::Solid),
                None => line_style(i),
            };
            (s.label.as_str(), c.stroke_width(5), dash.pattern())
        })
        .chain(fig.references.iter().enumerate().map(|(k, (_, label))| {
            let (style, dash) = reference_style(k);
            (label.as_str(), style, Some((dash.min(10), 5)))
        }));
    for (k, (label, style, pattern)) in entries.enumerate() {
        let top = y + m + k as i32 * row;
        let mid = top + z.legend as i32 / 2;
        let line = vec![(x + m, mid), (x + m + 40, mid)];
        match pattern {
            None => area.draw(&PathElement::new(line, style))?,
            Some((size, gap)) => area.draw(&plotters::element::DashedPathElement::new(line, size, gap, style))?,
        }
        area.draw(&Text::new(
            label.to_string(),
            (x + m + legend_area(z) as i32, top),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// The style of reference line `k` and its dash length: the first black with long dashes, the next
/// grey with short ones.
fn reference_style(k: usize) -> (ShapeStyle, u32) {
    if k == 0 {
        (BLACK.stroke_width(2), 14)
    } else {
        (RGBColor(110, 110, 110).stroke_width(2), 5)
    }
}

fn legend_area(z: Sizes) -> u32 {
    z.legend * 2 + 4
}

fn legend_margin(z: Sizes) -> u32 {
    z.margin.min(16)
}

/// The legend's width and height in pixels, as plotters lays it out.
fn legend_size(fig: &CurveFigure, z: Sizes) -> Result<(i32, i32), PlotError> {
    let mut text = plotters::element::MultiLineText::<(i32, i32), String>::new((0, 0), (FONT, z.legend));
    for label in fig
        .series
        .iter()
        .map(|s| &s.label)
        .chain(fig.references.iter().map(|(_, l)| l))
    {
        text.push_line(label.clone());
    }
    let (w, h) = text
        .estimate_dimension()
        .map_err(|e| PlotError(format!("cannot measure the legend: {e:?}")))?;
    let m = legend_margin(z) as i32;
    Ok((w + legend_area(z) as i32 + 2 * m, h + 2 * m))
}

/// The first corner, the figure's preferred one first, where the legend covers no data.
fn legend_corner<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    fig: &CurveFigure,
    a: &Axes,
    (w, h): (i32, i32),
) -> Option<SeriesLabelPosition> {
    use SeriesLabelPosition::*;
    let preferred = if fig.legend_lower_right { LowerRight } else { UpperLeft };
    let area = chart.plotting_area();
    let (x0, y0) = area.get_base_pixel();
    let (aw, ah) = area.dim_in_pixel();
    let (aw, ah) = (aw as i32, ah as i32);
    if w + 10 > aw || h + 10 > ah {
        return None;
    }
    // Every point of the data in pixels: the means and the bands' edges, each segment sampled every
    // 2 pixels.
    let mut points: Vec<(i32, i32)> = Vec::new();
    for s in &fig.series {
        for pick in [
            |p: &(f64, f64, f64, f64)| p.1,
            |p: &(f64, f64, f64, f64)| p.2,
            |p: &(f64, f64, f64, f64)| p.3,
        ] {
            let px: Vec<(i32, i32)> = s
                .points
                .iter()
                .map(|p| chart.backend_coord(&(p.0 / a.scale, pick(p))))
                .collect();
            if let [only] = px.as_slice() {
                points.push(*only);
            }
            for seg in px.windows(2) {
                let (p, q) = (seg[0], seg[1]);
                let n = ((q.0 - p.0).abs().max((q.1 - p.1).abs()) / 2).max(1);
                points.extend((0..=n).map(|k| (p.0 + (q.0 - p.0) * k / n, p.1 + (q.1 - p.1) * k / n)));
            }
        }
    }
    // Line widths and markers reach a few pixels beyond a point.
    let pad = if a.markers { MARKER + 1 } else { 2 };
    [preferred, UpperLeft, UpperRight, LowerRight, LowerLeft]
        .into_iter()
        .find(|pos| {
            let lx = match pos {
                UpperLeft | LowerLeft => 5,
                _ => aw - w - 5,
            };
            let ly = match pos {
                UpperLeft | UpperRight => 5,
                _ => ah - h - 5,
            };
            let (bx0, by0) = (x0 + lx - pad, y0 + ly - pad);
            let (bx1, by1) = (x0 + lx + w + pad, y0 + ly + h + pad);
            !points
                .iter()
                .any(|&(x, y)| x >= bx0 && x <= bx1 && y >= by0 && y <= by1)
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(label: &str, y: f64) -> Series {
        Series {
            label: label.into(),
            points: (0..=10).map(|k| (k as f64 * 1e5, y, y, y)).collect(),
            colour: None,
        }
    }

    /// Where `draw_chart` would put the legend of `fig` on a full-size figure.
    fn corner(fig: &CurveFigure) -> Option<SeriesLabelPosition> {
        super::super::register_fonts();
        let (w, h) = (fig.width, fig.height);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let axes = Axes::of(fig, Ranges::of(std::slice::from_ref(fig)));
        let chart = build_chart(&area, &axes, Sizes::FULL, Some("t")).unwrap();
        legend_corner(&chart, fig, &axes, legend_size(fig, Sizes::FULL).unwrap())
    }

    #[test]
    fn the_legend_moves_off_the_data_and_out_of_the_chart_when_no_corner_is_free() {
        use SeriesLabelPosition::*;
        // Low curves leave the upper left free (a reference line is not data: the legend names it).
        let mut low = CurveFigure::new("t", vec![flat("a", 0.0), flat("b", 0.1)]);
        low.references.push((1.0, "best".into()));
        assert!(matches!(corner(&low), Some(UpperLeft)));
        // A curve along the top moves it to the lower right (the first free corner after the upper ones).
        let top = CurveFigure::new("t", vec![flat("a", 1.0), flat("b", 0.9)]);
        assert!(matches!(corner(&top), Some(LowerRight)));
        // A band over the whole height leaves no corner free: the legend goes outside.
        let mut full = CurveFigure::new(
            "t",
            vec![flat("a", 0.5), flat("b", 0.5), flat("c", 0.5), flat("d", 0.5)],
        );
        full.series[0].points = (0..=10).map(|k| (k as f64 * 1e5, 0.5, 0.05, 1.0)).collect();
        assert!(corner(&full).is_none());
        render_curves(&full).unwrap();
    }

    #[test]
    fn thirty_two_series_each_have_a_style_of_their_own() {
        let styles: Vec<(RGBColor, Dash)> = (0..32).map(line_style).collect();
        for (i, a) in styles.iter().enumerate() {
            assert!(
                !styles[..i].contains(a),
                "series {i} repeats the style of an earlier one"
            );
        }
    }
}
