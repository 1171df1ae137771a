//! Generated maps as an axis of a sweep: labels, the generator's columns in every CSV, fingerprints and
//! best scores per map, and a resume that finds the same maps.

use std::path::Path;

use crate::common::{rgoal, sweep};

fn config(dir: &Path, map: &str) -> std::path::PathBuf {
    let path = dir.join("gen.toml");
    let text = format!("map = {map}\nsteps = 4_000\nbin = 1_000\nseeds = 2\ndepth = [0, 4]\n");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn generated_maps_are_an_axis_with_labels_columns_fingerprints_and_best_scores() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(
        dir.path(),
        "{ generate = { size = [16, 20], landmarks = 6, seed = [1, 2] } }",
    );
    let out = dir.path().join("out");
    sweep(&cfg, &out, &["--quiet"]);
    let labels = ["gen-s16-l6-r1", "gen-s16-l6-r2", "gen-s20-l6-r1", "gen-s20-l6-r2"];

    // Every CSV has the generator's parameters after the map's label.
    for file in ["runs.csv", "summary.csv", "status.csv", "metrics.csv", "episodes.csv"] {
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        let header = text.lines().next().unwrap();
        assert!(
            header.contains("map,map_width,map_height,map_landmarks,map_room,map_wall_density,map_seed,"),
            "{file}: {header}"
        );
    }
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let rows: Vec<&str> = metrics.lines().skip(1).collect();
    assert_eq!(rows.len(), 4 * 2 * 2);
    assert!(rows[0].starts_with("0,gen-s16-l6-r1,16,16,6,10,0.1,1,"), "{}", rows[0]);
    assert!(
        rows[15].starts_with("15,gen-s20-l6-r2,20,20,6,10,0.1,2,"),
        "{}",
        rows[15]
    );

    // The manifest names each map by its label, with the fingerprint and best score of the map that
    // `rgoal genmap` writes for the same parameters.
    let manifest: toml::Table = std::fs::read_to_string(out.join("manifest.toml"))
        .unwrap()
        .parse()
        .unwrap();
    for (label, (size, seed)) in labels.iter().zip([(16, 1), (16, 2), (20, 1), (20, 2)]) {
        let file = dir.path().join(format!("{label}.txt"));
        rgoal()
            .args(["genmap", "--width", &size.to_string(), "--height", &size.to_string()])
            .args(["--landmarks", "6", "--seed", &seed.to_string(), "--out"])
            .arg(&file)
            .assert()
            .success();
        let maze = rgoal::world::Maze::load(&file).unwrap();
        let env = rgoal::world::Env::new(maze);
        assert_eq!(
            manifest["maps"][*label].as_str().unwrap(),
            format!("{:016x}", env.maze().fingerprint()),
            "{label}"
        );
        assert_eq!(
            manifest["best_possible"][*label].as_float().unwrap(),
            rgoal::world::routes::best_episodes_per_step(&env),
            "{label}"
        );
    }
    // The resolved config writes one generate table per map, which parses back to the same sweep: a
    // resume runs nothing and leaves the files as they are.
    let before = std::fs::read(out.join("journal.jsonl")).unwrap();
    let again = sweep(&cfg, &out, &[]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("already complete"));
    assert_eq!(std::fs::read(out.join("journal.jsonl")).unwrap(), before);

    // Figures can facet and filter by the generator's parameters.
    let png = dir.path().join("facet.png");
    rgoal()
        .arg("plot")
        .arg(&out)
        .args(["--facet", "map_width", "--filter", "map_seed=1", "--out"])
        .arg(&png)
        .assert()
        .success();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    let json = rgoal()
        .arg("compare")
        .arg(&out)
        .args(["--by", "depth", "--json"])
        .output()
        .unwrap();
    assert!(json.status.success(), "{}", String::from_utf8_lossy(&json.stderr));
}

#[test]
fn a_file_map_and_a_generated_one_share_a_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(
        dir.path(),
        &format!(
            "[{:?}, {{ generate = {{ width = 24, height = 16, landmarks = 5 }} }}]",
            crate::common::map("four-rooms.txt")
        ),
    );
    let out = dir.path().join("out");
    sweep(&cfg, &out, &["--quiet"]);
    let status = std::fs::read_to_string(out.join("status.csv")).unwrap();
    let lines: Vec<&str> = status.lines().collect();
    // A map file has no generator parameters: its columns are empty.
    assert!(lines[1].contains("four-rooms.txt,,,,,,,"), "{}", lines[1]);
    assert!(
        lines[5].contains(",gen-w24-h16-l5-r0,24,16,5,10,0.1,0,"),
        "{}",
        lines[5]
    );
}

#[test]
fn a_bad_generate_table_is_refused_by_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config(dir.path(), "{ generate = { size = [16, 20], landmarks = [6, 1000] } }");
    let err = crate::common::refused(
        &[
            "sweep",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ],
        "map.generate.landmarks",
    );
    assert!(err.contains("gen-s16-l1000-r0"), "{err}");
    assert!(!dir.path().join("o").exists());
}
