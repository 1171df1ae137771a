//! A grid of learning-curve panels with shared axes: one panel per setting compared, so that curves
//! that would pile up in one chart can each be read, and compared across panels at the same scale.

use plotters::prelude::*;

use super::PlotError;
use super::chart::draw_chart;
use super::curves::{CurveFigure, Ranges, Sizes};
use super::format::{Draw, Format, heading, render};

/// Panels in rows of `columns`, under one title (and an optional note).
#[derive(Clone, Debug, PartialEq)]
pub struct PanelFigure {
    pub title: String,
    pub note: Option<String>,
    /// Each panel's curves and reference lines; its `title` is the panel's caption.
    pub panels: Vec<CurveFigure>,
    pub columns: usize,
    pub width: u32,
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
        (self.width, self.height)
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
    for (cell, panel) in area.split_evenly((rows, columns)).iter().zip(&fig.panels) {
        draw_chart(cell, panel, ranges, Sizes::PANEL, Some(&panel.title))?;
    }
    Ok(())
}
