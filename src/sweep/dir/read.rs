//! Reading the files of a sweep directory that the analysis commands read (`metrics.csv`, `summary.csv`,
//! `runs.csv`, `status.csv`), each read as a bounded regular file and checked before any number is used: a damaged,
//! hand-edited or foreign file is refused by its line and column rather than drawn or compared wrong
//! (a `final` of 1e200 once sent plotters' tick code spinning for minutes; a duplicated row counted a
//! run twice). Where the directory has a manifest, it is a sweep rgoal made: it is read only when no
//! writer holds it and its files are whole, and each file only if it is the one the manifest lists, by
//! its checksum (`verify`), so that no number comes from a file that disagrees with the journal;
//! every row must also be a run of its grid. `runs.csv`, the large one, is read a row at a time
//! ([`fold_runs`]), as the sweep writes it: a reader folds the rows as they come and never holds them.

use std::collections::HashMap;
use std::path::Path;

use super::manifest::Manifest;
use super::verify::{check_readable, read_made};
use crate::base::fs::read_input;
use crate::base::{ConfigError, FileError};
use crate::export::sweep::{METRICS_FILE, MetricsRow, STATUS_FILE, SUMMARY_FILE, StatusRow, SummaryRow};
use crate::export::{CsvRow, ParamColumns, csv_header, parse_rows};
use crate::run::RunId;
use crate::sweep::{GridPoint, SweepError, SweepSpec};

/// The largest `metrics.csv`, `summary.csv` or `runs.csv` read (a sweep of a thousand points of 300
/// windows has a summary of 100 MB).
pub(crate) const MAX_CSV_BYTES: u64 = 1 << 30;

/// The largest score accepted, in episodes per step. A real episode takes at least one step, and only an
/// episode whose start is its goal (drawn once in L, for L landmarks) or that the virtual-transition cap
/// cuts takes none; no run comes near a thousand episodes per step.
pub(crate) const MAX_SCORE: f64 = 1000.0;

/// The manifest of a sweep directory to read, if it has one, once the directory is known to be
/// readable: no writer holds it and its files are whole ([`check_readable`]).
pub(crate) fn open_input(dir: &Path) -> Result<Option<Manifest>, SweepError> {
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
) -> Result<Vec<u8>, SweepError> {
    Ok(match manifest {
        Some(m) => read_made(dir, m, name, MAX_CSV_BYTES, what)?,
        None => read_input(&dir.join(name), MAX_CSV_BYTES, what)?,
    })
}

/// The runs of a sweep directory's `metrics.csv`, checked (see the module's doc).
pub fn read_metrics(dir: &Path) -> Result<Vec<MetricsRow>, SweepError> {
    let path = dir.join(METRICS_FILE);
    let source = path.display().to_string();
    let manifest = open_input(dir)?;
    let bytes = read_file(dir, manifest.as_ref(), METRICS_FILE, "the metrics")?;
    let rows: Vec<MetricsRow> = parse_rows(&bytes, &source)?;
    let spec = manifest.as_ref().map(|m| m.spec(dir)).transpose()?;
    check_metrics(&rows, manifest.as_ref().zip(spec.as_ref()), &source)?;
    Ok(rows)
}

/// The rows of `status.csv` of a sweep directory rgoal made (its manifest `m`, read by [`open_input`]):
/// the file its manifest lists, checked by its checksum, and one row per run it says is done.
pub(crate) fn read_status(dir: &Path, m: &Manifest) -> Result<Vec<StatusRow>, SweepError> {
    let path = dir.join(STATUS_FILE);
    let bytes = read_file(dir, Some(m), STATUS_FILE, "the runs' status")?;
    let rows: Vec<StatusRow> = parse_rows(&bytes, &path.display().to_string())?;
    if rows.len() as u64 != m.runs_done {
        return Err(FileError::unusable(
            &path,
            format!(
                "holds {} runs, but the manifest says {} are done: it is not the file rgoal made from the journal",
                rows.len(),
                m.runs_done
            ),
        )
        .into());
    }
    Ok(rows)
}

