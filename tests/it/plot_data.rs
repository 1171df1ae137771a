//! `plot --kind effect` and `plot --data`: every number a figure draws, written out as a data frame takes
//! it (each axis its own column, then baseline, metric, statistic, estimate, low, high, n_runs,
//! n_baseline, n_maps, n_seeds, interval, series), and equal to a recomputation from the sweep's own CSV
//! files here.

use std::collections::BTreeMap;
use std::path::Path;

use rgoal::sweep::{read_metrics, read_summary};

/// `rgoal plot SWEEP ARGS --out DIR/fig.svg --data DIR/NAME`: the data file's rows as JSON values.
fn data_of(sweep: &Path, args: &[&str], name: &str) -> Vec<serde_json::Value> {
    let dir = sweep.parent().unwrap();
    let (fig, data) = (dir.join("fig.svg"), dir.join(name));
    let run = crate::common::rgoal()
        .arg("plot")
        .arg(sweep)
        .args(args)
        .arg("--out")
        .arg(&fig)
        .arg("--data")
        .arg(&data)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(fig.exists());
    let bytes = std::fs::read(&data).unwrap();
    if name.ends_with(".json") {
        serde_json::from_slice::<Vec<serde_json::Value>>(&bytes).unwrap()
    } else {
        let mut r = csv::Reader::from_reader(bytes.as_slice());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(&header[header.len() - 12..], TIDY, "the columns after the keys");
        r.records()
            .map(|rec| {
                let rec = rec.unwrap();
                let mut o = serde_json::Map::new();
                for (name, field) in header.iter().zip(rec.iter()) {
                    let numeric = ["estimate", "low", "high", "n_runs", "n_baseline", "n_maps", "n_seeds"];
                    let v = match (numeric.contains(&name.as_str()), field.parse::<f64>()) {
                        (true, Ok(x)) if x.fract() == 0.0 && !["estimate", "low", "high"].contains(&name.as_str()) => {
                            serde_json::Value::from(x as u64)
                        }
                        (true, Ok(x)) => serde_json::Value::from(x),
                        (true, Err(_)) => serde_json::Value::Null,
                        (false, _) => serde_json::Value::String(field.to_string()),
                    };
                    o.insert(name.clone(), v);
                }
                serde_json::Value::Object(o)
            })
            .collect()
    }
}

/// The columns of `plot --data` after the key columns.
const TIDY: [&str; 12] = [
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
    "interval",
    "series",
];

/// The mean final score of the runs with these (key, value) columns, and their count.
fn mean_final(sweep: &Path, at: &[(&str, &str)]) -> (f64, usize) {
    let runs = read_metrics(sweep).unwrap();
    let these: Vec<f64> = runs
        .iter()
        .filter(|r| at.iter().all(|(k, v)| r.params.get(k) == Some(*v)))
        .map(|r| r.metrics.final_)
        .collect();
    (these.iter().sum::<f64>() / these.len() as f64, these.len())
}

#[test]
fn effect_data_is_each_points_difference_and_ratio_of_means_from_metrics_csv() {
    let (_dir, sweep) = crate::common::small_sweep();
    let s = sweep.to_str().unwrap();
    for (effect, file) in [("difference", "d.csv"), ("ratio", "r.json")] {
        let rows = data_of(
            &sweep,
            &["--kind", "effect", "--x", "think", "--by", "depth", "--effect", effect],
            file,
        );
        // depth 2 and depth 100 each against depth 0, at think 0 and 2.
        assert_eq!(rows.len(), 4, "{rows:?}");
        for row in &rows {
            let think = row["think"].as_str().unwrap();
            let depth = row["depth"].as_str().unwrap();
            assert_eq!(
                (&row["baseline"], &row["statistic"], &row["metric"]),
                (&"0".into(), &effect.into(), &"final".into())
            );
            let (mine, n1) = mean_final(&sweep, &[("depth", depth), ("think", think)]);
            let (base, n0) = mean_final(&sweep, &[("depth", "0"), ("think", think)]);
            let want = if effect == "difference" {
                mine - base
            } else {
                mine / base
            };
            let got = row["estimate"].as_f64().unwrap();
            assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-12), "{row}: {want}");
            assert_eq!(
                (
                    row["n_runs"].as_u64().unwrap() as usize,
                    row["n_baseline"].as_u64().unwrap() as usize
                ),
                (n1, n0)
            );
            assert_eq!((row["n_maps"].as_u64(), row["n_seeds"].as_u64()), (Some(1), Some(3)));
            let (lo, hi) = (row["low"].as_f64().unwrap(), row["high"].as_f64().unwrap());
            assert!(lo <= got + 1e-12 && got <= hi + 1e-12, "{row}");
        }
    }
    // Each point is the compare of its runs: the same estimate and interval.
    let rows = data_of(&sweep, &["--kind", "effect", "--x", "think", "--by", "depth"], "e.json");
    let out = crate::common::rgoal()
        .args(["compare", s, "--by", "depth", "--filter", "think=2", "--json"])
        .output()
        .unwrap();
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = rows.iter().find(|r| r["think"] == "2" && r["depth"] == "100").unwrap();
    let ratio = &c["values"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["value"] == "100")
        .unwrap()["ratio"];
    assert_eq!(
        (&row["estimate"], &row["low"], &row["high"]),
        (&ratio["estimate"], &ratio["low"], &ratio["high"])
    );
}

