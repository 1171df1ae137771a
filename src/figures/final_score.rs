//! Figures of a per-run metric (`metrics.csv`) against one parameter (`--kind final`), a panel per value
//! of a facet key; the heat map over two is `heatmap.rs`.

use super::best::best_of;
use super::drawn::Drawn;
use crate::analysis::compare::MapsAs;
use crate::analysis::metric::Metric;
use crate::analysis::metric::{missing_column, no_value};
use crate::analysis::select::{CLASS_COLUMNS, distinct, follows, steps_follow_pretrain};
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, Series};
use crate::stats::layouts::{MIN_LAYOUTS, layout_mean_interval, too_few_layouts};
use crate::sweep::SweepSpec;

/// The value of `metric` for run `r`. A run that never reached half the best score has no time to
/// half: it counts as its budget (a lower bound), and `censored` counts it.
pub(super) fn value_of(metric: Metric, r: &MetricsRow, censored: &mut usize) -> Result<f64, ConfigError> {
    if let Some(v) = metric.of(r) {
        return Ok(v);
    }
    if !metric.censored() {
        return Err(no_value(metric, r));
    }
    missing_column(metric, r)?;
    *censored += 1;
    Ok(metric.budget(r))
}

/// A point of a line: x, the value as written, and the runs' values by map.
type Point = (f64, String, Vec<(String, Vec<String>, f64)>);

/// Each run's `metric` against the column `x`: per line (a value of the other axes), per value of `x`,
/// the mean over its runs and its 95% interval (cut at 0), in the panel titled `panel`, and the numbers
/// drawn. Generated maps are replicates (unless `maps` says they are fixed): a point pools the layouts
/// of its setting and its interval is over them (Student's t on the layout means); else the sweep's
/// interval over its runs. When `x` is a column of the map (`map_width`, say), the
/// maps are never lines.
pub(crate) fn final_figure(
    spec: &SweepSpec,
    runs: &[&MetricsRow],
    x: &str,
    metric: Metric,
    maps: MapsAs,
    panel: &str,
) -> Result<(CurveFigure, Vec<Drawn>), ConfigError> {
    let generated = runs.first().is_some_and(|r| r.params.layout().generator);
    let pooled = maps.pools(generated);
    let mut censored = 0;
    let lines = lines_of(spec, runs, x, metric, pooled, &mut censored)?;
    let Summary {
        series,
        drawn,
        mut xs,
        per,
        resampled,
    } = summarise(spec, lines, (x, metric), pooled, panel)?;
    let method = if resampled {
        "maps as replicates: 95% intervals by Student's t on the layout means"
    } else {
        spec.interval.label()
    };
    let mut fig = CurveFigure::new(format!("The {} against {x}", metric.short()), series);
    if !panel.is_empty() {
        fig.title = panel.to_string();
    }
    fig.note = Some(final_note(
        spec,
        metric,
        &format!("{per}; {method}"),
        censored,
        runs.len(),
    ));
    fig.x_is_steps = false;
    fig.markers = true;
    fig.x_label = x.to_string();
    fig.y_label = metric.label();
    xs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Every value of x as a tick: the figure's x scale keeps them, or drops them on a long linear axis.
    fig.x_ticks = Some(xs);
    if let (Metric::Final, Some(b)) = (metric, best_of(spec)) {
        fig.references.push((
            b.main,
            format!("best possible: {:.4} (optimal routes, all pairs)", b.main),
        ));
    }
    Ok((fig, drawn))
}

/// A line of a final-score figure: the runs' parameters with the columns that are not lines emptied, its
/// label, and its points in the order first met.
struct Line {
    key: ParamColumns,
    label: String,
    points: Vec<Point>,
}

