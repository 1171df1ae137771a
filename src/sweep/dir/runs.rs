//! Reading a sweep directory's per-window rows (`runs.csv`, or `runs.parquet`), the large file: checked
//! whole by its checksum, then read a row at a time, each row checked as it comes and given to the
//! reader, which folds it and never holds the file's rows.

use std::collections::HashMap;
use std::path::Path;

use super::manifest::Manifest;
use super::read::{GridRuns, Locator, MAX_CSV_BYTES, MAX_SCORE, number, open_input, out_of_range};
use super::verify::{check_made, read_made};
use crate::base::fs::{check_input, open_input_if_any, read_input};
use crate::base::hash::{FileSum, Summer};
use crate::base::{ConfigError, FileError};
use crate::export::RowReader;
use crate::export::sweep::{RUNS_FILE, RUNS_PARQUET_FILE, RunsRow};
use crate::run::RunId;
use crate::sweep::{SweepError, SweepSpec};

/// The file's name in errors.
const WHAT: &str = "the per-window rows";

/// The rows of a sweep directory's `runs.csv` (or `runs.parquet`, in a sweep of that format), checked as
/// [`fold_runs`] checks them, all in memory. A reader that can fold the rows as they come should call
/// [`fold_runs`]: it holds one row at a time.
pub fn read_runs(dir: &Path) -> Result<Vec<RunsRow>, SweepError> {
    let mut rows = Vec::new();
    fold_runs(dir, |r| rows.push(r))?;
    Ok(rows)
}

/// Gives `each` every row of a sweep directory's per-window file, in file order, one at a time, each
/// checked before it is given: each run's windows ending at increasing steps, and every score finite, in
/// range, and the window's episodes over its length. A window's length is not a column: it is the steps
/// since the run's window before (the windows tile a run from step 0), which also holds for a window in
/// which no episode ended, whose score tells nothing of its length. In a sweep rgoal made, the file is
/// the one its manifest names (of the sweep's format), checked whole by its checksum before any row is
/// read (a CSV again as it is read, so that a file changed meanwhile is refused), each run of it is a run
/// of the grid with every window of its parameters, and the other format's file, if one is beside it,
/// must hold the same rows. Either format is read a row at a time (a Parquet file's
/// compressed bytes held whole, its rows decoded a row group at a time).
/// When the rows are refused, `each` may have been given some of them: what it made of them is not to
/// be used.
pub fn fold_runs(dir: &Path, mut each: impl FnMut(RunsRow)) -> Result<(), SweepError> {
    let manifest = open_input(dir)?;
    let spec = manifest.as_ref().map(|m| m.spec(dir)).transpose()?;
    let name = match &spec {
        Some(spec) => spec.format.file(),
        None if !dir.join(RUNS_FILE).exists() && dir.join(RUNS_PARQUET_FILE).exists() => RUNS_PARQUET_FILE,
        None => RUNS_FILE,
    };
    // In a sweep rgoal made, the file is checked whole by its checksum before any row is read: a CSV as
    // it is summed from disk (and summed again as its rows are read), a Parquet file in the bytes that
    // are then parsed, so that what is checked is what is read.
    let (want, parquet) = match &manifest {
        Some(m) if name == RUNS_PARQUET_FILE => (None, Some(read_made(dir, m, name, MAX_CSV_BYTES, WHAT)?)),
        Some(m) => (Some(check_made(dir, m, name, MAX_CSV_BYTES, WHAT)?), None),
        None => (None, None),
    };
    if spec.is_some() {
        let other = [RUNS_FILE, RUNS_PARQUET_FILE]
            .into_iter()
            .find(|f| *f != name)
            .expect("two formats");
        if dir.join(other).exists() {
            same_rows_beside(dir, name, other)?;
        }
    }
    let source = dir.join(name).display().to_string();
    let mut rows = match parquet {
        Some(bytes) => PerWindowRows::parquet(bytes, &source)?,
        None => PerWindowRows::open(dir, name)?,
    };
    let grid = spec.as_ref().zip(manifest.as_ref()).map(|(s, m)| GridCheck::new(s, m));
    let mut checks = RowChecks {
        at: Locator {
            header: rows.header.clone(),
            source: &source,
        },
        grid,
        last: HashMap::new(),
    };
    for (i, row) in rows.by_ref().enumerate() {
        let mut r = row?;
        checks.row(i, &mut r)?;
        each(r);
    }
    if let Some(read) = rows.read_sum().filter(|s| s.bytes > MAX_CSV_BYTES) {
        return Err(FileError::unusable(
            &dir.join(name),
            format!(
                "the per-window rows grew past the limit of {MAX_CSV_BYTES} bytes while they were read ({} read)",
                read.bytes
            ),
        )
        .into());
    }
    if let (Some(want), Some(read)) = (want, rows.read_sum())
        && read != want
    {
        return Err(FileError::unusable(
            &dir.join(name),
            format!("it changed while it was read ({read}; the manifest says {want}): read it again"),
        )
        .into());
    }
    if let Some(grid) = checks.grid {
        grid.finish(&source)?;
    }
    Ok(())
}