#[test]
fn data_of_every_kind_equals_its_csv_source() {
    let (_dir, sweep) = crate::common::small_sweep();
    // Final scores against depth: a point per (think, depth), the mean of its 3 runs.
    let rows = data_of(&sweep, &["--kind", "final", "--x", "depth"], "f.csv");
    assert_eq!(rows.len(), 6);
    for row in &rows {
        let (think, depth) = (row["think"].as_str().unwrap(), row["depth"].as_str().unwrap());
        let (want, n) = mean_final(&sweep, &[("depth", depth), ("think", think)]);
        assert!((row["estimate"].as_f64().unwrap() - want).abs() < 1e-12, "{row}");
        assert_eq!(
            (&row["n_runs"], &row["statistic"]),
            (&(n as u64).into(), &"mean".into())
        );
    }
    // A heat map's cells: the same means, with no interval.
    let rows = data_of(&sweep, &["--kind", "heatmap", "--x", "depth", "--y", "think"], "h.json");
    assert_eq!(rows.len(), 6);
    for row in &rows {
        let (think, depth) = (row["think"].as_str().unwrap(), row["depth"].as_str().unwrap());
        let (want, _) = mean_final(&sweep, &[("depth", depth), ("think", think)]);
        assert!((row["estimate"].as_f64().unwrap() - want).abs() < 1e-12, "{row}");
        assert_eq!(row["low"], serde_json::Value::Null);
    }
    // Learning curves, faceted: every window of summary.csv, its mean and interval as written.
    let rows = data_of(&sweep, &["--facet", "think"], "c.csv");
    let summary = read_summary(&sweep, None).unwrap();
    assert_eq!(rows.len(), summary.len());
    type Window = (f64, f64, f64, u64);
    let mut by_key: BTreeMap<(String, String, u64), Window> = BTreeMap::new();
    for r in &summary {
        let key = (
            r.params.get("depth").unwrap().to_string(),
            r.params.get("think").unwrap().to_string(),
            r.step,
        );
        by_key.insert(key, (r.mean, r.ci_low, r.ci_high, r.n));
    }
    for row in &rows {
        let (think, depth) = (row["think"].as_str().unwrap(), row["depth"].as_str().unwrap());
        let step: u64 = row["step"].as_str().unwrap().parse().unwrap();
        let (m, lo, hi, n) = by_key[&(depth.to_string(), think.to_string(), step)];
        assert_eq!(
            (row["estimate"].as_f64(), row["low"].as_f64(), row["high"].as_f64()),
            (Some(m), Some(lo), Some(hi))
        );
        assert_eq!(
            (&row["n_runs"], &row["metric"]),
            (&n.into(), &"episodes_per_step".into())
        );
    }
}

#[test]
fn plot_refuses_an_effect_or_data_file_it_cannot_make() {
    let (dir, sweep) = crate::common::small_sweep();
    let s = sweep.to_str().unwrap();
    let refused = crate::common::refused;
    refused(
        &["plot", s, "--kind", "effect", "--x", "think"],
        "--by: kind effect needs",
    );
    refused(
        &["plot", s, "--kind", "effect", "--x", "think", "--by", "think"],
        "--x: is the key",
    );
    refused(
        &[
            "plot",
            s,
            "--kind",
            "effect",
            "--x",
            "think",
            "--by",
            "depth",
            "--baseline",
            "7",
        ],
        "--baseline",
    );
    refused(
        &[
            "plot",
            s,
            "--kind",
            "effect",
            "--x",
            "think",
            "--by",
            "depth",
            "--effect",
            "difference",
            "--log-y",
        ],
        "--log-y",
    );
    refused(
        &[
            "plot", s, "--kind", "heatmap", "--x", "depth", "--y", "think", "--log-x",
        ],
        "--log-x: a heat map",
    );
    // Learning curves take a log x axis (the windows' steps are positive).
    let log = dir.path().join("log.svg");
    let run = crate::common::rgoal()
        .args(["plot", s, "--log-x", "--out"])
        .arg(&log)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let txt = dir.path().join("d.txt");
    refused(&["plot", s, "--data", txt.to_str().unwrap()], "--data");
    assert!(
        !txt.exists() && !sweep.join("curves.png").exists(),
        "nothing written on refusal"
    );
}