/// The runs grouped into lines (a value of the other axes each) and, within a line, into points (a
/// value of `x` each), with each run's value of `metric`; `censored` counts the runs with no value.
fn lines_of(
    spec: &SweepSpec,
    runs: &[&MetricsRow],
    x: &str,
    metric: Metric,
    pooled: bool,
    censored: &mut usize,
) -> Result<Vec<Line>, ConfigError> {
    let number = |r: &MetricsRow| -> Result<f64, ConfigError> {
        let v = r.params.get(x).unwrap_or("");
        v.parse().map_err(|_| {
            ConfigError::option(
                "x",
                format!(
                    "column {x} holds {v:?}, not a number: kind final needs a numeric column such as depth or alpha"
                ),
            )
        })
    };
    let derived = steps_follow_pretrain(runs);
    // A map's columns that follow from x (its height, when x is its width) are no lines of their own.
    let following: Vec<&str> = r_keys(runs)
        .into_iter()
        .filter(|k| ParamColumns::is_map_key(k) && follows(runs, x, k))
        .collect();
    let blank = |k: &str| {
        (derived && k == "steps")
            || k == x
            || following.contains(&k)
            || (ParamColumns::is_map_key(x) && !pooled && ParamColumns::is_map_key(k))
            || ((pooled || ParamColumns::is_map_key(x)) && (k == "map" || k == "map_seed"))
    };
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
    let class_of = |r: &MetricsRow| -> Vec<String> {
        CLASS_COLUMNS
            .iter()
            .map(|a| r.params.get(a).unwrap_or("").to_string())
            .collect()
    };
    // The legend template would name the x column's value: lines are labelled by the other axes.
    let axes = label_keys(spec, runs, &blank);
    let mut lines: Vec<Line> = Vec::new();
    for r in runs {
        let (key, xv, v) = (line_of(r), number(r)?, value_of(metric, r, censored)?);
        let at = match lines.iter().position(|l| l.key == key) {
            Some(i) => i,
            None => {
                let label = if axes.is_empty() {
                    "mean over seeds".to_string()
                } else {
                    axes.iter()
                        .map(|k| format!("{k}={}", r.params.get(k).unwrap_or("")))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                lines.push(Line {
                    key,
                    label,
                    points: Vec::new(),
                });
                lines.len() - 1
            }
        };
        let points = &mut lines[at].points;
        let map = r.params.get("map").unwrap_or("").to_string();
        let entry = (map, class_of(r), v);
        match points.iter_mut().find(|(p, _, _)| *p == xv) {
            Some((_, _, vs)) => vs.push(entry),
            None => points.push((xv, r.params.get(x).unwrap_or("").to_string(), vec![entry])),
        }
    }
    Ok(lines)
}

/// The lines as drawn: a series per line (its points in order of x, each the mean and its interval),
/// the numbers drawn, the values of x with their text, what a point rests on, and whether any point
/// resampled maps.
struct Summary {
    series: Vec<Series>,
    drawn: Vec<Drawn>,
    xs: Vec<(f64, String)>,
    per: String,
    resampled: bool,
}

fn summarise(
    spec: &SweepSpec,
    lines: Vec<Line>,
    (x, metric): (&str, Metric),
    pooled: bool,
    panel: &str,
) -> Result<Summary, ConfigError> {
    let (mut per_point, mut seeds, mut most_maps) = (0, 0, 0);
    let mut resampled = false;
    let mut drawn = Vec::new();
    let mut xs: Vec<(f64, String)> = Vec::new();
    let mut series: Vec<Series> = Vec::with_capacity(lines.len());
    for Line { label, mut points, key } in lines {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The line's own axes, for the data's columns (x's is the point's).
        let line_keys: Vec<(String, String)> = crate::figures::sweep_curves::data_keys(spec, Some(&key))
            .into_iter()
            .filter(|k| *k != x)
            .map(|k| (k.to_string(), key.get(k).unwrap_or("").to_string()))
            .collect();
        let mut drawn_points = Vec::with_capacity(points.len());
        for (xv, written, entries) in points {
            let (vs, names, m, (lo, hi)) = point_interval(spec, &entries, pooled)?;
            per_point = per_point.max(vs.len());
            most_maps = most_maps.max(names.len());
            seeds = seeds.max(vs.len() / names.len().max(1));
            resampled |= pooled && names.len() > 1;
            if !xs.iter().any(|(p, _)| *p == xv) {
                xs.push((xv, written.clone()));
            }
            let mut d = Drawn::mean(panel, &label, &written, m, Some((lo.max(0.0), hi)), vs.len());
            d.keys = line_keys.clone();
            d.keys.push((x.to_string(), written));
            d.metric = metric.column().to_string();
            (d.n_maps, d.n_seeds) = (names.len().max(1), vs.len() / names.len().max(1));
            d.method = match pooled && names.len() > 1 {
                true => "Student's t on the layout means".to_string(),
                false => spec.interval.label().to_string(),
            };
            drawn.push(d);
            drawn_points.push((xv, m, lo.max(0.0), hi));
        }
        series.push(Series {
            label,
            colour: None,
            style: None,
            points: drawn_points,
        });
    }
    let per = if most_maps > 1 && pooled {
        format!("{most_maps} layouts x {seeds} seeds per point")
    } else {
        format!("{per_point} runs per point")
    };
    Ok(Summary {
        series,
        drawn,
        xs,
        per,
        resampled,
    })
}

/// A final-score figure's note: the config's title, what each point rests on, and what to know of
/// censored runs and the metric's direction.
fn final_note(spec: &SweepSpec, metric: Metric, points: &str, censored: usize, runs: usize) -> String {
    let mut notes: Vec<String> = spec.plot.as_ref().and_then(|p| p.title.clone()).into_iter().collect();
    notes.push(points.to_string());
    if censored > 0 {
        notes.push(format!(
            "{censored} of {runs} runs never reached half the best score: counted at their length (a lower bound)"
        ));
    }
    if metric.lower_is_better() {
        notes.push("lower is better".into());
    }
    notes.join("; ")
}

/// A point as drawn: its runs' values, their maps, the mean and its 95% interval.
type PointDrawn = (Vec<f64>, Vec<String>, f64, (f64, f64));

/// A point's runs (their values and maps), their mean and its 95% interval: Student's t on the layout
/// means where the point pools several maps as replicates (refused where they are too few for it), else
/// by the sweep's interval.
fn point_interval(
    spec: &SweepSpec,
    entries: &[(String, Vec<String>, f64)],
    pooled: bool,
) -> Result<PointDrawn, ConfigError> {
    let vs: Vec<f64> = entries.iter().map(|e| e.2).collect();
    let names = distinct(entries.iter().map(|e| e.0.as_str()));
    let m = vs.iter().sum::<f64>() / vs.len() as f64;
    let mut rng = crate::base::rng::seeded_stream(0xF1A1, 0, 0);
    let interval = if pooled && names.len() > 1 {
        over_layouts(entries, &names)?
    } else {
        spec.interval.interval(&vs, spec.bootstrap as usize, &mut rng)
    };
    Ok((vs, names, m, interval))
}

/// The 95% interval of the mean of a point's runs over its layouts: each map's mean over its runs is one
/// observation, grouped by generator setting (`crate::stats::layouts`).
fn over_layouts(entries: &[(String, Vec<String>, f64)], names: &[String]) -> Result<(f64, f64), ConfigError> {
    let per_map: Vec<(Vec<String>, f64)> = names
        .iter()
        .map(|n| {
            let these: Vec<&(String, Vec<String>, f64)> = entries.iter().filter(|e| e.0 == *n).collect();
            (
                these[0].1.clone(),
                these.iter().map(|e| e.2).sum::<f64>() / these.len() as f64,
            )
        })
        .collect();
    let class_keys = distinct_keys(per_map.iter().map(|(c, _)| c));
    let classes: Vec<Vec<f64>> = class_keys
        .iter()
        .map(|k| per_map.iter().filter(|(c, _)| c == k).map(|(_, v)| *v).collect())
        .collect();
    if names.len() < MIN_LAYOUTS || classes.iter().any(|c| c.len() < 2) {
        let what = format!(
            "a point's {} layouts (in {} generator settings)",
            names.len(),
            classes.len()
        );
        return Err(ConfigError::option("maps", too_few_layouts(&what)));
    }
    Ok(layout_mean_interval(&classes).1)
}

fn distinct_keys<'a>(keys: impl Iterator<Item = &'a Vec<String>>) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    for k in keys {
        if !out.contains(k) {
            out.push(k.clone());
        }
    }
    out
}

/// The column names of `runs`' rows.
fn r_keys(runs: &[&MetricsRow]) -> Vec<&'static str> {
    runs.first().map(|r| r.params.keys()).unwrap_or_default()
}

/// The columns a final-score figure labels its lines by: the config's axes that are not blanked, and the
/// map generator's settings that vary (a landmark count is an axis of its own), one of any two that
/// determine each other.
fn label_keys<'a>(spec: &SweepSpec, runs: &[&MetricsRow], blank: &dyn Fn(&str) -> bool) -> Vec<&'a str> {
    let mut axes: Vec<&str> = spec.axes().into_iter().filter(|a| !blank(a)).collect();
    for k in CLASS_COLUMNS {
        let twin = axes.iter().any(|a| follows(runs, a, k) && follows(runs, k, a));
        if !blank(k) && !twin && distinct(runs.iter().map(|r| r.params.get(k).unwrap_or(""))).len() > 1 {
            axes.push(k);
        }
    }
    axes
}
