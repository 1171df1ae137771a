//! The columns every sweep CSV shares, the parameters of a row's grid point, and the [`CsvRow`] trait
//! that gives a row type its header, its record and its reader.

use super::layout::ParamLayout;
use crate::base::ConfigError;
use crate::run::{PARAMS, Presence, RawValue, RunConfig};
use crate::world::source::GENERATED_COLUMNS;

/// The parameter columns of a row: the map as the config wrote it (a generated map by its label), in
/// a sweep with a generated map that map's parameters (`GENERATED_COLUMNS`, empty for a map file),
/// then every parameter of [`PARAMS`] as shown in CSV, in that order. A row in memory has every
/// parameter; a file leaves out those its [`ParamLayout`] has not got, and a reader puts them back.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ParamColumns(pub Vec<String>);

impl ParamColumns {
    /// The layout a sweep wrote `rows` in (rows in memory): a generated map's columns as theirs, and the
    /// parameters written only where used if any row gives one of them a value other than its default
    /// (a sweep writes them exactly then).
    pub fn layout_of<'a>(mut rows: impl Iterator<Item = &'a ParamColumns>) -> ParamLayout {
        let Some(first) = rows.next() else {
            return ParamLayout::PLAIN;
        };
        let defaults = RunConfig::default();
        let used = |p: &ParamColumns| {
            PARAMS
                .iter()
                .filter(|k| k.presence == Presence::WhenUsed)
                .any(|k| p.get(k.name) != Some((k.show)(&defaults).as_str()))
        };
        let methods = used(first) || rows.any(used);
        first.layout().with_methods(methods)
    }

    /// The values of these columns (a row's in memory) that a file in `layout` has.
    pub(crate) fn written(&self, layout: ParamLayout) -> impl Iterator<Item = &str> {
        let lead = 1 + if self.layout().generator {
            GENERATED_COLUMNS.len()
        } else {
            0
        };
        self.0.iter().enumerate().filter_map(move |(i, v)| {
            let keep = i < lead || PARAMS.get(i - lead).is_none_or(|p| layout.has(p));
            keep.then_some(v.as_str())
        })
    }

    /// The columns of a run of `config` on the map written `map`.
    pub fn of(map: &str, config: &RunConfig) -> ParamColumns {
        ParamColumns(
            std::iter::once(map.to_string())
                .chain(PARAMS.iter().map(|p| (p.show)(config)))
                .collect(),
        )
    }

    /// The columns of a run of `config` on the map `map` in a sweep with a generated map: `generator`
    /// holds the values of `GENERATED_COLUMNS`.
    pub fn with_generator(map: &str, generator: [String; 6], config: &RunConfig) -> ParamColumns {
        ParamColumns(
            std::iter::once(map.to_string())
                .chain(generator)
                .chain(PARAMS.iter().map(|p| (p.show)(config)))
                .collect(),
        )
    }

    /// The names of the parameter columns.
    pub fn header(layout: ParamLayout) -> Vec<&'static str> {
        let generator: &[&'static str] = if layout.generator { &GENERATED_COLUMNS } else { &[] };
        std::iter::once("map")
            .chain(generator.iter().copied())
            .chain(PARAMS.iter().filter(|p| layout.has(p)).map(|p| p.name))
            .collect()
    }

    /// Every key a parameter column can have, generated-map parameters included.
    pub fn all_keys() -> Vec<&'static str> {
        Self::header(ParamLayout::GENERATED.with_methods(true))
    }

    /// Whether `key` is a column of the map: its name or a generated map's parameter.
    pub fn is_map_key(key: &str) -> bool {
        key == "map" || GENERATED_COLUMNS.contains(&key)
    }

    /// Which column groups these columns have: in memory, every parameter, and a generated map's
    /// settings or not.
    pub fn layout(&self) -> ParamLayout {
        ParamLayout {
            generator: self.0.len() != 1 + PARAMS.len(),
            methods: true,
        }
    }

    /// The names of these columns.
    pub fn keys(&self) -> Vec<&'static str> {
        Self::header(self.layout())
    }

    /// The keys that take more than one value over `rows` (a sweep's axes), in column order; none for no
    /// rows.
    pub fn varying<'a>(rows: impl Iterator<Item = &'a ParamColumns> + Clone) -> Vec<&'static str> {
        let Some(first) = rows.clone().next() else {
            return Vec::new();
        };
        first
            .keys()
            .into_iter()
            .filter(|k| rows.clone().any(|p| p.get(k) != first.get(k)))
            .collect()
    }

    /// The value of column `key` (`map`, a generated map's parameter, or a run parameter's name).
    pub fn get(&self, key: &str) -> Option<&str> {
        // The columns' positions follow from the layout without building the header: the map, a
        // generated map's columns, then every parameter (a row in memory has them all).
        let generated = if self.layout().generator {
            GENERATED_COLUMNS.len()
        } else {
            0
        };
        let i = match key {
            "map" => 0,
            _ => match GENERATED_COLUMNS[..generated].iter().position(|c| *c == key) {
                Some(g) => 1 + g,
                None => 1 + generated + PARAMS.iter().position(|p| p.name == key)?,
            },
        };
        self.0.get(i).map(String::as_str)
    }

    /// The value of column `key` read as a `T` (a number, say): `None` if there is no such column or it
    /// does not read as one.
    pub fn parsed<T: std::str::FromStr>(&self, key: &str) -> Option<T> {
        self.get(key)?.parse().ok()
    }
}

