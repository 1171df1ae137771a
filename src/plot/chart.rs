//! Drawing learning-curve figures on any backend: the chart's axes, its bands and curves, its reference
//! lines and its legend (placed by `super::legend`).

use plotters::prelude::*;

use super::curves::{Axes, Chart, CurveFigure, MARKER, Ranges, Series, Sizes};
use super::format::{Draw, Format, fitted, human, render, wrapped};
use super::legend::{draw_legend, draw_outside_legend, legend_corner, legend_size};
use super::style::reference_style;
use super::{FONT, PlotError};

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
            let size = fitted(root, &fig.title, 40);
            let mut area = root.margin(16, 0, 0, 0).titled(&fig.title, (FONT, size).into_font())?;
            let grey = (FONT, 26).into_font().color(&RGBColor(90, 90, 90));
            for line in wrapped(root, note, 26) {
                area = area.titled(&line, grey.clone())?;
            }
            draw_chart(&area, fig, ranges, Sizes::FULL, None)
        }
        None => draw_chart(root, fig, ranges, Sizes::FULL, Some(&fig.title)),
    }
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
    let mut axes = Axes::of(fig, r);
    // The y axis's description runs along the plot area's height: smaller type where it is longer.
    let (_, h) = area.dim_in_pixel();
    let along = h.saturating_sub(z.x_area + 2 * z.margin + z.caption * 2);
    axes.y_desc_size = (z.axis * 3 / 5..=z.axis)
        .rev()
        .find(|&s| {
            area.estimate_text_size(&axes.y_label, &TextStyle::from((FONT, s).into_font()))
                .is_ok_and(|(w, _)| w <= along)
        })
        .unwrap_or(z.axis * 3 / 5);
    if !fig.legend {
        let mut chart = build_chart(area, &axes, z, caption)?;
        draw_data(&mut chart, fig, &axes, z)?;
        draw_ticks(area, &chart, fig, &axes, z)?;
        return label_references(area, &chart, fig, &axes, z);
    }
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
            draw_ticks(area, &chart, fig, &axes, z)?;
            draw_legend(&mut chart, position, z)
        }
        None => {
            let gap = z.margin.min(16);
            let (left, _) = area.split_horizontally(w.saturating_sub(legend.0 as u32 + gap));
            let mut chart = build_chart(&left, &axes, z, caption)?;
            draw_data(&mut chart, fig, &axes, z)?;
            draw_ticks(&left, &chart, fig, &axes, z)?;
            // Plotters clips its legend to the plot area, so this one is drawn by hand, level with
            // the plot area's top.
            let top = chart.plotting_area().get_base_pixel().1 - area.get_base_pixel().1;
            draw_outside_legend(area, fig, z, (w as i32 - legend.0 - 2, top), legend)
        }
    }
}

/// Each reference line's label written on the line, at the plot area's right end (a panel without a
/// legend of its own).
fn label_references<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart<'a, DB>,
    fig: &CurveFigure,
    a: &Axes,
    z: Sizes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    let style = (FONT, z.labels)
        .into_font()
        .color(&RGBColor(60, 60, 60))
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Right,
            plotters::style::text_anchor::VPos::Bottom,
        ));
    for (value, label) in &fig.references {
        let (px, py) = chart.backend_coord(&(a.x1, a.ty(*value)));
        area.draw(&Text::new(label.clone(), (px - bx - 6, py - by - 4), style.clone()))?;
    }
    Ok(())
}

/// A log axis's labelled values between 10^lo and 10^hi: 1, 2 and 5 times the powers of ten, or, where
/// that labels fewer than four values (an axis of less than a decade or two, as a ratio's often is),
/// 1, 1.5, 2, 3, 4, 6 and 8 times them, so that the axis can be read without counting minor ticks.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let within = |ms: &[f64]| -> Vec<f64> {
        (lo.floor() as i32..=hi.ceil() as i32)
            .flat_map(|e| ms.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| (lo..=hi).contains(&v.log10()))
            .collect()
    };
    let sparse = within(&[1.0, 2.0, 5.0]);
    if sparse.len() >= 4 {
        sparse
    } else {
        within(&[1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0])
    }
}

