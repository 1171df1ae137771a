//! One sweep directory's section of a report: the question it asks, where it came from, its grid and
//! runs, its learning curves inline as SVG, its metrics by grid point, the comparison of each axis, its
//! best possible scores, and its config as it ran. Every number is read from the directory's files by
//! the analysis layer, as `rgoal plot` and `rgoal compare` read them.

use std::path::Path;

use super::html::{escape, table};
use crate::base::FileError;
use crate::base::fs::read_input_if_any;
use crate::export::ParamColumns;
use crate::export::parse_rows;
use crate::export::sweep::{MetricsRow, STATUS_FILE, StatusRow};
use crate::plot::Format;
use crate::study::StudyError;
use crate::study::compare::{CompareOptions, Metric, RESAMPLES, compare_dirs};
use crate::study::figure::{PlotOptions, plot_sweep_dir};
use crate::study::inputs::read_metrics;
use crate::sweep::SweepSpec;
use crate::sweep::manifest::Manifest;

/// The section of the sweep directory `dir`: its title and its HTML.
pub fn section(dir: &Path) -> Result<(String, String), StudyError> {
    let manifest =
        Manifest::read(dir)?.ok_or_else(|| FileError::unusable(dir, "no manifest.toml here: not a sweep directory"))?;
    let spec = manifest.spec(dir)?;
    let title = spec.plot.as_ref().and_then(|p| p.title.clone()).unwrap_or_else(|| {
        dir.file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into())
    });
    let mut html = String::new();
    html.push_str(&provenance(dir, &manifest));
    html.push_str(&grid(&spec, &manifest));
    html.push_str(&status(dir, &manifest)?);
    let runs = read_metrics(dir)?;
    if runs.is_empty() {
        html.push_str("<p class=\"bad\">No run finished: there is nothing to draw or compare yet.</p>\n");
    } else {
        html.push_str(&curves(dir, &spec)?);
        html.push_str(&metrics_table(&spec, &runs));
        html.push_str(&comparisons(dir, &spec, &runs)?);
    }
    html.push_str(&best(&manifest));
    html.push_str(&format!(
        "<h3>The config as it ran</h3>\n<pre>{}</pre>\n",
        escape(&toml::to_string(&manifest.config).unwrap_or_default())
    ));
    Ok((title, html))
}

/// Where the runs came from: the rgoal and commit that ran them, the command, the times.
fn provenance(dir: &Path, m: &Manifest) -> String {
    format!(
        "<p class=\"meta\">Directory <code>{}</code>; runs made by rgoal {} (commit {}) with <code>{}</code>, \
         started {}, last finished {}; shard {}.</p>\n",
        escape(&dir.display().to_string()),
        escape(&m.rgoal_version),
        escape(m.git_commit.as_deref().unwrap_or("unknown")),
        escape(&m.command),
        escape(&m.started),
        escape(m.finished.as_deref().unwrap_or("not yet")),
        escape(&m.shard)
    )
}

