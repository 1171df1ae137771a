//! The shipped maps, the map format's rules, and every map error of the spec with its line and column.

use std::path::Path;

use rgoal::world::MapErrorKind;
use rgoal::world::mapgen::{MapSpec, generate};
use rgoal::world::{Landmark, Maze, Pos, Tile};

fn parse(text: &str) -> Result<Maze, rgoal::MapError> {
    Maze::parse(text, Path::new("test.txt"))
}

#[test]
fn paper_maze_matches_the_paper() {
    let maze = Maze::load(Path::new("maps/paper-fig4.txt")).unwrap();
    assert_eq!((maze.width(), maze.height()), (25, 19));
    assert_eq!(maze.n_cells(), 329);
    assert_eq!(maze.n_landmarks(), 20);
    assert_eq!(maze.near_pairs(8.0).len(), 60);
    // Landmark 0 is the first 'm' in reading order: line 2, column 4.
    assert_eq!(maze.pos(maze.landmark_cell(Landmark(0))), Pos { row: 1, col: 3 });
}

/// The paper's maze and the authors' second layout are shipped as they were given, and every committed
/// result was run on them: their grids are pinned by fingerprint (the one in `results/*/manifest.toml`),
/// so that a change to either file fails here before it changes a result.
#[test]
fn the_shipped_paper_maps_are_the_ones_the_results_were_run_on() {
    for (name, fingerprint) in [
        ("paper-fig4.txt", 0x8fd0_b3bd_e967_b12d_u64),
        ("rooms-10.txt", 0x0c76_1cc9_1409_1cbe),
    ] {
        let maze = Maze::load(&Path::new("maps").join(name)).unwrap();
        assert_eq!(maze.fingerprint(), fingerprint, "{name}: {:016x}", maze.fingerprint());
    }
}

