//! The file formats of a figure, and the one place that turns a figure into the bytes of either: a
//! figure type says how it draws itself on any backend ([`Draw`]), and [`render`] picks the backend.

use plotters::prelude::*;

use super::{FONT, PlotError, encode_png, register_fonts};

/// The file formats of a figure, by the output's extension.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    /// A PNG image.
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
    /// The figure's width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root`, an area of [`Draw::size`].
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
    let size = fitted(root, title, 40);
    let mut area = root.margin(14, 0, 0, 0).titled(title, (FONT, size).into_font())?;
    if let Some(note) = note {
        for line in wrapped(root, note, 24) {
            area = area.titled(&line, (FONT, 24).into_font().color(&RGBColor(90, 90, 90)))?;
        }
    }
    Ok(area)
}

/// `text` in lines that fit the width of `area` at type size `size`, broken after its "; " separators
/// (a line that cannot be broken stays whole).
pub(crate) fn wrapped<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    text: &str,
    size: u32,
) -> Vec<String> {
    let room = area.dim_in_pixel().0.saturating_sub(40);
    let fits = |t: &str| {
        area.estimate_text_size(t, &TextStyle::from((FONT, size).into_font()))
            .is_ok_and(|(w, _)| w <= room)
    };
    let mut lines: Vec<String> = Vec::new();
    for part in text.split("; ") {
        match lines.last_mut() {
            Some(line) if fits(&format!("{line}; {part}")) => {
                line.push_str("; ");
                line.push_str(part);
            }
            Some(line) => {
                line.push(';');
                lines.push(part.to_string());
            }
            None => lines.push(part.to_string()),
        }
    }
    lines
}

/// The largest type size up to `size` (and down to 60% of it) at which `text` fits the width of `area`
/// with a margin, so that a long title or note is not clipped at the figure's edges.
pub(crate) fn fitted<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, text: &str, size: u32) -> u32 {
    let room = area.dim_in_pixel().0.saturating_sub(40);
    let smallest = size * 3 / 5;
    (smallest..=size)
        .rev()
        .find(|&s| {
            area.estimate_text_size(text, &TextStyle::from((FONT, s).into_font()))
                .is_ok_and(|(w, _)| w <= room)
        })
        .unwrap_or(smallest)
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

/// A number for people: three significant digits, thousands as k and millions as M from 10,000 on
/// (1743333.33 is 1.74M, 20000 is 20k, 0.30000000000000004 is 0.3, 16 is 16).
pub fn human(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    // The unit after rounding to three digits, so that 999,950 is 1M rather than 1000k.
    let rounded = |v: f64| {
        if v == 0.0 {
            return 0.0;
        }
        let scale = 10f64.powi(2 - v.abs().log10().floor() as i32);
        (v * scale).round() / scale
    };
    let (value, suffix) = match rounded(x).abs() {
        a if a >= 1e9 => (x / 1e9, "G"),
        a if a >= 1e6 => (x / 1e6, "M"),
        a if a >= 1e4 => (x / 1e3, "k"),
        _ => (x, ""),
    };
    let value = rounded(value);
    if value == 0.0 {
        return "0".into();
    }
    let digits = (2 - value.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{value:.digits$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    format!("{text}{suffix}")
}

#[cfg(test)]
mod tests {
    use super::human;

    #[test]
    fn numbers_for_people_have_three_significant_digits() {
        let cases = [
            (1_743_333.333, "1.74M"),
            (20_000.0, "20k"),
            (350_000.0, "350k"),
            (0.300_000_000_000_000_04, "0.3"),
            (16.0, "16"),
            (0.012_54, "0.0125"),
            (1.0, "1"),
            (-0.05, "-0.05"),
            (0.0, "0"),
            (2500.0, "2500"),
            (3_000_000.0, "3M"),
            (999_950.0, "1M"),
            (9_999.0, "10k"),
        ];
        for (x, want) in cases {
            assert_eq!(human(x), want, "{x}");
        }
    }
}
