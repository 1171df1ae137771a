//! Where a sweep's map comes from: a map file, or the seeded generator of [`super::mapgen`]. A
//! generated map is named by a short label made of its parameters (`gen-s24-l12-r1`), so that the same
//! parameters always name, and build, the same map.

use std::path::{Path, PathBuf};

use super::map_error::{MapError, MapErrorKind};
use super::mapgen::{MapSpec, generate};
use super::maze::Maze;

/// The room side and wall density the generator uses unless told otherwise (those of `rgoal genmap`).
pub(crate) const DEFAULT_ROOM: u32 = 10;
pub(crate) const DEFAULT_WALL_DENSITY: f64 = 0.1;

/// The names of a generated map's parameters, in the order of [`MapSource::columns`].
pub(crate) const GENERATED_COLUMNS: [&str; 6] = [
    "map_width",
    "map_height",
    "map_landmarks",
    "map_room",
    "map_wall_density",
    "map_seed",
];

/// Where a map comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum MapSource {
    /// A map file, by its path.
    File(PathBuf),
    /// A map made by the generator.
    Generated(MapSpec),
}

impl MapSource {
    /// The map. The error names the file, or the generated map's label.
    pub fn load(&self) -> Result<Maze, MapError> {
        match self {
            MapSource::File(path) => Maze::load(path),
            MapSource::Generated(spec) => {
                let label = PathBuf::from(label(spec));
                let text = generate(spec).map_err(|e| MapError {
                    file: label.clone(),
                    line: None,
                    column: None,
                    kind: MapErrorKind::Generator(format!("{}: {}", e.key, e.message)),
                })?;
                Maze::parse(&text, &label)
            }
        }
    }

    /// The values of `GENERATED_COLUMNS` for this map: a generated map's parameters, or empty values
    /// for a map file.
    pub fn columns(&self) -> [String; 6] {
        match self {
            MapSource::File(_) => Default::default(),
            MapSource::Generated(s) => [
                s.width.to_string(),
                s.height.to_string(),
                s.landmarks.to_string(),
                s.room.to_string(),
                s.wall_density.to_string(),
                s.seed.to_string(),
            ],
        }
    }
}

/// The short name of a generated map: `gen-s24-l12-r1` for a square map of side 24 with 12 landmarks
/// and seed 1, `gen-w30-h20-l12-r1` for a rectangle; a room side or wall density other than the
/// defaults is added as `-k8` or `-d0.2` before the seed.
pub(crate) fn label(spec: &MapSpec) -> String {
    let mut s = if spec.width == spec.height {
        format!("gen-s{}", spec.width)
    } else {
        format!("gen-w{}-h{}", spec.width, spec.height)
    };
    s += &format!("-l{}", spec.landmarks);
    if spec.room != DEFAULT_ROOM {
        s += &format!("-k{}", spec.room);
    }
    if spec.wall_density != DEFAULT_WALL_DENSITY {
        s += &format!("-d{}", spec.wall_density);
    }
    s + &format!("-r{}", spec.seed)
}

/// The short name of a map for a legend: a file's stem (`paper-fig4`), or the generated map's label.
pub(crate) fn short_name(written: &str) -> &str {
    if written.starts_with("gen-") {
        return written;
    }
    Path::new(written)
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(width: u32, height: u32, landmarks: u32, seed: u64) -> MapSpec {
        MapSpec {
            width,
            height,
            landmarks,
            room: DEFAULT_ROOM,
            wall_density: DEFAULT_WALL_DENSITY,
            seed,
        }
    }

    #[test]
    fn labels_name_every_parameter_that_differs() {
        assert_eq!(label(&spec(24, 24, 12, 1)), "gen-s24-l12-r1");
        assert_eq!(label(&spec(30, 20, 8, 0)), "gen-w30-h20-l8-r0");
        let odd = MapSpec {
            room: 8,
            wall_density: 0.2,
            ..spec(24, 24, 12, 3)
        };
        assert_eq!(label(&odd), "gen-s24-l12-k8-d0.2-r3");
        assert_eq!(short_name("maps/paper-fig4.txt"), "paper-fig4");
        assert_eq!(short_name("gen-s24-l12-r1"), "gen-s24-l12-r1");
    }

    #[test]
    fn a_generated_map_loads_as_the_generator_writes_it() {
        let s = spec(24, 24, 12, 1);
        let maze = MapSource::Generated(s).load().unwrap();
        assert_eq!(maze.n_landmarks(), 12);
        assert_eq!(maze.to_text(), generate(&s).unwrap());
        let bad = MapSource::Generated(spec(24, 24, 1, 1)).load().unwrap_err().to_string();
        assert!(bad.starts_with("gen-s24-l1-r1: "), "{bad}");
        assert!(bad.contains("landmarks"), "{bad}");
    }
}
