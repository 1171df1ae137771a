//! Figures of each run's final score (`metrics.csv`): against one parameter (`--kind final`), or as a
//! heat map over two (`--kind heatmap`).

use super::best::best_of;
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, GridFigure, Series};
use crate::sweep::SweepSpec;

/// A line of the final-score figure: its other axes' columns, its label, and the seeds' final scores at
/// each value of x.
type FinalLine = (ParamColumns, String, Vec<(f64, Vec<f64>)>);

/// Each run's final score against the column `x`: per line (a value of the other axes), per value of
/// `x`, the mean over its seeds and the sweep's 95% interval (cut at 0).
pub(crate) fn final_figure(spec: &SweepSpec, runs: &[MetricsRow], x: &str) -> Result<CurveFigure, ConfigError> {
    let number = |r: &MetricsRow| -> Result<f64, ConfigError> {
        let v = r.params.get(x).unwrap_or("");
        v.parse().map_err(|_| {
            ConfigError::new(
                "--x",
                format!(
                    "column {x} holds {v:?}, not a number: --kind final needs a numeric column such as depth or alpha"
                ),
            )
        })
    };
    // A line per value of the other parameter columns.
    let line_of = |r: &MetricsRow| {
        let mut p = r.params.clone();
        let i = p.keys().iter().position(|h| *h == x).expect("a known key");
        p.0[i] = String::new();
        p
    };
    let mut lines: Vec<FinalLine> = Vec::new();
    for r in runs {
        let (key, xv) = (line_of(r), number(r)?);
        let at = match lines.iter().position(|(k, _, _)| *k == key) {
            Some(i) => i,
            None => {
                // The legend template would name the x column's value: label by the other axes.
                let axes: Vec<&str> = spec.axes().into_iter().filter(|a| *a != x).collect();
                let label = if axes.is_empty() {
                    "mean over seeds".to_string()
                } else {
                    axes.iter()
                        .map(|k| format!("{k}={}", r.params.get(k).unwrap_or("")))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                lines.push((key, label, Vec::new()));
                lines.len() - 1
            }
        };
        let points = &mut lines[at].2;
        match points.iter_mut().find(|(v, _)| *v == xv) {
            Some((_, finals)) => finals.push(r.metrics.final_),
            None => points.push((xv, vec![r.metrics.final_])),
        }
    }
    let mut seeds = 0;
    let series: Vec<Series> = lines
        .into_iter()
        .map(|(_, label, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let points = points
                .into_iter()
                .map(|(xv, finals)| {
                    seeds = seeds.max(finals.len());
                    let m = finals.iter().sum::<f64>() / finals.len() as f64;
                    let (lo, hi) = spec.interval.interval(
                        &finals,
                        spec.bootstrap as usize,
                        &mut crate::base::rng::run_rng(0xF1A1, 0, 0),
                    );
                    (xv, m, lo.max(0.0), hi)
                })
                .collect();
            Series {
                label,
                colour: None,
                points,
            }
        })
        .collect();
    let mut fig = CurveFigure::new(format!("The final score against {x} ({seeds} seeds)"), series);
    fig.note = spec.plot.as_ref().and_then(|p| p.title.clone());
    fig.x_is_steps = false;
    fig.markers = true;
    fig.x_label = x.to_string();
    fig.y_label = format!("final score, episodes per step ({})", spec.interval.label());
    if let Some(b) = best_of(spec) {
        fig.references.push((
            b.main,
            format!("best possible: {:.4} (optimal routes, all pairs)", b.main),
        ));
    }
    Ok(fig)
}

/// The mean final score over seeds per pair of values of `x` and `y`. The sweep's other axes must take
/// one value among `runs` (filter them), so that a cell never averages different settings.
pub(crate) fn heatmap_figure(
    spec: &SweepSpec,
    runs: &[MetricsRow],
    x: &str,
    y: &str,
) -> Result<GridFigure, ConfigError> {
    let others: Vec<&str> = spec.axes().into_iter().filter(|a| *a != x && *a != y).collect();
    for a in &others {
        let values = distinct(runs.iter().filter_map(|r| r.params.get(a)));
        if values.len() > 1 {
            return Err(ConfigError::new(
                "--filter",
                format!(
                    "the axis {a} has {} values here ({}): a cell would average them; choose one with --filter {a}=VALUE",
                    values.len(),
                    values.join(", ")
                ),
            ));
        }
    }
    // Values in numeric order when they are numbers, else as they first appear.
    let ordered = |key: &str| {
        let mut v = distinct(runs.iter().filter_map(|r| r.params.get(key)));
        if v.iter().all(|s| s.parse::<f64>().is_ok()) {
            v.sort_by(|a, b| {
                a.parse::<f64>()
                    .unwrap_or(0.0)
                    .total_cmp(&b.parse::<f64>().unwrap_or(0.0))
            });
        }
        v
    };
    let (xs, ys) = (ordered(x), ordered(y));
    let mut sums = vec![(0.0f64, 0usize); xs.len() * ys.len()];
    for r in runs {
        let i = xs
            .iter()
            .position(|v| Some(v.as_str()) == r.params.get(x))
            .expect("a value of x");
        let j = ys
            .iter()
            .position(|v| Some(v.as_str()) == r.params.get(y))
            .expect("a value of y");
        let cell = &mut sums[j * xs.len() + i];
        cell.0 += r.metrics.final_;
        cell.1 += 1;
    }
    let seeds = sums.iter().map(|c| c.1).max().unwrap_or(0);
    let fixed: Vec<String> = others
        .iter()
        .filter_map(|a| runs.first().and_then(|r| r.params.get(a)).map(|v| format!("{a} = {v}")))
        .collect();
    Ok(GridFigure {
        title: format!("The final score over {x} and {y} (mean over {seeds} seeds)"),
        note: Some(if fixed.is_empty() {
            "episodes per step over the last 10% of the main phase".to_string()
        } else {
            format!(
                "episodes per step over the last 10% of the main phase; {}",
                fixed.join(", ")
            )
        }),
        x_label: x.to_string(),
        y_label: y.to_string(),
        x_values: xs,
        y_values: ys,
        cells: sums.into_iter().map(|(s, n)| (n > 0).then(|| s / n as f64)).collect(),
        width: 1600,
        height: 1000,
    })
}

/// The distinct values, in the order they first appear.
pub(crate) fn distinct<'a>(values: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for v in values {
        if !out.iter().any(|o| o == v) {
            out.push(v.to_string());
        }
    }
    out
}