/// The rows of a per-window file as they are read, a row at a time: a CSV's bytes summed as they pass, a
/// Parquet file's decoded a row group at a time from its bytes, read whole (it is compressed). `header`
/// is the file's columns (a Parquet file's, as its CSV would have them), for errors' column numbers.
struct PerWindowRows {
    rows: Rows,
    header: Vec<String>,
}

/// A per-window file's rows, by its format (each reader boxed: it is one per file, and large).
enum Rows {
    Csv(Box<RowReader<RunsRow, SummedRead<std::io::BufReader<std::io::Take<std::fs::File>>>>>),
    Parquet(ParquetRowIter),
}

impl PerWindowRows {
    /// The rows of the file `name` of `dir`, read from the start.
    fn open(dir: &Path, name: &str) -> Result<PerWindowRows, SweepError> {
        let path = dir.join(name);
        let source = path.display().to_string();
        if name == RUNS_PARQUET_FILE {
            return Ok(PerWindowRows::parquet(
                read_input(&path, MAX_CSV_BYTES, WHAT)?,
                &source,
            )?);
        }
        check_input(&path, MAX_CSV_BYTES, WHAT)?;
        let file = open_input_if_any(&path, WHAT)?
            .ok_or_else(|| FileError::unusable(&path, "cannot read the per-window rows: it is missing"))?;
        let input = SummedRead {
            inner: std::io::BufReader::with_capacity(1 << 16, std::io::Read::take(file, MAX_CSV_BYTES + 1)),
            sum: Summer::new(),
        };
        let reader = RowReader::<RunsRow, _>::new(input, &source)?;
        let header = reader.header().to_vec();
        Ok(PerWindowRows {
            rows: Rows::Csv(Box::new(reader)),
            header,
        })
    }

    /// The rows of the Parquet file `bytes` (named `source`).
    fn parquet(bytes: Vec<u8>, source: &str) -> Result<PerWindowRows, ConfigError> {
        let (rows, header) = parquet_rows(bytes, source)?;
        Ok(PerWindowRows {
            rows: Rows::Parquet(rows),
            header,
        })
    }

    /// The checksum of a CSV's bytes read, once every row has been; `None` for a Parquet file, whose
    /// rows come from bytes read (and checked) whole before the first.
    fn read_sum(&self) -> Option<FileSum> {
        match &self.rows {
            Rows::Csv(reader) => Some(reader.get_ref().sum.finish()),
            Rows::Parquet(_) => None,
        }
    }
}

impl Iterator for PerWindowRows {
    type Item = Result<RunsRow, ConfigError>;

    fn next(&mut self) -> Option<Self::Item> {
        match &mut self.rows {
            Rows::Csv(reader) => reader.next(),
            Rows::Parquet(rows) => rows.next(),
        }
    }
}

/// A reader that sums the bytes it passes on.
struct SummedRead<R> {
    inner: R,
    sum: Summer,
}

impl<R: std::io::Read> std::io::Read for SummedRead<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.sum.update(&buf[..n]);
        Ok(n)
    }
}

/// What every row of a per-window file is checked for as it comes, and (`grid`) what the whole file is
/// checked for against its sweep.
struct RowChecks<'a> {
    at: Locator<'a>,
    grid: Option<GridCheck<'a>>,
    /// Each run's last window's end step.
    last: HashMap<RunId, u64>,
}

impl RowChecks<'_> {
    /// Checks row `i` and sets its window's length.
    fn row(&mut self, i: usize, r: &mut RunsRow) -> Result<(), ConfigError> {
        if let Some(grid) = &mut self.grid {
            grid.row(i, r, &self.at)?;
        }
        let before = self.last.get(&r.run_id).copied();
        if let Some(before) = before
            && r.window.step <= before
        {
            let m = format!(
                "run {} has a window ending at step {} after one ending at {before}",
                r.run_id, r.window.step
            );
            return Err(self.at.cell(i, "step", m));
        }
        let written = r.window.episodes_per_step();
        r.window.len = r.window.step - before.unwrap_or(0);
        let score = r.window.episodes_per_step();
        if !(score.is_finite() && (0.0..=MAX_SCORE).contains(&score)) {
            return Err(self
                .at
                .cell(i, "episodes_per_step", out_of_range("episodes_per_step", score)));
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
            return Err(self.at.cell(i, "episodes_per_step", m));
        }
        self.last.insert(r.run_id, r.window.step);
        Ok(())
    }
}

