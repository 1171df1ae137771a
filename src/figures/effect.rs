//! The effect figure (`plot --kind effect`): the effect of one axis (`--by`, a value against a baseline)
//! on a per-run metric, against another axis (`--x`), a line per value of the remaining axes, each point
//! with its 95% interval and a reference line at no effect. It answers an interaction question ("how
//! does the benefit of calls depend on the number of landmarks, with and without thought-mode?") in one
//! picture; every point is the `compare` of its runs, so the figure and `compare --filter` agree.

use super::drawn::Drawn;
use crate::analysis::StudyError;
use crate::analysis::compare::{CompareOptions, Compared, Estimate, MapsAs, compare_rows};
use crate::analysis::metric::Metric;
use crate::analysis::select::{distinct, follows, numeric_order, steps_follow_pretrain};
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, Series};

pub use super::plotted::Effect;

/// How an effect figure is made.
#[derive(Clone, Debug)]
pub(crate) struct EffectOptions<'a> {
    pub x: &'a str,
    pub by: &'a str,
    pub baseline: Option<String>,
    pub metric: Metric,
    pub effect: Effect,
    pub maps: MapsAs,
    pub resamples: usize,
    /// The legend template (`{key}` becomes a series' value of key).
    pub legend: Option<String>,
}

/// The effect of `o.by` against `o.x` among `runs` (one panel, titled `panel`), and the numbers drawn.
pub(crate) fn effect_panel(
    runs: &[&MetricsRow],
    o: &EffectOptions,
    panel: &str,
) -> Result<(CurveFigure, Vec<Drawn>), StudyError> {
    let (by_values, baseline) = values_and_baseline(runs, o)?;
    let others: Vec<&String> = by_values.iter().filter(|v| **v != baseline).collect();
    let xs = numeric_order(distinct(runs.iter().filter_map(|r| r.params.get(o.x))));
    let numeric: Option<Vec<f64>> = xs.iter().map(|v| v.parse::<f64>().ok()).collect();
    let position = |i: usize| numeric.as_ref().map_or(i as f64, |n| n[i]);
    let line_axes = line_axes(runs, o);
    let line_of = |r: &MetricsRow| -> Vec<String> {
        line_axes
            .iter()
            .map(|a| r.params.get(a).unwrap_or("").to_string())
            .collect()
    };
    let lines = distinct_lines(runs.iter().map(|r| line_of(r)));
    // A series per line and value: refused before its effects are resampled (999 of them once took 11 s
    // to be refused).
    if lines.len() * others.len() > super::plotted::MAX_SERIES {
        return Err(StudyError::TooManySeries(lines.len() * others.len()));
    }
    let mut series = Vec::new();
    let mut drawn = Vec::new();
    let mut counts = Counts {
        seeds: 0,
        maps: 0,
        censored: 0,
        resampled: false,
        method: String::new(),
    };
    for line in &lines {
        for value in &others {
            let label = label(o, &line_axes, line, value, &baseline, others.len());
            let mut points = Vec::new();
            for (i, xv) in xs.iter().enumerate() {
                let cell: Vec<&MetricsRow> = runs
                    .iter()
                    .copied()
                    .filter(|r| r.params.get(o.x) == Some(xv.as_str()) && line_of(r) == *line)
                    .filter(|r| r.params.get(o.by).is_some_and(|v| v == value.as_str() || v == baseline))
                    .collect();
                let has = |v: &str| cell.iter().any(|r| r.params.get(o.by) == Some(v));
                if !has(value) || !has(&baseline) {
                    continue;
                }
                let (e, mine, base) = cell_effect(&cell, o, value, &baseline, &mut counts)?;
                points.push((position(i), e.estimate, e.low, e.high));
                let mut d = Drawn::mean(panel, &label, xv, e.estimate, Some((e.low, e.high)), mine.n);
                d.keys = line_axes
                    .iter()
                    .zip(line.iter())
                    .map(|(k, v)| (k.to_string(), v.clone()))
                    .chain([(o.x.to_string(), xv.clone()), (o.by.to_string(), value.to_string())])
                    .collect();
                d.statistic = o.effect.name().to_string();
                d.metric = o.metric.column().to_string();
                d.baseline = baseline.clone();
                d.n_baseline = Some(base.n);
                (d.n_maps, d.n_seeds) = (mine.maps.max(1), mine.seeds);
                d.method = method_of_effect(&counts.method, o.effect);
                drawn.push(d);
            }
            series.push(Series {
                label,
                points,
                colour: None,
                style: None,
            });
        }
    }
    // A figure the data cannot give is refused, never drawn empty.
    if series.iter().all(|s| s.points.is_empty()) {
        return Err(nothing_to_draw(o, panel, &baseline, &line_axes));
    }
    let mut fig = CurveFigure::new(String::new(), series);
    annotate(&mut fig, o, panel, &baseline, counts);
    note_unbounded(&mut fig, o);
    // Every value of x as a tick: the figure's x scale keeps them, or drops them on a long linear axis.
    fig.x_ticks = Some(xs.iter().enumerate().map(|(i, v)| (position(i), v.clone())).collect());
    Ok((fig, drawn))
}