#[test]
fn every_shipped_map_loads() {
    let expect = [
        ("maps/paper-fig4.txt", 20),
        ("maps/rooms-10.txt", 10),
        ("maps/four-rooms.txt", 8),
        ("maps/large-100.txt", 50),
        ("maps/large-200.txt", 100),
    ];
    for (path, landmarks) in expect {
        let maze = Maze::load(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(maze.n_landmarks(), landmarks, "{path}");
    }
    let large = Maze::load(Path::new("maps/large-100.txt")).unwrap();
    assert!(large.width() >= 100 && large.height() >= 100);
}

#[test]
fn four_rooms_is_suttons_layout() {
    let maze = Maze::load(Path::new("maps/four-rooms.txt")).unwrap();
    assert_eq!((maze.width(), maze.height()), (13, 13));
    // Sutton, Precup and Singh (1999): 104 free cells, four of them doorways.
    assert_eq!(maze.n_cells(), 104);
    for (row, col) in [(3, 6), (6, 2), (7, 9), (10, 6)] {
        assert_eq!(maze.tile(row, col), Tile::Landmark, "doorway {row},{col}");
    }
}

#[test]
fn generated_maps_are_deterministic_and_valid() {
    let spec = MapSpec {
        width: 100,
        height: 100,
        landmarks: 50,
        room: 10,
        wall_density: 0.1,
        seed: 1,
    };
    let a = generate(&spec).unwrap();
    assert_eq!(a, generate(&spec).unwrap());
    assert_ne!(a, generate(&MapSpec { seed: 2, ..spec }).unwrap());
    let maze = parse(&a).unwrap();
    assert_eq!(maze.n_landmarks(), 50);
    // The committed map is what scripts/make-maps.sh generates.
    assert_eq!(std::fs::read_to_string("maps/large-100.txt").unwrap(), a);
}

#[test]
fn windows_line_ends_and_trailing_blank_lines_are_accepted() {
    let unix = parse("#####\n#m.m#\n#####\n").unwrap();
    let dos = parse("#####\r\n#m.m#\r\n#####\r\n\r\n\n").unwrap();
    assert_eq!(unix.fingerprint(), dos.fingerprint());
    assert_eq!(dos.n_cells(), 3);
}

#[test]
fn outside_the_grid_is_wall() {
    // No border: the agent cannot step off the grid.
    let maze = parse("m.m").unwrap();
    assert_eq!(maze.tile(-1, 0), Tile::Wall);
    assert_eq!(maze.tile(0, 3), Tile::Wall);
    assert_eq!(maze.n_cells(), 3);
}

fn error_at(text: &str) -> (usize, usize, MapErrorKind, String) {
    let e = parse(text).unwrap_err();
    let msg = e.to_string();
    (e.line.unwrap(), e.column.unwrap(), e.kind, msg)
}

#[test]
fn unknown_character_is_named_with_line_and_column() {
    let (line, col, kind, msg) = error_at("#####\n#m.x#\n#m..#\n");
    assert_eq!((line, col), (2, 4));
    assert_eq!(kind, MapErrorKind::UnknownChar('x'));
    assert!(msg.starts_with("test.txt:2:4: unknown character 'x'"), "{msg}");
}

#[test]
fn ragged_rows_are_named_with_line_and_column() {
    let (line, col, kind, msg) = error_at("#####\n#m.m#\n####\n");
    assert_eq!((line, col), (3, 5));
    assert_eq!(kind, MapErrorKind::Ragged { expected: 5, found: 4 });
    assert!(msg.contains("test.txt:3:5"), "{msg}");
    let (line, col, _, _) = error_at("#####\n#m.m##\n#####\n");
    assert_eq!((line, col), (2, 6));
}

#[test]
fn a_blank_line_inside_the_map_is_a_ragged_row() {
    let (line, col, kind, _) = error_at("#####\n\n#m.m#\n");
    assert_eq!((line, col), (2, 1));
    assert!(matches!(kind, MapErrorKind::Ragged { found: 0, .. }));
}

#[test]
fn empty_map_is_refused() {
    for text in ["", "\n\n", "\r\n"] {
        let (line, col, kind, msg) = error_at(text);
        assert_eq!((line, col), (1, 1));
        assert_eq!(kind, MapErrorKind::Empty);
        assert!(msg.contains("test.txt:1:1: the map is empty"), "{msg}");
    }
}

#[test]
fn fewer_than_two_landmarks_is_refused() {
    let (line, col, kind, _) = error_at("#####\n#.m.#\n#####\n");
    assert_eq!((line, col), (2, 3));
    assert_eq!(kind, MapErrorKind::TooFewLandmarks(1));
    let (line, col, kind, msg) = error_at("#####\n#...#\n#####\n");
    assert_eq!((line, col), (1, 1));
    assert_eq!(kind, MapErrorKind::TooFewLandmarks(0));
    assert!(msg.contains("at least 2"), "{msg}");
}

#[test]
fn unreachable_landmark_is_named_with_line_and_column() {
    let (line, col, kind, msg) = error_at("#######\n#m.#.m#\n#######\n");
    assert_eq!((line, col), (2, 6));
    assert!(matches!(kind, MapErrorKind::Unreachable { landmark: 1, .. }));
    assert!(
        msg.contains("landmark 1 cannot be reached from landmark 0 (at 2:2)"),
        "{msg}"
    );
    // A diagonal gap is a path: there is no corner-cutting rule.
    assert!(parse("####\n#m##\n##m#\n####\n").is_ok());
}

#[test]
fn binary_and_non_utf8_files_are_refused_with_their_position() {
    let e = Maze::parse_bytes(b"###\n#m\x00m\n", Path::new("bin.txt")).unwrap_err();
    assert_eq!((e.line, e.column, e.kind), (Some(2), Some(3), MapErrorKind::Binary));
    let e = Maze::parse_bytes(b"####\n#m\xffm\n", Path::new("latin.txt")).unwrap_err();
    assert_eq!(
        (e.line, e.column, e.kind.clone()),
        (Some(2), Some(3), MapErrorKind::NotUtf8)
    );
    assert!(e.to_string().starts_with("latin.txt:2:3:"));
}

#[test]
fn missing_file_and_directory_are_refused_by_name() {
    let e = Maze::load(Path::new("maps/no-such-map.txt")).unwrap_err();
    assert!(matches!(e.kind, MapErrorKind::Unreadable(_)));
    assert!(
        e.to_string().starts_with("maps/no-such-map.txt: cannot read the map"),
        "{e}"
    );
    let e = Maze::load(Path::new("maps")).unwrap_err();
    assert_eq!(e.kind, MapErrorKind::IsDirectory);
}