/// The rows of a sweep's per-window file against its manifest: every run of it a run of the grid, with
/// the parameters and seed of its id and as many windows as its steps make; and as many runs as the
/// manifest says finished.
struct GridCheck<'a> {
    runs: GridRuns<'a>,
    manifest: &'a Manifest,
    /// Each run's first row and its count of windows.
    windows: HashMap<RunId, (usize, u64)>,
}

impl<'a> GridCheck<'a> {
    fn new(spec: &'a SweepSpec, manifest: &'a Manifest) -> GridCheck<'a> {
        GridCheck {
            runs: GridRuns::new(spec),
            manifest,
            windows: HashMap::new(),
        }
    }

    /// Checks a run's first row against the grid (a later row of a run already met has an id of the
    /// grid), and counts the run's windows.
    fn row(&mut self, i: usize, r: &RunsRow, at: &Locator) -> Result<(), ConfigError> {
        if !self.windows.contains_key(&r.run_id) {
            self.runs.point_of_row(i, (r.run_id, &r.params, r.seed), at)?;
        }
        self.windows.entry(r.run_id).or_insert((i, 0)).1 += 1;
        Ok(())
    }

    fn finish(self, source: &str) -> Result<(), ConfigError> {
        // The first run (by its first row) whose windows are not all there, as a reader of the file
        // would meet it.
        let mut runs: Vec<(&RunId, &(usize, u64))> = self.windows.iter().collect();
        runs.sort_by_key(|(_, (line, _))| *line);
        for (run, (line, n)) in runs {
            let want = self.runs.point(*run).config.n_windows() as u64;
            if *n != want {
                return Err(ConfigError::new(
                    format!("{source}:{}", line + 2),
                    format!(
                        "run {run} has {n} windows, but its steps and bin make {want}: the file was cut or changed"
                    ),
                ));
            }
        }
        let finished = self.manifest.runs_done.saturating_sub(self.manifest.runs_failed);
        if self.windows.len() as u64 != finished {
            return Err(ConfigError::new(
                source.to_string(),
                format!(
                    "holds {} runs, but the manifest says {finished} finished: the file was cut or changed",
                    self.windows.len()
                ),
            ));
        }
        Ok(())
    }
}

/// Refuses the other format's per-window file beside the one a sweep's manifest names unless it holds
/// the same rows: a stale or foreign file there would be read by whoever reads that format. Both are
/// read in step, a row of each at a time.
fn same_rows_beside(dir: &Path, name: &str, other: &str) -> Result<(), SweepError> {
    let path = dir.join(other);
    let key = |r: &RunsRow| (r.run_id, r.seed, r.window.phase, r.window.step, r.window.episodes);
    let differs = (|| -> Result<Option<String>, SweepError> {
        let mut ours = PerWindowRows::open(dir, name)?;
        let Ok(mut theirs) = PerWindowRows::open(dir, other) else {
            return Ok(Some("it cannot be read as rows of this sweep".to_string()));
        };
        let (mut n_ours, mut n_theirs) = (0usize, 0usize);
        let mut first_different = None;
        loop {
            let (a, b) = (theirs.next(), ours.next());
            let a = match a.transpose() {
                Ok(a) => a,
                Err(_) => return Ok(Some("it cannot be read as rows of this sweep".to_string())),
            };
            let b = b.transpose()?;
            n_theirs += usize::from(a.is_some());
            n_ours += usize::from(b.is_some());
            match (a, b) {
                (None, None) => break,
                (Some(a), Some(b)) if first_different.is_none() && (key(&a) != key(&b) || a.params != b.params) => {
                    first_different = Some(n_ours);
                }
                _ => {}
            }
        }
        Ok(if n_theirs != n_ours {
            Some(format!("it holds {n_theirs} rows, {name} {n_ours}"))
        } else {
            first_different.map(|i| format!("its row {i} is not {name}'s"))
        })
    })()?;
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

/// A Parquet file's rows, read a row at a time.
type ParquetRowIter = Box<dyn Iterator<Item = Result<RunsRow, ConfigError>>>;

#[cfg(feature = "parquet")]
fn parquet_rows(bytes: Vec<u8>, source: &str) -> Result<(ParquetRowIter, Vec<String>), ConfigError> {
    let rows = crate::export::parquet::ParquetRows::<RunsRow>::new(bytes, source)?;
    let header = rows.header();
    Ok((Box::new(rows), header))
}

#[cfg(not(feature = "parquet"))]
fn parquet_rows(_: Vec<u8>, source: &str) -> Result<(ParquetRowIter, Vec<String>), ConfigError> {
    Err(ConfigError::new(
        source,
        "this sweep's rows are in Parquet, and this rgoal was built without the parquet feature \
         (--no-default-features): build it with cargo build --release",
    ))
}
