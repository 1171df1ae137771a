//! A sweep directory's output files, made from its journal entries (sorted by run id) as typed rows of
//! [`crate::export`], and written each atomically.

use std::path::Path;

use rayon::prelude::*;

use super::journal::{self, Entry, Status};
use super::manifest::{self, Manifest};
use super::spec::{GridPoint, SweepSpec};
use crate::base::FileError;
use crate::base::fs::write_atomic;
use crate::base::rng::run_rng;
use crate::export::sweep::{
    EPISODES_FILE, EpisodesRow, METRICS_FILE, MetricsRow, RUNS_FILE, RunsRow, STATUS_FILE, SUMMARY_FILE, StatusRow,
    SummaryRow,
};
use crate::export::{ParamColumns, csv_bytes};
use crate::run::{Phase, Window};

/// The seed of the bootstrap resampling; each (grid point, window) gets its own stream from it.
const BOOTSTRAP_SEED: u64 = 0xB007_5743;

/// The grid point of a run.
fn point_of<'a>(spec: &SweepSpec, points: &'a [GridPoint], run_id: u64) -> &'a GridPoint {
    &points[(run_id / spec.seeds) as usize]
}

/// The `runs.csv` rows of one finished run (none for a failed run).
pub(crate) fn runs_rows(spec: &SweepSpec, point: &GridPoint, entry: &Entry) -> Vec<RunsRow> {
    if entry.status != Status::Ok {
        return Vec::new();
    }
    let params = spec.columns(point);
    entry
        .result(&point.config)
        .windows
        .into_iter()
        .map(|window| RunsRow {
            run_id: entry.run_id,
            params: params.clone(),
            seed: entry.run_id % spec.seeds,
            window,
        })
        .collect()
}

/// `runs.csv`: one row per run and window.
pub(crate) fn runs_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let rows: Vec<RunsRow> = entries
        .iter()
        .flat_map(|e| runs_rows(spec, point_of(spec, points, e.run_id), e))
        .collect();
    csv_bytes(&rows, Some(spec.map_columns()))
}

fn status_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let rows: Vec<StatusRow> = entries
        .iter()
        .map(|e| StatusRow {
            run_id: e.run_id,
            params: spec.columns(point_of(spec, points, e.run_id)),
            seed: e.run_id % spec.seeds,
            ok: e.status == Status::Ok,
            error: e.error.clone().unwrap_or_default(),
            counters: e.counters,
        })
        .collect();
    csv_bytes(&rows, Some(spec.map_columns()))
}

/// `metrics.csv`: the scalar metrics of every finished run, with its map's best score possible from
/// the manifest and the count of its near pairs (loaded once per map and near distance).
fn metrics_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry], manifest: &Manifest) -> Vec<u8> {
    let mut mazes: std::collections::HashMap<usize, Option<crate::world::Maze>> = std::collections::HashMap::new();
    let mut near: std::collections::HashMap<(usize, u64), Option<u64>> = std::collections::HashMap::new();
    let rows: Vec<MetricsRow> = entries
        .iter()
        .filter(|e| e.status == Status::Ok)
        .map(|e| {
            let point = point_of(spec, points, e.run_id);
            let best = manifest.best_possible.get(&spec.maps[point.map]).copied();
            let d = point.config.near_distance;
            let near_pairs = *near.entry((point.map, d.to_bits())).or_insert_with(|| {
                let maze = mazes
                    .entry(point.map)
                    .or_insert_with(|| spec.map_sources[point.map].load().ok());
                maze.as_ref().map(|m| m.near_pairs(d).len() as u64)
            });
            MetricsRow {
                run_id: e.run_id,
                params: spec.columns(point),
                seed: e.run_id % spec.seeds,
                metrics: e.result(&point.config).metrics(best),
                near_pairs,
            }
        })
        .collect();
    csv_bytes(&rows, Some(spec.map_columns()))
}

/// The finished, successful entries of each grid point, in point order (points without any are left
/// out).
fn by_point<'a>(spec: &SweepSpec, entries: &'a [Entry]) -> Vec<(usize, Vec<&'a Entry>)> {
    let mut groups: Vec<(usize, Vec<&Entry>)> = Vec::new();
    for e in entries.iter().filter(|e| e.status == Status::Ok) {
        let p = (e.run_id / spec.seeds) as usize;
        match groups.last_mut() {
            Some((q, group)) if *q == p => group.push(e),
            _ => groups.push((p, vec![e])),
        }
    }
    groups
}

