//! The `baselines` study of `reproduce --all`: RGoal against the methods a reviewer asks for
//! (`crate::baseline`), on the same maps, schedule, caps, pre-training, seeds and statistics. Its config
//! (`scripts/sweeps/baselines.toml`) is a family: base keys and a `[methods]` table, each method a sweep
//! run into `OUT/baselines/NAME`. Every method has the same tuning grid (the base's `beta` values), so the
//! same budget of runs; its best setting is the beta whose runs have the highest mean normalized final
//! score over every map and pre-training setting (chosen on the runs it is then shown with, for every
//! method alike). Two figures and their numbers are drawn from the best settings:
//!
//! - `baselines.png` (numbers `baselines.csv`): each method's final score, and its steps to half the best
//!   score in the main phase, over RGoal's, by map, a panel per metric, pre-training setting and kind of
//!   map (the map files fixed; the generated mazes' layouts replicates), every point `compare`'s ratio
//!   with its 95% interval;
//! - `baselines-curves.png` (numbers `baselines-curves.csv`): the main phase's learning curves on its own clock, each a fraction of its
//!   map's best possible score, a panel per map (the generated sizes' layouts pooled) and pre-training
//!   setting.

use std::path::{Path, PathBuf};

use super::family::Family;
use crate::analysis::StudyError;
use crate::analysis::compare::{MapsAs, RESAMPLES};
use crate::analysis::metric::Metric;
use crate::analysis::metric::read_metrics_for;
use crate::analysis::select::numeric_order;
use crate::export::ParamColumns;
use crate::export::sweep::{MetricsRow, SummaryRow};
use crate::figures::drawn::{Drawn, to_csv};
use crate::figures::effect::{Effect, EffectOptions, effect_panel};
use crate::figures::layout_curves::over_layouts;
use crate::plot::{Colour, CurveFigure, PanelFigure, Series, colour, render_panels};
use crate::run::Phase;
use crate::sweep::SweepSpec;
use crate::sweep::dir::read::{open_input, read_summary};

/// The study's name: its config's stem, its directory and its figures' stem.
pub(crate) const BASELINES: &str = "baselines";

/// The method every other is compared with.
pub(crate) const RGOAL: &str = "rgoal";

/// The key every method is tuned on, the same grid for each.
const TUNED: &str = "beta";

/// The keys whose values differ between the methods at their best settings (their hierarchy and their
/// tuning): blanked in the rows compared, so that runs pair by map, pre-training and seed alone.
const SETTINGS: [&str; 5] = ["depth", "beta", "planning", "options", "method"];

/// The sweeps of the baselines config: RGoal first, then each method, by name.
pub(crate) fn load(path: &Path) -> Result<Vec<(String, SweepSpec)>, StudyError> {
    super::family::load(
        path,
        &Family {
            table: "methods",
            member: "method",
            first: RGOAL,
            what: "the baselines config",
        },
    )
}

/// One method at its best setting: its name, its best value of [`TUNED`], and its runs and curves at it
/// (the runs with [`SETTINGS`] blanked and `method` set to the name).
pub(crate) struct AtBest {
    pub name: String,
    pub tuned: String,
    pub runs: Vec<MetricsRow>,
    pub curves: Vec<SummaryRow>,
}

/// Each method of `sweeps` (directories under `dir`) at its best setting.
pub(crate) fn at_best(dir: &Path, sweeps: &[(String, SweepSpec)]) -> Result<Vec<AtBest>, StudyError> {
    sweeps
        .iter()
        .map(|(name, spec)| {
            let path = dir.join(name);
            let runs = read_metrics_for(&path, Metric::NormalizedFinal)?;
            let tuned = best_value(&runs);
            let kept = |p: &ParamColumns| p.get(TUNED) == Some(tuned.as_str());
            let mut best: Vec<MetricsRow> = runs.into_iter().filter(|r| kept(&r.params)).collect();
            for r in &mut best {
                for key in SETTINGS {
                    set(&mut r.params, key, if key == "method" { name } else { "" });
                }
            }
            let best_possible = open_input(&path)?.map(|m| m.best_possible).unwrap_or_default();
            let mut curves: Vec<SummaryRow> = read_summary(&path, Some(spec))?
                .into_iter()
                .filter(|r| kept(&r.params))
                .collect();
            // Each map's curve as a fraction of its best possible score, so that maps can be pooled.
            for r in &mut curves {
                let b = r
                    .params
                    .get("map")
                    .and_then(|m| best_possible.get(m))
                    .copied()
                    .unwrap_or(1.0);
                (r.mean, r.ci_low, r.ci_high) = (r.mean / b, r.ci_low / b, r.ci_high / b);
            }
            Ok(AtBest {
                name: name.clone(),
                tuned,
                runs: best,
                curves,
            })
        })
        .collect()
}

