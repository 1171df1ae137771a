//! Which runs go together in a comparison or a figure: the runs of several directories joined as one
//! study, those that pass the filters, the strata of `--within`, an axis's values in order, the columns
//! that follow from another, and the generated maps' classes. Used by `compare`, `contrast`, `effect`,
//! `final_score` and `figure` alike, so that a figure's points group as the comparison's do.

use std::path::PathBuf;

use super::StudyError;
use super::metric::Metric;
use super::metric::read_metrics_for;
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;

/// The generated map's columns that make a class of layouts: all but its seed.
pub(crate) const CLASS_COLUMNS: [&str; 5] = [
    "map_width",
    "map_height",
    "map_landmarks",
    "map_room",
    "map_wall_density",
];

/// Whether the runs' `steps` vary only as their pre-training budgets do (a sweep with `main_steps`: every
/// main phase the same length): `steps` is then no axis of its own, and never splits a stratum or a line.
pub(crate) fn steps_follow_pretrain(rows: &[&MetricsRow]) -> bool {
    let main = |r: &MetricsRow| -> Option<i128> {
        let steps: i128 = r.params.parsed("steps")?;
        let pretrain: i128 = r.params.parsed("pretrain")?;
        Some(steps - pretrain * 1000)
    };
    let firsts = rows.first().map(|r| (main(r), r.params.get("steps")));
    match firsts {
        Some((Some(m), steps)) => {
            rows.iter().all(|r| main(r) == Some(m)) && rows.iter().any(|r| r.params.get("steps") != steps)
        }
        _ => false,
    }
}

/// Whether column `key` takes one value at each value of column `x` among `runs` (it is a function of x).
pub(crate) fn follows(runs: &[&MetricsRow], x: &str, key: &str) -> bool {
    let mut seen: std::collections::HashMap<&str, &str> = std::collections::HashMap::new();
    runs.iter().all(|r| {
        let (xv, kv) = (r.params.get(x).unwrap_or(""), r.params.get(key).unwrap_or(""));
        *seen.entry(xv).or_insert(kv) == kv
    })
}

/// The distinct values, in the order they first appear.
pub(crate) fn distinct<'a>(values: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for v in values {
        if !out.iter().any(|o| o == v) {
            out.push(v.to_string());
        }
    }
    out
}

/// Values in numeric order when they are all numbers, else as they are (the order they first appear).
pub(crate) fn numeric_order(mut values: Vec<String>) -> Vec<String> {
    if values.iter().all(|s| s.parse::<f64>().is_ok()) {
        values.sort_by(|a, b| {
            a.parse::<f64>()
                .unwrap_or(0.0)
                .total_cmp(&b.parse::<f64>().unwrap_or(0.0))
        });
    }
    values
}

/// The keys, in the order of `keys`, that tell apart members of a group whose labels read alike: each
/// key whose values differ among them, leaving out a key that follows from those chosen before it (a
/// map's height from its width). `value(member, key)` gives a member's value of a key.
pub(crate) fn telling_keys<'k>(
    members: usize,
    keys: &[&'k str],
    value: impl Fn(usize, &str) -> String,
) -> Vec<&'k str> {
    let mut chosen: Vec<&str> = Vec::new();
    for &key in keys {
        let values: std::collections::HashSet<String> = (0..members).map(|m| value(m, key)).collect();
        if values.len() < 2 {
            continue;
        }
        let mut seen: std::collections::HashMap<Vec<String>, String> = std::collections::HashMap::new();
        let follows = !chosen.is_empty()
            && (0..members).all(|m| {
                let by: Vec<String> = chosen.iter().map(|c| value(m, c)).collect();
                seen.entry(by).or_insert_with(|| value(m, key)) == &value(m, key)
            });
        if !follows {
            chosen.push(key);
        }
    }
    chosen
}

/// A stratum as `KEY = VALUE, ...`.
pub(crate) fn stratum_text(within: &[(String, String)]) -> String {
    within
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The rows that pass `filters`, once `by`, every `within` key and the `extra` keys are known keys of
/// theirs (and no `within` key is `by`): the options of `compare` of those names.
pub(crate) fn filtered_rows<'a>(
    rows: &'a [MetricsRow],
    by: &str,
    within: &[String],
    filters: &[(String, String)],
    extra: &[&str],
) -> Result<Vec<&'a MetricsRow>, StudyError> {
    let keys = keys_of(rows);
    known(&keys, "by", by)?;
    for w in within {
        known(&keys, "within", w)?;
        if w == by {
            return Err(ConfigError::option("within", "is the key compared (by): give another key").into());
        }
    }
    if let Some(w) = within
        .iter()
        .enumerate()
        .find_map(|(i, w)| within[..i].contains(w).then_some(w))
    {
        return Err(ConfigError::option("within", format!("{w} is given twice")).into());
    }
    for k in extra {
        known(&keys, "contrast", k)?;
    }
    Ok(filtered(rows, &keys, filters)?)
}

