//! A report's figures: what `rgoal plot` draws of a sweep directory, as SVG (text stays text), each with
//! the command that draws it again. A figure with too many series for one chart is spread over panels by
//! the first axis that makes it fit; one the data cannot give (an effect with one value) is a note.

use std::path::Path;

use super::document::{Block, Inline, code, text};
use crate::analysis::StudyError;
use crate::analysis::metric::Metric;
use crate::figures::figure::{Figure, Kind, PlotOptions, Plotted, plot_sweep_dir};
use crate::plot::Format;

/// A figure of `dir` drawn with `opts`, under a level-3 heading: as asked if it fits in a few lines, else
/// with a panel per value of the first of `facets` that makes it fit (in at most [`MOST_LINES`] lines a
/// chart where one does). Named `name` in the Markdown's files.
pub(crate) fn figure(
    dir: &Path,
    name: &str,
    heading: &str,
    opts: &PlotOptions,
    facets: &[&str],
) -> Result<Vec<Block>, StudyError> {
    let mut blocks = vec![Block::Heading(3, heading.to_string())];
    let tries = std::iter::once(opts.facet.clone()).chain(
        facets
            .iter()
            .filter(|f| {
                opts.facet.is_none()
                    && opts.row.is_none()
                    && opts.col.is_none()
                    && ![&opts.x, &opts.y, &opts.by].contains(&&Some(f.to_string()))
            })
            .filter(|f| facet_values(dir, f) <= MAX_PANELS)
            .map(|f| Some(f.to_string())),
    );
    // The first figure that can be drawn, unless a facet gives charts of at most MOST_LINES lines where
    // it has more: then the first such facet's.
    let mut drawn: Option<(PlotOptions, Plotted)> = None;
    for (k, facet) in tries.enumerate() {
        let opts = PlotOptions { facet, ..opts.clone() };
        match plot_sweep_dir(dir, &opts) {
            Ok(plotted) => {
                let few = most_lines(&plotted.figure) <= MOST_LINES;
                if few || drawn.is_none() {
                    drawn = Some((opts, plotted));
                }
                if few {
                    break;
                }
            }
            Err(StudyError::TooManySeries(_)) => continue,
            // What the data cannot give (an axis with one value, a metric no run reached) is said, and
            // the rest of the report is made.
            Err(StudyError::Config(e)) if k == 0 => {
                blocks.push(Block::Paragraph(vec![
                    Inline::Warning("Not drawn: ".into()),
                    text(e.to_string()),
                ]));
                return Ok(blocks);
            }
            Err(StudyError::Config(_)) => continue,
            Err(e) => return Err(e),
        }
    }
    if let Some((opts, plotted)) = drawn {
        let svg = String::from_utf8_lossy(&plotted.figure.render(Format::Svg)?).into_owned();
        let svg = with_hover(&svg, &plotted.figure, &plotted.data);
        blocks.push(Block::Figure {
            name: name.to_string(),
            svg,
            alt: heading.to_string(),
            desc: plotted.figure.describe(),
            data: crate::figures::drawn::to_csv(&plotted.data),
        });
        blocks.push(Block::Note(vec![text("Drawn by "), code(command(&opts))]));
        return Ok(blocks);
    }
    blocks.push(Block::Paragraph(vec![
        Inline::Warning("Too many series to draw, even a panel per axis (at most ".into()),
        Inline::Warning(format!("{MAX_PANELS} panels of {} series): ", crate::plot::MAX_SERIES)),
        text("draw some with "),
        code(format!("{} --filter KEY=VALUE", command(opts))),
    ]));
    Ok(blocks)
}

/// The most lines a chart of the report draws where a panel per value of an axis gives fewer: a legend
/// of 32 entries ran past the figure's foot.
const MOST_LINES: usize = 12;

/// The lines of the figure's fullest chart.
fn most_lines(figure: &Figure) -> usize {
    match figure {
        Figure::Curves(f) => f.series.len(),
        Figure::Panels(p) => p.panels.iter().map(|f| f.series.len()).max().unwrap_or(0),
        Figure::Grid(_) => 0,
    }
}

/// The most panels a figure of the report is spread over: past a dozen a page no longer shows a figure but
/// a wall of them (a facet by a 1,000-value axis once made a 17 MB page).
pub(crate) const MAX_PANELS: usize = 12;