/// The value of [`TUNED`] whose runs have the highest mean normalized final score (the first such in
/// the grid's order).
fn best_value(runs: &[MetricsRow]) -> String {
    let values = numeric_order(crate::analysis::select::distinct(
        runs.iter().filter_map(|r| r.params.get(TUNED)),
    ));
    let mean = |v: &str| {
        let xs: Vec<f64> = runs
            .iter()
            .filter(|r| r.params.get(TUNED) == Some(v))
            .filter_map(|r| Metric::NormalizedFinal.of(r))
            .collect();
        xs.iter().sum::<f64>() / xs.len().max(1) as f64
    };
    let mut best: Option<(f64, &String)> = None;
    for v in &values {
        let m = mean(v);
        if best.is_none_or(|(b, _)| m > b) {
            best = Some((m, v));
        }
    }
    best.map(|(_, v)| v.clone()).unwrap_or_default()
}

/// Sets column `key` of `params` to `value`.
fn set(params: &mut ParamColumns, key: &str, value: &str) {
    if let Some(i) = params.keys().iter().position(|k| *k == key) {
        params.0[i] = value.to_string();
    }
}

/// The study's figures and numbers, from the directories of `sweeps` under `dir`: (file name, bytes).
pub(crate) fn figures(dir: &Path, sweeps: &[(String, SweepSpec)]) -> Result<Vec<(PathBuf, Vec<u8>)>, StudyError> {
    let methods = at_best(dir, sweeps)?;
    let settings = methods
        .iter()
        .map(|m| format!("{} {}", m.name, m.tuned))
        .collect::<Vec<_>>()
        .join(", ");
    let seeds = sweeps.first().map_or(0, |(_, s)| s.seeds);
    let pretrains = numeric_order(crate::analysis::select::distinct(
        methods
            .iter()
            .flat_map(|m| m.runs.iter().filter_map(|r| r.params.get("pretrain"))),
    ));
    let (effects, drawn) = effect_panels(&methods, &pretrains)?;
    let effect = PanelFigure {
        title: format!(
            "RGoal against the baselines: each method's final score and steps to half over RGoal's, at its best beta \
             ({seeds} seeds)"
        ),
        note: Some(format!(
            "best beta: {settings}; 1 = as RGoal; a final score above 1 is better, steps to half below 1"
        )),
        columns: effects.len().div_ceil(EFFECT_METRICS.len()).max(1),
        panels: effects,
        width: 2300,
        height: 1250,
    };
    let (curve_panels, curve_numbers) = curve_panels(&methods, &pretrains)?;
    let curves = PanelFigure {
        title: format!("The learning curves of RGoal and the baselines at their best beta ({seeds} seeds)"),
        note: Some(
            "episodes per step over the map's best possible; a generated size pools its layouts (band: interval \
             over layouts)"
                .into(),
        ),
        // A row of panels per pre-training setting.
        columns: curve_panels.len().div_ceil(pretrains.len().max(1)).max(1),
        panels: curve_panels,
        width: 2200,
        height: 1000,
    };
    Ok(vec![
        (PathBuf::from(format!("{BASELINES}.png")), render_panels(&effect)?),
        (PathBuf::from(format!("{BASELINES}.csv")), to_csv(&drawn)),
        (
            PathBuf::from(format!("{BASELINES}-curves.png")),
            render_panels(&curves)?,
        ),
        (PathBuf::from(format!("{BASELINES}-curves.csv")), to_csv(&curve_numbers)),
    ])
}

/// A map file's name without its folder and extension.
fn stem(path: &str) -> String {
    Path::new(path)
        .file_stem()
        .map_or(path.to_string(), |s| s.to_string_lossy().into_owned())
}