/// The x axis's ticks at given values (a parameter's), with their labels, under the plot area.
fn draw_ticks<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart<'a, DB>,
    fig: &CurveFigure,
    a: &Axes,
    z: Sizes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    if a.log_y {
        let style = TextStyle::from((FONT, z.labels).into_font()).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Right,
            plotters::style::text_anchor::VPos::Center,
        ));
        for v in log_ticks(a.y0, a.y1) {
            let (px, py) = chart.backend_coord(&(a.x0, v.log10()));
            let (px, py) = (px - bx, py - by);
            area.draw(&PathElement::new(vec![(px - 6, py), (px, py)], BLACK.stroke_width(1)))?;
            area.draw(&Text::new(human(v), (px - 10, py), style.clone()))?;
        }
    }
    // A log x axis without given ticks: as the y axis's.
    let decades: Vec<(f64, String)>;
    let ticks = match (&fig.x_ticks, a.log_x) {
        (Some(t), _) => t,
        (None, true) => {
            decades = log_ticks(a.x0, a.x1).into_iter().map(|v| (v, human(v))).collect();
            &decades
        }
        (None, false) => return Ok(()),
    };
    let style = TextStyle::from((FONT, z.labels).into_font()).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    ));
    for (x, label) in ticks {
        let (px, py) = chart.backend_coord(&(a.tx(*x), a.y0));
        let (px, py) = (px - bx, py - by);
        area.draw(&PathElement::new(vec![(px, py), (px, py + 6)], BLACK.stroke_width(1)))?;
        area.draw(&Text::new(label.clone(), (px, py + 10), style.clone()))?;
    }
    Ok(())
}

pub(crate) fn build_chart<'a, DB: DrawingBackend>(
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
        builder.caption(title, (FONT, fitted(area, title, z.caption)).into_font());
    }
    Ok(builder
        .margin(z.margin)
        .x_label_area_size(z.x_area)
        .y_label_area_size(z.y_area)
        .build_cartesian_2d(a.x0..a.x1, a.y0..a.y1)?)
}