/// How many values the column `key` takes among the runs of `dir` (0 when they cannot be read: the
/// figure itself will say why).
fn facet_values(dir: &Path, key: &str) -> usize {
    crate::sweep::dir::read::read_metrics(dir).map_or(0, |runs| {
        let values: std::collections::HashSet<&str> = runs.iter().filter_map(|r| r.params.get(key)).collect();
        values.len()
    })
}

/// The `rgoal plot` command line that draws `opts`.
pub(crate) fn command(opts: &PlotOptions) -> String {
    let mut c = String::from("rgoal plot DIR");
    match opts.kind {
        Kind::Curves => {}
        Kind::Final => c.push_str(" --kind final"),
        Kind::Heatmap => c.push_str(" --kind heatmap"),
        Kind::Effect => c.push_str(" --kind effect"),
    }
    for (flag, value) in [
        ("--x", &opts.x),
        ("--y", &opts.y),
        ("--by", &opts.by),
        ("--facet", &opts.facet),
        ("--row", &opts.row),
        ("--col", &opts.col),
        ("--hue", &opts.hue),
        ("--style", &opts.style),
    ] {
        if let Some(v) = value {
            c.push_str(&format!(" {flag} {v}"));
        }
    }
    if opts.kind != Kind::Curves && opts.metric != Metric::Final {
        c.push_str(&format!(" --metric {}", opts.metric));
    }
    if let Some(template) = &opts.legend {
        c.push_str(&format!(" --legend {template:?}"));
    }
    for (flag, on) in [(" --log-x", opts.log_x), (" --log-y", opts.log_y)] {
        if on {
            c.push_str(flag);
        }
    }
    c
}

/// `svg` with each marker of a figure's points (an SVG circle, drawn series by series and point by point
/// in `figure`'s order) holding a `<title>`: its series, x, value, interval and runs, which a browser
/// shows on hover with no script. Where the circles are not the markers one for one (a figure drawn
/// otherwise), the SVG is left as it is.
pub(crate) fn with_hover(svg: &str, figure: &Figure, data: &[crate::figures::drawn::Drawn]) -> String {
    let charts: Vec<&crate::plot::CurveFigure> = match figure {
        Figure::Curves(f) => vec![f],
        Figure::Panels(p) => p.panels.iter().collect(),
        Figure::Grid(_) => Vec::new(),
    };
    let single = charts.len() == 1;
    let mut titles: Vec<String> = Vec::new();
    for f in charts.iter().filter(|f| f.markers) {
        for s in &f.series {
            for &(x, mean, lo, hi) in &s.points {
                // The value x stands for: a categorical axis's tick there, else x itself.
                let value = f
                    .x_ticks
                    .as_ref()
                    .and_then(|t| t.iter().find(|(at, _)| *at == x))
                    .map_or_else(|| crate::plot::human(x), |(_, label)| label.clone());
                let same = |d: &str| {
                    d == value
                        || d.parse::<f64>()
                            .is_ok_and(|dx| (dx - x).abs() <= 1e-9 * x.abs().max(1.0))
                };
                // The point's runs, from the figure's numbers (the same panel, series and x).
                let n = data
                    .iter()
                    .find(|d| (single || d.panel == f.title) && d.series == s.label && same(&d.x))
                    .map_or(String::new(), |d| format!("; {} runs", d.n));
                let panel = if single {
                    String::new()
                } else {
                    format!("{}: ", f.title)
                };
                titles.push(format!(
                    "{panel}{}, {} = {}: {} [{}, {}]{n}",
                    s.label,
                    f.x_label,
                    value,
                    crate::plot::human(mean),
                    crate::plot::human(lo),
                    crate::plot::human(hi)
                ));
            }
        }
    }
    if titles.is_empty() || svg.matches("<circle ").count() != titles.len() {
        return svg.to_string();
    }
    let mut out = String::with_capacity(svg.len() + titles.len() * 80);
    let mut rest = svg;
    for title in &titles {
        let Some(at) = rest.find("<circle ") else { break };
        let Some(end) = rest[at..].find("/>").map(|e| at + e) else {
            break;
        };
        out.push_str(&rest[..end]);
        out.push_str(&format!("><title>{}</title></circle>", super::html::escape(title)));
        rest = &rest[end + 2..];
    }
    out.push_str(rest);
    out
}