/// A row of a sweep CSV: some columns of its own before the parameter columns, the parameter columns,
/// and some after. The column names are written once, in `LEADING` and `TRAILING`, beside the functions
/// that give and read their values in the same order.
pub trait CsvRow: Sized {
    /// The names of the row's own columns before the parameter columns.
    const LEADING: &'static [&'static str];
    /// The names of the row's own columns after the parameter columns.
    const TRAILING: &'static [&'static str];
    /// How many of the last `TRAILING` columns a file of an older rgoal may lack: they were added
    /// later, and read as empty where missing.
    const ADDED: usize = 0;

    /// The row's parameter columns.
    fn params(&self) -> &ParamColumns;
    /// The values of the `LEADING` columns, in order.
    fn leading(&self) -> Vec<String>;
    /// The values of the `TRAILING` columns, in order.
    fn trailing(&self) -> Vec<String>;
    /// The row from the values of its columns (`LEADING`, parameters, `TRAILING`); the error says which
    /// value is wrong.
    fn from_columns(leading: &[&str], params: ParamColumns, trailing: &[&str]) -> Result<Self, String>;
}

/// What a column holds, for the typed (Parquet) form of a file: each column of a CSV is written as
/// text, and these say what that text is.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// A whole number (a count, a step, an id, a seed).
    Integer,
    /// A real number, as Rust prints it (its shortest exact form, so that it reads back the same).
    Float,
    /// Text, written as it is.
    Text,
    /// `true` or `false`.
    Boolean,
}

/// A [`CsvRow`] whose own columns have kinds: what a typed, columnar file of its rows needs beyond the
/// names. The kinds are given in the order of `LEADING` and `TRAILING`.
pub trait TypedRow: CsvRow {
    /// The kinds of the `LEADING` columns, in order.
    const LEADING_KINDS: &'static [ColumnKind];
    /// The kinds of the `TRAILING` columns, in order.
    const TRAILING_KINDS: &'static [ColumnKind];
}

/// The kind of each column of a file of `R` whose rows have the map columns `map`, in the order of
/// [`csv_header`], and whether it may be empty (a generated map's parameter, in the row of a map file).
pub fn column_kinds<R: TypedRow>(map: ParamLayout) -> Vec<(ColumnKind, bool)> {
    let defaults = RunConfig::default();
    let generator: &[&str] = if map.generator { &GENERATED_COLUMNS } else { &[] };
    let required = |kinds: &'static [ColumnKind]| kinds.iter().map(|k| (*k, false));
    required(R::LEADING_KINDS)
        .chain(std::iter::once((ColumnKind::Text, false)))
        .chain(generator.iter().map(|name| {
            // The wall density is a fraction; the other parameters of a generated map are counts.
            let kind = if *name == "map_wall_density" {
                ColumnKind::Float
            } else {
                ColumnKind::Integer
            };
            (kind, true)
        }))
        .chain(PARAMS.iter().filter(|p| map.has(p)).map(|p| {
            let kind = match (p.get)(&defaults) {
                RawValue::Int(_) => ColumnKind::Integer,
                RawValue::Float(_) => ColumnKind::Float,
                RawValue::Str(_) => ColumnKind::Text,
                RawValue::Bool(_) => ColumnKind::Boolean,
            };
            (kind, false)
        }))
        .chain(required(R::TRAILING_KINDS))
        .collect()
}