/// The axes, their labels and the grid: the mesh's, except on an axis whose ticks `draw_ticks` draws
/// (log, or at given values), whose grid lines are drawn at its own ticks.
fn draw_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    fig: &CurveFigure,
    a: &Axes,
    z: Sizes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (scale, y_top) = (a.scale, a.y1);
    let (log_x, log_y) = (a.log_x, a.log_y);
    let no_label = |_: &f64| String::new();
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&a.x_label)
        .y_desc(&a.y_label)
        .axis_desc_style((FONT, a.y_desc_size))
        .label_style((FONT, z.labels))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210));
    let x_format = |x: &f64| {
        if log_x {
            human(10f64.powf(*x))
        } else if scale == 1e6 {
            format!("{x:.1}")
        } else if scale == 1e3 {
            format!("{x:.0}")
        } else {
            human(*x)
        }
    };
    let y_format = |y: &f64| match y_top {
        _ if log_y => human(10f64.powf(*y)),
        t if t >= 100.0 => format!("{y:.0}"),
        t if t >= 10.0 => format!("{y:.1}"),
        t if t >= 1.5 => format!("{y:.2}"),
        _ => format!("{y:.3}"),
    };
    // A log axis's ticks are drawn by `draw_ticks` at 1, 2 and 5 times the powers of ten.
    match log_y {
        true => mesh.y_label_formatter(&no_label),
        false => mesh.y_label_formatter(&y_format),
    };
    // Ticks at given values are drawn by `draw_ticks`: the mesh draws no x labels then.
    match (&fig.x_ticks, log_x) {
        (None, false) => mesh.x_label_formatter(&x_format),
        _ => mesh.x_label_formatter(&no_label),
    };
    // An axis whose ticks `draw_ticks` draws has neither the mesh's tick marks nor its grid lines, which
    // sit at evenly spaced values of the transformed axis (between 1 and 1.5, or halfway from 1 to 4 on
    // a categorical axis) and would read as ticks that name no value; its grid lines are drawn here at
    // its own ticks.
    let (own_x, own_y) = (fig.x_ticks.is_some() || log_x, log_y);
    if own_x {
        mesh.disable_x_mesh().x_labels(0);
    }
    if own_y {
        mesh.disable_y_mesh().y_labels(0);
    }
    mesh.draw()?;
    let grid = RGBColor(210, 210, 210).stroke_width(1);
    if own_y {
        for v in log_ticks(a.y0, a.y1) {
            chart.draw_series(LineSeries::new([(a.x0, v.log10()), (a.x1, v.log10())], grid))?;
        }
    }
    if own_x {
        let xs: Vec<f64> = match &fig.x_ticks {
            Some(t) => t.iter().map(|(x, _)| a.tx(*x)).collect(),
            None => log_ticks(a.x0, a.x1).into_iter().map(f64::log10).collect(),
        };
        for x in xs {
            chart.draw_series(LineSeries::new([(x, a.y0), (x, a.y1)], grid))?;
        }
    }
    Ok(())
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
    draw_mesh(chart, fig, a, z)?;
    let style_of = |i: usize, s: &Series| s.style_at(i);
    // Each unit's own line (a layout under its curve over layouts), thin and faint, beneath everything.
    for (parent, points) in &fig.units {
        let Some(s) = fig.series.get(*parent) else {
            continue;
        };
        let (c, _) = style_of(*parent, s);
        let points = points.iter().map(|&(x, y)| (a.tx(x), a.ty(y)));
        chart.draw_series(LineSeries::new(points, c.mix(0.45).stroke_width(1)))?;
    }
    // An interval's end that is unbounded, or at or below 0 on a log axis (a ratio over layouts one of
    // which has a mean of 0), is drawn to the axis's edge.
    let edge = |v: f64| {
        let t = a.ty(v);
        match t.is_nan() {
            true => a.y0,
            false => t.clamp(a.y0, a.y1),
        }
    };
    for (i, s) in fig.series.iter().enumerate() {
        let (c, _) = style_of(i, s);
        let mut band: Vec<(f64, f64)> = s.points.iter().map(|&(x, _, _, hi)| (a.tx(x), edge(hi))).collect();
        band.extend(s.points.iter().rev().map(|&(x, _, lo, _)| (a.tx(x), edge(lo))));
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
    }
    for (i, s) in fig.series.iter().enumerate() {
        let (c, dash) = style_of(i, s);
        let points = s.points.iter().map(|&(x, m, _, _)| (a.tx(x), a.ty(m)));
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
                    .map(|&(x, m, _, _)| Circle::new((a.tx(x), a.ty(m)), MARKER, c.filled())),
            )?;
        }
    }
    for (k, (best, label)) in fig.references.iter().enumerate() {
        let (style, dash) = reference_style(k);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(a.x0, a.ty(*best)), (a.x1, a.ty(*best))],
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

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(lo: f64, hi: f64) -> Vec<String> {
        log_ticks(lo.log10(), hi.log10()).into_iter().map(human).collect()
    }

    #[test]
    fn a_log_axis_of_a_ratio_is_labelled_densely_enough_to_read() {
        // The exploration study's effect axis, 0.55 to 4.3: 1, 2 and 5 would label only 1 and 2.
        assert_eq!(labels(0.55, 4.3), ["0.6", "0.8", "1", "1.5", "2", "3", "4"]);
    }

    #[test]
    fn a_log_axis_of_decades_keeps_one_two_five() {
        assert_eq!(
            labels(0.001, 0.2),
            ["0.001", "0.002", "0.005", "0.01", "0.02", "0.05", "0.1", "0.2"]
        );
    }
}
