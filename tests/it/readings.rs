//! The hand-written readings (`scripts/sweeps/NAME.md`) quote numbers of the full run; the report marks
//! them as the authors'. These tests hold their headline numbers to the committed files, so that a change
//! that moves the results (and regenerates `results/`) fails here until the reading is rewritten: a
//! reading cannot go stale in silence. Each number is recomputed as the reading says it was made.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn reading(name: &str) -> String {
    let text = std::fs::read_to_string(root().join(format!("scripts/sweeps/{name}.md"))).unwrap();
    // The reading as one line: its numbers may be broken across lines.
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The mean of `column` over the runs of `dir` whose `key` is `value`.
fn mean(dir: &str, key: &str, value: &str, column: &str) -> f64 {
    let runs = rgoal::sweep::read_metrics(&root().join("results").join(dir)).unwrap();
    let xs: Vec<f64> = runs
        .iter()
        .filter(|r| r.params.get(key) == Some(value))
        .map(|r| match column {
            "final" => r.metrics.final_,
            "normalized_final" => r.metrics.normalized_final.unwrap(),
            _ => unreachable!("a column of these tests"),
        })
        .collect();
    assert!(!xs.is_empty(), "{dir}: no run with {key} = {value}");
    xs.iter().sum::<f64>() / xs.len() as f64
}

fn compare_json(args: &[&str]) -> serde_json::Value {
    let out = crate::common::rgoal()
        .arg("compare")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_fig5_30m_reading_quotes_its_final_scores() {
    let text = reading("fig5-30m");
    let finals: Vec<String> = ["0", "1", "2", "3", "4", "100"]
        .iter()
        .map(|d| format!("{:.4}", mean("fig5-30m", "depth", d, "final")))
        .collect();
    assert!(
        text.contains(&format!("is {} for S = 0", finals[0])),
        "S = 0 ends at {}",
        finals[0]
    );
    let others = format!(
        "against {}, {}, {}, {} and {} for S = 1, 2, 3, 4 and 100",
        finals[1], finals[2], finals[3], finals[4], finals[5]
    );
    assert!(text.contains(&others), "the reading should say: {others}");
    let shares: Vec<f64> = ["1", "2", "3", "4", "100"]
        .iter()
        .map(|d| mean("fig5-30m", "depth", d, "normalized_final"))
        .collect();
    let (lo, hi) = shares
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let range = format!("({lo:.3}-{hi:.3} of the best)");
    assert!(text.contains(&range), "the reading should say {range}");
}

#[test]
fn the_maze_size_reading_quotes_its_ratio_over_twelve_layouts() {
    let text = reading("maze-size");
    let dir = root().join("results/maze-size");
    let v = compare_json(&[dir.to_str().unwrap(), "--by", "depth", "--metric", "steps_to_half"]);
    let at = |depth: &str| {
        let v = v["values"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["value"] == depth)
            .unwrap();
        let r = &v["ratio"];
        (
            r["estimate"].as_f64().unwrap(),
            r["low"].as_f64().unwrap(),
            r["high"].as_f64().unwrap(),
        )
    };
    let (e, lo, hi) = at("4");
    let s4 = format!("the ratio is {e:.3} [{lo:.3}, {hi:.3}] for S = 4");
    assert!(text.contains(&s4), "the reading should say: {s4}");
    let (s2, s100) = (at("2").0, at("100").0);
    let rest = format!("({s2:.3} for S = 2, {s100:.3} for S = 100;");
    assert!(text.contains(&rest), "the reading should say: {rest}");
}
