//! A sweep directory's output files, made from its journal entries (sorted by run id) as typed rows of
//! [`crate::export`], and written each atomically.

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::Path;

use rayon::prelude::*;

use super::journal::{self, Entry, Span, Status};
use super::manifest::{self, Manifest};
use crate::base::FileError;
use crate::base::fs::{AtomicFile, write_atomic};
use crate::base::hash::FileSum;
use crate::export::sweep::{
    EPISODES_FILE, EpisodesRow, METRICS_FILE, MetricsRow, RunsRow, STATUS_FILE, SUMMARY_FILE, StatusRow, SummaryRow,
};
use crate::export::{CsvSink, ParamColumns, csv_body, csv_bytes};
use crate::run::{Phase, RunId, Window};
use crate::sweep::spec::{GridPoint, RunsFormat, SweepSpec};
use crate::world::Maze;

/// The format of the files a sweep makes from its journal: raised whenever their bytes change for the
/// same journal (a column added), so that a complete sweep made by an older rgoal has its files made
/// again. 2: `metrics.csv` gained `greedy` and `greedy_main`.
pub(crate) const FILES_FORMAT: u32 = 2;

/// Gives `push` the per-window row of each of `windows`, the windows of the finished run `run_id`: one
/// row takes each window's values in turn, so that the parameter columns are copied once per run, not
/// once per row.
fn push_window_rows(
    spec: &SweepSpec,
    params: &ParamColumns,
    run_id: RunId,
    windows: &[Window],
    mut push: impl FnMut(&RunsRow) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let Some(&first) = windows.first() else {
        return Ok(());
    };
    let mut row = RunsRow {
        run_id,
        params: params.clone(),
        seed: spec.seed_of(run_id),
        window: first,
    };
    for window in windows {
        row.window = *window;
        push(&row)?;
    }
    Ok(())
}

fn status_row(spec: &SweepSpec, point: &GridPoint, e: &Entry) -> StatusRow {
    StatusRow {
        run_id: e.run_id,
        params: spec.columns(point),
        seed: spec.seed_of(e.run_id),
        ok: e.status == Status::Ok,
        error: e.error.clone().unwrap_or_default(),
        counters: e.counters,
    }
}

/// The count of near pairs of each (map, near distance) of the grid, for `metrics.csv`, from the sweep's
/// maps as they were loaded to run it (`mazes`, by map index).
fn near_pairs(points: &[GridPoint], mazes: &[&Maze]) -> HashMap<(usize, u64), u64> {
    let mut near = HashMap::new();
    for point in points {
        let d = point.config.near_distance;
        near.entry((point.map, d.to_bits()))
            .or_insert_with(|| mazes[point.map].near_pairs(d).len() as u64);
    }
    near
}

/// The entries a sweep's files are made from, sorted by run id, one per run: in memory, or in a journal
/// by its [`Index`](super::journal::Index) (read back a slice of runs at a time, so that they are never all in memory).
pub(crate) enum Entries<'a> {
    InMemory(&'a [Entry]),
    Journal { path: &'a Path, spans: &'a [Span] },
}

impl Entries<'_> {
    fn run_ids(&self) -> Vec<RunId> {
        match self {
            Entries::InMemory(entries) => entries.iter().map(|e| e.run_id).collect(),
            Entries::Journal { spans, .. } => spans.iter().map(|s| s.run_id).collect(),
        }
    }

    /// The entries `range` (positions in run order).
    fn load(&self, range: std::ops::Range<usize>) -> Result<std::borrow::Cow<'_, [Entry]>, FileError> {
        match self {
            Entries::InMemory(entries) => Ok(std::borrow::Cow::Borrowed(&entries[range])),
            Entries::Journal { path, spans } => Ok(std::borrow::Cow::Owned(journal::read_spans(path, &spans[range])?)),
        }
    }
}

