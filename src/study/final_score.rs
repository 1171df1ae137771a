//! Figures of a per-run metric (`metrics.csv`): against one parameter (`--kind final`), or as a heat map
//! over two (`--kind heatmap`), a panel per value of a facet key.

use super::best::best_of;
use super::metric::Metric;
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, GridFigure, GridPanel, Series};
use crate::sweep::SweepSpec;

/// A line of the figure: its other axes' columns, its label, and the runs' values at each value of x.
type Line = (ParamColumns, String, Vec<(f64, Vec<f64>)>);

/// The value of `metric` for run `r`. A run that never reached half the best score has no
/// `steps_to_half`: it counts as its length (a lower bound), and `censored` counts it.
fn value_of(metric: Metric, r: &MetricsRow, censored: &mut usize) -> Result<f64, ConfigError> {
    if let Some(v) = metric.of(r) {
        return Ok(v);
    }
    match metric {
        Metric::StepsToHalf => {
            *censored += 1;
            Ok(r.params.get("steps").and_then(|s| s.parse().ok()).unwrap_or(0.0))
        }
        _ => Err(ConfigError::new(
            "--metric",
            format!(
                "run {} has no {}: its map's best possible score is unknown",
                r.run_id,
                metric.column()
            ),
        )),
    }
}

/// Each run's `metric` against the column `x`: per line (a value of the other axes), per value of `x`,
/// the mean over its runs and the sweep's 95% interval (cut at 0). When `x` is a column of the map
/// (`map_width`, say), the maps are not lines: each point pools the runs of every map with that value
/// (the layouts of a size, and their seeds).
pub(crate) fn final_figure(
    spec: &SweepSpec,
    runs: &[MetricsRow],
    x: &str,
    metric: Metric,
) -> Result<CurveFigure, ConfigError> {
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
    let blank = |k: &str| k == x || (ParamColumns::is_map_key(x) && ParamColumns::is_map_key(k));
    // A line per value of the other parameter columns.
    let line_of = |r: &MetricsRow| {
        let mut p = r.params.clone();
        for (i, k) in r.params.keys().iter().enumerate() {
            if blank(k) {
                p.0[i] = String::new();
            }
        }
        p
    };
    let mut censored = 0;
    let mut lines: Vec<Line> = Vec::new();
    for r in runs {
        let (key, xv, v) = (line_of(r), number(r)?, value_of(metric, r, &mut censored)?);
        let at = match lines.iter().position(|(k, _, _)| *k == key) {
            Some(i) => i,
            None => {
                // The legend template would name the x column's value: label by the other axes.
                let axes: Vec<&str> = spec.axes().into_iter().filter(|a| !blank(a)).collect();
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
        match points.iter_mut().find(|(p, _)| *p == xv) {
            Some((_, vs)) => vs.push(v),
            None => points.push((xv, vec![v])),
        }
    }
    let mut per_point = 0;
    let series: Vec<Series> = lines
        .into_iter()
        .map(|(_, label, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let points = points
                .into_iter()
                .map(|(xv, vs)| {
                    per_point = per_point.max(vs.len());
                    let m = vs.iter().sum::<f64>() / vs.len() as f64;
                    let (lo, hi) = spec.interval.interval(
                        &vs,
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
    let what = match metric {
        Metric::Final => "The final score",
        Metric::Auc => "The area under the curve",
        Metric::StepsToHalf => "Steps to half the best score",
        Metric::NormalizedFinal => "The final score / best possible",
    };
    let mut fig = CurveFigure::new(format!("{what} against {x} ({per_point} runs per point)"), series);
    let mut notes: Vec<String> = spec.plot.as_ref().and_then(|p| p.title.clone()).into_iter().collect();
    if censored > 0 {
        notes.push(format!(
            "{censored} of {} runs never reached half the best score: counted at their length (a lower bound)",
            runs.len()
        ));
    }
    fig.note = (!notes.is_empty()).then(|| notes.join("; "));
    fig.x_is_steps = false;
    fig.markers = true;
    fig.x_label = x.to_string();
    fig.y_label = format!("{} ({})", metric.label(), spec.interval.label());
    if let (Metric::Final, Some(b)) = (metric, best_of(spec)) {
        fig.references.push((
            b.main,
            format!("best possible: {:.4} (optimal routes, all pairs)", b.main),
        ));
    }
    Ok(fig)
}

/// The mean of `metric` over seeds per pair of values of `x` and `y`, a panel per value of `facet`.
/// The sweep's other axes must take one value among `runs` (filter them), so that a cell never averages
/// different settings; every panel shares one colour scale.
pub(crate) fn heatmap_figure(
    spec: &SweepSpec,
    runs: &[MetricsRow],
    (x, y): (&str, &str),
    metric: Metric,
    facet: Option<&str>,
) -> Result<GridFigure, ConfigError> {
    // When a drawn key is a column of the map, a cell pools the maps that share its value.
    let pooled = [Some(x), Some(y), facet]
        .into_iter()
        .flatten()
        .any(ParamColumns::is_map_key);
    let others: Vec<&str> = spec
        .axes()
        .into_iter()
        .filter(|a| *a != x && *a != y && Some(*a) != facet && !(pooled && ParamColumns::is_map_key(a)))
        .collect();
    for a in &others {
        let values = distinct(runs.iter().filter_map(|r| r.params.get(a)));
        if values.len() > 1 {
            return Err(ConfigError::new(
                "--filter",
                format!(
                    "the axis {a} has {} values here ({}): a cell would average them; choose one with --filter {a}=VALUE (or --facet {a})",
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
    let facets: Vec<Option<String>> = match facet {
        Some(f) => ordered(f).into_iter().map(Some).collect(),
        None => vec![None],
    };
    let mut censored = 0;
    let mut seeds = 0;
    let mut panels = Vec::new();
    for value in &facets {
        let mut sums = vec![(0.0f64, 0usize); xs.len() * ys.len()];
        for r in runs
            .iter()
            .filter(|r| value.is_none() || r.params.get(facet.unwrap_or("")) == value.as_deref())
        {
            let i = xs
                .iter()
                .position(|v| Some(v.as_str()) == r.params.get(x))
                .expect("a value of x");
            let j = ys
                .iter()
                .position(|v| Some(v.as_str()) == r.params.get(y))
                .expect("a value of y");
            let cell = &mut sums[j * xs.len() + i];
            cell.0 += value_of(metric, r, &mut censored)?;
            cell.1 += 1;
        }
        seeds = sums.iter().map(|c| c.1).max().unwrap_or(0).max(seeds);
        panels.push(GridPanel {
            title: match (facet, value) {
                (Some(f), Some(v)) => format!("{f} = {v}"),
                _ => String::new(),
            },
            cells: sums.into_iter().map(|(s, n)| (n > 0).then(|| s / n as f64)).collect(),
        });
    }
    let fixed: Vec<String> = others
        .iter()
        .filter_map(|a| runs.first().and_then(|r| r.params.get(a)).map(|v| format!("{a} = {v}")))
        .collect();
    let mut note = match metric {
        Metric::Final => "episodes per step over the last 10% of the main phase".to_string(),
        m => format!("{} ({})", m.label(), m.column()),
    };
    if !fixed.is_empty() {
        note = format!("{note}; {}", fixed.join(", "));
    }
    if censored > 0 {
        note = format!("{note}; {censored} runs never reached half: counted at their length");
    }
    let name = match metric {
        Metric::Final => "final score".to_string(),
        m => m.column().to_string(),
    };
    Ok(GridFigure {
        title: format!("The {name} over {x} and {y} (mean over {seeds} seeds)"),
        note: Some(note),
        x_label: x.to_string(),
        y_label: y.to_string(),
        x_values: xs,
        y_values: ys,
        width: if panels.len() > 1 {
            1000 * panels.len().min(3) as u32
        } else {
            1600
        },
        height: 1000 * panels.len().div_ceil(3) as u32,
        panels,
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
