//! Parquet files of [`TypedRow`] rows: the same columns as their CSV, in the same order and under the
//! same names, typed (whole numbers as INT64, real numbers as DOUBLE, booleans, text as UTF-8) and
//! stored by column, dictionary-encoded and Snappy-compressed, which pandas, polars, DuckDB and Arrow
//! read directly. A sweep's `runs.csv` is the file that grows with runs times windows; `format =
//! "parquet"` writes it as `runs.parquet` instead (the `parquet` feature, on by default).
//!
//! The bytes depend only on the rows: row groups hold a fixed number of rows, and nothing else (no time,
//! no path) is written, so a sweep's file is the same whatever its threads, shards or interruptions.
//! Every value is made from the CSV's text of the column and read back to that text, so that the file
//! and the CSV say the same thing and one reader ([`CsvRow::from_columns`](super::CsvRow::from_columns)) reads both.

use std::io::Write;
use std::marker::PhantomData;
use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;

use super::columns::{ColumnKind, TypedRow, column_kinds, csv_header, row_from_fields};
use super::layout::ParamLayout;
use super::read::wrong_column;
use crate::base::ConfigError;
use crate::run::{PARAMS, RunConfig};
use crate::world::source::GENERATED_COLUMNS;

/// The rows of a row group: a reader can skip or read one group at a time, and a writer holds one group
/// (about 10 MB for a sweep's runs) before it writes it.
pub(crate) const ROWS_PER_GROUP: usize = 65_536;

/// Rows of `R` written one at a time to `W` as a Parquet file; [`ParquetSink::finish`] writes the last
/// row group and the footer.
pub(crate) struct ParquetSink<R, W: Write + Send> {
    writer: SerializedFileWriter<W>,
    /// The columns the file has.
    layout: ParamLayout,
    columns: Vec<Column>,
    rows: usize,
    kinds: PhantomData<fn(&R)>,
}

/// One column of the row group being filled: its values, their definition levels for a column that
/// may be empty (1 for a value, 0 for none), and the text of the last value added.
struct Column {
    values: Values,
    levels: Option<Vec<i16>>,
    last: String,
}

enum Values {
    Integer(Vec<i64>),
    Float(Vec<f64>),
    Text(Vec<ByteArray>),
    Boolean(Vec<bool>),
}

