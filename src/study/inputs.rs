//! The files of a sweep directory that the analysis commands read (`metrics.csv`, `summary.csv`,
//! `runs.csv`), each read as a bounded regular file and checked before any number is used: a damaged,
//! hand-edited or foreign file is refused by its line and column rather than drawn or compared wrong
//! (a `final` of 1e200 once sent plotters' tick code spinning for minutes; a duplicated row counted a
//! run twice). Where the directory has a manifest, it is a sweep rgoal made: it is read only when no
//! writer holds it and its files are whole, and each file only if it is the one the manifest lists, by
//! its checksum (`sweep::verify`), so that no number comes from a file that disagrees with the journal;
//! every row must also be a run of its grid.

use std::collections::HashMap;
use std::path::Path;

use super::StudyError;
use super::metric::Metric;
use crate::base::fs::read_input;
use crate::base::{ConfigError, FileError};
use crate::export::sweep::{METRICS_FILE, MetricsRow, RUNS_FILE, RUNS_PARQUET_FILE, RunsRow, SUMMARY_FILE, SummaryRow};
use crate::export::{CsvRow, ParamColumns, csv_header, parse_rows};
use crate::sweep::SweepSpec;
use crate::sweep::manifest::Manifest;
use crate::sweep::verify::{check_readable, read_made};

/// The largest `metrics.csv`, `summary.csv` or `runs.csv` read (a sweep of a thousand points of 300
/// windows has a summary of 100 MB).
pub(crate) const MAX_CSV_BYTES: u64 = 1 << 30;

/// The largest score accepted, in episodes per step. A real episode takes at least one step, and only an
/// episode whose start is its goal (drawn once in L, for L landmarks) or that the virtual-transition cap
/// cuts takes none; no run comes near a thousand episodes per step.
pub(crate) const MAX_SCORE: f64 = 1000.0;

/// The manifest of a sweep directory to read, if it has one, once the directory is known to be
/// readable: no writer holds it and its files are whole ([`check_readable`]).
pub(crate) fn open_input(dir: &Path) -> Result<Option<Manifest>, StudyError> {
    let manifest = Manifest::read(dir)?;
    if let Some(m) = &manifest {
        check_readable(dir, m)?;
    }
    Ok(manifest)
}

/// The bytes of the file `name` of a directory opened by [`open_input`]: in a sweep rgoal made, only the
/// file its manifest lists, checked by its checksum ([`read_made`]); else any bounded regular file.
pub(crate) fn read_file(
    dir: &Path,
    manifest: Option<&Manifest>,
    name: &str,
    what: &str,
) -> Result<Vec<u8>, StudyError> {
    Ok(match manifest {
        Some(m) => read_made(dir, m, name, MAX_CSV_BYTES, what)?,
        None => read_input(&dir.join(name), MAX_CSV_BYTES, what)?,
    })
}

/// The runs of a sweep directory's `metrics.csv`, checked (see the module's doc).
pub fn read_metrics(dir: &Path) -> Result<Vec<MetricsRow>, StudyError> {
    let path = dir.join(METRICS_FILE);
    let source = path.display().to_string();
    let manifest = open_input(dir)?;
    let bytes = read_file(dir, manifest.as_ref(), METRICS_FILE, "the metrics")?;
    let rows: Vec<MetricsRow> = parse_rows(&bytes, &source)?;
    let spec = manifest.as_ref().map(|m| m.spec(dir)).transpose()?;
    check_metrics(&rows, manifest.as_ref().zip(spec.as_ref()), &source)?;
    Ok(rows)
}

