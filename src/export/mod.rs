//! Exporters: every CSV rgoal writes, as typed rows, and pure functions from results to bytes. A row type
//! is the one place its columns are named; the same type writes the file and reads it back, so the
//! writer and the reader of a file cannot drift apart. Only the command layer and the sweep driver
//! write the bytes to files.

mod columns;
mod layout;
#[cfg(feature = "parquet")]
pub mod parquet;
mod read;
pub mod run;
pub mod sweep;
mod write;

pub use columns::{ColumnKind, CsvRow, ParamColumns, TypedRow, column_kinds, csv_header};
pub use layout::ParamLayout;
pub use read::{RowReader, parse_rows};
pub use write::{CsvSink, csv_body, csv_bytes};
