//! Writing rows of a [`CsvRow`] type as CSV: all at once ([`csv_bytes`], [`csv_body`]) or a row at a
//! time ([`CsvSink`]), byte-identical to the `csv` crate's writer (a proptest holds them to it).

use super::columns::{CsvRow, ParamColumns, csv_header};
use super::layout::ParamLayout;

/// The CSV bytes of `rows` in the layout `layout`, its header first.
pub fn csv_bytes<R: CsvRow>(rows: &[R], layout: ParamLayout) -> Vec<u8> {
    let mut sink = CsvSink::<R, _>::new(Vec::new(), layout).expect("writing to memory cannot fail");
    for r in rows {
        sink.push(r).expect("writing to memory cannot fail");
    }
    sink.into_inner().expect("writing to memory cannot fail")
}

/// The CSV bytes of `rows` in the layout `layout`, without a header: a piece of a file that is grown
/// by appending rows, its header written once.
pub fn csv_body<R: CsvRow>(rows: &[R], layout: ParamLayout) -> Vec<u8> {
    let mut sink = CsvSink::<R, _>::body(Vec::new(), layout);
    for r in rows {
        sink.push(r).expect("writing to memory cannot fail");
    }
    sink.into_inner().expect("writing to memory cannot fail")
}

/// Rows of `R` written one at a time to `W` as CSV, byte for byte as [`csv_bytes`] writes them all at
/// once: what writes a file too large to hold as rows. The encoding is the `csv` crate's default (a
/// field quoted when it holds a comma, a quote, CR or LF; quotes doubled; LF after each record), written
/// here by hand for the sweep's hot loop: a grid point's parameter columns, the same on every row of
/// its runs, are encoded once and their bytes reused (a `runs.csv` row is mostly those columns).
/// `tests::the_sink_writes_what_the_csv_crate_writes` holds it to the crate's bytes.
pub struct CsvSink<R, W: std::io::Write> {
    w: W,
    /// The columns the file has.
    layout: ParamLayout,
    /// The parameter columns of the last row, and their encoded bytes.
    params: Option<(ParamColumns, Vec<u8>)>,
    line: Vec<u8>,
    rows: std::marker::PhantomData<fn(&R)>,
}

impl<R: CsvRow, W: std::io::Write> CsvSink<R, W> {
    /// A sink into `w` of a file in the layout `layout`, which first gets the header.
    pub fn new(mut w: W, layout: ParamLayout) -> std::io::Result<Self> {
        let mut line = Vec::new();
        encode_fields(&mut line, csv_header::<R>(layout).iter().map(String::as_str));
        line.push(b'\n');
        w.write_all(&line)?;
        Ok(Self::body(w, layout))
    }

    /// A sink into `w` of rows in the layout `layout`, without a header (a piece of a file whose header
    /// is written once).
    pub fn body(w: W, layout: ParamLayout) -> Self {
        CsvSink {
            w,
            layout,
            params: None,
            line: Vec::new(),
            rows: std::marker::PhantomData,
        }
    }

    /// Writes one row.
    pub fn push(&mut self, r: &R) -> std::io::Result<()> {
        if self.params.as_ref().is_none_or(|(p, _)| p != r.params()) {
            let mut bytes = Vec::new();
            encode_fields(&mut bytes, r.params().written(self.layout));
            self.params = Some((r.params().clone(), bytes));
        }
        let params = &self.params.as_ref().expect("just set").1;
        let line = &mut self.line;
        line.clear();
        let leading = r.leading();
        encode_fields(line, leading.iter().map(String::as_str));
        if !leading.is_empty() {
            line.push(b',');
        }
        line.extend_from_slice(params);
        let trailing = r.trailing();
        if !trailing.is_empty() {
            line.push(b',');
        }
        encode_fields(line, trailing.iter().map(String::as_str));
        line.push(b'\n');
        self.w.write_all(line)
    }

    /// The writer, every row written into it.
    pub fn into_inner(self) -> std::io::Result<W> {
        Ok(self.w)
    }
}

/// Appends `fields` to `out` as CSV fields separated by commas, each quoted where the `csv` crate's
/// default writer quotes it.
fn encode_fields<'a>(out: &mut Vec<u8>, fields: impl Iterator<Item = &'a str>) {
    for (i, field) in fields.enumerate() {
        if i > 0 {
            out.push(b',');
        }
        let bytes = field.as_bytes();
        if bytes.iter().any(|b| matches!(b, b',' | b'"' | b'\r' | b'\n')) {
            out.push(b'"');
            for &b in bytes {
                if b == b'"' {
                    out.push(b'"');
                }
                out.push(b);
            }
            out.push(b'"');
        } else {
            out.extend_from_slice(bytes);
        }
    }
}
