//! A report's statistics: the comparison of each axis by each fair metric, as `rgoal compare DIR --by
//! AXIS --metric M` computes it, in numbers for people (three significant figures), with each setting's
//! spread; and the measured coverage of the sweep's interval method at its seed count.

use rayon::prelude::*;

use super::document::{Block, Inline, code, heading, table, text};
use super::extremes::{SHOWN, highest_and_lowest};
use super::verdict::{Comparisons, Entry};
use crate::analysis::compare::{Compared, Comparison, Estimate, RESAMPLES};
use crate::base::rng::seeded_stream;
use crate::plot::human;
use crate::stats::MeanInterval;
use crate::stats::coverage::{Population, coverage};

/// A table per axis and metric of `compared`: each value's runs, mean, spread (SD, min and max), IQM,
/// P(value > baseline), and the difference and ratio of means with their intervals.
pub(crate) fn comparisons(compared: &Comparisons) -> Vec<Block> {
    let mut blocks = Vec::new();
    for e in &compared.entries {
        blocks.extend(entry_table(e));
    }
    for (axis, metric, found) in &compared.contrasts {
        blocks.push(Block::Heading(4, format!("{metric}: the effect of {axis}, contrasted")));
        match found {
            Ok(t) => blocks.push(Block::Preformatted(t.clone())),
            Err(why) => blocks.push(Block::Paragraph(vec![
                Inline::Warning("Not contrasted: ".into()),
                text(why.clone()),
            ])),
        }
    }
    if blocks.is_empty() {
        return blocks;
    }
    blocks.insert(0, heading("Comparisons"));
    blocks.insert(
        1,
        Block::Note(vec![text(format!(
            "A bootstrap interval (IQM, P) draws {RESAMPLES} resamples; the config's bootstrap key sets the \
             resamples of the sweep's own curve bands, not these."
        ))]),
    );
    blocks
}

/// One comparison's heading, note, warnings and table (or why it could not be made).
fn entry_table(e: &Entry) -> Vec<Block> {
    let Entry {
        axis,
        within,
        metric,
        result,
    } = e;
    let mut blocks = Vec::new();
    blocks.push(Block::Heading(
        4,
        match within.is_empty() {
            true => format!("{metric} by {axis}"),
            false => format!("{metric} by {axis}, {within}"),
        },
    ));
    let c = match result {
        Ok(c) => c,
        Err(why) => {
            blocks.push(Block::Paragraph(vec![
                Inline::Warning("Not compared: ".into()),
                text(why.clone()),
            ]));
            return blocks;
        }
    };
    let rows: Vec<Vec<String>> = c.values.iter().map(|v| row(c, v)).collect();
    // Each row carries its mean, unrounded, in a last cell while the extremes are chosen.
    let (baseline, others): (Vec<_>, Vec<_>) = rows.into_iter().zip(&c.values).partition(|(_, v)| v.is_baseline);
    let baseline: Vec<Vec<String>> = baseline.into_iter().map(|(r, _)| r).collect();
    let others: Vec<Vec<String>> = others
        .into_iter()
        .map(|(mut r, v)| {
            r.push(v.mean.to_string());
            r
        })
        .collect();
    let (mut others, left_out) =
        highest_and_lowest(others, |r| r.last().and_then(|m| m.parse().ok()).unwrap_or(f64::NAN));
    for r in &mut others {
        r.pop();
    }
    let rows: Vec<Vec<String>> = baseline.into_iter().chain(others).collect();
    let strata = if c.strata_axes.is_empty() {
        "none".to_string()
    } else {
        c.strata_axes.join(", ")
    };
    let mut note = vec![
        text(format!(
            "{}{}. Strata: {strata}; {}; ",
            metric.label(),
            if c.lower_is_better { " (lower is better)" } else { "" },
            c.method
        )),
        code(format!("rgoal compare DIR --by {axis} --metric {metric}")),
        text(" gives these numbers in full."),
    ];
    if left_out > 0 {
        note.push(text(format!(
            " Of its {} values, the baseline and the {SHOWN} with the highest mean and the {SHOWN} with the \
             lowest; the command above gives every value (with ",
            c.values.len()
        )));
        note.push(code("--json"));
        note.push(text(", as data)."));
    }
    blocks.push(Block::Note(note));
    for w in &c.warnings {
        blocks.push(Block::Paragraph(vec![
            Inline::Warning("Note: ".into()),
            text(w.clone()),
        ]));
    }
    let better = format!(
        "P({axis} = v {} {axis} = {}) [95%]",
        if c.lower_is_better { "<" } else { ">" },
        c.baseline
    );
    let ratio = if c.maps_resampled {
        "ratio (geometric mean over layouts) [95%]"
    } else {
        "ratio of means [95%]"
    };
    blocks.push(table(
        &[
            axis,
            "runs",
            "mean",
            "SD",
            "min to max",
            "IQM [95%]",
            &better,
            "difference of means [95%]",
            ratio,
        ],
        rows,
    ));
    blocks
}

