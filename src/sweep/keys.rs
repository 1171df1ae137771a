//! A sweep config's keys beside the run parameters, and how each key's value is read: which keys there
//! are and which of them a resume compares, a value or a list of values (an axis) and its checks, and
//! the keys of their own (`main_steps`, `greedy`, `interval`). `spec.rs` builds the grid from them.

use crate::base::ConfigError;
use crate::run::record::GreedyPairs;
use crate::run::{PARAMS, RawValue, RunConfig};
use crate::stats::MeanInterval;

/// The keys that are not run parameters.
pub(super) const SWEEP_KEYS: [&str; 10] = [
    "map",
    "seeds",
    "base_seed",
    "bootstrap",
    "interval",
    "plot",
    "report",
    "main_steps",
    "format",
    "greedy",
];

/// The keys that say how the results are summarised and drawn, not which runs are run: a resume or a
/// merge does not compare them, and they are not in the journal's sweep fingerprint.
pub(crate) const OUTPUT_KEYS: [&str; 5] = ["bootstrap", "interval", "plot", "report", "format"];

/// The keys that say what is measured of a run beside its training, without changing it: a resume, a
/// merge or a growth does not compare them, and they are not in the journal's sweep fingerprint. A run
/// is measured as the invocation that ran it said; one done before keeps what it had.
pub(crate) const EVALUATION_KEYS: [&str; 1] = ["greedy"];

/// Whether `key` is a key of a sweep's runs, as a resume compares them: neither an output key nor an
/// evaluation key.
pub(crate) fn is_runs_key(key: &str) -> bool {
    !OUTPUT_KEYS.contains(&key) && !EVALUATION_KEYS.contains(&key)
}

/// The largest sweep config read (a config is a few hundred bytes).
pub(super) const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The default number of bootstrap resamples behind each confidence interval.
pub(crate) const DEFAULT_BOOTSTRAP: u64 = 1000;

/// Checks the type of every value of parameter `p` now, so that a bad one is named by its place in the
/// list, and that no value comes twice: two grid points of one value would run the same seeds twice, and
/// every CSV would hold each of their rows twice. Values are compared as the run takes them (`1` and
/// `1.0` are one alpha, `0.0` and `-0.0` one beta).
pub(super) fn check_values(p: &crate::run::Param, vals: &[RawValue], axis: bool) -> Result<(), ConfigError> {
    // A hashable form of a value as the run takes it: -0.0 is 0.0 (NaN was refused by `set`). A map of
    // them keeps the check linear (an axis may have a million values).
    let key = |v: &RawValue| -> (u8, u64, String) {
        match v {
            RawValue::Int(i) => (0, *i as u64, String::new()),
            RawValue::Float(f) => (1, (f + 0.0).to_bits(), String::new()),
            RawValue::Str(s) => (2, 0, s.clone()),
            RawValue::Bool(b) => (3, u64::from(*b), String::new()),
        }
    };
    let mut taken: std::collections::HashMap<(u8, u64, String), usize> =
        std::collections::HashMap::with_capacity(vals.len());
    for (i, val) in vals.iter().enumerate() {
        let mut probe = RunConfig::default();
        (p.set)(&mut probe, val).map_err(|m| ConfigError::new(index_key(p.name, axis, i), m))?;
        if let Some(j) = taken.insert(key(&(p.get)(&probe)), i) {
            return Err(ConfigError::new(
                index_key(p.name, axis, i),
                format!(
                    "{} is the value of {} again; give each value of an axis once (more seeds are `seeds`)",
                    val.to_toml(),
                    index_key(p.name, axis, j)
                ),
            ));
        }
    }
    Ok(())
}

/// The values of a key: a list (an axis) or a scalar.
pub(super) fn values_of(key: &str, v: &toml::Value) -> Result<(Vec<RawValue>, bool), ConfigError> {
    match v {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err(ConfigError::new(key, "an empty list: an axis needs at least one value"));
            }
            let vals = items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    RawValue::from_toml(item).ok_or_else(|| {
                        ConfigError::new(format!("{key}[{i}]"), format!("expected a single value, got {item}"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok((vals, true))
        }
        other => RawValue::from_toml(other)
            .map(|v| (vec![v], false))
            .ok_or_else(|| ConfigError::new(key, format!("expected a value or a list of values, got {other}"))),
    }
}

pub(super) fn index_key(key: &str, axis: bool, i: usize) -> String {
    if axis { format!("{key}[{i}]") } else { key.to_string() }
}

/// Refuses a config key that is neither a sweep key nor a run parameter, listing the known ones.
pub(super) fn check_keys(table: &toml::Table) -> Result<(), ConfigError> {
    for key in table.keys() {
        if !SWEEP_KEYS.contains(&key.as_str()) && !PARAMS.iter().any(|p| p.name == key) {
            let known: Vec<&str> = SWEEP_KEYS
                .iter()
                .copied()
                .chain(PARAMS.iter().map(|p| p.name))
                .collect();
            return Err(ConfigError::new(
                key,
                format!("unknown key; the known keys are {}", known.join(", ")),
            ));
        }
    }
    Ok(())
}

/// `main_steps`, if given: the main phase's length at every grid point, instead of `steps`.
pub(super) fn main_steps_of(table: &toml::Table) -> Result<Option<u64>, ConfigError> {
    Ok(match table.get("main_steps") {
        None => None,
        Some(_) if table.contains_key("steps") => {
            return Err(ConfigError::new(
                "main_steps",
                "give steps (the total, pre-training included) or main_steps (the main phase's length, the \
                 same at every point), not both",
            ));
        }
        Some(toml::Value::Integer(i)) if *i >= 1 => Some(*i as u64),
        Some(other) => {
            return Err(ConfigError::new(
                "main_steps",
                format!("expected a single integer of at least 1 (real steps), got {other}"),
            ));
        }
    })
}

/// `greedy`: the pairs of each run's greedy score: 0 (none, the default), a number of pairs, or "all".
pub(super) fn greedy_of(table: &toml::Table) -> Result<GreedyPairs, ConfigError> {
    Ok(match table.get("greedy") {
        None | Some(toml::Value::Integer(0)) => GreedyPairs::Off,
        Some(toml::Value::Integer(n)) if *n > 0 && *n <= 1_000_000 => GreedyPairs::Sample(*n as u64),
        Some(toml::Value::String(s)) if s == "all" => GreedyPairs::All,
        Some(other) => {
            return Err(ConfigError::new(
                "greedy",
                format!(
                    "expected the pairs of each run's greedy score: 0 (none), a number up to 1000000, or \"all\", got \
                     {other}"
                ),
            ));
        }
    })
}

/// `interval`: the method of the 95% interval of the mean, by its name (the chosen one if not given).
pub(super) fn interval_of(table: &toml::Table) -> Result<MeanInterval, ConfigError> {
    Ok(match table.get("interval") {
        None => MeanInterval::CHOSEN,
        Some(toml::Value::String(s)) => MeanInterval::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = MeanInterval::ALL.iter().map(|m| m.name()).collect();
            ConfigError::new("interval", format!("expected one of {}, got {s:?}", names.join(", ")))
        })?,
        Some(other) => {
            return Err(ConfigError::new(
                "interval",
                format!("expected the name of a method, got {other}"),
            ));
        }
    })
}
