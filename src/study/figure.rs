//! A sweep's learning-curve figure from its `summary.csv`: one line per grid point, labelled by the
//! config's `[plot]` table or by its axes, and the dashed line of the best score possible. Reads a sweep
//! directory; runs nothing.

use std::path::Path;

use super::StudyError;
use crate::base::{ConfigError, FileError};
use crate::export::sweep::{SUMMARY_FILE, SummaryRow};
use crate::export::{ParamColumns, parse_rows};
use crate::plot::{CurveFigure, Series, render_curves};
use crate::run::Phase;
use crate::sweep::manifest::Manifest;
use crate::sweep::{GridPoint, SweepSpec};
use crate::world::routes::{best_episodes_per_step, best_pretrain_episodes_per_step};
use crate::world::{Env, Maze};

/// The legend label of a grid point: the `[plot]` legend template with `{key}` replaced by the point's
/// columns, or the axes as `key=value`.
fn label(spec: &SweepSpec, params: &ParamColumns) -> String {
    let value = |key: &str| params.get(key).map(str::to_string);
    if let Some(template) = spec.plot.as_ref().and_then(|p| p.legend.clone()) {
        let mut out = template;
        for key in ParamColumns::header() {
            out = out.replace(&format!("{{{key}}}"), &value(key).unwrap_or_default());
        }
        return out;
    }
    let axes = spec.axes();
    if axes.is_empty() {
        return "all runs".into();
    }
    axes.iter()
        .map(|k| format!("{k}={}", value(k).unwrap_or_default()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The legend label of one grid point of `spec`, as the sweep's figure labels it.
pub fn point_label(spec: &SweepSpec, point: &GridPoint) -> String {
    label(spec, &ParamColumns::of(&spec.maps[point.map], &point.config))
}

/// The best scores possible on a sweep's map: in the main phase (all pairs) and in pre-training (the near
/// pairs), each in episodes per step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Best {
    pub main: f64,
    pub pretrain: Option<f64>,
}

/// The figure of a sweep. `best` holds the best scores possible (drawn dashed unless the `[plot]` table
/// says `no_best`; the pre-training one only where pre-training is drawn).
pub fn sweep_figure(spec: &SweepSpec, rows: &[SummaryRow], best: Option<Best>) -> CurveFigure {
    let plot = spec.plot.clone().unwrap_or_default();
    let mut series: Vec<Series> = Vec::new();
    let mut last: Option<&ParamColumns> = None;
    let mut seeds = 0;
    for row in rows.iter().filter(|r| r.phase == Phase::Main || !plot.after_pretrain) {
        if last != Some(&row.params) {
            series.push(Series {
                label: label(spec, &row.params),
                points: Vec::new(),
            });
            last = Some(&row.params);
        }
        seeds = seeds.max(row.n);
        series
            .last_mut()
            .expect("pushed above")
            .points
            .push((row.step as f64, row.mean, row.ci_low, row.ci_high));
    }
    let title = plot.title.clone().unwrap_or_else(|| "RGoal learning curves".into());
    let mut fig = CurveFigure::new(format!("{title} ({seeds} seeds)"), series);
    if plot.after_pretrain {
        fig.x_label = "real steps (millions), main phase only: pre-training not shown".into();
        fig.legend_lower_right = true;
    }
    if let (false, Some(b)) = (plot.no_best, best) {
        fig.references.push((
            b.main,
            format!("best possible: {:.4} (optimal routes, all pairs)", b.main),
        ));
        let pretrain_drawn = !plot.after_pretrain && rows.iter().any(|r| r.phase == Phase::Pretrain);
        if let (true, Some(p)) = (pretrain_drawn, b.pretrain) {
            fig.references
                .push((p, format!("best possible in pre-training: {p:.4} (near pairs)")));
        }
    }
    fig
}

/// The learning-curve figure of a sweep directory, from its manifest and `summary.csv`, with the best
/// score possible when the sweep has one map and it can be loaded.
pub fn render_sweep_dir(dir: &Path) -> Result<Vec<u8>, StudyError> {
    let manifest =
        Manifest::read(dir)?.ok_or_else(|| FileError::unusable(dir, "no manifest.toml here: not a sweep directory"))?;
    let text = toml::to_string(&manifest.config).expect("a table serialises");
    let spec = SweepSpec::parse(&text, Path::new(""))
        .map_err(|e| ConfigError::new(format!("{}: {}", dir.join("manifest.toml").display(), e.key), e.message))?;
    let summary_path = dir.join(SUMMARY_FILE);
    let bytes =
        std::fs::read(&summary_path).map_err(|e| FileError::unusable(&summary_path, format!("cannot read: {e}")))?;
    let rows: Vec<SummaryRow> = parse_rows(&bytes, &summary_path.display().to_string())?;
    // The best scores need the map; a sweep over several maps, or whose map is gone, is drawn without.
    let best = match spec.map_paths.as_slice() {
        [one] => Maze::load(one).ok().map(|m| {
            let env = Env::new(m);
            let near = env
                .maze()
                .near_pairs(spec.points().next().map_or(8.0, |p| p.config.near_distance));
            Best {
                main: best_episodes_per_step(&env),
                pretrain: (!near.is_empty()).then(|| best_pretrain_episodes_per_step(&env, &near)),
            }
        }),
        _ => None,
    };
    Ok(render_curves(&sweep_figure(&spec, &rows, best))?)
}