/// The grid: each axis with its values, the seeds, the runs; the interval method and the seed count
/// from which it holds its level.
fn grid(spec: &SweepSpec, m: &Manifest) -> String {
    let axes = spec.axes();
    let points: Vec<_> = spec.points().collect();
    let rows: Vec<Vec<String>> = axes
        .iter()
        .map(|a| {
            let mut values: Vec<String> = Vec::new();
            for p in &points {
                let v = spec.columns(p).get(a).unwrap_or("").to_string();
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            vec![a.to_string(), values.len().to_string(), values.join(", ")]
        })
        .collect();
    let mut out = format!(
        "<h3>Grid</h3>\n<p>{} grid points x {} seeds = {} runs (base seed {}).</p>\n",
        spec.n_points(),
        spec.seeds,
        m.runs_total,
        spec.base_seed
    );
    if !rows.is_empty() {
        out.push_str(&table(&["axis", "values", "each"], &rows));
    }
    let holds = spec.interval.holds_from();
    out.push_str(&format!(
        "<p>Bands and intervals of the mean: {} (measured to hold its level from {holds} seeds{}).</p>\n",
        escape(spec.interval.label()),
        if (spec.seeds as usize) < holds {
            format!("; this sweep has {}, so its bands are indicative only", spec.seeds)
        } else {
            String::new()
        }
    ));
    out
}

/// The runs' status: done, failed (each with its error), missing.
fn status(dir: &Path, m: &Manifest) -> Result<String, StudyError> {
    let path = dir.join(STATUS_FILE);
    let rows: Vec<StatusRow> = match read_input_if_any(&path, crate::study::inputs::MAX_CSV_BYTES, "status.csv")? {
        Some(bytes) => parse_rows(&bytes, &path.display().to_string())?,
        None => Vec::new(),
    };
    let failed: Vec<&StatusRow> = rows.iter().filter(|r| !r.ok).collect();
    let done = rows.len() - failed.len();
    let missing = m.runs_in_shard.saturating_sub(rows.len() as u64);
    let mut out = format!(
        "<h3>Runs</h3>\n<p>{done} done, <span class=\"{}\">{} failed</span>, {missing} not run{}.</p>\n",
        if failed.is_empty() { "" } else { "bad" },
        failed.len(),
        if m.complete {
            ""
        } else {
            " (the sweep is not complete: run its command again to resume)"
        }
    );
    if !failed.is_empty() {
        let rows: Vec<Vec<String>> = failed
            .iter()
            .map(|r| vec![r.run_id.to_string(), r.seed.to_string(), r.error.clone()])
            .collect();
        out.push_str(&table(&["run", "seed", "error"], &rows));
    }
    Ok(out)
}

/// The learning curves as `rgoal plot DIR` draws them, inline as SVG (text stays text); where they are
/// too many for one chart, faceted by the first axis that makes them fit.
fn curves(dir: &Path, spec: &SweepSpec) -> Result<String, StudyError> {
    let facets = std::iter::once(None).chain(spec.axes().into_iter().map(|a| Some(a.to_string())));
    for facet in facets {
        let opts = PlotOptions {
            facet: facet.clone(),
            ..PlotOptions::default()
        };
        match plot_sweep_dir(dir, &opts) {
            Ok(plotted) => {
                // Inline SVG in HTML needs no namespace declaration; without it the page names no URL.
                let svg = String::from_utf8(plotted.figure.render(Format::Svg)?)
                    .unwrap_or_default()
                    .replace(" xmlns=\"http://www.w3.org/2000/svg\"", "");
                let how = facet.map_or(String::new(), |f| {
                    format!(
                        " (a panel per {}: <code>rgoal plot DIR --facet {}</code>)",
                        escape(&f),
                        escape(&f)
                    )
                });
                return Ok(format!("<h3>Learning curves{how}</h3>\n<figure>\n{svg}\n</figure>\n"));
            }
            Err(StudyError::Config(e)) if e.message.contains("series, more than") => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(
        "<h3>Learning curves</h3>\n<p>Too many curves to draw on one page, even a panel per axis: draw them \
        with <code>rgoal plot DIR --filter KEY=VALUE --facet KEY</code>.</p>\n"
            .to_string(),
    )
}

/// A row per grid point: its varying axes, the runs, and the mean of each metric (steps to half over
/// the runs that reached it, with the count of those that did not).
fn metrics_table(spec: &SweepSpec, runs: &[MetricsRow]) -> String {
    let axes = ParamColumns::varying(runs.iter().map(|r| &r.params));
    let mut points: Vec<(&ParamColumns, Vec<&MetricsRow>)> = Vec::new();
    for r in runs {
        match points.iter_mut().find(|(p, _)| **p == r.params) {
            Some((_, rs)) => rs.push(r),
            None => points.push((&r.params, vec![r])),
        }
    }
    let mean = |xs: &[f64]| {
        if xs.is_empty() {
            String::new()
        } else {
            format!("{:.5}", xs.iter().sum::<f64>() / xs.len() as f64)
        }
    };
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|(p, rs)| {
            let mut row: Vec<String> = axes.iter().map(|a| p.get(a).unwrap_or("").to_string()).collect();
            let reached: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.metrics.steps_to_half.map(|s| s as f64))
                .collect();
            row.push(rs.len().to_string());
            row.push(mean(&rs.iter().map(|r| r.metrics.final_).collect::<Vec<_>>()));
            row.push(mean(&rs.iter().map(|r| r.metrics.auc).collect::<Vec<_>>()));
            row.push(mean(
                &rs.iter().filter_map(|r| r.metrics.normalized_final).collect::<Vec<_>>(),
            ));
            row.push(if reached.is_empty() {
                String::new()
            } else {
                format!("{:.0}", reached.iter().sum::<f64>() / reached.len() as f64)
            });
            row.push((rs.len() - reached.len()).to_string());
            row
        })
        .collect();
    let mut headers: Vec<&str> = axes.clone();
    headers.extend([
        "runs",
        "final",
        "auc",
        "normalized final",
        "steps to half (reached)",
        "never reached half",
    ]);
    let _ = spec;
    format!(
        "<h3>Metrics by grid point</h3>\n<p>Means over each point's runs, from <code>metrics.csv</code>.</p>\n{}",
        table(&headers, &rows)
    )
}

/// The comparison of each axis (the final score), as `rgoal compare DIR --by AXIS` prints it.
fn comparisons(dir: &Path, spec: &SweepSpec, runs: &[MetricsRow]) -> Result<String, StudyError> {
    let varying = ParamColumns::varying(runs.iter().map(|r| &r.params));
    let mut out = String::new();
    for axis in spec.axes().into_iter().filter(|a| varying.contains(a) && *a != "map") {
        let opts = CompareOptions {
            by: axis.to_string(),
            metric: Metric::Final,
            resamples: RESAMPLES,
            ..CompareOptions::default()
        };
        let c = compare_dirs(&[dir.to_path_buf()], &opts)?;
        let est = |e: Option<crate::study::compare::Estimate>| {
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
        let how = if c.maps_resampled {
            format!("maps as replicates: two-level bootstrap over {} maps", c.maps)
        } else {
            "stratified bootstrap".to_string()
        };
        out.push_str(&format!(
            "<h4>final by {}</h4>\n<p class=\"meta\">Strata: {}; 95% intervals by {how}; <code>rgoal compare DIR --by {}</code>.</p>\n{}",
            escape(axis),
            escape(&if c.strata_axes.is_empty() { "none".to_string() } else { c.strata_axes.join(", ") }),
            escape(axis),
            table(
                &[axis, "runs", "mean", "IQM [95%]", &format!("P(better than {})", c.baseline), "difference [95%]", "ratio [95%]"],
                &rows
            )
        ));
    }
    if out.is_empty() {
        return Ok(String::new());
    }
    Ok(format!("<h3>Comparisons</h3>\n{out}"))
}

/// The best score possible on each map (optimal routes), from the manifest.
fn best(m: &Manifest) -> String {
    if m.best_possible.is_empty() {
        return String::new();
    }
    let rows: Vec<Vec<String>> = m
        .best_possible
        .iter()
        .map(|(map, b)| vec![map.clone(), format!("{b:.5}")])
        .collect();
    format!(
        "<h3>Best possible scores</h3>\n{}",
        table(&["map", "episodes per step (optimal routes, all pairs)"], &rows)
    )
}