/// The row of one record of a file of `R` (its columns `LEADING`, parameters, `TRAILING`, as text,
/// less the `missing` columns added since an older rgoal wrote it); `at` names the record in errors. The
/// reader behind [`parse_rows`] and the Parquet reader.
pub(crate) fn row_from_fields<R: CsvRow>(
    mut fields: Vec<&str>,
    map: ParamLayout,
    missing: usize,
    at: &str,
) -> Result<R, ConfigError> {
    let (lead, np) = (R::LEADING.len(), ParamColumns::header(map).len());
    fields.resize(fields.len() + missing.min(R::ADDED), "");
    if fields.len() != lead + np + R::TRAILING.len() {
        return Err(ConfigError::new(
            at,
            format!(
                "{} columns where the header has {}",
                fields.len(),
                lead + np + R::TRAILING.len()
            ),
        ));
    }
    let params = ParamColumns(fields[lead..lead + np].iter().map(|s| s.to_string()).collect());
    R::from_columns(&fields[..lead], params, &fields[lead + np..]).map_err(|m| ConfigError::new(at, m))
}

/// The header of the CSV of `R` whose rows have the map columns `map`.
pub fn csv_header<R: CsvRow>(map: ParamLayout) -> Vec<String> {
    R::LEADING
        .iter()
        .copied()
        .chain(ParamColumns::header(map))
        .chain(R::TRAILING.iter().copied())
        .map(str::to_string)
        .collect()
}