/// [`read_metrics`], with the value of `metric` for each run where it is not a column: for
/// `mean:A-B`, the run's episodes per step over the whole main-phase windows of `runs.csv` that lie in
/// main-phase steps [A, B) (the main phase's clock starts at its first step; the first main window,
/// which may begin in pre-training, counts from 0).
pub(crate) fn read_metrics_for(dir: &Path, metric: Metric) -> Result<Vec<MetricsRow>, StudyError> {
    let mut rows = read_metrics(dir)?;
    let Metric::Mean { from, to } = metric else {
        return Ok(rows);
    };
    let mut spans: HashMap<u64, (u64, u64)> = HashMap::new();
    let main_start: HashMap<u64, Option<u64>> = rows
        .iter()
        .map(|r| {
            let total = r.params.get("steps").and_then(|s| s.parse::<u64>().ok());
            (r.run_id, total.zip(r.metrics.main_steps).map(|(t, m)| t - m))
        })
        .collect();
    if main_start.values().any(Option::is_none) {
        return Err(ConfigError::option(
            "metric",
            format!(
                "{metric}: {} was written by an older rgoal and lacks main_steps; run the sweep's command again \
                 to write it anew (no run runs)",
                dir.join(METRICS_FILE).display()
            ),
        )
        .into());
    }
    check_span_within_main(&rows, metric, &main_start)?;
    for w in read_runs(dir)? {
        let Some(Some(start)) = main_start.get(&w.run_id) else {
            continue;
        };
        let end = w.window.step.saturating_sub(*start);
        let begin = end.saturating_sub(w.window.len);
        if w.window.phase == crate::run::Phase::Main && begin >= from && end <= to {
            let e = spans.entry(w.run_id).or_default();
            (e.0, e.1) = (e.0 + w.window.episodes, e.1 + w.window.len);
        }
    }
    for r in &mut rows {
        r.metrics.window_mean = spans
            .get(&r.run_id)
            .filter(|(_, len)| *len > 0)
            .map(|(episodes, len)| *episodes as f64 / *len as f64);
        if r.metrics.window_mean.is_none() {
            let (bin, main) = (bin_of(r), r.metrics.main_steps.unwrap_or(0));
            return Err(ConfigError::option(
                "metric",
                format!(
                    "run {} has no {metric}: no whole main-phase window lies in main-phase steps [{from}, {to}) (the \
                     windows are {bin} steps, the main phase {main} steps long): give a span of whole windows, e.g. \
                     mean:{}-{}",
                    r.run_id,
                    main.saturating_sub(bin),
                    main
                ),
            )
            .into());
        }
    }
    Ok(rows)
}

/// A run's window, `bin` (0 if its row lacks it).
fn bin_of(r: &MetricsRow) -> u64 {
    r.params.get("bin").and_then(|b| b.parse().ok()).unwrap_or(0)
}

/// Refuses a span `mean:A-B` that ends past the main phase of a run, by more than the windows' rounding:
/// that run's mean would be over a shorter span than asked, and cut without a word. The main phase ends
/// where its last window does; a span may end at that end rounded up to the window.
fn check_span_within_main(
    rows: &[MetricsRow],
    metric: Metric,
    main_start: &HashMap<u64, Option<u64>>,
) -> Result<(), ConfigError> {
    let Metric::Mean { to, .. } = metric else {
        return Ok(());
    };
    let shortest = rows
        .iter()
        .filter(|r| main_start.get(&r.run_id).is_some_and(Option::is_some))
        .filter_map(|r| Some((r, r.metrics.main_steps?)))
        .min_by_key(|(_, main)| *main);
    let Some((r, main)) = shortest else {
        return Ok(());
    };
    let bin = bin_of(r).max(1);
    let limit = main.div_ceil(bin) * bin;
    if to <= limit {
        return Ok(());
    }
    Err(ConfigError::option(
        "metric",
        format!(
            "{metric}: the span ends past the main phase, which is {main} steps long in run {} (the shortest here; \
             its windows are {bin} steps): its mean would be cut to the main phase without a word; end the span at \
             {limit} at most, e.g. mean:{}-{main}, or compare auc, the whole main phase",
            r.run_id,
            main.saturating_sub(bin)
        ),
    ))
}

/// The summary rows of a sweep directory, checked as `rgoal plot` checks them; with `spec` (the
/// directory's sweep), also against its grid.
pub fn read_summary(dir: &Path, spec: Option<&SweepSpec>) -> Result<Vec<SummaryRow>, StudyError> {
    let path = dir.join(SUMMARY_FILE);
    let source = path.display().to_string();
    let manifest = open_input(dir)?;
    let bytes = read_file(dir, manifest.as_ref(), SUMMARY_FILE, "the summary")?;
    let rows: Vec<SummaryRow> = parse_rows(&bytes, &source)?;
    check_summary(spec, &rows, &source)?;
    Ok(rows)
}