/// The summary rows of a sweep directory, checked as `rgoal plot` checks them; with `spec` (the
/// directory's sweep), also against its grid.
pub fn read_summary(dir: &Path, spec: Option<&SweepSpec>) -> Result<Vec<SummaryRow>, SweepError> {
    let path = dir.join(SUMMARY_FILE);
    let source = path.display().to_string();
    let manifest = open_input(dir)?;
    let bytes = read_file(dir, manifest.as_ref(), SUMMARY_FILE, "the summary")?;
    let rows: Vec<SummaryRow> = parse_rows(&bytes, &source)?;
    check_summary(spec, &rows, &source)?;
    Ok(rows)
}

/// Names a row's line and a column's number in a CSV of `R`.
pub(super) struct Locator<'a> {
    pub(super) header: Vec<String>,
    pub(super) source: &'a str,
}

impl<'a> Locator<'a> {
    /// The locator of a file of `R` whose rows, in memory, are `rows`: the file has the columns of the
    /// layout its sweep wrote them in ([`ParamColumns::layout_of`]).
    pub(super) fn new<'r, R: CsvRow + 'r>(rows: impl IntoIterator<Item = &'r R>, source: &'a str) -> Locator<'a> {
        Locator {
            header: csv_header::<R>(ParamColumns::layout_of(rows.into_iter().map(CsvRow::params))),
            source,
        }
    }

    /// The error of row `i` (0-based, after the header), column `name`.
    pub(super) fn cell(&self, i: usize, name: &str, message: String) -> ConfigError {
        let column = self.header.iter().position(|h| h == name).map_or(0, |c| c + 1);
        ConfigError::new(format!("{}:{}:{column}", self.source, i + 2), message)
    }

    /// The error of row `i` as a whole.
    pub(super) fn row(&self, i: usize, message: String) -> ConfigError {
        ConfigError::new(format!("{}:{}", self.source, i + 2), message)
    }
}

/// A sweep's grid, against which a row of one of its files is checked to be one of its runs; each grid
/// point's parameter columns are made once, when a row first names it.
pub(super) struct GridRuns<'a> {
    spec: &'a SweepSpec,
    points: Vec<GridPoint>,
    columns: HashMap<usize, ParamColumns>,
}

impl<'a> GridRuns<'a> {
    pub(super) fn new(spec: &'a SweepSpec) -> GridRuns<'a> {
        GridRuns {
            spec,
            points: spec.points().collect(),
            columns: HashMap::new(),
        }
    }

    /// The grid point of run `id`, the run of row `i`, once the row is checked to be that run: its id one
    /// of the sweep's, its parameters and seed those of that id.
    pub(super) fn point_of_row(
        &mut self,
        i: usize,
        (id, params, seed): (RunId, &ParamColumns, u64),
        at: &Locator,
    ) -> Result<&GridPoint, ConfigError> {
        let spec = self.spec;
        if !spec.has_run(id) {
            let message = format!(
                "run {id} does not exist: the sweep of the manifest has {} runs",
                spec.n_runs()
            );
            return Err(at.cell(i, "run_id", message));
        }
        let p = spec.point_of(id);
        let points = &self.points;
        let want = self.columns.entry(p).or_insert_with(|| spec.columns(&points[p]));
        if params != want || seed != spec.seed_of(id) {
            let message =
                format!("the parameters or the seed of this row are not those of run {id} in the sweep's manifest");
            return Err(at.row(i, message));
        }
        Ok(&self.points[p])
    }

    /// The grid point of run `id`, one of the sweep's.
    pub(super) fn point(&self, id: RunId) -> &GridPoint {
        &self.points[self.spec.point_of(id)]
    }
}

pub(super) fn out_of_range(name: &str, v: f64) -> String {
    format!(
        "{name} is {}; a score is a finite number from 0 to {MAX_SCORE} episodes per step",
        number(v)
    )
}

/// A number as a person would write it: 1e200 rather than its 201 digits.
pub(super) fn number(v: f64) -> String {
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
    let mut grid = sweep.map(|(m, spec)| (m, spec, GridRuns::new(spec)));
    let mut lines: HashMap<RunId, usize> = HashMap::with_capacity(rows.len());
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
        let Some((manifest, spec, runs)) = &mut grid else {
            continue;
        };
        let point = runs.point_of_row(i, (r.run_id, &r.params, r.seed), &at)?;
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
