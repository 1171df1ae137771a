//! A report's figures: what `rgoal plot` draws of a sweep directory, as SVG (text stays text), each with
//! the command that draws it again. A figure with too many series for one chart is spread over panels by
//! the first axis that makes it fit; one the data cannot give (an effect with one value) is a note.

use std::path::Path;

use super::document::{Block, Inline, code, text};
use crate::plot::Format;
use crate::study::StudyError;
use crate::study::figure::{Kind, PlotOptions, plot_sweep_dir};
use crate::study::metric::Metric;

/// A figure of `dir` drawn with `opts`, under a level-3 heading: as asked if it fits, else with a panel
/// per value of the first of `facets` that makes it fit. Named `name` in the Markdown's files.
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
            .filter(|f| opts.facet.is_none() && ![&opts.x, &opts.y, &opts.by].contains(&&Some(f.to_string())))
            .map(|f| Some(f.to_string())),
    );
    for facet in tries {
        let opts = PlotOptions { facet, ..opts.clone() };
        match plot_sweep_dir(dir, &opts) {
            Ok(plotted) => {
                let svg = String::from_utf8_lossy(&plotted.figure.render(Format::Svg)?).into_owned();
                blocks.push(Block::Figure {
                    name: name.to_string(),
                    svg,
                    alt: heading.to_string(),
                });
                blocks.push(Block::Note(vec![text("Drawn by "), code(command(&opts))]));
                return Ok(blocks);
            }
            Err(StudyError::TooManySeries(_)) => continue,
            // What the data cannot give (an axis with one value, a metric no run reached) is said, and
            // the rest of the report is made.
            Err(StudyError::Config(e)) => {
                blocks.push(Block::Paragraph(vec![
                    Inline::Warning("Not drawn: ".into()),
                    text(e.to_string()),
                ]));
                return Ok(blocks);
            }
            Err(e) => return Err(e),
        }
    }
    blocks.push(Block::Paragraph(vec![
        Inline::Warning("Too many series to draw, even a panel per axis: ".into()),
        text("draw some with "),
        code(format!("{} --filter KEY=VALUE", command(opts))),
    ]));
    Ok(blocks)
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
    ] {
        if let Some(v) = value {
            c.push_str(&format!(" {flag} {v}"));
        }
    }
    if opts.kind != Kind::Curves && opts.metric != Metric::Final {
        c.push_str(&format!(" --metric {}", opts.metric));
    }
    for (flag, on) in [(" --log-x", opts.log_x), (" --log-y", opts.log_y)] {
        if on {
            c.push_str(flag);
        }
    }
    c
}
