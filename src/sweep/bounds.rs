//! The limits a sweep config must keep before its grid is expanded (so that a size that would become
//! more memory than a sweep may take is refused by its key, at once), and the check of its `[plot]`
//! legend template.

use crate::base::ConfigError;
use crate::run::{MAX_WINDOWS, PARAMS, RawValue};

/// The most bootstrap resamples per interval (the default is 1,000).
pub const MAX_BOOTSTRAP: u64 = 100_000;
/// The most grid points of one sweep.
pub const MAX_POINTS: u64 = 1_000_000;
/// The most runs of one sweep (grid points x seeds).
pub const MAX_RUNS: u64 = 10_000_000;
/// The most score windows of all runs together (each is 8 bytes in the journal's memory image).
pub const MAX_TOTAL_WINDOWS: u64 = 200_000_000;

/// The largest manifest rgoal reads back. Every writer checks it first, so that rgoal never writes a
/// manifest it would then refuse to read (and strand the runs it describes). A manifest holds the
/// resolved config, whose generated maps each become a table of their own, so it may be many times
/// its config's size (a config is at most 1 MiB).
pub(super) const MAX_MANIFEST_BYTES: u64 = 16 << 20;
/// What a manifest may grow by after its first write: a later invocation writes other counts, times
/// and command line.
pub(crate) const MANIFEST_ROOM: u64 = 64 << 10;

/// Refuses, before any map is made or loaded, a sweep whose manifest would be larger than rgoal reads
/// back: its resolved config (`resolved_bytes` as TOML) and, per map, its fingerprint and best score
/// under its name (`map_names`).
pub(crate) fn check_manifest_size<'a>(
    resolved_bytes: usize,
    map_names: impl Iterator<Item = &'a String>,
) -> Result<(), ConfigError> {
    // A map's two entries: `"NAME" = "0123456789abcdef"` and `"NAME" = 0.0123456789012345`, quoted.
    let maps: u64 = map_names.map(|n| 2 * n.len() as u64 + 64).sum();
    // The manifest's own fields: versions, commit, command line, times, counts.
    let fields = 8 << 10;
    let estimate = resolved_bytes as u64 + maps + fields;
    if estimate + MANIFEST_ROOM > MAX_MANIFEST_BYTES {
        return Err(ConfigError::new(
            "grid",
            format!(
                "the sweep's manifest would be about {estimate} bytes (it lists every axis value and map), \
                 more than the {} that rgoal reads back: split the sweep into several",
                MAX_MANIFEST_BYTES - MANIFEST_ROOM
            ),
        ));
    }
    Ok(())
}

/// What of a sweep config becomes memory: its maps, the values of each parameter (in `PARAMS` order),
/// the names of its axes, its seeds and its bootstrap resamples.
pub(crate) struct Sizes<'a> {
    pub maps: usize,
    pub values: &'a [(Vec<RawValue>, bool)],
    pub axes: Vec<&'static str>,
    pub seeds: u64,
    pub bootstrap: u64,
}

impl Sizes<'_> {
    /// Refuses, before the grid is expanded, a sweep whose size would become more memory than a sweep
    /// may take: too many grid points, runs, score windows in all, or bootstrap resamples. The error
    /// names the key and the size.
    pub(crate) fn check(&self) -> Result<(), ConfigError> {
        if self.bootstrap > MAX_BOOTSTRAP {
            return Err(ConfigError::new(
                "bootstrap",
                format!("{} resamples is more than the limit of {MAX_BOOTSTRAP}", self.bootstrap),
            ));
        }
        let points = self
            .values
            .iter()
            .try_fold(self.maps as u64, |n, (v, _)| n.checked_mul(v.len() as u64))
            .filter(|&n| n <= MAX_POINTS)
            .ok_or_else(|| {
                let sizes: Vec<String> = self.axes.iter().map(|a| a.to_string()).collect();
                ConfigError::new(
                    "grid",
                    format!(
                        "the axes ({}) make more than {MAX_POINTS} grid points; split the sweep into several",
                        sizes.join(" x ")
                    ),
                )
            })?;
        let runs = points.saturating_mul(self.seeds);
        if runs > MAX_RUNS {
            return Err(ConfigError::new(
                "seeds",
                format!(
                    "{points} grid points x {} seeds make {runs} runs, more than the limit of {MAX_RUNS}",
                    self.seeds
                ),
            ));
        }
        // The windows of every run are held at the end (the summary is made from them); the most steps
        // over the smallest window bounds a run's count without expanding the grid.
        let ints = |key: &str| -> Vec<u64> {
            let i = PARAMS.iter().position(|p| p.name == key).expect("a parameter");
            let ints = self.values[i].0.iter().filter_map(|v| match v {
                RawValue::Int(n) => Some((*n).max(1) as u64),
                _ => None,
            });
            ints.collect()
        };
        let most_steps = ints("steps").into_iter().max().unwrap_or(1);
        let least_bin = ints("bin").into_iter().min().unwrap_or(1);
        let per_run = most_steps.div_ceil(least_bin);
        if per_run > MAX_WINDOWS {
            return Err(ConfigError::new(
                "bin",
                format!(
                    "steps / bin = {per_run} score windows, more than the limit of {MAX_WINDOWS}; use a larger bin"
                ),
            ));
        }
        let total = runs.saturating_mul(per_run);
        if total > MAX_TOTAL_WINDOWS {
            return Err(ConfigError::new(
                "seeds",
                format!(
                    "{runs} runs of up to {per_run} score windows (steps / bin) make {total} windows in all, more \
                     than the limit of {MAX_TOTAL_WINDOWS}; use fewer seeds or points, or a larger bin"
                ),
            ));
        }
        Ok(())
    }
}

/// Refuses a `[plot]` title or legend with a control character (a figure's text is one line; in an SVG
/// most control characters are not even XML), and a legend whose placeholders are not columns.
pub(crate) fn check_plot_text(plot: &super::PlotSpec) -> Result<(), ConfigError> {
    for (key, text) in [("plot.title", &plot.title), ("plot.legend", &plot.legend)] {
        if let Some(text) = text
            && let Some(c) = text.chars().find(|c| c.is_control())
        {
            return Err(ConfigError::new(
                key,
                format!("{text:?} holds the control character {c:?}; a figure's text is one line of printable text"),
            ));
        }
    }
    match plot.legend.as_deref() {
        Some(legend) => check_placeholders(legend),
        None => Ok(()),
    }
}

/// Refuses a legend template whose `{placeholder}` is not a column (a misspelt key would be printed as
/// it is, in every label).
pub(crate) fn check_placeholders(template: &str) -> Result<(), ConfigError> {
    let keys = crate::export::ParamColumns::all_keys();
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        let Some(close) = rest[open..].find('}') else {
            return Err(ConfigError::new(
                "plot.legend",
                format!("{template:?} opens a {{ that it does not close"),
            ));
        };
        let key = &rest[open + 1..open + close];
        if !keys.contains(&key) {
            return Err(ConfigError::new(
                "plot.legend",
                format!(
                    "unknown placeholder {{{key}}} in {template:?}; the keys are {}",
                    keys.join(", ")
                ),
            ));
        }
        rest = &rest[open + close + 1..];
    }
    Ok(())
}