/// The positions of each grid point's entries, in point order (points without any are left out): runs
/// are numbered point by point, so each point's entries are consecutive in run order.
fn by_point(spec: &SweepSpec, run_ids: &[RunId]) -> Vec<(usize, std::ops::Range<usize>)> {
    let mut groups: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
    let mut start = 0;
    for (i, &r) in run_ids.iter().enumerate() {
        let p = spec.point_of(r);
        let next = run_ids.get(i + 1).map(|&n| spec.point_of(n));
        if next != Some(p) {
            groups.push((p, start..i + 1));
            start = i + 1;
        }
    }
    groups
}

/// Each grid point's entries (by their positions in run order) in pieces of at most [`RUNS_AT_ONCE`]
/// runs, in point order.
fn pieces(spec: &SweepSpec, run_ids: &[RunId]) -> Vec<(usize, std::ops::Range<usize>)> {
    by_point(spec, run_ids)
        .into_iter()
        .flat_map(|(p, range)| {
            range
                .clone()
                .step_by(RUNS_AT_ONCE)
                .map(move |a| (p, a..(a + RUNS_AT_ONCE).min(range.end)))
        })
        .collect()
}

/// The chunks of `pieces` made at once: runs of consecutive pieces of at most [`RUNS_AT_ONCE`] runs in
/// all (a piece is never larger), as ranges of piece indices.
fn chunks(pieces: &[(usize, std::ops::Range<usize>)]) -> Vec<std::ops::Range<usize>> {
    let mut chunks = Vec::new();
    let mut start = 0;
    while start < pieces.len() {
        let mut end = start + 1;
        let mut runs = pieces[start].1.len();
        while end < pieces.len() && runs + pieces[end].1.len() <= RUNS_AT_ONCE {
            runs += pieces[end].1.len();
            end += 1;
        }
        chunks.push(start..end);
        start = end;
    }
    chunks
}

/// The output files of a sweep directory beside its per-window rows (whose file is the sweep format's),
/// in the order they are renamed into place: the journal, then the rows, then these others.
const OUTPUTS: [&str; 5] = [journal::FILE, STATUS_FILE, SUMMARY_FILE, EPISODES_FILE, METRICS_FILE];
const JOURNAL: usize = 0;
const STATUS: usize = 1;
const SUMMARY: usize = 2;
const EPISODES: usize = 3;
const METRICS: usize = 4;

/// How many runs' rows are made at once (in parallel) before they are written: what bounds the memory
/// of writing the files, whatever the number of runs.
const RUNS_AT_ONCE: usize = 256;

/// Where the per-window rows go: CSV bytes into `runs.csv`, or rows into a Parquet file.
enum RunsSink {
    Csv(AtomicFile),
    #[cfg(feature = "parquet")]
    Parquet(Box<crate::export::parquet::ParquetSink<RunsRow, AtomicFile>>),
}

/// The per-window rows of a piece of runs, made for their sink.
enum RunsPiece {
    Csv(Vec<u8>),
    /// The grid point's parameter columns once, and the ids of its finished runs (their windows are the
    /// piece's): the rows are made one at a time as they are written, so that a piece never holds a
    /// row's copy of the columns.
    #[cfg(feature = "parquet")]
    Parquet(ParamColumns, Vec<RunId>),
}

impl RunsSink {
    /// The sink of `spec`'s format into `path`; a format this build cannot write is refused when the sweep
    /// starts ([`crate::sweep::spec::RunsFormat::check_built`]), so it is not met here.
    fn create(path: &Path, spec: &SweepSpec) -> std::io::Result<RunsSink> {
        let file = AtomicFile::create(path)?;
        match spec.format {
            RunsFormat::Csv => {
                let mut file = file;
                file.write_all(&csv_bytes::<RunsRow>(&[], spec.layout()))?;
                Ok(RunsSink::Csv(file))
            }
            #[cfg(feature = "parquet")]
            RunsFormat::Parquet => Ok(RunsSink::Parquet(Box::new(crate::export::parquet::ParquetSink::new(
                file,
                spec.layout(),
            )?))),
            #[cfg(not(feature = "parquet"))]
            RunsFormat::Parquet => Err(std::io::Error::other(
                "this rgoal was built without the parquet feature",
            )),
        }
    }