/// A stratum of `--within`: each key and its value, and the stratum's runs.
pub(crate) type WithinStratum<'a> = (Vec<(String, String)>, Vec<&'a MetricsRow>);

/// The runs of each combination of values of the keys `within` (one stratum of all the runs for none),
/// each key's values in numeric order, the first key slowest; a combination with no run is left out.
pub(crate) fn strata_of<'a>(rows: &[&'a MetricsRow], within: &[String]) -> Vec<WithinStratum<'a>> {
    let mut strata: Vec<WithinStratum<'a>> = vec![(Vec::new(), rows.to_vec())];
    for key in within {
        let mut next = Vec::new();
        for (stratum, these) in strata {
            for v in numeric_order(distinct(these.iter().filter_map(|r| r.params.get(key)))) {
                let kept: Vec<&MetricsRow> = these
                    .iter()
                    .copied()
                    .filter(|r| r.params.get(key) == Some(&v))
                    .collect();
                let mut s = stratum.clone();
                s.push((key.clone(), v));
                next.push((s, kept));
            }
        }
        strata = next;
    }
    strata
}

/// The runs of every directory's `metrics.csv`, in the order given. A directory whose columns differ
/// from the first's (a generated map's columns in one only), or a run of the same settings and seed in
/// two directories, is refused: the join would compare unlike runs or count one twice.
pub(crate) fn read_joined(dirs: &[PathBuf], metric: Metric) -> Result<Vec<MetricsRow>, StudyError> {
    let mut rows: Vec<MetricsRow> = Vec::new();
    let mut seen: std::collections::HashMap<(ParamColumns, u64), usize> = std::collections::HashMap::new();
    for (k, dir) in dirs.iter().enumerate() {
        let these = read_metrics_for(dir, metric)?;
        if let (Some(first), Some(this)) = (rows.first(), these.first())
            && first.params.layout() != this.params.layout()
        {
            return Err(ConfigError::new(
                dir.display().to_string(),
                format!(
                    "its metrics.csv has other columns than {}'s (a generated map's in one only): these are not \
                     one study",
                    dirs[0].display()
                ),
            )
            .into());
        }
        for r in these {
            if let Some(j) = seen.insert((r.params.clone(), r.seed), k)
                && j != k
            {
                return Err(ConfigError::new(
                    dir.display().to_string(),
                    format!(
                        "run {} (seed {}) has the settings and seed of a run in {}: a run may be in one \
                         directory only",
                        r.run_id,
                        r.seed,
                        dirs[j].display()
                    ),
                )
                .into());
            }
            rows.push(r);
        }
    }
    Ok(rows)
}

fn keys_of(rows: &[MetricsRow]) -> Vec<&'static str> {
    rows.first().map_or_else(
        || ParamColumns::header(crate::export::ParamLayout::PLAIN),
        |r| r.params.keys(),
    )
}

fn known(keys: &[&str], option: &str, key: &str) -> Result<(), ConfigError> {
    if keys.contains(&key) {
        return Ok(());
    }
    Err(ConfigError::option(
        option,
        format!("unknown key {key:?}; the keys are {}", keys.join(", ")),
    ))
}

/// The rows that pass every filter; a filter no row passes is refused with the values there are.
fn filtered<'a>(
    rows: &'a [MetricsRow],
    keys: &[&str],
    filters: &[(String, String)],
) -> Result<Vec<&'a MetricsRow>, ConfigError> {
    let mut kept: Vec<&MetricsRow> = rows.iter().collect();
    for (key, value) in filters {
        known(keys, "filter", key)?;
        let values = distinct(kept.iter().filter_map(|r| r.params.get(key)));
        kept.retain(|r| r.params.get(key) == Some(value.as_str()));
        if kept.is_empty() {
            return Err(ConfigError::option(
                "filter",
                format!("no run has {key} = {value}; its values are {}", values.join(", ")),
            ));
        }
    }
    Ok(kept)
}
