//! Analysis III through the binary: interactions (`compare --within A,B`, `--contrast K`), numbers a data
//! frame takes (`compare --csv`, the rows of `--json`), and figures that say what ran (a categorical
//! axis, every `{key}` of a legend filled, a figure the data cannot give refused).

use std::path::{Path, PathBuf};

use crate::common::{map, refused, rgoal, sweep};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = rgoal().args(args).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A sweep of 2 policies x 2 depths x 2 thinks, 3 seeds, on the four-rooms map.
fn study(dir: &Path) -> PathBuf {
    let config = dir.join("study.toml");
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 20_000\nbin = 2_000\nseeds = 3\ndepth = [0, 4]\nthink = [0, 2]\npolicy = [\"softmax\", \"epsilon-greedy\"]\n",
            map("four-rooms.txt")
        ),
    )
    .unwrap();
    let out = dir.join("study");
    sweep(&config, &out, &["--quiet"]);
    out
}

/// The effect of policy at depth 4 minus its effect at depth 0, in each stratum of think, is the
/// difference of the two `compare --filter depth=D` effects (to rounding: the runs are summed in another
/// order), and the ratio of ratios is theirs; the intervals hold the estimates.
#[test]
fn a_contrast_is_the_difference_of_two_filtered_effects() {
    let dir = tempfile::tempdir().unwrap();
    let d = study(dir.path());
    let c = json(&[
        "compare",
        s(&d),
        "--by",
        "policy",
        "--within",
        "think",
        "--contrast",
        "depth",
    ]);
    let contrasts = c["contrasts"].as_array().unwrap();
    assert_eq!(contrasts.len(), 2, "one per value of think: {c}");
    for k in contrasts {
        let think = k["within"][0][1].as_str().unwrap();
        let effect = |depth: &str| {
            let v = json(&[
                "compare",
                s(&d),
                "--by",
                "policy",
                "--filter",
                &format!("think={think}"),
                "--filter",
                &format!("depth={depth}"),
            ]);
            let row = v["values"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["value"] == "epsilon-greedy")
                .unwrap()
                .clone();
            (
                row["difference"]["estimate"].as_f64().unwrap(),
                row["ratio"]["estimate"].as_f64().unwrap(),
            )
        };
        let ((d4, r4), (d0, r0)) = (effect("4"), effect("0"));
        let dd = &k["difference_of_differences"];
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-9);
        assert!(close(dd["estimate"].as_f64().unwrap(), d4 - d0), "{k}");
        assert!(
            close(k["ratio_of_ratios"]["estimate"].as_f64().unwrap(), r4 / r0),
            "{k}"
        );
        let (lo, hi, e) = (dd["low"].as_f64().unwrap(), dd["high"].as_f64().unwrap(), d4 - d0);
        assert!(lo <= e && e <= hi, "{k}");
        assert_eq!((&k["level"], &k["level_baseline"]), (&"4".into(), &"0".into()));
    }
    refused(
        &["compare", s(&d), "--by", "policy", "--contrast", "policy"],
        "--contrast: policy is the key compared",
    );
}