/// The rows of a sweep directory's `runs.csv` (or `runs.parquet`, in a sweep of that format), checked:
/// each run's windows ending at increasing steps, and every score finite, in range, and the window's
/// episodes over its length. A window's length is not a column: it is the steps since the run's window
/// before (the windows tile a run from step 0), which also holds for a window in which no episode ended,
/// whose score tells nothing of its length. In a sweep rgoal made, the file is the one its manifest
/// names (of the sweep's format), each run of it is a run of the grid with every window of its
/// parameters, and the other format's file, if one is beside it, must hold the same rows.
pub fn read_runs(dir: &Path) -> Result<Vec<RunsRow>, StudyError> {
    let manifest = open_input(dir)?;
    let spec = manifest.as_ref().map(|m| m.spec(dir)).transpose()?;
    let name = match &spec {
        Some(spec) => spec.format.file(),
        None if !dir.join(RUNS_FILE).exists() && dir.join(RUNS_PARQUET_FILE).exists() => RUNS_PARQUET_FILE,
        None => RUNS_FILE,
    };
    let mut rows = runs_rows(
        dir,
        name,
        read_file(dir, manifest.as_ref(), name, "the per-window rows")?,
    )?;
    if let Some(spec) = &spec {
        let other = [RUNS_FILE, RUNS_PARQUET_FILE]
            .into_iter()
            .find(|f| *f != name)
            .expect("two formats");
        if dir.join(other).exists() {
            same_rows_beside(dir, name, &rows, other)?;
        }
        if let Some(m) = &manifest {
            check_runs(spec, m, &rows, &dir.join(name).display().to_string())?;
        }
    }
    if rows.is_empty() {
        return Ok(rows);
    }
    let source = dir.join(name).display().to_string();
    let at = Locator::new(rows.iter(), &source);
    let mut last: HashMap<u64, u64> = HashMap::new();
    for (i, r) in rows.iter_mut().enumerate() {
        let before = last.get(&r.run_id).copied();
        if let Some(before) = before
            && r.window.step <= before
        {
            let m = format!(
                "run {} has a window ending at step {} after one ending at {before}",
                r.run_id, r.window.step
            );
            return Err(at.cell(i, "step", m).into());
        }
        let written = r.window.episodes_per_step();
        r.window.len = r.window.step - before.unwrap_or(0);
        let score = r.window.episodes_per_step();
        if !(score.is_finite() && (0.0..=MAX_SCORE).contains(&score)) {
            return Err(at
                .cell(i, "episodes_per_step", out_of_range("episodes_per_step", score))
                .into());
        }
        // The written score is episodes / len to the last bit (both formats keep an f64 exactly); a
        // zero-episode window reads back as 0 / 0 before its length is known.
        if written.to_bits() != score.to_bits() && r.window.episodes > 0 {
            let m = format!(
                "episodes_per_step is {}, but {} episodes in the {} steps since the run's window before make {}: \
                 the file was changed or damaged; rebuild it from the journal with rgoal merge",
                number(written),
                r.window.episodes,
                r.window.len,
                number(score)
            );
            return Err(at.cell(i, "episodes_per_step", m).into());
        }
        last.insert(r.run_id, r.window.step);
    }
    Ok(rows)
}

/// The rows of the per-window file `name` (CSV or Parquet, by its name), as written.
fn runs_rows(dir: &Path, name: &str, bytes: Vec<u8>) -> Result<Vec<RunsRow>, StudyError> {
    let source = dir.join(name).display().to_string();
    Ok(match name {
        RUNS_PARQUET_FILE => parquet_rows(bytes, &source)?,
        _ => parse_rows(&bytes, &source)?,
    })
}

