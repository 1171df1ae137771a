//! The map parser and the config parser fed arbitrary bytes and strings: each returns a value or an
//! error, never panics, and what it accepts is valid.

use std::path::Path;

use proptest::prelude::*;
use rgoal::sweep::SweepSpec;
use rgoal::world::Maze;

/// Rectangular grids of map characters (so that the parser gets past its row checks into landmarks
/// and reachability), now and then with one byte replaced by anything.
fn maplike() -> impl Strategy<Value = Vec<u8>> {
    let tile = prop_oneof![6 => Just(b'.'), 4 => Just(b'#'), 1 => Just(b'm')];
    (1usize..14, 1usize..10)
        .prop_flat_map(move |(w, h)| {
            (
                prop::collection::vec(tile.clone(), w * h),
                Just(w),
                prop::option::weighted(0.3, (any::<prop::sample::Index>(), any::<u8>())),
                any::<bool>(),
            )
        })
        .prop_map(|(cells, w, mutation, crlf)| {
            let mut bytes = Vec::new();
            for row in cells.chunks(w) {
                bytes.extend_from_slice(row);
                bytes.extend_from_slice(if crlf { b"\r\n" } else { b"\n" });
            }
            if let Some((at, b)) = mutation {
                let i = at.index(bytes.len());
                bytes[i] = b;
            }
            bytes
        })
}

/// A config of `key = value` lines drawn from the real keys (and a misspelt one) and from TOML values of
/// every type and range, valid or not.
fn configlike() -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec![
        "map",
        "seeds",
        "base_seed",
        "bootstrap",
        "steps",
        "bin",
        "depth",
        "think",
        "pretrain",
        "alpha",
        "beta",
        "call_cost",
        "init_value",
        "init_noise",
        "near_distance",
        "max_episode_steps",
        "max_episode_virtual",
        "alpah",
    ]);
    let scalar = prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        (0i64..5000).prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-2.0f64..2.0).prop_map(|v| format!("{v:?}")),
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "true",
            "\"x\"",
            "\"maps/four-rooms.txt\"",
            "{}"
        ])
        .prop_map(str::to_string),
    ];
    let value = prop_oneof![
        3 => scalar.clone(),
        1 => prop::collection::vec(scalar, 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
    ];
    let line = prop_oneof![
        8 => (key, value).prop_map(|(k, v)| format!("{k} = {v}")),
        1 => Just("[plot]".to_string()),
        1 => Just("title = \"t\"".to_string()),
    ];
    prop::collection::vec(line, 0..8).prop_map(|lines| format!("map = \"m.txt\"\n{}\n", lines.join("\n")))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn the_map_parser_never_panics_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = Maze::parse_bytes(&bytes, Path::new("fuzz.txt"));
    }

    #[test]
    fn the_map_parser_never_panics_on_maplike_bytes_and_what_it_accepts_is_valid(bytes in maplike()) {
        match Maze::parse_bytes(&bytes, Path::new("fuzz.txt")) {
            Ok(maze) => {
                prop_assert!(maze.n_landmarks() >= 2);
                // Every landmark reaches every other, as the spec demands of an accepted map.
                let reach = maze.reachable_from(maze.landmark_cell(rgoal::world::Landmark(0)));
                for l in maze.landmarks() {
                    prop_assert!(reach[maze.landmark_cell(l).index()]);
                }
                // Its text form parses back to the same map.
                let again = Maze::parse(&maze.to_text(), Path::new("again.txt")).unwrap();
                prop_assert_eq!(again.fingerprint(), maze.fingerprint());
            }
            Err(e) => {
                // An error always names the file and, when it has a place, a 1-based line and column.
                let text = e.to_string();
                prop_assert!(text.starts_with("fuzz.txt"), "{}", text);
                prop_assert!(e.line.is_none_or(|l| l >= 1));
                prop_assert!(e.column.is_none_or(|c| c >= 1));
            }
        }
    }

    #[test]
    fn the_config_parser_never_panics_on_arbitrary_strings(text in "\\PC{0,200}") {
        let _ = SweepSpec::parse(&text, Path::new("."));
    }

    #[test]
    fn the_config_parser_never_panics_on_configlike_text_and_what_it_accepts_is_valid(text in configlike()) {
        match SweepSpec::parse(&text, Path::new(".")) {
            Ok(spec) => {
                prop_assert!(spec.seeds >= 1);
                prop_assert!(spec.n_runs() >= 1);
                for point in spec.points() {
                    prop_assert!(point.config.validate().is_ok(), "{:?}", point.config);
                }
            }
            Err(e) => prop_assert!(!e.key.is_empty() && !e.message.is_empty(), "{:?}", e),
        }
    }
}

/// The generators reach the parsers' acceptance paths, not only their first refusals.
#[test]
fn the_generators_produce_both_accepted_and_refused_inputs() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut maps_ok, mut configs_ok) = (0, 0);
    for _ in 0..500 {
        let bytes = maplike().new_tree(&mut runner).unwrap().current();
        maps_ok += Maze::parse_bytes(&bytes, Path::new("m.txt")).is_ok() as u32;
        let text = configlike().new_tree(&mut runner).unwrap().current();
        configs_ok += SweepSpec::parse(&text, Path::new(".")).is_ok() as u32;
    }
    assert!((25..475).contains(&maps_ok), "{maps_ok} of 500 maps accepted");
    assert!((25..475).contains(&configs_ok), "{configs_ok} of 500 configs accepted");
}
