//! The studies beyond the paper that `rgoal reproduce --all` (or `--only NAME`) runs, each a sweep of
//! `scripts/sweeps/NAME.toml` and one figure drawn from it as `rgoal plot` would draw it. `docs/studies.md`
//! reads each (from `scripts/sweeps/NAME.md`, the notes the report opens with).

use super::figure::{Kind, PlotOptions};
use super::metric::Metric;

/// A study: the stem of its config and outputs, and how its figure is drawn.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Study {
    pub name: &'static str,
    /// What it asks, for the progress notes.
    pub question: &'static str,
    plot: fn() -> PlotOptions,
}

impl Study {
    /// The `rgoal plot` options of the study's figure.
    pub(crate) fn plot_options(&self) -> PlotOptions {
        (self.plot)()
    }
}

/// The studies, in the order they run: the cheapest first, so that the first figures come soon.
pub(crate) const STUDIES: [Study; 6] = [
    Study {
        name: "sensitivity",
        question: "how sensitive is RGoal to alpha and beta?",
        // rgoal plot DIR --kind heatmap --x alpha --y beta --facet depth
        plot: || PlotOptions {
            kind: Kind::Heatmap,
            x: Some("alpha".into()),
            y: Some("beta".into()),
            facet: Some("depth".into()),
            ..PlotOptions::default()
        },
    },
    Study {
        name: "maze-size",
        question: "do calls pay more as mazes grow?",
        // rgoal plot DIR --kind final --x map_width --metric steps_to_half
        plot: || PlotOptions {
            kind: Kind::Final,
            x: Some("map_width".into()),
            metric: Metric::StepsToHalf,
            ..PlotOptions::default()
        },
    },
    Study {
        name: "pretrain-size",
        question: "does pre-training pay off more on larger mazes, early or at the end?",
        // rgoal plot DIR --kind effect --x map_width --by pretrain --metric mean:0-1M --log-y
        plot: || PlotOptions {
            kind: Kind::Effect,
            x: Some("map_width".into()),
            by: Some("pretrain".into()),
            metric: Metric::Mean { from: 0, to: 1_000_000 },
            log_y: true,
            ..PlotOptions::default()
        },
    },
    Study {
        name: "landmarks",
        question: "how does the benefit of calls depend on the number of landmarks, with and without thought-mode?",
        // rgoal plot DIR --kind effect --x map_landmarks --by depth --metric steps_to_half
        plot: || PlotOptions {
            kind: Kind::Effect,
            x: Some("map_landmarks".into()),
            by: Some("depth".into()),
            metric: Metric::StepsToHalf,
            ..PlotOptions::default()
        },
    },
    Study {
        name: "exploration",
        question: "does the exploration rule matter for RGoal, and does its effect depend on the depth and the maze's size?",
        // rgoal plot DIR --kind effect --x depth --by policy --col map_width --log-y (a ratio: 0.5 and 2
        // are as far from 1)
        plot: || PlotOptions {
            kind: Kind::Effect,
            x: Some("depth".into()),
            by: Some("policy".into()),
            col: Some("map_width".into()),
            log_y: true,
            ..PlotOptions::default()
        },
    },
    Study {
        name: "fig5-30m",
        question: "does flat Sarsa end best?",
        // rgoal plot DIR
        plot: PlotOptions::default,
    },
];