/// Parses column `name` of a row as a `T`, or says which column holds what.
pub(crate) fn field<T: std::str::FromStr>(value: &str, name: &str) -> Result<T, String> {
    value
        .parse()
        .map_err(|_| format!("column {name} holds {value:?}, which is not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::sweep::StatusRow;
    use crate::export::{csv_bytes, parse_rows};
    use crate::run::RunId;
    use proptest::prelude::*;

    /// `get` finds a column by its layout without building the header (it once built it per call):
    /// every key of both layouts is the value at its place in the header, and an unknown key is none.
    #[test]
    fn get_is_the_value_under_the_header() {
        let config = RunConfig::default();
        let generated = std::array::from_fn(|i| format!("g{i}"));
        for row in [
            ParamColumns::of("maps/a.txt", &config),
            ParamColumns::with_generator("gen", generated, &config),
        ] {
            for (i, key) in row.keys().into_iter().enumerate() {
                assert_eq!(row.get(key), Some(row.0[i].as_str()), "{key}");
            }
            assert_eq!(row.get("no_such_column"), None);
            assert_eq!(row.parsed::<u64>("steps"), Some(config.steps));
        }
        let plain = ParamColumns::of("maps/a.txt", &config);
        assert_eq!(plain.get(GENERATED_COLUMNS[0]), None);
    }

    /// The bytes the `csv` crate's default writer gives the same records.
    fn by_the_csv_crate(rows: &[StatusRow], map: ParamLayout) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(csv_header::<StatusRow>(map)).unwrap();
        for r in rows {
            let record = r
                .leading()
                .into_iter()
                .chain(r.params().written(map).map(str::to_string))
                .chain(r.trailing());
            w.write_record(record).unwrap();
        }
        w.into_inner().unwrap()
    }

    /// A status file without one parameter's column, the file an rgoal before that parameter wrote.
    fn without_column(bytes: &[u8], name: &str) -> Vec<u8> {
        let text = String::from_utf8(bytes.to_vec()).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let k = header.iter().position(|h| *h == name).unwrap();
        text.lines()
            .map(|l| {
                let mut cells: Vec<&str> = l.split(',').collect();
                cells.remove(k);
                cells.join(",") + "\n"
            })
            .collect::<String>()
            .into_bytes()
    }

    /// Adding a run parameter once made every committed CSV unreadable (a strict header): a file without
    /// a parameter's column is read with the parameter's default, which every run of its rgoal had.
    #[test]
    fn a_file_without_a_parameter_column_reads_it_as_its_default() {
        let config = RunConfig {
            alpha: 0.2,
            ..RunConfig::default()
        };
        let row = StatusRow {
            run_id: RunId(3),
            params: ParamColumns::of("m.txt", &config),
            seed: 1,
            ok: true,
            error: String::new(),
            counters: Default::default(),
        };
        let bytes = csv_bytes(std::slice::from_ref(&row), ParamLayout::PLAIN);
        for name in ["beta_end", "near_distance", "alpha"] {
            let back = parse_rows::<StatusRow>(&without_column(&bytes, name), "s.csv").unwrap();
            let mut want = row.clone();
            let p = PARAMS.iter().position(|p| p.name == name).unwrap();
            want.params.0[1 + p] = (PARAMS[p].show)(&RunConfig::default());
            assert_eq!(back, vec![want], "{name}");
        }
        // A column that is not a parameter's is still required, and an unknown one refused.
        let e = parse_rows::<StatusRow>(&without_column(&bytes, "seed"), "s.csv").unwrap_err();
        assert!(e.message.contains("should be \"seed\""), "{}", e.message);
        let mut extra = String::from_utf8(bytes.clone())
            .unwrap()
            .replacen("run_id,", "run_id,colour,", 1);
        extra = extra.replacen("\n3,", "\n3,red,", 1);
        let e = parse_rows::<StatusRow>(extra.as_bytes(), "s.csv").unwrap_err();
        assert!(
            e.message.contains("column 2 is \"colour\" but should be \"map\""),
            "{}",
            e.message
        );
    }

    /// Adding the baselines' parameters would have changed every committed CSV: a file of the paper's
    /// agent is written without their columns, a file with a baseline with them, and both read back
    /// with every parameter.
    #[test]
    fn the_parameters_of_the_baselines_are_columns_only_where_used() {
        let status = |config: &RunConfig| StatusRow {
            run_id: RunId(0),
            params: ParamColumns::of("m.txt", config),
            seed: 0,
            ok: true,
            error: String::new(),
            counters: Default::default(),
        };
        let paper = status(&RunConfig::default());
        let plain = String::from_utf8(csv_bytes(std::slice::from_ref(&paper), ParamLayout::PLAIN)).unwrap();
        assert!(plain.lines().next().unwrap().contains(",beta_end,seed,"), "{plain}");
        assert!(!plain.contains("method"), "{plain}");
        assert_eq!(
            parse_rows::<StatusRow>(plain.as_bytes(), "s.csv").unwrap(),
            vec![paper.clone()]
        );
        let dyna = status(&RunConfig {
            depth: 0,
            method: crate::agent::Method::Dyna,
            planning: 5,
            ..RunConfig::default()
        });
        let layout = ParamLayout::PLAIN.with_methods(true);
        let both = csv_bytes(&[paper.clone(), dyna.clone()], layout);
        let text = String::from_utf8(both.clone()).unwrap();
        assert!(
            text.lines()
                .next()
                .unwrap()
                .contains(",beta_end,method,planning,options,seed,"),
            "{text}"
        );
        assert!(
            text.contains(",rgoal,0,learned,") && text.contains(",dyna,5,learned,"),
            "{text}"
        );
        assert_eq!(parse_rows::<StatusRow>(&both, "s.csv").unwrap(), vec![paper, dyna]);
        assert_eq!(
            both,
            by_the_csv_crate(&parse_rows::<StatusRow>(&both, "s.csv").unwrap(), layout)
        );
    }

    proptest! {
        /// Map names and error texts of any characters (commas, quotes, CR, LF, spaces, empty), rows
        /// whose parameter columns repeat and change: the sink writes what the crate writes.
        #[test]
        fn the_sink_writes_what_the_csv_crate_writes(
            maps in proptest::collection::vec("[a-z,\" \r\n\t;é]{0,6}", 1..4),
            errors in proptest::collection::vec("[a-z,\" \r\n]{0,6}", 1..6),
        ) {
            let rows: Vec<StatusRow> = errors
                .iter()
                .enumerate()
                .map(|(i, error)| StatusRow {
                    run_id: RunId(i as u64),
                    params: ParamColumns::of(&maps[i % maps.len()], &RunConfig::default()),
                    seed: i as u64,
                    ok: error.is_empty(),
                    error: error.clone(),
                    counters: Default::default(),
                })
                .collect();
            prop_assert_eq!(csv_bytes(&rows, ParamLayout::PLAIN), by_the_csv_crate(&rows, ParamLayout::PLAIN));
        }
    }
}
