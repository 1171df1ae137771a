//! Grids of values over two parameters (heat maps of a score): one annotated cell per pair of values,
//! coloured on a linear viridis scale from the smallest value to the largest of every panel, so that
//! panels side by side compare by colour.

use plotters::coord::ranged1d::{IntoSegmentedCoord, SegmentValue};
use plotters::prelude::*;

use super::format::{Draw, Format, heading, human, render};
use super::heatmap::viridis;
use super::{FONT, PlotError};

/// Panels of cells over x values (columns) and y values (rows), in rows of three.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreGridFigure {
    /// The figure's title.
    pub title: String,
    /// A line of notes under the title.
    pub note: Option<String>,
    /// The x axis's label (its key).
    pub x_label: String,
    /// The y axis's label (its key).
    pub y_label: String,
    /// The x axis's values, in order.
    pub x_values: Vec<String>,
    /// The y axis's values, in order.
    pub y_values: Vec<String>,
    /// The panels, a facet's value each.
    pub panels: Vec<ScoreGridPanel>,
    /// A colour bar at the right, with this label (the metric and its direction).
    pub scale_label: Option<String>,
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
}

/// One panel of a [`ScoreGridFigure`].
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreGridPanel {
    /// Its caption (none if empty).
    pub title: String,
    /// `cells[y * x_values.len() + x]`; `None` where no run has the pair.
    pub cells: Vec<Option<f64>>,
}

/// Draws the grid as the bytes of a PNG or an SVG file.
pub fn render_grid(fig: &ScoreGridFigure, format: Format) -> Result<Vec<u8>, PlotError> {
    render(fig, format)
}

impl Draw for ScoreGridFigure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw_grid(root, self)
    }
}

fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &ScoreGridFigure,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let area = heading(root, &fig.title, fig.note.as_deref())?;
    let values: Vec<f64> = fig
        .panels
        .iter()
        .flat_map(|p| p.cells.iter().flatten().copied())
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let columns = fig.panels.len().clamp(1, 3);
    let rows = fig.panels.len().div_ceil(columns).max(1);
    let area = match &fig.scale_label {
        Some(label) => {
            let (w, _) = area.dim_in_pixel();
            let (left, right) = area.split_horizontally(w.saturating_sub(COLOUR_BAR_WIDTH));
            draw_colour_bar(&right, label, (lo, hi))?;
            left
        }
        None => area,
    };
    for (cell, panel) in area.split_evenly((rows, columns)).iter().zip(&fig.panels) {
        draw_panel(cell, fig, panel, (lo, hi))?;
    }
    Ok(())
}

/// The width of the colour bar's strip, its labels included.
const COLOUR_BAR_WIDTH: u32 = 230;

/// A vertical colour bar from `lo` (bottom) to `hi` (top), its ends and middle labelled, and `label`
/// along it.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    label: &str,
    (lo, hi): (f64, f64),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = (110i32, h as i32 - 110);
    let (x0, x1) = (20i32, 56i32);
    let steps = 100;
    for k in 0..steps {
        let y = bottom - (bottom - top) * (k + 1) / steps;
        let y_next = bottom - (bottom - top) * k / steps;
        let colour = viridis((f64::from(k) + 0.5) / f64::from(steps));
        area.draw(&Rectangle::new([(x0, y), (x1, y_next)], colour.filled()))?;
    }
    area.draw(&Rectangle::new([(x0, top), (x1, bottom)], BLACK.stroke_width(1)))?;
    let style = TextStyle::from((FONT, 22).into_font()).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    let ticks: Vec<(f64, i32)> = if hi > lo {
        vec![(lo, bottom), ((lo + hi) / 2.0, (top + bottom) / 2), (hi, top)]
    } else {
        vec![(lo, (top + bottom) / 2)]
    };
    for (v, y) in ticks {
        area.draw(&PathElement::new(vec![(x1, y), (x1 + 6, y)], BLACK.stroke_width(1)))?;
        area.draw(&Text::new(cell_text(v), (x1 + 10, y), style.clone()))?;
    }
    let along = TextStyle::from((FONT, 24).into_font().transform(FontTransform::Rotate270)).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    area.draw(&Text::new(label.to_string(), (x1 + 150, (top + bottom) / 2), along))?;
    Ok(())
}

/// A cell's number: 4 decimals for a score, three significant digits (1.74M) for a large value.
fn cell_text(v: f64) -> String {
    if v.abs() >= 10.0 { human(v) } else { format!("{v:.4}") }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &ScoreGridFigure,
    panel: &ScoreGridPanel,
    (lo, hi): (f64, f64),
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (nx, ny) = (fig.x_values.len(), fig.y_values.len());
    let t = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let mut builder = ChartBuilder::on(area);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, 30).into_font());
    }
    let mut chart = builder
        .margin(30)
        .x_label_area_size(80)
        .y_label_area_size(140)
        // A segmented range a..b has a segment per value from a to b included.
        .build_cartesian_2d((0..nx.max(1) - 1).into_segmented(), (0..ny.max(1) - 1).into_segmented())?;
    let name = |names: &[String], v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) => names.get(*i).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .axis_desc_style((FONT, 28))
        .label_style((FONT, 24))
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&|v| name(&fig.x_values, v))
        .y_label_formatter(&|v| name(&fig.y_values, v))
        .draw()?;
    for y in 0..ny {
        for x in 0..nx {
            let corner = |i: usize, j: usize| (SegmentValue::Exact(i), SegmentValue::Exact(j));
            let Some(v) = panel.cells[y * nx + x] else {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [corner(x, y), corner(x + 1, y + 1)],
                    RGBColor(235, 235, 235).filled(),
                )))?;
                continue;
            };
            let colour = viridis(t(v));
            chart.draw_series(std::iter::once(Rectangle::new(
                [corner(x, y), corner(x + 1, y + 1)],
                colour.filled(),
            )))?;
            // Dark text on the light end of the scale, white on the dark end.
            let ink = if t(v) > 0.6 { BLACK } else { WHITE };
            let style =
                TextStyle::from((FONT, 26).into_font())
                    .color(&ink)
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ));
            chart.draw_series(std::iter::once(Text::new(
                cell_text(v),
                (SegmentValue::CenterOf(x), SegmentValue::CenterOf(y)),
                style,
            )))?;
        }
    }
    Ok(())
}