    /// Makes the rows of `results` (the finished runs `ok` of one grid point) for this sink.
    fn piece(
        format: RunsFormat,
        spec: &SweepSpec,
        params: &ParamColumns,
        ok: &[&Entry],
        results: &[crate::run::RunResult],
    ) -> RunsPiece {
        match format {
            #[cfg(feature = "parquet")]
            RunsFormat::Parquet => RunsPiece::Parquet(params.clone(), ok.iter().map(|e| e.run_id).collect()),
            _ => {
                let mut runs = CsvSink::<RunsRow, _>::body(Vec::new(), spec.layout());
                for (e, result) in ok.iter().zip(results) {
                    push_window_rows(spec, params, e.run_id, &result.windows, |r| runs.push(r))
                        .expect("writing to memory cannot fail");
                }
                RunsPiece::Csv(runs.into_inner().expect("writing to memory cannot fail"))
            }
        }
    }

    /// Writes a piece's rows; `windows` are the windows of its finished runs, in order (what a Parquet
    /// piece's rows are made from).
    #[cfg_attr(not(feature = "parquet"), allow(unused_variables))]
    fn write(&mut self, spec: &SweepSpec, piece: &RunsPiece, windows: &[Vec<Window>]) -> std::io::Result<()> {
        match (self, piece) {
            (RunsSink::Csv(file), RunsPiece::Csv(bytes)) => file.write_all(bytes),
            #[cfg(feature = "parquet")]
            (RunsSink::Parquet(sink), RunsPiece::Parquet(params, run_ids)) => run_ids
                .iter()
                .zip(windows)
                .try_for_each(|(&run_id, windows)| push_window_rows(spec, params, run_id, windows, |r| sink.push(r))),
            #[cfg(feature = "parquet")]
            _ => unreachable!("a piece is made for its sink's format"),
        }
    }

    fn commit(self) -> std::io::Result<FileSum> {
        match self {
            RunsSink::Csv(file) => file.commit(),
            #[cfg(feature = "parquet")]
            RunsSink::Parquet(sink) => sink.finish()?.commit(),
        }
    }
}

