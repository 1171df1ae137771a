//! The studies beyond the paper that `rgoal reproduce --all` (or `--only NAME`) runs, each a sweep of
//! `scripts/sweeps/NAME.toml` and one figure drawn from it as `rgoal plot` would draw it: what a study
//! is and how its entry in the registry (`scripts/sweeps/experiments.toml`, read by [`super::registry`])
//! is read. A study is added with its config, its notes and an entry there. `docs/studies.md` reads
//! each (from `scripts/sweeps/NAME.md`, the notes the report opens with).

use crate::analysis::metric::Metric;
use crate::figures::figure::{Kind, PlotOptions};

/// A study: the stem of its config and outputs, what it asks, and how its figure is drawn.
#[derive(Clone, Debug)]
pub(crate) struct Study {
    pub name: String,
    /// What it asks, for the progress notes and the report's title of its section.
    pub question: String,
    plot: PlotOptions,
}

impl Study {
    /// The `rgoal plot` options of the study's figure.
    pub(crate) fn plot_options(&self) -> PlotOptions {
        self.plot.clone()
    }
}

/// A study of the registry, as written.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Entry {
    name: String,
    question: String,
    figure: Figure,
}

/// A study's figure: the flags of `rgoal plot` that draw it, without their dashes.
#[derive(Default, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Figure {
    kind: Option<String>,
    x: Option<String>,
    y: Option<String>,
    facet: Option<String>,
    by: Option<String>,
    col: Option<String>,
    metric: Option<String>,
    log_y: bool,
}

impl Study {
    /// The study of a registry's entry, or what is wrong with its figure.
    pub(crate) fn from_entry(Entry { name, question, figure }: Entry) -> Result<Study, String> {
        let kind = match figure.kind.as_deref() {
            None | Some("curves") => Kind::Curves,
            Some("final") => Kind::Final,
            Some("heatmap") => Kind::Heatmap,
            Some("effect") => Kind::Effect,
            Some(other) => {
                return Err(format!(
                    "{name}: figure.kind is {other:?}; the kinds are curves, final, heatmap and effect"
                ));
            }
        };
        let metric = match figure.metric {
            Some(m) => m.parse::<Metric>().map_err(|e| format!("{name}: figure.metric: {e}"))?,
            None => Metric::default(),
        };
        let plot = PlotOptions {
            kind,
            x: figure.x,
            y: figure.y,
            facet: figure.facet,
            by: figure.by,
            col: figure.col,
            metric,
            log_y: figure.log_y,
            ..PlotOptions::default()
        };
        Ok(Study { name, question, plot })
    }
}