/// The distinct lines among `lines` (each a line's values of its axes), in the axes' order.
fn distinct_lines(lines: impl Iterator<Item = Vec<String>>) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    let mut seen: std::collections::HashSet<Vec<String>> = std::collections::HashSet::new();
    for l in lines {
        if seen.insert(l.clone()) {
            out.push(l);
        }
    }
    out.sort_by(|a, b| compare_values(a, b));
    out
}

/// The refusal of an effect figure no point of which has runs of both a value and its baseline: what
/// to filter, or to draw against.
fn nothing_to_draw(o: &EffectOptions, panel: &str, baseline: &str, line_axes: &[&str]) -> StudyError {
    let within = if panel.is_empty() {
        String::new()
    } else {
        format!(" in {panel}")
    };
    ConfigError::option(
        "filter",
        format!(
            "no point has runs of both a value of {by} and its baseline {baseline}{within}: each value of {by} ran at \
             other settings of the other axes ({}); filter those axes to one value, or draw the effect against \
             another x",
            line_axes.join(", "),
            by = o.by,
        ),
    )
    .into()
}

/// Says in the figure's note where an interval is drawn to the axis's edge because it is unbounded there
/// (a layout's mean of 0 has no log ratio).
fn note_unbounded(fig: &mut CurveFigure, o: &EffectOptions) {
    let unbounded = fig
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .any(|p| !p.2.is_finite() || !p.3.is_finite() || (o.effect == Effect::Ratio && p.2 <= 0.0));
    if unbounded {
        let why =
            "an interval drawn to the axis's edge is unbounded there: a layout's mean is 0, so its ratio has no log";
        fig.note = Some(fig.note.take().map_or(why.to_string(), |n| format!("{n}; {why}")));
    }
}

/// The axes an effect figure draws a line per value of: the varying ones but x and `by`, and not the
/// layout of a generated map when maps are replicates (the points pool the layouts, and their intervals
/// resample them).
fn line_axes<'a>(runs: &[&'a MetricsRow], o: &EffectOptions) -> Vec<&'a str> {
    let generated = runs.first().is_some_and(|r| r.params.layout().generator);
    let pooled_maps = o.maps.pools(generated) || ParamColumns::is_map_key(o.x);
    let derived = steps_follow_pretrain(runs);
    ParamColumns::varying(runs.iter().map(|r| &r.params))
        .into_iter()
        .filter(|a| *a != o.x && *a != o.by && !(pooled_maps && (*a == "map" || *a == "map_seed")))
        .filter(|a| !(derived && *a == "steps"))
        // A map's column that follows from x or from by (its height, when x or by is its width) is no
        // line of its own: split by it, no point would hold both arms.
        .filter(|a| !(ParamColumns::is_map_key(a) && (follows(runs, o.x, a) || follows(runs, o.by, a))))
        .collect()
}

/// The effect of `value` against the baseline at one point, from the point's runs of either (`cell`),
/// and how many runs it rests on; `counts` takes in what the point rests on.
fn cell_effect(
    cell: &[&MetricsRow],
    o: &EffectOptions,
    value: &str,
    baseline: &str,
    counts: &mut Counts,
) -> Result<(Estimate, Compared, Compared), StudyError> {
    let opts = CompareOptions {
        by: o.by.to_string(),
        metric: o.metric,
        baseline: Some(baseline.to_string()),
        resamples: o.resamples,
        filters: Vec::new(),
        within: Vec::new(),
        maps: o.maps,
    };
    let c = compare_rows(cell, &opts)?;
    counts.resampled |= c.maps_resampled;
    counts.method = c.method.clone();
    let find = |v: &str| c.values.iter().find(|x| x.value == v).expect("a value of the cell");
    let (mine, base): (&Compared, &Compared) = (find(value), find(baseline));
    let e = match o.effect {
        Effect::Ratio => mine.ratio,
        Effect::Difference => mine.difference,
    }
    .expect("a value other than the baseline has an effect");
    counts.seeds = counts.seeds.max(mine.seeds).max(base.seeds);
    counts.maps = counts.maps.max(mine.maps).max(base.maps);
    counts.censored += mine.censored + base.censored;
    Ok((e, mine.clone(), base.clone()))
}

/// The values of `o.by` among `runs` in numeric order, and the baseline among them (by default the
/// first); refused where there is no effect to draw.
fn values_and_baseline(runs: &[&MetricsRow], o: &EffectOptions) -> Result<(Vec<String>, String), StudyError> {
    if o.x == o.by {
        return Err(ConfigError::option("x", "is the key whose effect is drawn (by): give another key").into());
    }
    let by_values = numeric_order(distinct(runs.iter().filter_map(|r| r.params.get(o.by))));
    if by_values.len() < 2 {
        return Err(ConfigError::option(
            "by",
            format!("{} takes one value in these runs: there is no effect to draw", o.by),
        )
        .into());
    }
    let baseline = o.baseline.clone().unwrap_or_else(|| by_values[0].clone());
    if !by_values.contains(&baseline) {
        return Err(ConfigError::option(
            "baseline",
            format!(
                "{} has no value {baseline:?}; its values are {}",
                o.by,
                by_values.join(", ")
            ),
        )
        .into());
    }
    Ok((by_values, baseline))
}