/// Writes every output file of a sweep directory from its journal entries (sorted by run id, one per
/// run) and its maps (`mazes`, by map index, as they were loaded to run or check it), with `manifest`
/// (or `keep`, the directory's own, unchanged, when the files made are the ones it lists): each into a temporary file, at most [`RUNS_AT_ONCE`] runs at a time (their rows made in
/// parallel, then written in order), then each renamed into place, the manifest last, with every file's
/// checksum and `files_made = true`: the commit of the files. What stays in memory is a grid point's
/// window scores, for its summary; the rows of all the runs never are. The per-window rows of the other
/// format, left by an earlier config, are removed: they would be stale.
pub(crate) fn write_outputs(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    mazes: &[&Maze],
    entries: Entries,
    manifest: &Manifest,
    keep: Option<&Manifest>,
) -> Result<(), FileError> {
    let paths = OUTPUTS.map(|name| dir.join(name));
    let mut files = Vec::with_capacity(OUTPUTS.len());
    for path in &paths {
        files.push(AtomicFile::create(path).map_err(FileError::write(path))?);
    }
    let runs_path = dir.join(spec.format.file());
    let mut runs = RunsSink::create(&runs_path, spec).map_err(FileError::write(&runs_path))?;
    let map = spec.layout();
    let headers: [Vec<u8>; 5] = [
        Vec::new(),
        csv_bytes::<StatusRow>(&[], map),
        csv_bytes::<SummaryRow>(&[], map),
        csv_bytes::<EpisodesRow>(&[], map),
        csv_bytes::<MetricsRow>(&[], map),
    ];
    let mut write = |k: usize, bytes: &[u8]| files[k].write_all(bytes).map_err(FileError::write(&paths[k]));
    for (k, header) in headers.iter().enumerate() {
        write(k, header)?;
    }
    let near = near_pairs(points, mazes);
    let pieces = pieces(spec, &entries.run_ids());
    let mut point: Option<PointSummary> = None;
    for std::ops::Range { start, end } in chunks(&pieces) {
        let first = pieces[start].1.start;
        let loaded = entries.load(first..pieces[end - 1].1.end)?;
        let made: Vec<Piece> = pieces[start..end]
            .par_iter()
            .map(|(p, range)| {
                piece(
                    spec,
                    &points[*p],
                    &loaded[range.start - first..range.end - first],
                    manifest,
                    &near,
                )
            })
            .collect();
        for ((p, _), made) in pieces[start..end].iter().zip(made) {
            if point.as_ref().is_some_and(|s| s.point != *p) {
                let (summary, episodes) = point.take().expect("a point in progress").rows(spec, points);
                write(SUMMARY, &summary)?;
                write(EPISODES, &episodes)?;
            }
            let summary = point.get_or_insert_with(|| PointSummary::new(*p));
            for (k, bytes) in [
                (JOURNAL, &made.journal),
                (STATUS, &made.status),
                (METRICS, &made.metrics),
            ] {
                write(k, bytes)?;
            }
            runs.write(spec, &made.runs, &made.windows)
                .map_err(FileError::write(&runs_path))?;
            summary.add(made);
        }
    }
    if let Some(last) = point {
        let (summary, episodes) = last.rows(spec, points);
        write(SUMMARY, &summary)?;
        write(EPISODES, &episodes)?;
    }
    let mut sums: BTreeMap<String, FileSum> = BTreeMap::new();
    let mut files = files.into_iter();
    let journal = files.next().expect("the journal comes first");
    let sum = journal.commit().map_err(FileError::write(&paths[JOURNAL]))?;
    sums.insert(OUTPUTS[JOURNAL].to_string(), sum);
    let sum = runs.commit().map_err(FileError::write(&runs_path))?;
    sums.insert(spec.format.file().to_string(), sum);
    for ((file, path), name) in files.zip(&paths[STATUS..]).zip(&OUTPUTS[STATUS..]) {
        let sum = file.commit().map_err(FileError::write(path))?;
        sums.insert(name.to_string(), sum);
    }
    for other in RunsFormat::ALL.into_iter().filter(|f| *f != spec.format) {
        let stale = dir.join(other.file());
        if stale.exists() {
            std::fs::remove_file(&stale).map_err(FileError::write(&stale))?;
        }
    }
    // A restore whose files are the ones the directory's manifest lists leaves that manifest as it is.
    let made = match keep {
        Some(old) if old.files == sums => old.clone(),
        _ => Manifest {
            files_made: Some(true),
            files_format: Some(FILES_FORMAT),
            files: sums,
            ..manifest.clone()
        },
    };
    let path = dir.join(manifest::FILE);
    write_atomic(&path, made.to_toml().as_bytes()).map_err(FileError::write(&path))
}

/// What a piece of one grid point's runs adds to the files: the bytes of its journal lines, its
/// per-window rows, the bytes of its `status.csv` and `metrics.csv` rows, and what the point's summary needs of it.
struct Piece {
    journal: Vec<u8>,
    runs: RunsPiece,
    status: Vec<u8>,
    metrics: Vec<u8>,
    /// Each finished run's windows.
    windows: Vec<Vec<Window>>,
    /// The episode lengths of its finished runs, pre-training and main phase.
    lengths: (hdrhistogram::Histogram<u64>, hdrhistogram::Histogram<u64>),
}

/// The runs of one grid point seen so far, for its `summary.csv` and `episodes.csv` rows: per window,
/// every finished run's episodes (the first run's window for its step and length, and whether any run's
/// was in the main phase), and the episode lengths.
struct PointSummary {
    point: usize,
    windows: Vec<Window>,
    episodes: Vec<Vec<u64>>,
    runs: u64,
    lengths: (hdrhistogram::Histogram<u64>, hdrhistogram::Histogram<u64>),
}

impl PointSummary {
    fn new(point: usize) -> Self {
        PointSummary {
            point,
            windows: Vec::new(),
            episodes: Vec::new(),
            runs: 0,
            lengths: (crate::run::record::new_histogram(), crate::run::record::new_histogram()),
        }
    }