/// Refuses the other format's per-window file beside the one a sweep's manifest names unless it holds
/// the same rows: a stale or foreign file there would be read by whoever reads that format.
fn same_rows_beside(dir: &Path, name: &str, rows: &[RunsRow], other: &str) -> Result<(), StudyError> {
    let path = dir.join(other);
    let key = |r: &RunsRow| (r.run_id, r.seed, r.window.phase, r.window.step, r.window.episodes);
    let theirs = read_input(&path, MAX_CSV_BYTES, "the per-window rows")
        .map_err(StudyError::from)
        .and_then(|b| runs_rows(dir, other, b));
    let differs = match &theirs {
        Err(_) => Some("it cannot be read as rows of this sweep".to_string()),
        Ok(t) if t.len() != rows.len() => Some(format!("it holds {} rows, {name} {}", t.len(), rows.len())),
        Ok(t) => t
            .iter()
            .zip(rows)
            .position(|(a, b)| key(a) != key(b) || a.params != b.params)
            .map(|i| format!("its row {} is not {name}'s", i + 1)),
    };
    match differs {
        None => Ok(()),
        Some(why) => Err(FileError::unusable(
            &path,
            format!(
                "beside {name}, the per-window rows this sweep's manifest names, and not the same rows ({why}): \
                 it is stale or another sweep's; move it out of the directory"
            ),
        )
        .into()),
    }
}

/// Checks the rows of a sweep's per-window file against its manifest: every run of it a run of the
/// grid, with the parameters and seed of its id and as many windows as its steps make; and as many
/// runs as the manifest says finished.
fn check_runs(spec: &SweepSpec, manifest: &Manifest, rows: &[RunsRow], source: &str) -> Result<(), ConfigError> {
    let points: Vec<_> = spec.points().collect();
    let mut columns: HashMap<usize, ParamColumns> = HashMap::new();
    let mut windows: HashMap<u64, (usize, u64)> = HashMap::new();
    for (i, r) in rows.iter().enumerate() {
        let at = || Locator::new(rows.iter(), source);
        if r.run_id >= spec.n_runs() {
            let m = format!(
                "run {} does not exist: the sweep of the manifest has {} runs",
                r.run_id,
                spec.n_runs()
            );
            return Err(at().cell(i, "run_id", m));
        }
        let p = (r.run_id / spec.seeds) as usize;
        let entry = windows.entry(r.run_id).or_insert((i, 0));
        if entry.1 == 0 {
            let want = columns.entry(p).or_insert_with(|| spec.columns(&points[p]));
            if r.params != *want || r.seed != r.run_id % spec.seeds {
                let m = format!(
                    "the parameters or the seed of this row are not those of run {} in the sweep's manifest",
                    r.run_id
                );
                return Err(at().row(i, m));
            }
        }
        entry.1 += 1;
    }
    for (run, (line, n)) in &windows {
        let want = points[(*run / spec.seeds) as usize].config.n_windows() as u64;
        if *n != want {
            return Err(ConfigError::new(
                format!("{source}:{}", line + 2),
                format!("run {run} has {n} windows, but its steps and bin make {want}: the file was cut or changed"),
            ));
        }
    }
    let finished = manifest.runs_done.saturating_sub(manifest.runs_failed);
    if windows.len() as u64 != finished {
        return Err(ConfigError::new(
            source.to_string(),
            format!(
                "holds {} runs, but the manifest says {finished} finished: the file was cut or changed",
                windows.len()
            ),
        ));
    }
    Ok(())
}

#[cfg(feature = "parquet")]
fn parquet_rows(bytes: Vec<u8>, source: &str) -> Result<Vec<RunsRow>, ConfigError> {
    crate::export::parquet::parse_parquet_rows(bytes, source)
}

#[cfg(not(feature = "parquet"))]
fn parquet_rows(_: Vec<u8>, source: &str) -> Result<Vec<RunsRow>, ConfigError> {
    Err(ConfigError::new(
        source,
        "this sweep's rows are in Parquet, and this rgoal was built without the parquet feature \
         (--no-default-features): build it with cargo build --release",
    ))
}

