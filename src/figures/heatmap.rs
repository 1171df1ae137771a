//! The heat map of a per-run metric (`metrics.csv`) over two parameters (`--kind heatmap`), a panel per
//! value of a facet key, every panel on one colour scale.

use super::drawn::Drawn;
use super::final_score::value_of;
use crate::analysis::metric::Metric;
use crate::analysis::select::{distinct, numeric_order};
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{ScoreGridFigure, ScoreGridPanel};
use crate::sweep::SweepSpec;

/// The mean of `metric` over seeds per pair of values of `x` and `y`, a panel per value of `facet`.
/// The sweep's other axes must take one value among `runs` (filter them), so that a cell never averages
/// different settings; every panel shares one colour scale.
pub(crate) fn heatmap_figure(
    spec: &SweepSpec,
    runs: &[MetricsRow],
    (x, y): (&str, &str),
    metric: Metric,
    facet: Option<&str>,
) -> Result<(ScoreGridFigure, Vec<Drawn>), ConfigError> {
    if x == y {
        return Err(ConfigError::option(
            "y",
            format!("is the key of x ({x}): a heat map draws two keys against each other; give another key"),
        ));
    }
    // When a drawn key is a column of the map, a cell pools the maps that share its value.
    let pooled = [Some(x), Some(y), facet]
        .into_iter()
        .flatten()
        .any(ParamColumns::is_map_key);
    let others: Vec<&str> = spec
        .axes()
        .into_iter()
        .filter(|a| *a != x && *a != y && Some(*a) != facet && !(pooled && ParamColumns::is_map_key(a)))
        // With main_steps, steps follow pretrain: the axis to choose a value of is pretrain.
        .filter(|a| !(*a == "steps" && spec.main_steps.is_some()))
        .collect();
    one_value_each(runs, &others)?;
    let ordered = |key: &str| numeric_order(distinct(runs.iter().filter_map(|r| r.params.get(key))));
    let (xs, ys) = (ordered(x), ordered(y));
    let facets: Vec<Option<String>> = match facet {
        Some(f) => ordered(f).into_iter().map(Some).collect(),
        None => vec![None],
    };
    let mut censored = 0;
    let mut seeds = 0;
    let mut most_maps = 0;
    let mut panels = Vec::new();
    let mut drawn = Vec::new();
    for value in &facets {
        let place = PanelPlace {
            keys: (x, y),
            values: (&xs, &ys),
            facet: (facet, value.as_deref()),
        };
        let one = heat_panel(runs, &place, metric, &mut censored)?;
        seeds = seeds.max(one.seeds);
        most_maps = most_maps.max(one.most_maps);
        drawn.extend(one.drawn);
        panels.push(one.panel);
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
    let name = metric.short();
    let over = if most_maps > 1 {
        format!("{seeds} seeds x {most_maps} maps")
    } else {
        format!("{seeds} seeds")
    };
    let fig = ScoreGridFigure {
        title: format!("The {name} over {x} and {y} (mean over {over})"),
        scale_label: Some(format!(
            "{} ({})",
            metric.column(),
            if metric.lower_is_better() {
                "lower is better"
            } else {
                "higher is better"
            }
        )),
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
    };
    Ok((fig, drawn))
}

/// Refuses `runs` when an axis of `others` takes more than one value among them: a heat map's cell would
/// average them.
fn one_value_each(runs: &[MetricsRow], others: &[&str]) -> Result<(), ConfigError> {
    for a in others {
        let values = distinct(runs.iter().filter_map(|r| r.params.get(a)));
        if values.len() > 1 {
            return Err(ConfigError::option(
                "filter",
                format!(
                    "the axis {a} has {} values here ({}): a cell would average them; choose one with a filter {a} = VALUE (or a facet of {a})",
                    values.len(),
                    values.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Where a heat map's panel stands: the two keys drawn and their values in order, and the facet key
/// with this panel's value of it.
struct PanelPlace<'a> {
    keys: (&'a str, &'a str),
    values: (&'a [String], &'a [String]),
    facet: (Option<&'a str>, Option<&'a str>),
}

/// A heat map's panel, the numbers it draws, and the most seeds per map and maps in one of its cells.
struct DrawnPanel {
    panel: ScoreGridPanel,
    drawn: Vec<Drawn>,
    seeds: usize,
    most_maps: usize,
}

/// One panel of a heat map: the mean of `metric` per cell over the runs with the panel's facet value.
fn heat_panel(
    runs: &[MetricsRow],
    place: &PanelPlace,
    metric: Metric,
    censored: &mut usize,
) -> Result<DrawnPanel, ConfigError> {
    let ((x, y), (xs, ys), (facet, value)) = (place.keys, place.values, place.facet);
    let mut sums = vec![(0.0f64, 0usize); xs.len() * ys.len()];
    let mut maps: Vec<Vec<&str>> = vec![Vec::new(); xs.len() * ys.len()];
    for r in runs
        .iter()
        .filter(|r| value.is_none() || r.params.get(facet.unwrap_or("")) == value)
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
        cell.0 += value_of(metric, r, censored)?;
        cell.1 += 1;
        let map = r.params.get("map").unwrap_or("");
        if !maps[j * xs.len() + i].contains(&map) {
            maps[j * xs.len() + i].push(map);
        }
    }
    let (mut seeds, mut most_maps) = (0, 0);
    for (c, (_, n)) in sums.iter().enumerate() {
        let m = maps[c].len().max(1);
        most_maps = most_maps.max(m);
        seeds = seeds.max(*n / m);
    }
    let title = match (facet, value) {
        (Some(f), Some(v)) => format!("{f} = {v}"),
        _ => String::new(),
    };
    let mut drawn = Vec::new();
    for (c, &(s, n)) in sums.iter().enumerate().filter(|(_, (_, n))| *n > 0) {
        let (xv, yv) = (&xs[c % xs.len()], &ys[c / xs.len()]);
        let mut d = Drawn::mean(&title, &format!("{y} = {yv}"), xv, s / n as f64, None, n);
        d.keys = facet
            .zip(value)
            .map(|(f, v)| (f.to_string(), v.to_string()))
            .into_iter()
            .chain([(x.to_string(), xv.clone()), (y.to_string(), yv.clone())])
            .collect();
        d.metric = metric.column().to_string();
        (d.n_maps, d.n_seeds) = (maps[c].len().max(1), n / maps[c].len().max(1));
        drawn.push(d);
    }
    let panel = ScoreGridPanel {
        title,
        cells: sums.into_iter().map(|(s, n)| (n > 0).then(|| s / n as f64)).collect(),
    };
    Ok(DrawnPanel {
        panel,
        drawn,
        seeds,
        most_maps,
    })
}