    fn add(&mut self, piece: Piece) {
        for run in piece.windows {
            if self.windows.is_empty() {
                self.windows = run.clone();
                self.episodes = vec![Vec::new(); run.len()];
            }
            for ((k, w), mine) in run.iter().enumerate().zip(self.windows.iter_mut()) {
                self.episodes[k].push(w.episodes);
                if w.phase == Phase::Main {
                    mine.phase = Phase::Main;
                }
            }
            self.runs += 1;
        }
        self.lengths
            .0
            .add(&piece.lengths.0)
            .expect("auto-resizing histograms add");
        self.lengths
            .1
            .add(&piece.lengths.1)
            .expect("auto-resizing histograms add");
    }

    /// The point's `summary.csv` and `episodes.csv` rows (none if no run finished): the mean score over
    /// the seeds that finished and its 95% interval by the sweep's `interval` method, window by window
    /// (in parallel), and the episode-length quantiles of each phase that had episodes.
    fn rows(self, spec: &SweepSpec, points: &[GridPoint]) -> (Vec<u8>, Vec<u8>) {
        if self.runs == 0 {
            return (Vec::new(), Vec::new());
        }
        let point = &points[self.point];
        let params = spec.columns(point);
        let summary: Vec<SummaryRow> = (0..self.windows.len())
            .into_par_iter()
            .map(|k| {
                let template = self.windows[k];
                let windows: Vec<Window> = self.episodes[k]
                    .iter()
                    .map(|&episodes| Window { episodes, ..template })
                    .collect();
                let refs: Vec<&Window> = windows.iter().collect();
                SummaryRow::of(&params, &refs, spec.interval, spec.bootstrap, point.index, k)
            })
            .collect();
        let episodes: Vec<EpisodesRow> = [(Phase::Pretrain, &self.lengths.0), (Phase::Main, &self.lengths.1)]
            .into_iter()
            .filter(|(_, h)| !h.is_empty())
            .map(|(phase, h)| EpisodesRow {
                params: params.clone(),
                phase,
                runs: self.runs,
                episodes: h.len(),
                p50: h.value_at_quantile(0.5),
                p90: h.value_at_quantile(0.9),
                p99: h.value_at_quantile(0.99),
                max: h.max(),
            })
            .collect();
        let layout = spec.layout();
        (csv_body(&summary, layout), csv_body(&episodes, layout))
    }
}

/// The bytes and the summary's share of one piece of a grid point's runs.
fn piece(
    spec: &SweepSpec,
    point: &GridPoint,
    group: &[Entry],
    manifest: &Manifest,
    near: &HashMap<(usize, u64), u64>,
) -> Piece {
    let journal: String = group.iter().map(Entry::line).collect();
    let ok: Vec<&Entry> = group.iter().filter(|e| e.status == Status::Ok).collect();
    let results: Vec<crate::run::RunResult> = ok.iter().map(|e| e.result(&point.config)).collect();
    let params = spec.columns(point);
    let runs = RunsSink::piece(spec.format, spec, &params, &ok, &results);
    let status: Vec<StatusRow> = group.iter().map(|e| status_row(spec, point, e)).collect();
    let best = manifest.best_possible.get(&spec.maps[point.map]).copied();
    let near_pairs = Some(near[&(point.map, point.config.near_distance.to_bits())]);
    let metrics: Vec<MetricsRow> = ok
        .iter()
        .zip(&results)
        .map(|(e, result)| MetricsRow {
            run_id: e.run_id,
            params: params.clone(),
            seed: spec.seed_of(e.run_id),
            metrics: result.metrics(best),
            near_pairs,
        })
        .collect();
    let mut lengths = (crate::run::record::new_histogram(), crate::run::record::new_histogram());
    for e in &ok {
        e.add_lengths(&mut lengths.0, &mut lengths.1);
    }
    Piece {
        journal: journal.into_bytes(),
        runs,
        status: csv_body(&status, spec.layout()),
        metrics: csv_body(&metrics, spec.layout()),
        windows: results.into_iter().map(|r| r.windows).collect(),
        lengths,
    }
}
