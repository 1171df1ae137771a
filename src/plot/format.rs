//! The file formats of a figure, and the one place that turns a figure into the bytes of either: a
//! figure type says how it draws itself on any backend ([`Draw`]), and [`render`] picks the backend.

use plotters::prelude::*;

use super::{FONT, PlotError, encode_png, register_fonts};

/// The file formats of a figure, by the output's extension.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    /// Vector output, with the text as text (no font file is needed to view it).
    Svg,
}

impl Format {
    /// The format of a file named `path`, or `None` for an extension rgoal does not write.
    pub fn of(path: &std::path::Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// A figure that can draw itself on any plotters backend, at its own size.
pub trait Draw {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static;
}

/// Clears `root` to white and draws a multi-panel figure's title, and its note under it in smaller grey
/// type; returns the area below them.
pub(crate) fn heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    note: Option<&str>,
) -> Result<DrawingArea<DB, plotters::coord::Shift>, PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let mut area = root.margin(14, 0, 0, 0).titled(title, (FONT, 40).into_font())?;
    if let Some(note) = note {
        area = area.titled(note, (FONT, 24).into_font().color(&RGBColor(90, 90, 90)))?;
    }
    Ok(area)
}

/// The bytes of `fig` as a PNG or an SVG file.
pub fn render<F: Draw>(fig: &F, format: Format) -> Result<Vec<u8>, PlotError> {
    register_fonts();
    let (w, h) = fig.size();
    match format {
        Format::Png => {
            let mut buf = vec![255u8; (w * h * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                fig.draw(&root)?;
                root.present()?;
            }
            Ok(encode_png(&buf, w, h))
        }
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                fig.draw(&root)?;
                root.present()?;
            }
            Ok(xml_chars(svg).into_bytes())
        }
    }
}

/// `svg` with every character that XML 1.0 forbids (the control characters but tab, line feed and
/// carriage return) replaced by U+FFFD: text from a config or a map name may hold one, and plotters
/// writes text as it is, which would make the file no XML at all.
fn xml_chars(svg: String) -> String {
    let forbidden = |c: char| (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r');
    if !svg.contains(forbidden) {
        return svg;
    }
    svg.chars().map(|c| if forbidden(c) { '\u{FFFD}' } else { c }).collect()
}
