//! The `map` key of a sweep config: a map file, a generated map, or a list of either.
//!
//! ```toml
//! map = "maps/paper-fig4.txt"
//! map = ["maps/paper-fig4.txt", "maps/rooms-10.txt"]
//! map = { generate = { size = [16, 24, 32], landmarks = 12, seed = [1, 2, 3] } }
//! ```
//!
//! A `generate` table gives the parameters of `rgoal genmap`: `size` (a square map's side) or `width`
//! and `height`, `landmarks`, and optionally `room` (default 10), `wall_density` (default 0.1) and
//! `seed` (default 0). Each may be a list: every combination is a map, `size` (or `width`, then
//! `height`) varying slowest and `seed` fastest, each named by its label (`gen-s24-l12-r1`). The
//! resolved config (the manifest's) writes one `generate` table of single values per map, so it parses
//! back to the same maps.

use std::path::Path;

use crate::base::ConfigError;
use crate::world::MapSource;
use crate::world::mapgen::{MapSpec, generate};
use crate::world::source::{DEFAULT_ROOM, DEFAULT_WALL_DENSITY, label};

/// The most maps one `generate` table may make.
pub(super) const MAX_GENERATED_MAPS: u64 = 10_000;

/// The keys of a `generate` table.
const GENERATE_KEYS: [&str; 7] = ["size", "width", "height", "landmarks", "room", "wall_density", "seed"];

/// The maps of the `map` value `v`, each with its name, and whether `map` is an axis (written as a
/// list, or a `generate` table with a list in it). Relative paths are resolved against `base`. Every
/// generated map is made once to check that the generator takes its parameters.
#[cfg(test)]
pub(crate) fn maps_of(v: &toml::Value, base: &Path) -> Result<(Vec<(String, MapSource)>, bool), ConfigError> {
    let parsed = parse_maps(v, base)?;
    check_generated(&parsed.unchecked)?;
    Ok((parsed.maps, parsed.axis))
}

/// A generated map whose parameters are still to be checked by making it (see [`check_generated`]):
/// the config key of its `generate` table, its parameters, and whether the table gave `size`.
pub(crate) struct Unchecked {
    key: String,
    spec: MapSpec,
    by_size: bool,
}

/// Makes every generated map once, so that parameters the generator refuses are named by the config's
/// key before any run starts. It is the costly part of reading a config (a map a few milliseconds), so
/// it comes after every cheap check.
pub(crate) fn check_generated(maps: &[Unchecked]) -> Result<(), ConfigError> {
    for m in maps {
        generate(&m.spec).map_err(|e| {
            let k = match e.key.as_str() {
                "width" | "height" if m.by_size => "size",
                k => k,
            };
            ConfigError::new(format!("{}.{k}", m.key), format!("{}: {}", label(&m.spec), e.message))
        })?;
    }
    Ok(())
}

/// The maps of a `map` value, before the generated ones are made.
pub(crate) struct ParsedMaps {
    /// Each map's name and source.
    pub maps: Vec<(String, MapSource)>,
    /// Whether `map` is an axis.
    pub axis: bool,
    /// The generated maps, for [`check_generated`].
    pub unchecked: Vec<Unchecked>,
}

/// The maps of the `map` value `v` (as the tests' `maps_of` gives them) without making the generated
/// maps: they are returned to be checked.
pub(crate) fn parse_maps(v: &toml::Value, base: &Path) -> Result<ParsedMaps, ConfigError> {
    let mut unchecked = Vec::new();
    let (maps, axis) = match v {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err(ConfigError::new("map", "an empty list: an axis needs at least one map"));
            }
            let mut maps = Vec::new();
            for (i, item) in items.iter().enumerate() {
                maps.extend(one_item(item, &format!("map[{i}]"), base, &mut unchecked)?.0);
            }
            (maps, true)
        }
        other => one_item(other, "map", base, &mut unchecked)?,
    };
    let mut first: std::collections::HashMap<&str, usize> = std::collections::HashMap::with_capacity(maps.len());
    for (i, (name, _)) in maps.iter().enumerate() {
        if let Some(j) = first.insert(name, i) {
            return Err(ConfigError::new(
                "map",
                format!("map {} and map {} are both {name:?}; give each map once", j + 1, i + 1),
            ));
        }
    }
    Ok(ParsedMaps { maps, axis, unchecked })
}

/// The resolved form of one map: its path as written, or a `generate` table of single values.
pub(crate) fn resolved(name: &str, source: &MapSource) -> toml::Value {
    match source {
        MapSource::File(_) => toml::Value::String(name.to_string()),
        MapSource::Generated(s) => {
            let mut g = toml::Table::new();
            g.insert("width".into(), toml::Value::Integer(s.width.into()));
            g.insert("height".into(), toml::Value::Integer(s.height.into()));
            g.insert("landmarks".into(), toml::Value::Integer(s.landmarks.into()));
            g.insert("room".into(), toml::Value::Integer(s.room.into()));
            g.insert("wall_density".into(), toml::Value::Float(s.wall_density));
            g.insert("seed".into(), toml::Value::Integer(s.seed as i64));
            let mut t = toml::Table::new();
            t.insert("generate".into(), toml::Value::Table(g));
            toml::Value::Table(t)
        }
    }
}