/// Names a row's line and a column's number in a CSV of `R`.
struct Locator<'a> {
    header: Vec<String>,
    source: &'a str,
}

impl<'a> Locator<'a> {
    /// The locator of a file of `R` whose rows, in memory, are `rows`: the file has the columns of the
    /// layout its sweep wrote them in ([`ParamColumns::layout_of`]).
    fn new<'r, R: CsvRow + 'r>(rows: impl IntoIterator<Item = &'r R>, source: &'a str) -> Locator<'a> {
        Locator {
            header: csv_header::<R>(ParamColumns::layout_of(rows.into_iter().map(CsvRow::params))),
            source,
        }
    }

    /// The error of row `i` (0-based, after the header), column `name`.
    fn cell(&self, i: usize, name: &str, message: String) -> ConfigError {
        let column = self.header.iter().position(|h| h == name).map_or(0, |c| c + 1);
        ConfigError::new(format!("{}:{}:{column}", self.source, i + 2), message)
    }

    /// The error of row `i` as a whole.
    fn row(&self, i: usize, message: String) -> ConfigError {
        ConfigError::new(format!("{}:{}", self.source, i + 2), message)
    }
}

fn out_of_range(name: &str, v: f64) -> String {
    format!(
        "{name} is {}; a score is a finite number from 0 to {MAX_SCORE} episodes per step",
        number(v)
    )
}

/// A number as a person would write it: 1e200 rather than its 201 digits.
fn number(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Checks the rows of a `metrics.csv`: every score finite and in [0, [`MAX_SCORE`]]; `steps_to_half`
/// at least 1; `best_possible` finite and positive, and `normalized_final` equal to `final` over it;
/// each `run_id` once. With the directory's manifest and sweep, each row is also a run of the grid (its
/// id below the sweep's count, its parameters and seed those of that id) whose `steps_to_half` is at
/// most its steps and whose `best_possible` is the manifest's for its map.
fn check_metrics(rows: &[MetricsRow], sweep: Option<(&Manifest, &SweepSpec)>, source: &str) -> Result<(), ConfigError> {
    if rows.is_empty() {
        return Ok(());
    }
    let at = Locator::new(rows.iter(), source);
    let grid = sweep.map(|(m, spec)| (m, spec, spec.points().collect::<Vec<_>>()));
    let mut lines: HashMap<u64, usize> = HashMap::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let m = &r.metrics;
        for (name, v) in [
            ("final", Some(m.final_)),
            ("auc", Some(m.auc)),
            ("normalized_final", m.normalized_final),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && (0.0..=MAX_SCORE).contains(&v))
            {
                return Err(at.cell(i, name, out_of_range(name, v)));
            }
        }
        if m.steps_to_half == Some(0) {
            return Err(at.cell(
                i,
                "steps_to_half",
                "steps_to_half is 0; a window ends after at least one step".into(),
            ));
        }
        if let Some(b) = m.best_possible {
            if !(b.is_finite() && b > 0.0 && b <= MAX_SCORE) {
                let message = format!("best_possible is {b}; a map's best score is a finite number above 0");
                return Err(at.cell(i, "best_possible", message));
            }
            if let Some(n) = m.normalized_final
                && (n - m.final_ / b).abs() > 1e-9 * (1.0 + n.abs())
            {
                let message = format!("normalized_final is {n}, but final / best_possible is {}", m.final_ / b);
                return Err(at.cell(i, "normalized_final", message));
            }
        }
        if let Some(line) = lines.insert(r.run_id, i + 2) {
            let message = format!("run {} is also on line {line}: each run has one row", r.run_id);
            return Err(at.cell(i, "run_id", message));
        }
        let Some((manifest, spec, points)) = &grid else {
            continue;
        };
        if r.run_id >= spec.n_runs() {
            let message = format!(
                "run {} does not exist: the sweep of the manifest has {} runs",
                r.run_id,
                spec.n_runs()
            );
            return Err(at.cell(i, "run_id", message));
        }
        let point = &points[(r.run_id / spec.seeds) as usize];
        if r.params != spec.columns(point) || r.seed != r.run_id % spec.seeds {
            let message = format!(
                "the parameters or the seed of this row are not those of run {} in the sweep's manifest",
                r.run_id
            );
            return Err(at.row(i, message));
        }
        if let Some(s) = m.steps_to_half
            && s > point.config.steps
        {
            let message = format!("steps_to_half is {s}, beyond the run's {} steps", point.config.steps);
            return Err(at.cell(i, "steps_to_half", message));
        }
        // A manifest of an older rgoal may have no best scores: then there is nothing to check against.
        let known = manifest.best_possible.get(&spec.maps[point.map]).copied();
        if let (Some(b), Some(k)) = (m.best_possible, known)
            && b != k
        {
            let message = format!(
                "best_possible is {b}, but the manifest gives {k} for map {}",
                spec.maps[point.map]
            );
            return Err(at.cell(i, "best_possible", message));
        }
    }
    Ok(())
}