/// Whether a run is on a generated map.
fn generated(p: &ParamColumns) -> bool {
    p.get("map_width").is_some_and(|w| !w.is_empty())
}

/// The metrics of the effect figure, a row of panels each: where each method ends, and how soon it
/// gets there.
const EFFECT_METRICS: [Metric; 2] = [Metric::Final, Metric::StepsToHalfMain];

/// The effect panels: per metric, per pre-training setting, the map files (fixed) and the generated
/// sizes (layouts as replicates), each method's value over RGoal's.
fn effect_panels(methods: &[AtBest], pretrains: &[String]) -> Result<(Vec<CurveFigure>, Vec<Drawn>), StudyError> {
    let mut panels = Vec::new();
    let mut drawn = Vec::new();
    for metric in EFFECT_METRICS {
        for p in pretrains {
            for on_generated in [false, true] {
                if let Some((panel, numbers)) = effect_panel_of(methods, metric, p, on_generated)? {
                    panels.push(panel);
                    drawn.extend(numbers);
                }
            }
        }
    }
    Ok((panels, drawn))
}

/// One effect panel: `metric` of each method over RGoal's, for pre-training `p`, on the generated mazes
/// or the map files (`None` where the study has none of them).
fn effect_panel_of(
    methods: &[AtBest],
    metric: Metric,
    p: &str,
    on_generated: bool,
) -> Result<Option<(CurveFigure, Vec<Drawn>)>, StudyError> {
    let mut runs: Vec<MetricsRow> = methods
        .iter()
        .flat_map(|m| &m.runs)
        .filter(|r| r.params.get("pretrain") == Some(p) && generated(&r.params) == on_generated)
        .cloned()
        .collect();
    if runs.is_empty() {
        return Ok(None);
    }
    // The sizes as categories, so that both kinds of panel share the x axis's positions; a map file by
    // its name.
    for r in &mut runs {
        if on_generated {
            let w = r.params.get("map_width").unwrap_or("").to_string();
            set(&mut r.params, "map_width", &format!("{w} x {w}"));
        } else {
            let name = stem(r.params.get("map").unwrap_or(""));
            set(&mut r.params, "map", &name);
        }
    }
    let refs: Vec<&MetricsRow> = runs.iter().collect();
    let opts = EffectOptions {
        x: if on_generated { "map_width" } else { "map" },
        by: "method",
        baseline: Some(RGOAL.into()),
        metric,
        effect: Effect::Ratio,
        maps: if on_generated {
            MapsAs::Replicates
        } else {
            MapsAs::Fixed
        },
        resamples: RESAMPLES,
        legend: Some("{method}".into()),
    };
    let kind = if on_generated { "generated mazes" } else { "map files" };
    let what = match metric {
        Metric::Final => "final score",
        _ => "steps to half the best score (main phase)",
    };
    let title = format!("{what}: {kind}, P = {p}");
    let (mut fig, mut numbers) = effect_panel(&refs, &opts, &title)?;
    fig.title = title;
    // A ratio: 1/2 and 2 are as far from 1.
    fig.log_y = true;
    if on_generated {
        fig.x_label = "generated maze, side x side (layouts as replicates)".into();
    }
    // Each point's pre-training and the best settings it compares.
    let tuned = |name: &str| {
        methods
            .iter()
            .find(|m| m.name == name)
            .map_or(String::new(), |m| m.tuned.clone())
    };
    for d in &mut numbers {
        let method = d
            .keys
            .iter()
            .find(|(k, _)| k == "method")
            .map(|(_, v)| v.clone())
            .unwrap_or_default();
        d.keys.push(("pretrain".into(), p.to_string()));
        d.keys.push((TUNED.into(), tuned(&method)));
        d.keys.push((format!("{RGOAL}_{TUNED}"), tuned(RGOAL)));
    }
    Ok(Some((fig, numbers)))
}