/// `--within think,depth` is one comparison per combination, each that of `--filter` both.
#[test]
fn within_several_keys_is_a_comparison_per_combination() {
    let dir = tempfile::tempdir().unwrap();
    let d = study(dir.path());
    let v = json(&["compare", s(&d), "--by", "policy", "--within", "think,depth"]);
    let groups = v["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 4);
    assert_eq!(groups[1]["value"], "think = 0, depth = 4");
    let one = json(&[
        "compare",
        s(&d),
        "--by",
        "policy",
        "--filter",
        "think=0",
        "--filter",
        "depth=4",
    ]);
    assert_eq!(groups[1]["comparison"]["values"], one["values"]);
    refused(
        &["compare", s(&d), "--by", "policy", "--within", "think,think"],
        "--within: think is given twice",
    );
}

/// `compare --csv FILE` (and the rows of `--json`): a row per (stratum, value, statistic), each axis its
/// own column, then the tidy columns, and every number that of metrics.csv recomputed here.
#[test]
fn compare_csv_has_a_row_per_stratum_value_and_statistic_equal_to_metrics_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = study(dir.path());
    let csv = dir.path().join("c.csv");
    let run = rgoal()
        .args([
            "compare",
            s(&d),
            "--by",
            "policy",
            "--within",
            "think",
            "--csv",
            s(&csv),
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "think",
            "policy",
            "baseline",
            "metric",
            "statistic",
            "estimate",
            "low",
            "high",
            "n_runs",
            "n_baseline",
            "n_maps",
            "n_seeds",
            "interval"
        ]
    );
    let metrics = rgoal::sweep::read_metrics(&d).unwrap();
    let mut means = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        let (think, policy, statistic) = (&rec[0], &rec[1], &rec[4]);
        assert_eq!((&rec[2], &rec[3]), ("softmax", "final"));
        if statistic != "mean" {
            continue;
        }
        let runs: Vec<f64> = metrics
            .iter()
            .filter(|m| m.params.get("think") == Some(think) && m.params.get("policy") == Some(policy))
            .map(|m| m.metrics.final_)
            .collect();
        let want = runs.iter().sum::<f64>() / runs.len() as f64;
        assert!((rec[5].parse::<f64>().unwrap() - want).abs() < 1e-12, "{rec:?}");
        assert_eq!(rec[8].parse::<usize>().unwrap(), runs.len());
        means += 1;
    }
    assert_eq!(means, 4);
    let v = json(&["compare", s(&d), "--by", "policy"]);
    let rows = v["rows"].as_array().unwrap();
    let diff = rows.iter().find(|r| r["statistic"] == "difference").unwrap();
    assert_eq!(diff["estimate"], v["values"][1]["difference"]["estimate"]);
    assert_eq!((&diff["n_runs"], &diff["n_baseline"]), (&12.into(), &12.into()));
}

/// Depth 0, 1, 4, 100 on a linear axis merged "0" and "1" and drew a line from 4 to 100 through values
/// that never ran: the axis is categorical there, each value a tick at its own evenly spaced place.
#[test]
fn an_unevenly_spaced_axis_is_categorical_with_a_tick_at_each_value() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("d.toml");
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 10_000\nbin = 2_000\nseeds = 2\ndepth = [0, 1, 4, 100]\n",
            map("four-rooms.txt")
        ),
    )
    .unwrap();
    let d = dir.path().join("d");
    sweep(&config, &d, &["--quiet"]);
    let svg = dir.path().join("f.svg");
    let plot = |extra: &[&str]| {
        let run = rgoal()
            .args(["plot", s(&d), "--kind", "final", "--x", "depth", "--out", s(&svg)])
            .args(extra)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        std::fs::read_to_string(&svg).unwrap()
    };
    // The tick labels' x positions: evenly spaced, in the values' order.
    let tick_xs = |text: &str| -> Vec<f64> {
        let doc = roxmltree::Document::parse(text).unwrap();
        let mut xs = Vec::new();
        for v in ["0", "1", "4", "100"] {
            let node = doc
                .descendants()
                .filter(|n| n.tag_name().name() == "text" && n.text().map(str::trim) == Some(v))
                .min_by(|a, b| {
                    let y = |n: &roxmltree::Node| n.attribute("y").and_then(|y| y.parse::<f64>().ok()).unwrap_or(0.0);
                    y(b).total_cmp(&y(a))
                })
                .unwrap_or_else(|| panic!("no tick {v}"));
            xs.push(node.attribute("x").unwrap().parse::<f64>().unwrap());
        }
        xs
    };
    let xs = tick_xs(&plot(&[]));
    let gaps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(
        gaps.iter().all(|g| (g - gaps[0]).abs() < 2.0 && *g > 50.0),
        "ticks at {xs:?}"
    );
    // A linear axis, asked for, puts 100 far from 4.
    let xs = tick_xs(&plot(&["--x-scale", "linear"]));
    assert!(xs[3] - xs[2] > 10.0 * (xs[1] - xs[0]), "linear ticks at {xs:?}");
}

