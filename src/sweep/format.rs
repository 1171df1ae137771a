//! The format of a sweep's per-window rows: the `format` key of its config.

use crate::base::ConfigError;

/// The format of a sweep's per-window rows (`format` in its config): `runs.csv`, or the same columns
/// typed in `runs.parquet` (written and read by an rgoal built with the `parquet` feature, the
/// default). The other files are CSV either way: they hold a row per run or per grid point.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum RunsFormat {
    /// `runs.csv`.
    #[default]
    Csv,
    /// `runs.parquet`.
    Parquet,
}

impl RunsFormat {
    /// Every format, as a config may name it.
    pub const ALL: [RunsFormat; 2] = [RunsFormat::Csv, RunsFormat::Parquet];

    /// Its name in a config.
    pub fn name(self) -> &'static str {
        match self {
            RunsFormat::Csv => "csv",
            RunsFormat::Parquet => "parquet",
        }
    }

    /// The format a config's `format` key gives (CSV where there is none); the error names the key.
    pub(crate) fn from_config(value: Option<&toml::Value>) -> Result<RunsFormat, ConfigError> {
        let expected = "expected \"csv\" or \"parquet\"";
        match value {
            None => Ok(RunsFormat::Csv),
            Some(toml::Value::String(s)) => RunsFormat::ALL
                .into_iter()
                .find(|f| f.name() == s)
                .ok_or_else(|| ConfigError::new("format", format!("{expected}, got {s:?}"))),
            Some(other) => Err(ConfigError::new("format", format!("{expected}, got {other}"))),
        }
    }

    /// The file the rows go to.
    pub fn file(self) -> &'static str {
        match self {
            RunsFormat::Csv => crate::export::sweep::RUNS_FILE,
            RunsFormat::Parquet => crate::export::sweep::RUNS_PARQUET_FILE,
        }
    }

    /// Refuses a format this build cannot write, before any run runs.
    pub fn check_built(self) -> Result<(), ConfigError> {
        if self == RunsFormat::Parquet && !cfg!(feature = "parquet") {
            return Err(ConfigError::new(
                "format",
                "\"parquet\" needs an rgoal built with the parquet feature, which this one was built without \
                 (--no-default-features): build it with cargo build --release, or write format = \"csv\"",
            ));
        }
        Ok(())
    }
}

crate::base::display_by_name!(RunsFormat);
