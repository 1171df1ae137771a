//! The sweep's CSV files, as pure functions from the journal's entries (sorted by run id) to bytes.
//! Rows are in run order (grid point, then seed), so the bytes depend only on the config.

use rayon::prelude::*;

use crate::run::Phase;
use crate::seed::run_rng;
use crate::sweep::config::{GridPoint, SweepSpec, param_columns, param_header};
use crate::sweep::journal::{Entry, Status};
use crate::sweep::stats::{bootstrap_ci, mean};

/// The seed of the bootstrap resampling; each (grid point, window) gets its own stream from it.
const BOOTSTRAP_SEED: u64 = 0xB007_5743;

fn writer() -> csv::Writer<Vec<u8>> {
    csv::Writer::from_writer(Vec::new())
}

fn bytes(w: csv::Writer<Vec<u8>>) -> Vec<u8> {
    w.into_inner().expect("writing to memory cannot fail")
}

fn header(before: &[&str], after: &[&str]) -> Vec<String> {
    before
        .iter()
        .chain(param_header().iter())
        .chain(after)
        .map(|s| s.to_string())
        .collect()
}

/// The header of `runs.csv`.
pub fn runs_header() -> Vec<String> {
    header(&["run_id"], &["seed", "phase", "step", "episodes", "episodes_per_step"])
}

/// The rows of one finished run in `runs.csv` (none for a failed run), without the header.
pub fn runs_rows(spec: &SweepSpec, point: &GridPoint, entry: &Entry) -> Vec<u8> {
    let mut w = writer();
    if entry.status == Status::Ok {
        let params = param_columns(spec, point);
        let seed = (entry.run_id % spec.seeds).to_string();
        for win in entry.result(&point.config).windows {
            let mut row = vec![entry.run_id.to_string()];
            row.extend(params.iter().cloned());
            row.extend([
                seed.clone(),
                win.phase.name().to_string(),
                win.step.to_string(),
                win.episodes.to_string(),
                win.episodes_per_step().to_string(),
            ]);
            w.write_record(&row).expect("writing to memory cannot fail");
        }
    }
    bytes(w)
}

/// `runs.csv`: one row per run and window.
pub fn runs_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let mut w = writer();
    w.write_record(runs_header()).expect("writing to memory cannot fail");
    let mut out = bytes(w);
    for e in entries {
        out.extend(runs_rows(spec, &points[(e.run_id / spec.seeds) as usize], e));
    }
    out
}

/// The header of `status.csv`.
pub fn status_header() -> Vec<String> {
    header(
        &["run_id"],
        &[
            "seed",
            "status",
            "error",
            "steps",
            "episodes",
            "pretrain_episodes",
            "truncated_episodes",
            "virtual_capped_episodes",
            "thought_episodes",
            "truncated_thought_episodes",
            "calls",
            "virtual_transitions",
        ],
    )
}

/// `status.csv`: one row per finished run with its status, its totals and, for a failed run, the error.
/// Truncated episodes are counted here, never silent.
pub fn status_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let mut w = writer();
    w.write_record(status_header()).expect("writing to memory cannot fail");
    for e in entries {
        let point = &points[(e.run_id / spec.seeds) as usize];
        let c = &e.counters;
        let mut row = vec![e.run_id.to_string()];
        row.extend(param_columns(spec, point));
        row.push((e.run_id % spec.seeds).to_string());
        row.push(if e.status == Status::Ok { "ok" } else { "failed" }.to_string());
        row.push(e.error.clone().unwrap_or_default());
        row.extend(
            [
                c.steps,
                c.episodes,
                c.pretrain_episodes,
                c.truncated_episodes,
                c.virtual_capped_episodes,
                c.thought_episodes,
                c.truncated_thought_episodes,
                c.calls,
                c.virtual_transitions,
            ]
            .map(|v| v.to_string()),
        );
        w.write_record(&row).expect("writing to memory cannot fail");
    }
    bytes(w)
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

/// The header of `summary.csv`.
pub fn summary_header() -> Vec<String> {
    header(&[], &["phase", "step", "n", "mean", "ci_low", "ci_high"])
}

/// `summary.csv`: one row per grid point and window: the mean score over the seeds that finished and
/// its 95% percentile-bootstrap interval. A window is `main` if it is main for any seed.
pub fn summary_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let mut w = writer();
    w.write_record(summary_header()).expect("writing to memory cannot fail");
    let mut out = bytes(w);
    let blocks: Vec<Vec<u8>> = by_point(spec, entries)
        .into_par_iter()
        .map(|(p, group)| {
            let point = &points[p];
            let params = param_columns(spec, point);
            let results: Vec<_> = group.iter().map(|e| e.result(&point.config)).collect();
            let mut w = writer();
            for k in 0..point.config.n_windows() {
                let scores: Vec<f64> = results.iter().map(|r| r.windows[k].episodes_per_step()).collect();
                let main = results.iter().any(|r| r.windows[k].phase == Phase::Main);
                let mut rng = run_rng(BOOTSTRAP_SEED, point.index as u64, k as u64);
                let (lo, hi) = bootstrap_ci(&scores, spec.bootstrap as usize, &mut rng);
                let mut row = params.clone();
                row.extend([
                    if main { "main" } else { "pretrain" }.to_string(),
                    results[0].windows[k].step.to_string(),
                    scores.len().to_string(),
                    mean(&scores).to_string(),
                    lo.to_string(),
                    hi.to_string(),
                ]);
                w.write_record(&row).expect("writing to memory cannot fail");
            }
            bytes(w)
        })
        .collect();
    for b in blocks {
        out.extend(b);
    }
    out
}

/// The header of `episodes.csv`.
pub fn episodes_header() -> Vec<String> {
    header(&[], &["phase", "runs", "episodes", "p50", "p90", "p99", "max"])
}

/// `episodes.csv`: per grid point and phase, the distribution of real steps per episode over all its
/// seeds (an HdrHistogram with 3 significant digits): p50, p90, p99 and max. Episodes cut by the end of
/// the run are not in it; truncated ones are, at the cap.
pub fn episodes_csv(spec: &SweepSpec, points: &[GridPoint], entries: &[Entry]) -> Vec<u8> {
    let mut w = writer();
    w.write_record(episodes_header())
        .expect("writing to memory cannot fail");
    for (p, group) in by_point(spec, entries) {
        let params = param_columns(spec, &points[p]);
        let mut pre = crate::record::new_histogram();
        let mut main = crate::record::new_histogram();
        for e in &group {
            let l = e.lengths();
            pre.add(&l.pretrain).expect("auto-resizing histograms add");
            main.add(&l.main).expect("auto-resizing histograms add");
        }
        for (phase, h) in [("pretrain", &pre), ("main", &main)] {
            if h.is_empty() {
                continue;
            }
            let mut row = params.clone();
            row.push(phase.to_string());
            row.push(group.len().to_string());
            row.push(h.len().to_string());
            for q in [0.5, 0.9, 0.99] {
                row.push(h.value_at_quantile(q).to_string());
            }
            row.push(h.max().to_string());
            w.write_record(&row).expect("writing to memory cannot fail");
        }
    }
    bytes(w)
}