/// The curve panels: per pre-training setting, a panel per map file and per generated size, a curve per
/// method.
fn curve_panels(methods: &[AtBest], pretrains: &[String]) -> Result<(Vec<CurveFigure>, Vec<Drawn>), StudyError> {
    let first = methods.first().map(|m| m.curves.as_slice()).unwrap_or_default();
    let files = crate::analysis::select::distinct(
        first
            .iter()
            .filter(|r| !generated(&r.params))
            .filter_map(|r| r.params.get("map")),
    );
    let sizes = numeric_order(crate::analysis::select::distinct(
        first
            .iter()
            .filter(|r| generated(&r.params))
            .filter_map(|r| r.params.get("map_width")),
    ));
    // RGoal grey, each baseline in the colour the effect figure gives it (its place among the
    // baselines' names in order).
    let mut names: Vec<&str> = methods
        .iter()
        .map(|m| m.name.as_str())
        .filter(|n| *n != RGOAL)
        .collect();
    names.sort_unstable();
    let colour_of = |name: &str| match names.iter().position(|n| *n == name) {
        Some(k) => colour(k),
        None => Colour(90, 90, 90),
    };
    let mut panels = Vec::new();
    let mut drawn = Vec::new();
    for p in pretrains {
        let groups = files
            .iter()
            .map(|f| Group {
                key: "map",
                value: f.clone(),
                pooled: false,
            })
            .chain(sizes.iter().map(|w| Group {
                key: "map_width",
                value: w.clone(),
                pooled: true,
            }));
        for group in groups {
            let title = format!("{}, P = {p}", group.name());
            let mut series = Vec::new();
            for m in methods {
                let (mut curve, numbers) = method_curve(m, p, &group, &title)?;
                curve.colour = Some(colour_of(&m.name));
                series.push(curve);
                drawn.extend(numbers);
            }
            let mut panel = CurveFigure::new(title, series);
            panel.y_label = "fraction of the best possible score".into();
            panel.x_label = "real steps of the main phase".into();
            panels.push(panel);
        }
    }
    Ok((panels, drawn))
}

/// The maps of one curve panel: a map file, or a generated size whose layouts are pooled.
struct Group {
    key: &'static str,
    value: String,
    pooled: bool,
}

impl Group {
    /// The panel's name for the maps: a file's stem, or the generated size.
    fn name(&self) -> String {
        match self.pooled {
            true => format!("generated {0} x {0}", self.value),
            false => stem(&self.value),
        }
    }
}

/// Method `m`'s main-phase curve on the maps of `group` with pre-training `p`, and its numbers (in the
/// panel `panel`).
fn method_curve(m: &AtBest, p: &str, group: &Group, panel: &str) -> Result<(Series, Vec<Drawn>), StudyError> {
    let rows: Vec<SummaryRow> = m
        .curves
        .iter()
        .filter(|r| r.params.get("pretrain") == Some(p) && r.params.get(group.key) == Some(group.value.as_str()))
        .cloned()
        .collect();
    let rows = match group.pooled {
        true => over_layouts(&rows)?.map_or(rows, |(pooled, _)| pooled),
        false => rows,
    };
    // The main phase on its own clock: pre-training's near pairs are another task, whose episodes per
    // step are not a fraction of the main task's best.
    let start = p.parse::<u64>().unwrap_or(0) * 1000;
    let rows: Vec<&SummaryRow> = rows.iter().filter(|r| r.phase == Phase::Main).collect();
    let label = format!("{} ({TUNED} {})", m.name, m.tuned);
    let mut drawn = Vec::with_capacity(rows.len());
    for r in &rows {
        let step = r.step.saturating_sub(start);
        let interval = Some((r.ci_low, r.ci_high));
        let mut d = Drawn::mean(panel, &label, &step.to_string(), r.mean, interval, r.n as usize);
        let maps = if group.pooled {
            group.value.clone()
        } else {
            stem(&group.value)
        };
        d.keys = vec![
            ("pretrain".into(), p.to_string()),
            (group.key.into(), maps),
            ("method".into(), m.name.clone()),
            (TUNED.into(), m.tuned.clone()),
            ("step".into(), step.to_string()),
        ];
        d.metric = "fraction_of_best_possible".into();
        (d.n_maps, d.method) = match group.pooled {
            true => (r.n as usize, "interval over layouts".into()),
            false => (1, "the sweep's interval".into()),
        };
        drawn.push(d);
    }
    let points = rows
        .iter()
        .map(|r| (r.step.saturating_sub(start) as f64, r.mean, r.ci_low, r.ci_high))
        .collect();
    let series = Series {
        label,
        colour: None,
        style: None,
        points,
    };
    Ok((series, drawn))
}
