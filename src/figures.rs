//! A sweep's learning-curve figure from its `summary.csv`: one line per grid point, labelled by the
//! config's `[plot]` table or by its axes, and the dashed line of the best score possible.

use crate::error::ConfigError;
use crate::plot::{CurveFigure, Series};
use crate::sweep::config::{SweepSpec, param_header};

/// One row of `summary.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// The parameter columns, as written.
    pub params: Vec<String>,
    pub main: bool,
    pub step: f64,
    pub n: u64,
    pub mean: f64,
    pub ci_low: f64,
    pub ci_high: f64,
}

/// Parses the bytes of a `summary.csv`; `source` names it in errors.
pub fn parse_summary(bytes: &[u8], source: &str) -> Result<Vec<SummaryRow>, ConfigError> {
    let mut r = csv::Reader::from_reader(bytes);
    let np = param_header().len();
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let bad = |m: String| ConfigError::new(format!("{source}:{}", i + 2), m);
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        if rec.len() != np + 6 {
            return Err(bad(format!("expected {} columns, found {}", np + 6, rec.len())));
        }
        let num = |k: usize| {
            rec[k]
                .parse::<f64>()
                .map_err(|_| bad(format!("column {} is not a number", k + 1)))
        };
        rows.push(SummaryRow {
            params: rec.iter().take(np).map(str::to_string).collect(),
            main: &rec[np] == "main",
            step: num(np + 1)?,
            n: num(np + 2)? as u64,
            mean: num(np + 3)?,
            ci_low: num(np + 4)?,
            ci_high: num(np + 5)?,
        });
    }
    Ok(rows)
}

/// The legend label of a grid point: the `[plot]` legend template with `{key}` replaced by the point's
/// columns, or the axes as `key=value`.
fn label(spec: &SweepSpec, params: &[String]) -> String {
    let header = param_header();
    let value = |key: &str| header.iter().position(|h| *h == key).map(|i| params[i].clone());
    if let Some(template) = spec.plot.as_ref().and_then(|p| p.legend.clone()) {
        let mut out = template;
        for key in &header {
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
pub fn point_label(spec: &SweepSpec, point: &crate::sweep::config::GridPoint) -> String {
    label(spec, &crate::sweep::config::param_columns(spec, point))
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
    let mut last: Option<&Vec<String>> = None;
    let mut seeds = 0;
    for row in rows.iter().filter(|r| r.main || !plot.after_pretrain) {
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
            .push((row.step, row.mean, row.ci_low, row.ci_high));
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
        let pretrain_drawn = !plot.after_pretrain && rows.iter().any(|r| !r.main);
        if let (true, Some(p)) = (pretrain_drawn, b.pretrain) {
            fig.references
                .push((p, format!("best possible in pre-training: {p:.4} (near pairs)")));
        }
    }
    fig
}