/// The config's legend "S = {depth}" was left unfilled in effect figures ("S = {depth} (2)"), and
/// `--kind final` ignored `--legend`: every `{key}` is filled in every kind where the key is one value
/// along a series, and the figure says so where it is not.
#[test]
fn every_key_of_a_legend_template_is_filled_in_every_kind() {
    let dir = tempfile::tempdir().unwrap();
    let d = study(dir.path());
    let data = dir.path().join("d.json");
    for args in [
        vec!["--kind", "final", "--x", "think", "--legend", "S = {depth}, {policy}"],
        vec![
            "--kind",
            "effect",
            "--x",
            "think",
            "--by",
            "policy",
            "--legend",
            "S = {depth}: {policy} vs softmax",
        ],
        vec!["--legend", "S = {depth}, T = {think}, {policy}"],
    ] {
        let run = rgoal()
            .args(["plot", s(&d), "--out", s(&dir.path().join("f.svg")), "--data", s(&data)])
            .args(&args)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let rows: Vec<serde_json::Value> = serde_json::from_slice(&std::fs::read(&data).unwrap()).unwrap();
        for r in &rows {
            let series = r["series"].as_str().unwrap();
            assert!(
                !series.contains('{') && series.starts_with("S = "),
                "{args:?}: {series}"
            );
        }
        let svg = std::fs::read_to_string(dir.path().join("f.svg")).unwrap();
        assert!(!svg.contains("{depth}") && !svg.contains("{policy}"), "{args:?}");
    }
    // A key that is x, not one value along a series: default labels, and the note says why.
    let run = rgoal()
        .args([
            "plot",
            s(&d),
            "--kind",
            "final",
            "--x",
            "depth",
            "--legend",
            "S = {depth}",
            "--out",
        ])
        .arg(dir.path().join("g.svg"))
        .output()
        .unwrap();
    assert!(run.status.success());
    let svg = std::fs::read_to_string(dir.path().join("g.svg")).unwrap();
    assert!(svg.contains("is not one value along a series: default labels") && !svg.contains("S = {depth}"));
}

/// `plot --kind effect --by map_width` over generated maps (map_height follows the width) drew an empty
/// figure and exited 0: lines no longer split by a column that follows `by`, and a figure no point of
/// which has both arms is refused with what to do.
#[test]
fn an_effect_figure_the_data_cannot_give_is_refused_never_drawn_empty() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("g.toml");
    std::fs::write(
        &config,
        "map = { generate = { size = [12, 16], landmarks = 5, seed = [1, 2, 3] } }\nsteps = 8_000\nbin = 2_000\n\
         seeds = 2\ndepth = [0, 4]\n",
    )
    .unwrap();
    let d = dir.path().join("g");
    sweep(&config, &d, &["--quiet"]);
    let svg = dir.path().join("e.svg");
    let run = rgoal()
        .args([
            "plot",
            s(&d),
            "--kind",
            "effect",
            "--x",
            "depth",
            "--by",
            "map_width",
            "--out",
            s(&svg),
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "by map_width against depth draws: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    // Two sweeps of one study in which depth 0 ran only at think 0 and depth 4 only at think 2: no point
    // of an effect of depth against think has both arms.
    let (a, b) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    let base = format!(
        "map = {:?}\nsteps = 8_000\nbin = 2_000\nseeds = 2\n",
        map("four-rooms.txt")
    );
    std::fs::write(&a, format!("{base}depth = 0\nthink = 0\n")).unwrap();
    std::fs::write(&b, format!("{base}depth = 4\nthink = 2\n")).unwrap();
    let (da, db) = (dir.path().join("da"), dir.path().join("db"));
    sweep(&a, &da, &["--quiet"]);
    sweep(&b, &db, &["--quiet"]);
    let err = refused(
        &[
            "plot",
            s(&da),
            s(&db),
            "--kind",
            "effect",
            "--x",
            "think",
            "--by",
            "depth",
            "--out",
            s(&svg),
        ],
        "no point has runs of both a value of depth and its baseline 0",
    );
    assert!(err.contains("filter"), "{err}");
}
