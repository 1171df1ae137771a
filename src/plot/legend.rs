//! Where a chart's legend goes: in the figure's preferred corner if it covers no data there, else in the
//! first free corner, else outside the plot area on its right (drawn by hand, as plotters clips its own
//! legend to the plot area).

use plotters::prelude::*;

use super::curves::{Axes, Chart, CurveFigure, MARKER, Sizes};
use super::style::reference_style;
use super::{FONT, PlotError};

pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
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
pub(crate) fn draw_outside_legend<DB: DrawingBackend>(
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
            let (c, dash) = s.style_at(i);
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

fn legend_area(z: Sizes) -> u32 {
    z.legend * 2 + 4
}

pub(crate) fn legend_margin(z: Sizes) -> u32 {
    z.margin.min(16)
}

/// The legend's width and height in pixels, as plotters lays it out.
pub(crate) fn legend_size(fig: &CurveFigure, z: Sizes) -> Result<(i32, i32), PlotError> {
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
pub(crate) fn legend_corner<'a, DB: DrawingBackend + 'a>(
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
                .map(|p| chart.backend_coord(&(a.tx(p.0), a.ty(pick(p)))))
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
    use crate::plot::chart::build_chart;
    use crate::plot::curves::{Ranges, Series};
    use crate::plot::render_curves;

    fn flat(label: &str, y: f64) -> Series {
        Series {
            label: label.into(),
            points: (0..=10).map(|k| (k as f64 * 1e5, y, y, y)).collect(),
            colour: None,
            style: None,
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
}
