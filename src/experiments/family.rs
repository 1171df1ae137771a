//! A family of sweeps from one config: base keys and a table of members, each member the base with its
//! own keys changed, run into `OUT/FAMILY/NAME`. The variants' switches (`variants.rs`) and the
//! baselines' methods (`baselines.rs`) are families.

use std::path::Path;

use crate::analysis::StudyError;
use crate::base::ConfigError;
use crate::base::fs::{check_plain_name, read_input};
use crate::sweep::SweepSpec;

/// What a family's config calls its parts.
pub(crate) struct Family {
    /// The table of members (`switches`, `methods`).
    pub table: &'static str,
    /// One member, in messages (`switch`, `method`).
    pub member: &'static str,
    /// The member every other is drawn beside, which must be there and comes first.
    pub first: &'static str,
    /// The config, in messages.
    pub what: &'static str,
}

/// The sweeps of a family's config at `path`: the first member, then the others in the config's order,
/// each by name.
pub(crate) fn load(path: &Path, family: &Family) -> Result<Vec<(String, SweepSpec)>, StudyError> {
    let bad = |key: &str, m: String| ConfigError::new(format!("{}: {key}", path.display()), m);
    let bytes = read_input(path, 1 << 20, family.what)?;
    let mut table: toml::Table = String::from_utf8_lossy(&bytes)
        .parse()
        .map_err(|e: toml::de::Error| bad("toml", e.to_string().trim_end().to_string()))?;
    let (key, member, first) = (family.table, family.member, family.first);
    let Some(toml::Value::Table(members)) = table.remove(key) else {
        return Err(bad(
            key,
            format!("missing: a table of {key}, each a table of the keys it changes"),
        )
        .into());
    };
    if !members.contains_key(first) {
        return Err(bad(
            key,
            format!("needs an entry `{first} = {{}}`: the agent every {member} is drawn beside"),
        )
        .into());
    }
    let mut names: Vec<&String> = members.keys().collect();
    names.sort_by_key(|n| (n.as_str() != first, members.keys().position(|k| k == *n)));
    let mut sweeps = Vec::new();
    for name in names {
        // Each member is run into a directory of its name under the output.
        check_plain_name(name).map_err(|m| bad(&format!("{key}.{name:?}"), m))?;
        let Some(toml::Value::Table(keys)) = members.get(name) else {
            return Err(bad(&format!("{key}.{name}"), "expected a table of keys".into()).into());
        };
        let mut config = table.clone();
        for (k, v) in keys {
            config.insert(k.clone(), v.clone());
        }
        let text = toml::to_string(&config).expect("a table serialises");
        let spec =
            SweepSpec::parse(&text, Path::new("")).map_err(|e| bad(&format!("{key}.{name}.{}", e.key), e.message))?;
        sweeps.push((name.clone(), spec));
    }
    Ok(sweeps)
}
