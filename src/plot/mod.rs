//! Figures as PNG or SVG bytes ([`Format`]): learning curves with their confidence bands, final scores
//! and effects against an axis, heat maps, the maze, and a route on it.
//!
//! Every renderer is a pure function from data to bytes; only the command layer writes files. Text is
//! drawn with an embedded DejaVu Sans (see `fonts/LICENSE-DejaVu.txt`) through plotters' ab_glyph
//! backend, so the figures render on a machine with no fonts and no fontconfig. Colours are the
//! Okabe-Ito palette, which stays distinguishable under the common colour-vision deficiencies.

mod chart;
pub(crate) mod curves;
mod format;
pub(crate) mod grid;
pub(crate) mod heatmap;
mod legend;
pub(crate) mod maze;
pub(crate) mod panels;
mod style;

use plotters::style::FontStyle;
pub(crate) use plotters::style::RGBColor;

pub use chart::{render_curves, render_curves_as};
pub use curves::{CurveFigure, Series};
pub use format::{Draw, Format, human, render};
pub use grid::{ScoreGridFigure, ScoreGridPanel, render_grid};
pub use heatmap::{LandmarkUseFigure, LandmarkUsePanel, render_heatmap};
pub use maze::{CallMark, RouteTrace, Stretch, render_maze};
pub use panels::{PanelFigure, render_panels, render_panels_as};

/// The font family name the figures use.
pub(crate) const FONT: &str = "sans-serif";

static DEJAVU_SANS: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters, once per process.
pub(crate) fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            plotters::style::register_font(FONT, style, DEJAVU_SANS)
                .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
        }
    });
}

/// The series' colours: Okabe and Ito's colour-blind-safe palette where its colours stand out on white,
/// the rest darkened so that every line has at least 3:1 contrast with the background (WCAG's
/// minimum for a graphic's parts): their orange (2.2:1) is an ochre, their sky blue (2.3:1) a wine and
/// their yellow (1.3:1) a grey; black last.
pub const PALETTE: [Colour; 8] = [
    Colour(0, 114, 178),   // blue
    Colour(213, 94, 0),    // vermillion
    Colour(0, 158, 115),   // bluish green
    Colour(204, 121, 167), // reddish purple
    Colour(160, 110, 0),   // ochre
    Colour(136, 34, 85),   // wine
    Colour(110, 110, 110), // grey
    Colour(0, 0, 0),       // black
];

/// A colour of a figure: its red, green and blue, 0 to 255 (plotters' own type stays inside this layer).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Colour(pub u8, pub u8, pub u8);

impl From<Colour> for RGBColor {
    fn from(c: Colour) -> RGBColor {
        RGBColor(c.0, c.1, c.2)
    }
}

/// The most series a figure (or a facet grid) draws: past the palette's colours solid, long-dashed,
/// short-dashed and dotted (`style`), two series would look alike.
pub const MAX_SERIES: usize = PALETTE.len() * 4;

/// The colour of series `i`.
pub fn colour(i: usize) -> Colour {
    PALETTE[i % PALETTE.len()]
}

/// A figure that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the figure: {0}")]
pub struct PlotError(pub String);

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        PlotError(e.to_string())
    }
}

/// Encodes an RGB buffer as PNG.
pub(crate) fn encode_png(rgb: &[u8], width: u32, height: u32) -> Vec<u8> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, width, height, image::ColorType::Rgb8)
        .expect("encoding a well-sized RGB buffer to memory cannot fail");
    out
}

#[cfg(test)]
mod palette_tests {
    use super::PALETTE;

    /// WCAG 2's contrast ratio of two colours: (L1 + 0.05) / (L2 + 0.05) of their relative luminances.
    fn contrast(a: (u8, u8, u8), b: (u8, u8, u8)) -> f64 {
        let channel = |c: u8| {
            let c = f64::from(c) / 255.0;
            if c <= 0.03928 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let lum = |(r, g, b): (u8, u8, u8)| 0.2126 * channel(r) + 0.7152 * channel(g) + 0.0722 * channel(b);
        let (x, y) = (lum(a), lum(b));
        (x.max(y) + 0.05) / (x.min(y) + 0.05)
    }

    #[test]
    fn every_line_colour_has_three_to_one_contrast_on_white() {
        for c in PALETTE {
            let ratio = contrast((c.0, c.1, c.2), (255, 255, 255));
            assert!(ratio >= 3.0, "{c:?} has {ratio:.2}:1 on white");
        }
        // The formula as WCAG gives it: black on white is 21:1, Okabe and Ito's yellow 1.32:1.
        assert!((contrast((0, 0, 0), (255, 255, 255)) - 21.0).abs() < 1e-9);
        assert!((contrast((240, 228, 66), (255, 255, 255)) - 1.32).abs() < 0.01);
    }
}
