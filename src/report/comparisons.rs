//! A report's statistics: the comparison of each axis as `rgoal compare DIR --by AXIS` prints it, and
//! the measured coverage of the sweep's interval method at its seed count.

use std::path::Path;

use rayon::prelude::*;

use super::document::{Block, Inline, code, heading, table, text};
use super::sweep::{SHOWN, highest_and_lowest};
use crate::base::rng::seeded_stream;
use crate::stats::MeanInterval;
use crate::stats::coverage::{Population, coverage};
use crate::study::StudyError;
use crate::study::compare::{CompareOptions, Estimate, Metric, RESAMPLES, compare_dirs};

/// The comparison of the final score along each of `axes`.
pub(crate) fn comparisons(dir: &Path, axes: &[String]) -> Result<Vec<Block>, StudyError> {
    let mut blocks = Vec::new();
    for axis in axes {
        let opts = CompareOptions {
            by: axis.clone(),
            metric: Metric::Final,
            resamples: RESAMPLES,
            ..CompareOptions::default()
        };
        let c = compare_dirs(&[dir.to_path_buf()], &opts)?;
        let est = |e: Option<Estimate>| {
            e.map_or("-".to_string(), |e| {
                format!("{:.4} [{:.4}, {:.4}]", e.estimate, e.low, e.high)
            })
        };
        let rows: Vec<Vec<String>> = c
            .values
            .iter()
            .map(|v| {
                vec![
                    v.value.clone(),
                    if c.maps_resampled {
                        format!("{} ({} x {})", v.n, v.seeds, v.maps)
                    } else {
                        v.n.to_string()
                    },
                    format!("{:.5}", v.mean),
                    match (v.iqm, v.iqm_low, v.iqm_high) {
                        (Some(i), Some(l), Some(h)) => format!("{i:.5} [{l:.5}, {h:.5}]"),
                        _ => "-".into(),
                    },
                    if v.is_baseline {
                        "baseline".into()
                    } else {
                        match (v.p_improvement, v.p_low, v.p_high) {
                            (Some(p), Some(l), Some(h)) => format!("{p:.3} [{l:.3}, {h:.3}]"),
                            _ => "-".into(),
                        }
                    },
                    est(v.difference),
                    est(v.ratio),
                ]
            })
            .collect();
        // The baseline first, then the other values; past the page's size, the extremes by mean.
        let (baseline, others): (Vec<_>, Vec<_>) = rows.into_iter().zip(&c.values).partition(|(_, v)| v.is_baseline);
        let (baseline, others): (Vec<Vec<String>>, Vec<Vec<String>>) = (
            baseline.into_iter().map(|(r, _)| r).collect(),
            others.into_iter().map(|(r, _)| r).collect(),
        );
        let (others, left_out) = highest_and_lowest(others, |r| r[2].parse().unwrap_or(f64::NAN));
        let rows: Vec<Vec<String>> = baseline.into_iter().chain(others).collect();
        let how = &c.method;
        let strata = if c.strata_axes.is_empty() {
            "none".to_string()
        } else {
            c.strata_axes.join(", ")
        };
        blocks.push(Block::Heading(4, format!("final by {axis}")));
        let mut note = vec![
            text(format!(
                "Strata: {strata}; {how}; a bootstrap draws {RESAMPLES} resamples; "
            )),
            code(format!("rgoal compare DIR --by {axis}")),
            text("."),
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
        let better = format!("P(better than {})", c.baseline);
        blocks.push(table(
            &[
                axis,
                "runs",
                "mean",
                "IQM [95%]",
                &better,
                "difference [95%]",
                "ratio [95%]",
            ],
            rows,
        ));
    }
    if blocks.is_empty() {
        return Ok(blocks);
    }
    blocks.insert(0, heading("Comparisons"));
    Ok(blocks)
}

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
    let holds = method.holds_from();
    let mut first = vec![text(format!(
        "Bands and intervals of the mean: {} (rgoal measured it to hold its level from {holds} seeds",
        method.label()
    ))];
    if seeds < holds {
        first.push(text("; "));
        first.push(Inline::Warning(format!(
            "this sweep has {seeds}, so its bands are indicative only"
        )));
    }
    first.push(text(")."));
    let rows = cells
        .iter()
        .map(|(p, c)| vec![p.name().to_string(), format!("{:.1}%", 100.0 * c)])
        .collect();
    vec![
        heading("Intervals"),
        Block::Paragraph(first),
        Block::Note(vec![
            text(format!(
                "Its coverage at {n} seeds{}, measured on {COVERAGE_SAMPLES} simulated samples of each population \
                 (a share of 95% is its target; the measurement's own standard error is 0.7 points); ",
                if n == seeds {
                    String::new()
                } else {
                    format!(" (this sweep has {seeds})")
                }
            )),
            code(format!("rgoal coverage --simulated --sizes {n}")),
            text(" measures every method."),
        ]),
        table(&["population", &format!("coverage at n = {n}")], rows),
    ]
}
