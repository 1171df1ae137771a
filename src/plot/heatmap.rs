//! Heat maps of landmark use: one panel per setting, x = real steps, y = landmark, colour = calls per
//! window (mean over seeds) on a log scale shared by all panels, with a colour bar.

use plotters::prelude::*;

use super::format::{Draw, Format, render};
use super::{FONT, PlotError};

/// One panel: `values[window * rows + row]`, window `w` ending at real step `(w + 1) * bin`.
#[derive(Clone, Debug, PartialEq)]
pub struct LandmarkUsePanel {
    /// The panel's title.
    pub label: String,
    /// How many rows (landmarks) it has.
    pub rows: usize,
    /// The window's length in real steps.
    pub bin: u64,
    /// The values, window by window: `values[window * rows + row]`.
    pub values: Vec<f64>,
}

/// A heat-map figure.
#[derive(Clone, Debug, PartialEq)]
pub struct LandmarkUseFigure {
    /// The figure's title.
    pub title: String,
    /// The y axis's label.
    pub row_label: String,
    /// What the colour means, for the colour bar.
    pub value_label: String,
    /// The panels, a setting each.
    pub panels: Vec<LandmarkUsePanel>,
    /// The width in pixels.
    pub width: u32,
    /// The height in pixels.
    pub height: u32,
}

/// Viridis at 0..=1, by linear interpolation between 6 of its colours.
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 6] = [
        (68.0, 1.0, 84.0),
        (65.0, 68.0, 135.0),
        (42.0, 120.0, 142.0),
        (34.0, 168.0, 132.0),
        (122.0, 209.0, 81.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour scale: log10(1 + v), so that zero is the darkest colour and a few calls are visible beside
/// thousands.
fn scale(v: f64) -> f64 {
    (1.0 + v.max(0.0)).log10()
}

/// Draws a heat-map figure as PNG bytes.
pub fn render_heatmap(fig: &LandmarkUseFigure) -> Result<Vec<u8>, PlotError> {
    render(fig, Format::Png)
}

impl Draw for LandmarkUseFigure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        let fig = self;
        let w = fig.width;
        let top = fig
            .panels
            .iter()
            .flat_map(|p| p.values.iter())
            .fold(0.0f64, |m, &v| m.max(v));
        let top_scaled = scale(top).max(1e-9);
        root.fill(&WHITE)?;
        let root = root.titled(&fig.title, (FONT, 34).into_font())?;
        let (plots, bar) = root.split_horizontally(w - 200);
        let n = fig.panels.len().max(1);
        for (panel, area) in fig.panels.iter().zip(plots.split_evenly((n, 1))) {
            let windows = panel.values.len() / panel.rows.max(1);
            let x_max = windows as f64 * panel.bin as f64 / 1e6;
            // Row r is drawn from r - 0.5 to r + 0.5, so that each label sits in the middle of its row.
            let mut chart = ChartBuilder::on(&area)
                .caption(&panel.label, (FONT, 26).into_font())
                .margin(12)
                .x_label_area_size(55)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..x_max, -0.5..panel.rows as f64 - 0.5)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("real steps (millions)")
                .y_desc(&fig.row_label)
                .y_labels(panel.rows + 1)
                .y_label_formatter(&|y| {
                    if (y - y.round()).abs() < 1e-6 && *y >= 0.0 {
                        format!("{}", y.round() as i64)
                    } else {
                        String::new()
                    }
                })
                .label_style((FONT, 17).into_font())
                .axis_desc_style((FONT, 22).into_font())
                .draw()?;
            let dx = panel.bin as f64 / 1e6;
            chart.draw_series((0..windows).flat_map(|wi| {
                (0..panel.rows).map(move |r| {
                    let v = panel.values[wi * panel.rows + r];
                    let x0 = wi as f64 * dx;
                    Rectangle::new(
                        [(x0, r as f64 - 0.5), (x0 + dx, r as f64 + 0.5)],
                        viridis(scale(v) / top_scaled).filled(),
                    )
                })
            }))?;
        }
        // The colour bar, with ticks at round numbers of calls per window on its right.
        let (bar_title, bar) = bar.split_vertically(110);
        // The label is broken into lines that fit the bar's 200 pixels.
        let mut lines = vec![String::new()];
        for word in fig.value_label.split_whitespace() {
            let last = lines.last_mut().expect("one line at least");
            if !last.is_empty() && last.len() + 1 + word.len() > 17 {
                lines.push(word.to_string());
            } else {
                if !last.is_empty() {
                    last.push(' ');
                }
                last.push_str(word);
            }
        }
        for (i, line) in lines.iter().enumerate() {
            bar_title.draw(&Text::new(
                line.clone(),
                (10, 30 + 24 * i as i32),
                (FONT, 19).into_font(),
            ))?;
        }
        let mut chart = ChartBuilder::on(&bar)
            .margin_bottom(80)
            .margin_left(10)
            .build_cartesian_2d(0.0..2.2, 0.0..top_scaled)?;
        let steps = 200;
        chart.draw_series((0..steps).map(|i| {
            let (y0, y1) = (
                top_scaled * i as f64 / steps as f64,
                top_scaled * (i + 1) as f64 / steps as f64,
            );
            Rectangle::new([(0.0, y0), (1.0, y1)], viridis(y0 / top_scaled).filled())
        }))?;
        let ticks = [
            0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0, 30000.0, 100000.0,
        ];
        chart.draw_series(ticks.iter().filter(|&&t| t <= top).map(|&t| {
            EmptyElement::at((1.0, scale(t)))
                + PathElement::new(vec![(0, 0), (8, 0)], BLACK)
                + Text::new(format!("{t}"), (14, -9), (FONT, 18).into_font())
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(scale(0.0), 0.0);
        assert_eq!(scale(9.0), 1.0);
    }

    #[test]
    fn a_heat_map_renders_both_panels_and_its_colours() {
        let panel = |label: &str, k: f64| LandmarkUsePanel {
            label: label.into(),
            rows: 3,
            bin: 10_000,
            values: (0..30).map(|i| k * i as f64).collect(),
        };
        let fig = LandmarkUseFigure {
            title: "t".into(),
            row_label: "landmark".into(),
            value_label: "calls per window".into(),
            panels: vec![panel("a", 1.0), panel("b", 10.0)],
            width: 800,
            height: 600,
        };
        let png = render_heatmap(&fig).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (800, 600));
        // The darkest and brightest colours of the scale are both drawn.
        let has = |c: RGBColor| img.pixels().any(|p| p.0 == [c.0, c.1, c.2]);
        assert!(has(viridis(0.0)) && has(viridis(1.0)));
    }
}
