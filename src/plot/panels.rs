//! A grid of learning-curve panels with shared axes: one panel per setting compared, so that curves
//! that would pile up in one chart can each be read, and compared across panels at the same scale.

use plotters::prelude::*;

use super::chart::draw_chart;
use super::curves::{CurveFigure, Ranges, Sizes};
use super::format::{Draw, Format, heading, render};
use super::style::Dash;
use super::{FONT, PlotError};

/// Panels in rows of `columns`, under one title (and an optional note).
#[derive(Clone, Debug, PartialEq)]
pub struct PanelFigure {
    /// The figure's title.
    pub title: String,
    /// A line of notes under the title.
    pub note: Option<String>,
    /// Each panel's curves and reference lines; its `title` is the panel's caption.
    pub panels: Vec<CurveFigure>,
    /// Panels per row.
    pub columns: usize,
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
}

/// Draws the panels as PNG bytes, every panel on the same x and y ranges.
pub fn render_panels(fig: &PanelFigure) -> Result<Vec<u8>, PlotError> {
    render_panels_as(fig, Format::Png)
}

/// Draws the panels as the bytes of a PNG or an SVG file.
pub fn render_panels_as(fig: &PanelFigure, format: Format) -> Result<Vec<u8>, PlotError> {
    render(fig, format)
}

impl Draw for PanelFigure {
    fn size(&self) -> (u32, u32) {
        // The grid's legend is added under the panels.
        (self.width, self.height + legend_layout(self).2)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw_panels(root, self)
    }
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    fig: &PanelFigure,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let area = heading(root, &fig.title, fig.note.as_deref())?;
    let columns = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(columns).max(1);
    let ranges = Ranges::of(&fig.panels);
    // One legend for the grid, under it: every panel keeps its whole area for its data.
    let entries = legend_entries(&fig.panels);
    let (w, h) = area.dim_in_pixel();
    let z = Sizes::FULL;
    let (widest, per_row, legend_h) = legend_layout(fig);
    let (panels_area, legend_area) = area.split_vertically(h.saturating_sub(legend_h));
    let shared = shares_legend(fig);
    for (cell, panel) in panels_area.split_evenly((rows, columns)).iter().zip(&fig.panels) {
        let mut panel = panel.clone();
        panel.legend = !shared;
        draw_chart(cell, &panel, ranges, Sizes::PANEL, Some(&panel.title))?;
    }
    if !shared {
        return Ok(());
    }
    let font = (FONT, z.legend).into_font();
    let left = (w.saturating_sub(widest * per_row.min(entries.len()) as u32) / 2) as i32;
    for (k, (label, colour, dash)) in entries.iter().enumerate() {
        let (col, row) = ((k % per_row) as i32, (k / per_row) as i32);
        let (x, y) = (left + col * widest as i32, 15 + row * ROW as i32);
        let mid = y + z.legend as i32 / 2 + 2;
        let line = vec![(x, mid), (x + 40, mid)];
        let style = colour.stroke_width(5);
        match dash.pattern() {
            None => legend_area.draw(&PathElement::new(line, style))?,
            Some((size, gap)) => {
                legend_area.draw(&plotters::element::DashedPathElement::new(line, size, gap, style))?
            }
        }
        legend_area.draw(&Text::new(label.clone(), (x + ENTRY_SAMPLE as i32, y), font.clone()))?;
    }
    Ok(())
}

/// The grid legend's entry width, entries per row and height in pixels (from the labels' lengths: DejaVu
/// Sans averages under 0.6 em per character).
fn legend_layout(fig: &PanelFigure) -> (u32, usize, u32) {
    let entries = if shares_legend(fig) {
        legend_entries(&fig.panels)
    } else {
        Vec::new()
    };
    let chars = entries.iter().map(|(l, _, _)| l.chars().count()).max().unwrap_or(0) as u32;
    let widest = chars * Sizes::FULL.legend * 3 / 5 + ENTRY_SAMPLE + 40;
    let per_row = (fig.width.saturating_sub(40) / widest.max(1)).max(1) as usize;
    let rows = entries.len().div_ceil(per_row) as u32;
    let height = if entries.is_empty() { 0 } else { rows * ROW + 50 };
    (widest, per_row, height)
}

/// The width of a legend entry's line sample and its gap to the label, and a legend row's height.
const ENTRY_SAMPLE: u32 = 52;
const ROW: u32 = 34;

/// Whether one legend under the grid can name every series: each style stands for one label. Where
/// panels reuse a style for different labels (each panel's own setting against a shared baseline, as
/// the variants' figures draw), every panel keeps a legend of its own.
fn shares_legend(fig: &PanelFigure) -> bool {
    let entries = legend_entries(&fig.panels);
    entries
        .iter()
        .enumerate()
        .all(|(i, (_, c, d))| !entries[..i].iter().any(|(_, c2, d2)| c2 == c && d2 == d))
}

/// The series of every panel, once per label, each drawn as in its panels.
fn legend_entries(panels: &[CurveFigure]) -> Vec<(String, RGBColor, Dash)> {
    let mut entries: Vec<(String, RGBColor, Dash)> = Vec::new();
    for p in panels {
        for (i, s) in p.series.iter().enumerate() {
            if entries.iter().any(|(l, _, _)| *l == s.label) {
                continue;
            }
            let (c, d) = s.style_at(i);
            entries.push((s.label.clone(), c, d));
        }
    }
    entries
}