impl<R: TypedRow, W: Write + Send> ParquetSink<R, W> {
    /// A sink into `w` of rows in the layout `map`.
    pub(crate) fn new(w: W, map: ParamLayout) -> std::io::Result<Self> {
        let header = csv_header::<R>(map);
        let kinds = column_kinds::<R>(map);
        let fields = header
            .iter()
            .zip(&kinds)
            .map(|(name, &(kind, optional))| {
                let physical = match kind {
                    ColumnKind::Integer => PhysicalType::INT64,
                    ColumnKind::Float => PhysicalType::DOUBLE,
                    ColumnKind::Text => PhysicalType::BYTE_ARRAY,
                    ColumnKind::Boolean => PhysicalType::BOOLEAN,
                };
                let repetition = if optional {
                    Repetition::OPTIONAL
                } else {
                    Repetition::REQUIRED
                };
                let logical = (kind == ColumnKind::Text).then_some(LogicalType::String);
                Type::primitive_type_builder(name, physical)
                    .with_repetition(repetition)
                    .with_logical_type(logical)
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(io_error)?;
        let schema = Type::group_type_builder("schema")
            .with_fields(fields)
            .build()
            .map_err(io_error)?;
        let properties = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
        let writer = SerializedFileWriter::new(w, Arc::new(schema), Arc::new(properties)).map_err(io_error)?;
        let columns = kinds
            .iter()
            .map(|&(kind, optional)| Column::new(kind, optional))
            .collect();
        Ok(ParquetSink {
            writer,
            layout: map,
            columns,
            rows: 0,
            kinds: PhantomData,
        })
    }

    /// Writes one row (its row group once it is full).
    pub(crate) fn push(&mut self, r: &R) -> std::io::Result<()> {
        let (leading, trailing) = (r.leading(), r.trailing());
        let texts = leading
            .iter()
            .map(String::as_str)
            .chain(r.params().written(self.layout))
            .chain(trailing.iter().map(String::as_str));
        let mut n = 0;
        for (column, text) in self.columns.iter_mut().zip(texts) {
            column.push(text)?;
            n += 1;
        }
        if n != self.columns.len() {
            return Err(io_error(format!(
                "a row of {n} columns in a file of {}",
                self.columns.len()
            )));
        }
        self.rows += 1;
        if self.rows == ROWS_PER_GROUP {
            self.write_group()?;
        }
        Ok(())
    }

    /// Writes the rows not yet written and the file's footer, and gives the writer back.
    pub(crate) fn finish(mut self) -> std::io::Result<W> {
        if self.rows > 0 {
            self.write_group()?;
        }
        self.writer.into_inner().map_err(io_error)
    }

    fn write_group(&mut self) -> std::io::Result<()> {
        let mut group = self.writer.next_row_group().map_err(io_error)?;
        for column in &mut self.columns {
            let mut writer = group
                .next_column()
                .map_err(io_error)?
                .ok_or_else(|| io_error("the schema has fewer columns than the rows"))?;
            let levels = column.levels.as_deref();
            let written = match &column.values {
                Values::Integer(v) => writer.typed::<Int64Type>().write_batch(v, levels, None),
                Values::Float(v) => writer.typed::<DoubleType>().write_batch(v, levels, None),
                Values::Text(v) => writer.typed::<ByteArrayType>().write_batch(v, levels, None),
                Values::Boolean(v) => writer.typed::<BoolType>().write_batch(v, levels, None),
            };
            written.map_err(io_error)?;
            writer.close().map_err(io_error)?;
            column.clear();
        }
        group.close().map_err(io_error)?;
        self.rows = 0;
        Ok(())
    }
}

impl Column {
    fn new(kind: ColumnKind, optional: bool) -> Column {
        let values = match kind {
            ColumnKind::Integer => Values::Integer(Vec::new()),
            ColumnKind::Float => Values::Float(Vec::new()),
            ColumnKind::Text => Values::Text(Vec::new()),
            ColumnKind::Boolean => Values::Boolean(Vec::new()),
        };
        Column {
            values,
            levels: optional.then(Vec::new),
            last: String::new(),
        }
    }

    /// Adds the value written `text` in the CSV (none, for an empty text in a column that may be empty).
    /// A column repeats its values (a grid point's parameters on every row of its runs, the phase): a
    /// repeat of the last value's text copies that value instead of parsing the text again (or
    /// allocating a text's bytes again).
    fn push(&mut self, text: &str) -> std::io::Result<()> {
        if let Some(levels) = &mut self.levels {
            levels.push(i16::from(!text.is_empty()));
            if text.is_empty() {
                return Ok(());
            }
        }
        let bad = |kind: &str| io_error(format!("{text:?} is not {kind}"));
        let repeat = text == self.last;
        match &mut self.values {
            Values::Integer(v) => match v.last() {
                Some(&x) if repeat => v.push(x),
                _ => v.push(text.parse().map_err(|_| bad("a whole number"))?),
            },
            Values::Float(v) => match v.last() {
                Some(&x) if repeat => v.push(x),
                _ => v.push(text.parse().map_err(|_| bad("a number"))?),
            },
            Values::Text(v) => match v.last() {
                Some(x) if repeat => v.push(x.clone()),
                _ => v.push(ByteArray::from(text)),
            },
            Values::Boolean(v) => match v.last() {
                Some(&x) if repeat => v.push(x),
                _ => v.push(text.parse().map_err(|_| bad("true or false"))?),
            },
        }
        if !repeat {
            self.last.clear();
            self.last.push_str(text);
        }
        Ok(())
    }

    fn clear(&mut self) {
        match &mut self.values {
            Values::Integer(v) => v.clear(),
            Values::Float(v) => v.clear(),
            Values::Text(v) => v.clear(),
            Values::Boolean(v) => v.clear(),
        }
        if let Some(levels) = &mut self.levels {
            levels.clear();
        }
    }
}

/// The Parquet bytes of `rows`, whose map columns are `map` (the tests' way to write a file in memory).
#[cfg(test)]
pub(crate) fn parquet_bytes<R: TypedRow>(rows: &[R], map: ParamLayout) -> Vec<u8> {
    let mut sink = ParquetSink::<R, _>::new(Vec::new(), map).expect("writing to memory cannot fail");
    for r in rows {
        sink.push(r).expect("rgoal's own rows are of their columns' kinds");
    }
    sink.finish().expect("writing to memory cannot fail")
}

/// Reads the rows of a Parquet file of `R`; `source` names the file in errors, which give the row. Its
/// columns must be those `ParquetSink` writes, by name and in order.
pub fn parse_parquet_rows<R: TypedRow>(bytes: Vec<u8>, source: &str) -> Result<Vec<R>, ConfigError> {
    ParquetRows::new(bytes, source)?.collect()
}

/// The rows of a Parquet file of `R` read one at a time, as [`parse_parquet_rows`] reads them: the file's
/// bytes are held (compressed, as written), its rows decoded a row group at a time.
pub struct ParquetRows<R> {
    rows: parquet::record::reader::RowIter<'static>,
    map: ParamLayout,
    source: String,
    read: usize,
    row: PhantomData<R>,
}

impl<R: TypedRow> ParquetRows<R> {
    /// Reads the schema of the Parquet file `bytes` (named `source` in errors) and matches it to `R`'s.
    pub fn new(bytes: Vec<u8>, source: &str) -> Result<Self, ConfigError> {
        let reader = SerializedFileReader::new(bytes::Bytes::from(bytes)).map_err(|e| not_parquet(source, e))?;
        let got: Vec<String> = reader
            .metadata()
            .file_metadata()
            .schema_descr()
            .columns()
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        let map = if got.get(R::LEADING.len() + 1).map(String::as_str) == Some(GENERATED_COLUMNS[0]) {
            ParamLayout::GENERATED
        } else {
            ParamLayout::PLAIN
        };
        let map = map.with_methods(got.iter().any(|h| h == "method"));
        let want = csv_header::<R>(map);
        if let Some(k) = (0..want.len().max(got.len())).find(|&k| got.get(k) != want.get(k)) {
            let (got, want) = (
                got.get(k).map_or("", String::as_str),
                want.get(k).map_or("", String::as_str),
            );
            return Err(ConfigError::new(source, wrong_column(k, got, want)));
        }
        Ok(ParquetRows {
            rows: parquet::record::reader::RowIter::from_file_into(Box::new(reader)),
            map,
            source: source.to_string(),
            read: 0,
            row: PhantomData,
        })
    }

    /// The file's columns, as its CSV would have them.
    pub fn header(&self) -> Vec<String> {
        csv_header::<R>(self.map)
    }
}

impl<R: TypedRow> Iterator for ParquetRows<R> {
    type Item = Result<R, ConfigError>;

    fn next(&mut self) -> Option<Self::Item> {
        let row = self.rows.next()?;
        self.read += 1;
        let at = format!("{}: row {}", self.source, self.read);
        Some((|| {
            let row = row.map_err(|e| ConfigError::new(&at, e.to_string()))?;
            let texts = row
                .get_column_iter()
                .map(|(name, field)| {
                    text_of(field).ok_or_else(|| {
                        ConfigError::new(
                            &at,
                            format!("column {name} holds {field}, of a type rgoal never writes"),
                        )
                    })
                })
                .collect::<Result<Vec<String>, ConfigError>>()?;
            let texts = in_memory_fields(self.map, R::LEADING.len(), texts);
            row_from_fields(texts.iter().map(String::as_str).collect(), self.map.in_memory(), 0, &at)
        })())
    }
}

/// The error of a file the Parquet reader cannot open.
fn not_parquet(source: &str, e: parquet::errors::ParquetError) -> ConfigError {
    ConfigError::new(
        source,
        format!("not a Parquet file rgoal can read ({e}); it may be damaged or cut short"),
    )
}

/// The fields of a record of a file in `layout`, its first `lead` fields a row's own, with the
/// parameters the layout leaves out put back as their defaults: the record as a row in memory has it.
fn in_memory_fields(layout: ParamLayout, lead: usize, mut fields: Vec<String>) -> Vec<String> {
    if layout.methods {
        return fields;
    }
    let defaults = RunConfig::default();
    let first = lead + 1 + if layout.generator { GENERATED_COLUMNS.len() } else { 0 };
    for (k, p) in PARAMS.iter().enumerate() {
        if !layout.has(p) {
            let at = (first + k).min(fields.len());
            fields.insert(at, (p.show)(&defaults));
        }
    }
    fields
}

/// A value as its CSV column writes it: a real number in its shortest exact form, as Rust prints it
/// (what the writer parsed it from), none as the empty text.
fn text_of(field: &Field) -> Option<String> {
    Some(match field {
        Field::Null => String::new(),
        Field::Bool(b) => b.to_string(),
        Field::Long(i) => i.to_string(),
        Field::Double(x) => x.to_string(),
        Field::Str(s) => s.clone(),
        _ => return None,
    })
}

fn io_error(e: impl ToString) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::ParamColumns;
    use crate::export::sweep::RunsRow;
    use crate::run::{Phase, RunConfig, RunId, Window};

    fn row(run_id: u64, map: &str, generator: Option<[String; 6]>, config: &RunConfig, window: Window) -> RunsRow {
        RunsRow {
            run_id: RunId(run_id),
            params: match generator {
                Some(g) => ParamColumns::with_generator(map, g, config),
                None => ParamColumns::of(map, config),
            },
            seed: run_id % 3,
            window,
        }
    }

    /// The rows as the CSV reader reads them back (a window without episodes has no length there).
    fn through_csv(rows: &[RunsRow], map: ParamLayout) -> Vec<RunsRow> {
        crate::export::parse_rows(&crate::export::csv_bytes(rows, map), "runs.csv").unwrap()
    }

    fn window(step: u64, episodes: u64, phase: Phase) -> Window {
        Window {
            phase,
            step,
            len: 1000,
            episodes,
        }
    }

    /// Every kind of column, a fraction that is not exact in binary, an f32 parameter, and the empty
    /// generator columns of a map file beside a generated map's: the rows read back equal, through the
    /// same reader as the CSV's.
    #[test]
    fn rows_read_back_as_written() {
        let config = RunConfig {
            alpha: 0.3,
            beta: 1.5,
            near_distance: 2.0 / 3.0,
            stack: false,
            ..RunConfig::default()
        };
        let generated = ["24", "20", "12", "5", "0.35", "7"].map(String::from);
        let rows = vec![
            row(
                0,
                "maps/a.txt",
                Some(Default::default()),
                &config,
                window(1000, 3, Phase::Pretrain),
            ),
            row(
                1,
                "maps/a.txt",
                Some(Default::default()),
                &config,
                window(2000, 0, Phase::Main),
            ),
            row(
                2,
                "gen-24x20",
                Some(generated),
                &RunConfig::default(),
                window(1000, 7, Phase::Main),
            ),
        ];
        let bytes = parquet_bytes(&rows, ParamLayout::GENERATED);
        assert_eq!(&bytes[..4], b"PAR1");
        let back: Vec<RunsRow> = parse_parquet_rows(bytes, "runs.parquet").unwrap();
        assert_eq!(back, through_csv(&rows, ParamLayout::GENERATED));

        let plain = vec![row(
            5,
            "maps/paper-fig4.txt",
            None,
            &config,
            window(3000, 56, Phase::Main),
        )];
        let back: Vec<RunsRow> = parse_parquet_rows(parquet_bytes(&plain, ParamLayout::PLAIN), "runs.parquet").unwrap();
        assert_eq!(back, plain);
    }

    /// A sweep with a baseline writes the baselines' columns, a sweep without them does not, and both
    /// read back with every parameter (as the CSV does).
    #[test]
    fn the_baselines_columns_are_written_where_used_and_read_back() {
        let dyna = RunConfig {
            depth: 0,
            method: crate::agent::Method::Dyna,
            planning: 5,
            ..RunConfig::default()
        };
        let rows = vec![
            row(0, "m.txt", None, &RunConfig::default(), window(1000, 3, Phase::Main)),
            row(1, "m.txt", None, &dyna, window(1000, 9, Phase::Main)),
        ];
        let layout = ParamLayout::PLAIN.with_methods(true);
        let back: Vec<RunsRow> = parse_parquet_rows(parquet_bytes(&rows, layout), "runs.parquet").unwrap();
        assert_eq!(back, through_csv(&rows, layout));
        assert_eq!(back[1].params.get("planning"), Some("5"));
        let paper = &rows[..1];
        let plain = parquet_bytes(paper, ParamLayout::PLAIN);
        assert!(
            plain.len() < parquet_bytes(paper, layout).len(),
            "no method columns in a paper sweep"
        );
        let back: Vec<RunsRow> = parse_parquet_rows(plain, "runs.parquet").unwrap();
        assert_eq!(back, through_csv(paper, ParamLayout::PLAIN));
        assert_eq!(back[0].params.get("method"), Some("rgoal"));
    }

    /// Ten rows more than a row group holds: a file of two groups.
    fn two_groups_of_rows() -> Vec<RunsRow> {
        let config = RunConfig::default();
        (0..ROWS_PER_GROUP as u64 + 10)
            .map(|i| {
                row(
                    i / 4,
                    "m.txt",
                    None,
                    &config,
                    window(1000 * (i % 4 + 1), i % 17, Phase::Main),
                )
            })
            .collect()
    }

    /// More rows than a row group: several groups, the same rows back, and the same bytes every time.
    #[test]
    fn rows_span_row_groups_and_bytes_repeat() {
        let rows = two_groups_of_rows();
        let bytes = parquet_bytes(&rows, ParamLayout::PLAIN);
        assert_eq!(bytes, parquet_bytes(&rows, ParamLayout::PLAIN));
        let reader = SerializedFileReader::new(bytes::Bytes::from(bytes.clone())).unwrap();
        assert_eq!(reader.metadata().num_row_groups(), 2);
        let back: Vec<RunsRow> = parse_parquet_rows(bytes, "runs.parquet").unwrap();
        assert!(back == through_csv(&rows, ParamLayout::PLAIN), "the rows differ");
    }

    /// The rows come a row at a time: a file whose second row group is damaged gives the first group's
    /// rows, then an error that names the file and the row (a reader stops there).
    #[test]
    fn a_damaged_row_group_is_refused_at_its_first_row() {
        let rows = two_groups_of_rows();
        let mut bytes = parquet_bytes(&rows, ParamLayout::PLAIN);
        let reader = SerializedFileReader::new(bytes::Bytes::from(bytes.clone())).unwrap();
        let second = reader.metadata().row_group(1).column(0);
        let (at, len) = second.byte_range();
        for b in &mut bytes[at as usize..(at + len) as usize] {
            *b = 0xff;
        }
        let mut read = ParquetRows::<RunsRow>::new(bytes, "d/runs.parquet").unwrap();
        let good = read.by_ref().take(ROWS_PER_GROUP).filter(Result::is_ok).count();
        assert_eq!(good, ROWS_PER_GROUP, "the first row group reads whole");
        let e = read.next().expect("a row after the first group").unwrap_err();
        assert_eq!(e.key, format!("d/runs.parquet: row {}", ROWS_PER_GROUP + 1), "{e}");
    }

    #[test]
    fn a_damaged_file_is_refused_by_name() {
        let rows = vec![row(
            0,
            "m.txt",
            None,
            &RunConfig::default(),
            window(1000, 1, Phase::Main),
        )];
        let mut bytes = parquet_bytes(&rows, ParamLayout::PLAIN);
        bytes.truncate(bytes.len() - 20);
        let e = parse_parquet_rows::<RunsRow>(bytes, "d/runs.parquet").unwrap_err();
        assert_eq!(e.key, "d/runs.parquet");
        assert!(e.message.contains("not a Parquet file"), "{e}");
    }
}