/// The summary of every grid point and window: the mean score over the seeds that finished and its 95%
/// interval by the sweep's `interval` method (Student's t unless the config says otherwise).
pub(crate) fn summary_rows(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<SummaryRow> {
    let blocks: Vec<Vec<SummaryRow>> = by_point(spec, entries)
        .into_par_iter()
        .map(|(p, group)| {
            let point = &points[p];
            let params = spec.columns(point);
            let results: Vec<_> = group.iter().map(|e| e.result(&point.config)).collect();
            (0..point.config.n_windows())
                .map(|k| {
                    let windows: Vec<&Window> = results.iter().map(|r| &r.windows[k]).collect();
                    window_summary(spec, point.index, k, &params, &windows)
                })
                .collect()
        })
        .collect();
    blocks.into_iter().flatten().collect()
}

/// The summary of window `k` of grid point `point` over its seeds' windows: the mean score and its 95%
/// interval by the sweep's `interval` method, from the point's and window's own random stream.
pub(crate) fn window_summary(
    spec: &SweepSpec,
    point: usize,
    k: usize,
    params: &ParamColumns,
    windows: &[&Window],
) -> SummaryRow {
    let scores: Vec<f64> = windows.iter().map(|w| w.episodes_per_step()).collect();
    // The mean from the integer counts, one division: 56 / 100,000 prints as 0.00056, where a mean of
    // the rates would print 0.0005600000000000001.
    let episodes: u64 = windows.iter().map(|w| w.episodes).sum();
    let len = windows[0].len;
    let mean = episodes as f64 / (len as f64 * scores.len() as f64);
    let main = windows.iter().any(|w| w.phase == Phase::Main);
    let mut rng = run_rng(BOOTSTRAP_SEED, point as u64, k as u64);
    let (ci_low, ci_high) = spec.interval.interval(&scores, spec.bootstrap as usize, &mut rng);
    // A score is never negative, so an interval cut at 0 holds the truth exactly when the uncut one
    // does: the cut changes no coverage, and no band dips below the axis.
    let ci_low = if ci_low < 0.0 { 0.0 } else { ci_low };
    SummaryRow {
        params: params.clone(),
        phase: if main { Phase::Main } else { Phase::Pretrain },
        step: windows[0].step,
        n: scores.len() as u64,
        mean,
        ci_low,
        ci_high,
    }
}

fn episodes_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let mut rows = Vec::new();
    for (p, group) in by_point(spec, entries) {
        let params = spec.columns(&points[p]);
        let mut pre = crate::run::record::new_histogram();
        let mut main = crate::run::record::new_histogram();
        for e in &group {
            let l = e.lengths();
            pre.add(&l.pretrain).expect("auto-resizing histograms add");
            main.add(&l.main).expect("auto-resizing histograms add");
        }
        for (phase, h) in [(Phase::Pretrain, &pre), (Phase::Main, &main)] {
            if h.is_empty() {
                continue;
            }
            rows.push(EpisodesRow {
                params: params.clone(),
                phase,
                runs: group.len() as u64,
                episodes: h.len(),
                p50: h.value_at_quantile(0.5),
                p90: h.value_at_quantile(0.9),
                p99: h.value_at_quantile(0.99),
                max: h.max(),
            });
        }
    }
    csv_bytes(&rows, Some(spec.map_columns()))
}

/// Writes every output file of a sweep directory from its journal entries, each atomically.
pub(crate) fn write_outputs(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    entries: &[Entry],
    manifest: &Manifest,
) -> Result<(), FileError> {
    let journal: String = entries.iter().map(Entry::line).collect();
    let files: [(&str, Vec<u8>); 7] = [
        (journal::FILE, journal.into_bytes()),
        (RUNS_FILE, runs_csv(spec, points, entries)),
        (STATUS_FILE, status_csv(spec, points, entries)),
        (
            SUMMARY_FILE,
            csv_bytes(&summary_rows(spec, points, entries), Some(spec.map_columns())),
        ),
        (EPISODES_FILE, episodes_csv(spec, points, entries)),
        (METRICS_FILE, metrics_csv(spec, points, entries, manifest)),
        (manifest::FILE, manifest.to_toml().into_bytes()),
    ];
    for (name, bytes) in files {
        let path = dir.join(name);
        write_atomic(&path, &bytes).map_err(FileError::write(&path))?;
    }
    Ok(())
}