/// Past the 32 styles that stay distinct, a figure is refused with what to do; a legend template that
/// leaves out a varying key gives repeated labels, which are numbered and the figure says so.
#[test]
fn too_many_series_are_refused_and_repeated_labels_told_apart_by_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("many.toml");
    let depths: Vec<String> = (0..33).map(|d| d.to_string()).collect();
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 2_000\nbin = 1_000\nseeds = 1\ndepth = [{}]\n",
            crate::common::map("four-rooms.txt"),
            depths.join(", ")
        ),
    )
    .unwrap();
    let out = dir.path().join("many");
    crate::common::sweep(&config, &out, &["--quiet"]);
    let o = out.to_str().unwrap();
    crate::common::refused(
        &["plot", o],
        "--filter: the figure would draw 33 series, more than the 32",
    );
    let svg = dir.path().join("two.svg");
    let run = crate::common::rgoal()
        .args(["plot", o, "--filter", "depth=1", "--legend", "calls", "--out"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(run.status.success());
    // One series: nothing repeated.
    assert!(!std::fs::read_to_string(&svg).unwrap().contains("numbered"));
    let small = tempfile::tempdir().unwrap();
    let config = crate::common::small_config(small.path());
    let sweep = small.path().join("s");
    crate::common::sweep(&config, &sweep, &["--quiet"]);
    let run = crate::common::rgoal()
        .arg("plot")
        .arg(&sweep)
        .args(["--filter", "think=0", "--legend", "calls", "--out"])
        .arg(&svg)
        .output()
        .unwrap();
    assert!(run.status.success());
    // A template that leaves out the key the lines differ by: each label gets it, rather than a number.
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        ["calls, depth=0", "calls, depth=2", "calls, depth=100"]
            .iter()
            .all(|l| text.contains(l))
            && !text.contains("calls (2)")
            && !text.contains("numbered"),
        "{text}"
    );
}

/// `plot --interval METHOD` draws the bands the sweep would have written with that method: recomputed
/// from runs.csv, equal to the summary.csv of the same sweep run with `interval = METHOD`.
#[test]
fn another_interval_is_recomputed_from_runs_csv_as_the_sweep_would_write_it() {
    let (dir, sweep) = crate::common::small_sweep();
    let config = dir.path().join("sweep.toml");
    let other = dir.path().join("percentile.toml");
    let text = std::fs::read_to_string(&config).unwrap() + "interval = \"percentile-bootstrap\"\n";
    std::fs::write(&other, text).unwrap();
    let percentile = dir.path().join("percentile");
    crate::common::sweep(&other, &percentile, &["--quiet"]);
    let rows = data_of(&sweep, &["--interval", "percentile-bootstrap"], "p.csv");
    let summary = read_summary(&percentile, None).unwrap();
    assert_eq!(rows.len(), summary.len());
    for (row, s) in rows.iter().zip(&summary) {
        assert_eq!(row["step"], s.step.to_string());
        assert_eq!(
            (row["estimate"].as_f64(), row["low"].as_f64(), row["high"].as_f64()),
            (Some(s.mean), Some(s.ci_low), Some(s.ci_high))
        );
    }
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).unwrap();
    assert!(
        svg.contains("percentile bootstrap") || svg.contains("percentile-bootstrap"),
        "the method is named"
    );
    crate::common::refused(
        &[
            "plot",
            sweep.to_str().unwrap(),
            "--kind",
            "heatmap",
            "--x",
            "depth",
            "--y",
            "think",
            "--interval",
            "student-t",
        ],
        "--interval",
    );
    crate::common::refused(&["plot", sweep.to_str().unwrap(), "--interval", "wide"], "--interval");
}

/// Two directories of one study (think = 0 and think = 2, run apart) are drawn as one: the same numbers,
/// labelled by the key that differs between them, as one sweep holding both; --out is needed, and a
/// directory whose points are also in another is refused.
#[test]
fn several_directories_of_one_study_plot_as_one_sweep() {
    let (dir, whole) = crate::common::small_sweep();
    let config = std::fs::read_to_string(dir.path().join("sweep.toml")).unwrap();
    let mut parts = Vec::new();
    for think in ["0", "2"] {
        let cfg = dir.path().join(format!("think{think}.toml"));
        std::fs::write(&cfg, config.replace("think = [0, 2]", &format!("think = {think}"))).unwrap();
        let out = dir.path().join(format!("think{think}"));
        crate::common::sweep(&cfg, &out, &["--quiet"]);
        parts.push(out);
    }
    let joined = |args: &[&str], name: &str| -> Vec<serde_json::Value> {
        let data = dir.path().join(name);
        let run = crate::common::rgoal()
            .arg("plot")
            .args(&parts)
            .args(args)
            .arg("--out")
            .arg(dir.path().join("joined.svg"))
            .arg("--data")
            .arg(&data)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        serde_json::from_slice(&std::fs::read(&data).unwrap()).unwrap()
    };
    let sorted = |mut v: Vec<serde_json::Value>| {
        v.sort_by_key(|r| r.to_string());
        v
    };
    for (args, name) in [(vec!["--kind", "final", "--x", "depth"], "f.json"), (vec![], "c.json")] {
        let one = data_of(&whole, &args, name);
        assert_eq!(sorted(joined(&args, name)), sorted(one), "{args:?}");
    }
    let p: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    crate::common::refused(&["plot", p[0], p[1]], "--out: a figure of several directories");
    let twice = dir.path().join("twice.svg");
    crate::common::refused(
        &["plot", p[0], whole.to_str().unwrap(), "--out", twice.to_str().unwrap()],
        "also in an earlier directory",
    );
}