/// A value's row of a comparison table: its value, runs, mean, SD, min to max, IQM, P(A > B), and the
/// difference and ratio with their intervals, in three significant figures.
fn row(c: &Comparison, v: &Compared) -> Vec<String> {
    let est = |e: Option<Estimate>| {
        e.map_or("-".to_string(), |e| {
            format!("{} [{}, {}]", human(e.estimate), human(e.low), human(e.high))
        })
    };
    let scores: Vec<f64> = v.strata.iter().flat_map(|(_, s)| s.iter().copied()).collect();
    let (lo, hi) = scores
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let sd = if scores.len() > 1 {
        human(crate::stats::std_dev(&scores))
    } else {
        "-".into()
    };
    vec![
        v.value.clone(),
        if c.maps_resampled {
            format!("{} ({} x {})", v.n, v.seeds, v.maps)
        } else {
            v.n.to_string()
        },
        human(v.mean),
        sd,
        if scores.is_empty() {
            "-".into()
        } else {
            format!("{} to {}", human(lo), human(hi))
        },
        match (v.iqm, v.iqm_low, v.iqm_high) {
            (Some(i), Some(l), Some(h)) => format!("{} [{}, {}]", human(i), human(l), human(h)),
            _ => "-".into(),
        },
        if v.is_baseline {
            "baseline".into()
        } else {
            match (v.p_improvement, v.p_low, v.p_high) {
                (Some(p), Some(l), Some(h)) => format!("{p:.2} [{l:.2}, {h:.2}]"),
                _ => "-".into(),
            }
        },
        est(v.difference),
        est(v.ratio),
    ]
}

/// How a coverage table's summary line begins: the page keeps each such table once (`once_per_page`).
pub(crate) const COVERAGE: &str = "The coverage of";

/// Simulated samples per population for [`interval_coverage`]: its Monte Carlo standard error at 95% is
/// 0.7 points.
const COVERAGE_SAMPLES: usize = 1000;

/// The largest seed count simulated: past it every method is at its large-sample coverage.
const COVERAGE_MAX_SEEDS: usize = 100;

/// The interval method of the sweep's bands and intervals of the mean, where it was measured to hold its
/// level, and its coverage measured now at the sweep's seed count on the populations of `rgoal coverage
/// --simulated` (a fixed stream: the same table every time).
pub(crate) fn interval_coverage(method: MeanInterval, seeds: usize) -> Vec<Block> {
    let n = seeds.clamp(2, COVERAGE_MAX_SEEDS);
    let cells: Vec<(Population, f64)> = Population::ALL
        .into_par_iter()
        .enumerate()
        .map(|(k, population)| {
            let mut rng = seeded_stream(16, 0xC0FE_0001, k as u64);
            (
                population,
                coverage(method, population, n, COVERAGE_SAMPLES, RESAMPLES / 2, &mut rng),
            )
        })
        .collect();
    // What the measurement says at this count, in words: the populations it holds on, and those it
    // does not (a share below 92.5% is short of 95% by more than three of the measurement's standard
    // errors).
    let short: Vec<String> = cells
        .iter()
        .filter(|(_, c)| *c < 0.925)
        .map(|(p, c)| format!("{} on {} scores", pct(*c), p.name()))
        .collect();
    let held: Vec<f64> = cells.iter().filter(|(_, c)| *c >= 0.925).map(|(_, c)| *c).collect();
    let mut first = vec![text(format!("Bands and intervals of the mean: {}. ", method.label()))];
    let at = if n == seeds {
        format!("At this sweep's {seeds} seeds")
    } else {
        format!("At {n} seeds (this sweep has {seeds})")
    };
    let held_text = match (held.first(), held.len()) {
        (None, _) => String::new(),
        (Some(_), k) => format!(
            "it covers {} to {} on {k} of the {} simulated populations",
            pct(held.iter().copied().fold(f64::INFINITY, f64::min)),
            pct(held.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
            cells.len()
        ),
    };
    match (short.is_empty(), held_text.is_empty()) {
        (true, _) => first.push(text(format!("{at} {held_text}: it holds its level here."))),
        (false, true) => first.push(Inline::Warning(format!(
            "{at} it falls short of 95% on every population ({}): its bands are indicative only.",
            short.join(", ")
        ))),
        (false, false) => {
            first.push(text(format!("{at} {held_text}, ")));
            first.push(Inline::Warning(format!("but only {}", short.join(", "))));
            first.push(text("."));
        }
    }
    let rows = cells.iter().map(|(p, c)| vec![p.name().to_string(), pct(*c)]).collect();
    vec![
        heading("Intervals"),
        Block::Paragraph(first),
        Block::Details {
            summary: format!("{COVERAGE} the {} at n = {n}, as measured", method.label()),
            blocks: vec![
                Block::Note(vec![
                    text(format!(
                        "Measured on {COVERAGE_SAMPLES} simulated samples of each population (a share of 95% is its \
                         target; the measurement's own standard error is 0.7 points); "
                    )),
                    code(format!("rgoal coverage --simulated --sizes {n}")),
                    text(" measures every method."),
                ]),
                table(&["population", &format!("coverage at n = {n}")], rows),
            ],
        },
    ]
}

/// A share as a percentage with one decimal.
fn pct(share: f64) -> String {
    format!("{:.1}%", 100.0 * share)
}
