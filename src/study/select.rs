//! Which runs go together in a comparison or a figure: an axis's values in order, the columns that
//! follow from another, and the generated maps' classes. Used by `compare`, `effect` and `final_score`
//! alike, so that a figure's points group as the comparison's do.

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
        let steps: i128 = r.params.get("steps")?.parse().ok()?;
        let pretrain: i128 = r.params.get("pretrain")?.parse().ok()?;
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