/// The maps of one item of `map` (at `key`): a path, or a `generate` table, which may make several.
fn one_item(
    v: &toml::Value,
    key: &str,
    base: &Path,
    unchecked: &mut Vec<Unchecked>,
) -> Result<(Vec<(String, MapSource)>, bool), ConfigError> {
    match v {
        toml::Value::String(s) if s.trim().is_empty() => Err(ConfigError::new(
            key,
            "an empty path: give the map file, e.g. \"maps/paper-fig4.txt\"",
        )),
        toml::Value::String(s) => Ok((vec![(s.clone(), MapSource::File(base.join(s)))], false)),
        toml::Value::Table(t) => {
            let Some(toml::Value::Table(g)) = t.get("generate").filter(|_| t.len() == 1) else {
                return Err(ConfigError::new(
                    key,
                    "a map table must be { generate = { size = ..., landmarks = ... } }",
                ));
            };
            generated(g, &format!("{key}.generate"), unchecked)
        }
        other => Err(ConfigError::new(
            key,
            format!("expected a map file's path or {{ generate = {{ ... }} }}, got {other}"),
        )),
    }
}

/// The maps of a `generate` table at `key`, in the order of the module doc, and whether it has a list.
fn generated(
    g: &toml::Table,
    key: &str,
    unchecked: &mut Vec<Unchecked>,
) -> Result<(Vec<(String, MapSource)>, bool), ConfigError> {
    if let Some(k) = g.keys().find(|k| !GENERATE_KEYS.contains(&k.as_str())) {
        return Err(ConfigError::new(
            format!("{key}.{k}"),
            format!("unknown key; the keys of generate are {}", GENERATE_KEYS.join(", ")),
        ));
    }
    let mut any_list = false;
    let mut ints = |name: &str, default: Option<u64>, max: u64| -> Result<Option<Vec<u64>>, ConfigError> {
        let at = |i: Option<usize>| match i {
            Some(i) => format!("{key}.{name}[{i}]"),
            None => format!("{key}.{name}"),
        };
        let int = |v: &toml::Value, i: Option<usize>| match v {
            toml::Value::Integer(n) if *n >= 0 && (*n as u64) <= max => Ok(*n as u64),
            other => Err(ConfigError::new(
                at(i),
                format!("expected a whole number from 0 to {max}, got {other}"),
            )),
        };
        match g.get(name) {
            None => Ok(default.map(|d| vec![d])),
            Some(toml::Value::Array(items)) => {
                any_list = true;
                if items.is_empty() {
                    return Err(ConfigError::new(at(None), "an empty list: give at least one value"));
                }
                items
                    .iter()
                    .enumerate()
                    .map(|(i, v)| int(v, Some(i)))
                    .collect::<Result<_, _>>()
                    .map(Some)
            }
            Some(v) => Ok(Some(vec![int(v, None)?])),
        }
    };
    let side = u64::from(u32::MAX);
    let sizes = ints("size", None, side)?;
    let widths = ints("width", None, side)?;
    let heights = ints("height", None, side)?;
    let landmarks = ints("landmarks", None, side)?
        .ok_or_else(|| ConfigError::new(format!("{key}.landmarks"), "missing: how many landmarks, e.g. 12"))?;
    let rooms = ints("room", Some(u64::from(DEFAULT_ROOM)), side)?.expect("a default");
    let seeds = ints("seed", Some(0), i64::MAX as u64)?.expect("a default");
    let by_size = sizes.is_some();
    let shapes: Vec<(u64, u64)> = match (sizes, widths, heights) {
        (Some(s), None, None) => s.iter().map(|&n| (n, n)).collect(),
        (None, Some(w), Some(h)) => w.iter().flat_map(|&w| h.iter().map(move |&h| (w, h))).collect(),
        (Some(_), _, _) => {
            return Err(ConfigError::new(
                format!("{key}.size"),
                "give size (a square map) or width and height, not both",
            ));
        }
        _ => {
            return Err(ConfigError::new(
                format!("{key}.size"),
                "missing: give size (a square map's side), or width and height",
            ));
        }
    };
    let densities: Vec<f64> = match g.get("wall_density") {
        None => vec![DEFAULT_WALL_DENSITY],
        Some(v) => {
            let one = |v: &toml::Value, at: String| match v {
                toml::Value::Float(x) => Ok(*x),
                toml::Value::Integer(n) => Ok(*n as f64),
                other => Err(ConfigError::new(
                    at,
                    format!("expected a number in [0, 0.5), got {other}"),
                )),
            };
            match v {
                toml::Value::Array(items) if !items.is_empty() => {
                    any_list = true;
                    items
                        .iter()
                        .enumerate()
                        .map(|(i, v)| one(v, format!("{key}.wall_density[{i}]")))
                        .collect::<Result<_, _>>()?
                }
                v => vec![one(v, format!("{key}.wall_density"))?],
            }
        }
    };
    let count = [shapes.len(), landmarks.len(), rooms.len(), densities.len(), seeds.len()]
        .iter()
        .try_fold(1u64, |n, &k| n.checked_mul(k as u64))
        .filter(|&n| n <= MAX_GENERATED_MAPS);
    if count.is_none() {
        return Err(ConfigError::new(
            key,
            format!("the lists make more than {MAX_GENERATED_MAPS} maps; split the sweep into several"),
        ));
    }
    let mut maps = Vec::new();
    for &(width, height) in &shapes {
        for &l in &landmarks {
            for &room in &rooms {
                for &wall_density in &densities {
                    for &seed in &seeds {
                        let spec = MapSpec {
                            width: width as u32,
                            height: height as u32,
                            landmarks: l as u32,
                            room: room as u32,
                            wall_density,
                            seed,
                        };
                        unchecked.push(Unchecked {
                            key: key.to_string(),
                            spec,
                            by_size,
                        });
                        maps.push((label(&spec), MapSource::Generated(spec)));
                    }
                }
            }
        }
    }
    Ok((maps, any_list))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maps(text: &str) -> Result<(Vec<String>, bool), ConfigError> {
        let v: toml::Table = text.parse().unwrap();
        maps_of(&v["map"], Path::new("")).map(|(m, axis)| (m.into_iter().map(|(n, _)| n).collect(), axis))
    }

    #[test]
    fn a_generate_table_makes_every_combination_seed_fastest() {
        let (names, axis) =
            maps("map = { generate = { size = [16, 20], landmarks = [6, 8], seed = [1, 2] } }").unwrap();
        assert!(axis);
        assert_eq!(
            names,
            [
                "gen-s16-l6-r1",
                "gen-s16-l6-r2",
                "gen-s16-l8-r1",
                "gen-s16-l8-r2",
                "gen-s20-l6-r1",
                "gen-s20-l6-r2",
                "gen-s20-l8-r1",
                "gen-s20-l8-r2"
            ]
        );
        let (names, axis) = maps("map = { generate = { width = 30, height = 20, landmarks = 8 } }").unwrap();
        assert_eq!((names, axis), (vec!["gen-w30-h20-l8-r0".to_string()], false));
        let (names, _) = maps("map = [\"a.txt\", { generate = { size = 16, landmarks = 6, room = 8 } }]").unwrap();
        assert_eq!(names, ["a.txt", "gen-s16-l6-k8-r0"]);
    }

    #[test]
    fn bad_generate_tables_are_refused_by_key() {
        let key = |t: &str| maps(t).unwrap_err().key;
        assert_eq!(key("map = { generate = { size = 16 } }"), "map.generate.landmarks");
        assert_eq!(
            key("map = { generate = { size = 16, landmarks = 6, colour = 1 } }"),
            "map.generate.colour"
        );
        assert_eq!(key("map = { generate = { landmarks = 6 } }"), "map.generate.size");
        assert_eq!(
            key("map = { generate = { size = 16, width = 3, landmarks = 6 } }"),
            "map.generate.size"
        );
        assert_eq!(
            key("map = { generate = { size = [16, -1], landmarks = 6 } }"),
            "map.generate.size[1]"
        );
        assert_eq!(
            key("map = { generate = { size = 3, landmarks = 6 } }"),
            "map.generate.size"
        );
        assert_eq!(
            key("map = { generate = { width = 3, height = 9, landmarks = 6 } }"),
            "map.generate.width"
        );
        assert_eq!(
            key("map = [{ generate = { size = 16, landmarks = 1 } }]"),
            "map[0].generate.landmarks"
        );
        assert_eq!(key("map = { size = 16 }"), "map");
        assert_eq!(
            key("map = { generate = { size = 16, landmarks = 6, wall_density = \"x\" } }"),
            "map.generate.wall_density"
        );
        let e = maps("map = { generate = { size = [16, 16], landmarks = 6 } }").unwrap_err();
        assert!(e.message.contains("both \"gen-s16-l6-r0\""), "{e}");
        let e = maps("map = { generate = { size = 16, landmarks = 6, seed = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20], room = [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24], wall_density = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.2, 0.21, 0.22, 0.23] } }").unwrap_err();
        assert!(e.message.contains("more than 10000 maps"), "{e}");
    }
}
