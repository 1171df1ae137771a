//! How a curve is drawn: its colour and dash pattern, so that up to 32 series stay distinct, and the
//! style of the reference lines.

use plotters::prelude::*;

use super::colour;

/// How series `i` is drawn when it has no colour of its own: the palette's colours first as solid
/// lines, then again dashed, then with short dashes, then dotted, so that up to 32 series differ.
pub(crate) fn line_style(i: usize) -> (RGBColor, Dash) {
    const DASHES: [Dash; 4] = [Dash::Solid, Dash::Long, Dash::Short, Dash::Dotted];
    (colour(i).into(), DASHES[(i / super::PALETTE.len()) % DASHES.len()])
}

/// A line's dash pattern.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Dash {
    Solid,
    Long,
    Short,
    Dotted,
}

impl Dash {
    /// The dash length and the gap in pixels, for a dashed pattern.
    pub(crate) fn pattern(self) -> Option<(u32, u32)> {
        match self {
            Dash::Solid => None,
            Dash::Long => Some((16, 8)),
            Dash::Short => Some((7, 6)),
            Dash::Dotted => Some((3, 5)),
        }
    }
}

/// The style of reference line `k` and its dash length: the first black with long dashes, the next
/// grey with short ones.
pub(crate) fn reference_style(k: usize) -> (ShapeStyle, u32) {
    if k == 0 {
        (BLACK.stroke_width(2), 14)
    } else {
        (RGBColor(110, 110, 110).stroke_width(2), 5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