/// What an effect figure's points rest on: the most seeds and maps behind a value at a point, the
/// censored runs, and whether the intervals resampled maps.
struct Counts {
    seeds: usize,
    maps: usize,
    censored: usize,
    resampled: bool,
    /// How the points' intervals were computed (the compare's words, the last point's).
    method: String,
}

/// The effect figure's title (or the panel's), axes, no-effect line and notes.
fn annotate(fig: &mut CurveFigure, o: &EffectOptions, panel: &str, baseline: &str, c: Counts) {
    let Counts {
        seeds,
        maps,
        censored,
        method,
        ..
    } = c;
    let what = o.metric.short();
    let per_point = if maps > 1 {
        format!("{seeds} seeds x {maps} maps per value and point")
    } else {
        format!("{seeds} seeds per value and point")
    };
    fig.title = panel_title(panel, format!("The effect of {} on the {what}, against {}", o.by, o.x));
    fig.x_is_steps = false;
    fig.markers = true;
    fig.y_from_zero = false;
    fig.x_label = o.x.to_string();
    // The intervals drawn are of the effect drawn: the method's words for it.
    let over_layouts = method.starts_with("maps as replicates");
    let method = method_of_effect(&method, o.effect);
    let mean = if censored > 0 { "restricted mean" } else { "mean" };
    // The metric is the title's; the axis says what the number is: over layouts a ratio is
    // the geometric mean of each layout's ratio of means, not a ratio of two pooled means.
    fig.y_label = match (o.effect, over_layouts) {
        (Effect::Ratio, false) => format!("ratio of the {mean} to {} = {baseline}'s", o.by),
        (Effect::Ratio, true) => format!("ratio to {} = {baseline}'s (geometric mean over layouts)", o.by),
        (Effect::Difference, _) => format!("difference of the {mean} from {} = {baseline}'s", o.by),
    };
    fig.references.push((
        o.effect.none(),
        format!("no effect ({} {})", o.effect.name(), o.effect.none()),
    ));
    // Over layouts the method's words already count the layouts and seeds.
    let mut notes = if over_layouts {
        vec![method]
    } else {
        vec![per_point, method]
    };
    if o.metric.lower_is_better() {
        notes.push(format!(
            "lower is better: below the dashed line {} needs fewer steps than {} = {baseline}",
            o.by, o.by
        ));
    }
    if censored > 0 {
        notes.push(format!(
            "{censored} runs never reached half the best score: counted at their step budget"
        ));
    }
    fig.note = Some(notes.join("; "));
}

/// The words of a compare's interval method for one effect: over layouts, the t interval
/// of a difference (or ratio) on M layouts; else the stratified bootstrap.
fn method_of_effect(method: &str, effect: Effect) -> String {
    match method.split_once(": ") {
        Some((over, _)) if over.starts_with("maps as replicates") => {
            let how = match effect {
                Effect::Difference => "Student's t on the layout means",
                Effect::Ratio => "t on the layouts' log ratios (their geometric mean)",
            };
            format!("{over}: 95% intervals, {how}")
        }
        _ => "95% stratified-bootstrap intervals".to_string(),
    }
}

/// A panel's own title, or the figure's title when it stands alone.
fn panel_title(panel: &str, title: String) -> String {
    if panel.is_empty() { title } else { panel.to_string() }
}

/// A series' legend label: the template with `{key}` replaced, or the line's axes as `key=value`, and
/// the compared value where there are several.
fn label(o: &EffectOptions, axes: &[&str], line: &[String], value: &str, baseline: &str, values: usize) -> String {
    if let Some(template) = &o.legend {
        let mut out = template.replace(&format!("{{{}}}", o.by), value);
        for (k, v) in axes.iter().zip(line) {
            out = out.replace(&format!("{{{k}}}"), v);
        }
        return out;
    }
    let mut parts: Vec<String> = axes.iter().zip(line).map(|(k, v)| format!("{k}={v}")).collect();
    if values > 1 || parts.is_empty() {
        parts.push(format!("{}={value} vs {baseline}", o.by));
    }
    parts.join(", ")
}

/// Two lists of values in numeric order, entry by entry (text after numbers, text in order).
fn compare_values(a: &[String], b: &[String]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        let o = match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(p), Ok(q)) => p.total_cmp(&q),
            (Ok(_), Err(_)) => std::cmp::Ordering::Less,
            (Err(_), Ok(_)) => std::cmp::Ordering::Greater,
            _ => x.cmp(y),
        };
        if o != std::cmp::Ordering::Equal {
            return o;
        }
    }
    a.len().cmp(&b.len())
}