/// Checks a summary before it is drawn, so that a damaged or hand-edited file is refused by its line and
/// column rather than drawn wrong (or, with an infinite mean, not at all): at least one row; every mean
/// and bound finite and in [0, [`MAX_SCORE`]] with `ci_low <= mean <= ci_high`; `n` at least 1; steps
/// positive and increasing within a grid point. With `spec`, every row of a grid point of the sweep, and
/// as many rows as its runs have windows.
fn check_summary(spec: Option<&SweepSpec>, rows: &[SummaryRow], source: &str) -> Result<(), ConfigError> {
    if rows.is_empty() {
        return Err(ConfigError::new(
            format!("{source}:2"),
            "no rows: the sweep has no finished run to draw yet".to_string(),
        ));
    }
    let at = Locator::new(rows.iter(), source);
    let windows: Option<HashMap<ParamColumns, usize>> = spec.map(|spec| {
        spec.points()
            .map(|p| (spec.columns(&p), p.config.n_windows()))
            .collect()
    });
    let mut seen: Vec<(&ParamColumns, usize, u64)> = Vec::new();
    let mut first_lines: HashMap<&ParamColumns, usize> = HashMap::new();
    for (i, r) in rows.iter().enumerate() {
        for (name, v) in [("mean", r.mean), ("ci_low", r.ci_low), ("ci_high", r.ci_high)] {
            if !(v.is_finite() && (0.0..=MAX_SCORE).contains(&v)) {
                return Err(at.cell(i, name, out_of_range(name, v)));
            }
        }
        if !(r.ci_low <= r.mean && r.mean <= r.ci_high) {
            let m = format!(
                "the interval [{}, {}] does not hold the mean {}",
                r.ci_low, r.ci_high, r.mean
            );
            return Err(at.cell(i, "mean", m));
        }
        if r.n == 0 {
            return Err(at.cell(i, "n", "n is 0; a summary row holds at least one seed".into()));
        }
        if let Some(windows) = &windows
            && !windows.contains_key(&r.params)
        {
            let message = "the parameters of this row are not a grid point of the sweep's manifest".to_string();
            return Err(at.row(i, message));
        }
        match seen.last_mut() {
            Some((params, count, last)) if *params == &r.params => {
                if r.step <= *last {
                    return Err(at.cell(i, "step", format!("step {} does not follow step {last}", r.step)));
                }
                *count += 1;
                *last = r.step;
            }
            _ => {
                if r.step == 0 {
                    return Err(at.cell(i, "step", "step 0: a window ends after at least one step".into()));
                }
                if let Some(line) = first_lines.insert(&r.params, i + 2) {
                    let message = format!("the rows of this grid point began on line {line} and were interrupted");
                    return Err(at.row(i, message));
                }
                seen.push((&r.params, 1, r.step));
            }
        }
    }
    let Some(windows) = windows else {
        return Ok(());
    };
    for (params, count, _) in seen {
        let want = windows[params];
        if count != want {
            return Err(ConfigError::new(
                source.to_string(),
                format!(
                    "a grid point has {count} rows but its runs have {want} windows (map {})",
                    params.get("map").unwrap_or("")
                ),
            ));
        }
    }
    Ok(())
}
