//! Reading rows of a [`CsvRow`] type from CSV: all at once ([`parse_rows`]) or a row at a time
//! ([`RowReader`]), matching a file's header to the type's (a file of an older rgoal, without a
//! parameter's column or the last added ones, is read with their defaults).

use super::columns::{CsvRow, csv_header, row_from_fields};
use super::layout::ParamLayout;
use crate::base::ConfigError;
use crate::run::{PARAMS, RunConfig};
use crate::world::source::GENERATED_COLUMNS;

/// Reads the rows of a CSV of `R`; `source` names the file in errors, which give the line. The header
/// must be the one [`csv_header`] writes, with two allowances for files of an older rgoal: a run
/// parameter's column may be missing (a parameter added since), and is then read as the parameter's
/// default, which is what every run of that older rgoal had; and the last `R::ADDED` columns may be
/// missing, read as empty. Any other difference (a file of another kind or version) is refused by the
/// first column that differs. The header says whether the rows have a generated map's columns.
pub fn parse_rows<R: CsvRow>(bytes: &[u8], source: &str) -> Result<Vec<R>, ConfigError> {
    RowReader::new(bytes, source)?.collect()
}

/// The rows of a CSV of `R` read one at a time from `input`, as [`parse_rows`] reads them: what a
/// reader of a file too large to hold as rows (a sweep's `runs.csv`) folds as it goes.
pub struct RowReader<R, I: std::io::Read> {
    records: csv::StringRecordsIntoIter<I>,
    header: Vec<String>,
    plan: Vec<Take>,
    map: ParamLayout,
    source: String,
    line: usize,
    row: std::marker::PhantomData<R>,
}

impl<R: CsvRow, I: std::io::Read> RowReader<R, I> {
    /// Reads the header of `input` (named `source` in errors) and matches it to `R`'s.
    pub fn new(input: I, source: &str) -> Result<Self, ConfigError> {
        let mut r = csv::Reader::from_reader(input);
        let got = r
            .headers()
            .map_err(|e| ConfigError::new(format!("{source}:1"), e.to_string()))?
            .clone();
        let map = if got.iter().any(|h| h == GENERATED_COLUMNS[0]) {
            ParamLayout::GENERATED
        } else {
            ParamLayout::PLAIN
        }
        .in_memory();
        let plan = column_plan::<R>(&got.iter().collect::<Vec<_>>(), map)
            .map_err(|m| ConfigError::new(format!("{source}:1"), m))?;
        Ok(RowReader {
            records: r.into_records(),
            header: got.iter().map(str::to_string).collect(),
            plan,
            map,
            source: source.to_string(),
            line: 1,
            row: std::marker::PhantomData,
        })
    }

    /// The file's header, as written.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The input the rows are read from (once every row has been, it has given every byte).
    pub fn get_ref(&self) -> &I {
        self.records.reader().get_ref()
    }
}

impl<R: CsvRow, I: std::io::Read> Iterator for RowReader<R, I> {
    type Item = Result<R, ConfigError>;

    fn next(&mut self) -> Option<Self::Item> {
        let rec = self.records.next()?;
        self.line += 1;
        let at = format!("{}:{}", self.source, self.line);
        Some(rec.map_err(|e| ConfigError::new(&at, e.to_string())).and_then(|rec| {
            if rec.len() != self.header.len() {
                let m = format!("{} columns where the header has {}", rec.len(), self.header.len());
                return Err(ConfigError::new(&at, m));
            }
            let fields: Vec<&str> = self
                .plan
                .iter()
                .map(|take| match take {
                    Take::Column(c) => &rec[*c],
                    Take::Default(text) => text.as_str(),
                    Take::Empty => "",
                })
                .collect();
            row_from_fields(fields, self.map, 0, &at)
        }))
    }
}

/// Where each column of the header [`csv_header`] writes comes from in a file.
enum Take {
    /// The file's column of that number.
    Column(usize),
    /// A parameter's column the file has not got: its default, as a column holds it.
    Default(String),
    /// A trailing column added since the file was written.
    Empty,
}

/// Matches a file's header `got` to the one of `R` with the map columns `map` (see [`parse_rows`]).
fn column_plan<R: CsvRow>(got: &[&str], map: ParamLayout) -> Result<Vec<Take>, String> {
    let want = csv_header::<R>(map);
    let defaults = RunConfig::default();
    let default_of = |name: &str| PARAMS.iter().find(|p| p.name == name).map(|p| (p.show)(&defaults));
    let differs = |k: usize, got: Option<&&str>, want: Option<&String>| {
        wrong_column(k, got.copied().unwrap_or(""), want.map_or("", String::as_str))
    };
    let mut plan = Vec::with_capacity(want.len());
    let mut c = 0;
    for (k, name) in want.iter().enumerate() {
        if got.get(c) == Some(&name.as_str()) {
            plan.push(Take::Column(c));
            c += 1;
        } else if let Some(text) = default_of(name).filter(|_| !got.contains(&name.as_str())) {
            plan.push(Take::Default(text));
        } else if c == got.len() && k >= want.len() - R::ADDED {
            plan.push(Take::Empty);
        } else {
            return Err(differs(c, got.get(c), Some(name)));
        }
    }
    if c < got.len() {
        return Err(differs(c, got.get(c), None));
    }
    Ok(plan)
}

/// Why a file whose column `k` (0-based) is `got` where rgoal writes `want` (either empty past the
/// header's end) is refused: it is of another kind or version.
pub(crate) fn wrong_column(k: usize, got: &str, want: &str) -> String {
    format!(
        "column {} is {got:?} but should be {want:?}; this file was not written by this version of rgoal",
        k + 1
    )
}
