//! `rgoal reproduce --quick` end to end, and the paper's orderings that its summaries show with 3 seeds.
//! About 30 s in release; in a debug build it is skipped. Run it with:
//!     cargo test --release --test it reproduce::

use std::collections::BTreeMap;
use std::path::Path;

use rgoal::export::parse_rows;
use rgoal::export::sweep::SummaryRow;
use rgoal::run::Phase;

fn summary(dir: &Path) -> Vec<SummaryRow> {
    parse_rows(&std::fs::read(dir.join("summary.csv")).unwrap(), "summary.csv").unwrap()
}

/// Summary rows by the value of the column `key`.
fn by(dir: &Path, key: &str) -> BTreeMap<u64, Vec<SummaryRow>> {
    let mut out: BTreeMap<u64, Vec<SummaryRow>> = BTreeMap::new();
    for r in summary(dir) {
        out.entry(r.params.get(key).unwrap().parse().unwrap())
            .or_default()
            .push(r);
    }
    out
}

/// Summary rows by the values of the columns `keys`, as written.
fn by_text(dir: &Path, keys: &[&str]) -> BTreeMap<Vec<String>, Vec<SummaryRow>> {
    let mut out: BTreeMap<Vec<String>, Vec<SummaryRow>> = BTreeMap::new();
    for r in summary(dir) {
        out.entry(keys.iter().map(|k| r.params.get(k).unwrap().to_string()).collect())
            .or_default()
            .push(r);
    }
    out
}

/// The mean score over the windows whose end step is in [from, to].
fn mean_between(rows: &[SummaryRow], from: f64, to: f64) -> f64 {
    let w: Vec<f64> = rows
        .iter()
        .filter(|r| r.step as f64 >= from && r.step as f64 <= to)
        .map(|r| r.mean)
        .collect();
    w.iter().sum::<f64>() / w.len() as f64
}

/// Runs `rgoal reproduce --quick --quiet --out OUT` with `extra` flags.
fn quick(out: &Path, extra: &[&str]) -> std::process::ExitStatus {
    std::process::Command::new(env!("CARGO_BIN_EXE_rgoal"))
        .args(["reproduce", "--quick", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .status()
        .unwrap()
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: cargo test --release --test it reproduce::"
)]
fn quick_reproduce_shows_the_orderings_that_hold_at_its_scale() {
    let out = tempfile::tempdir().unwrap();
    assert!(quick(out.path(), &[]).success());
    for png in [
        "fig5.png",
        "fig6.png",
        "fig7.png",
        "stackless.png",
        "think-no-pretrain.png",
        "beta-annealing.png",
        "landmark-use.png",
        "variants-s4.png",
        "variants-s100.png",
        "maze.png",
        "route.png",
    ] {
        let bytes = std::fs::read(out.path().join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000, "{png}");
    }

    // The page of it all, beside the figures: a section per experiment, each with its verdict.
    let page = std::fs::read_to_string(out.path().join("report.html")).unwrap();
    // Every learning-curve experiment of the registry, and the first variant sweep.
    for id in rgoal::experiments::reproduce::experiments().chain(["variants-paper"]) {
        assert!(page.contains(&format!("<section id=\"{id}\">")), "{id}");
    }
    // A quick page does not carry the full run's hand-written reading, whose numbers are not its own.
    assert!(
        !page.contains("The paper: a deeper stack converges faster"),
        "fig5's notes quote the full run"
    );
    assert!(page.contains("<code>--quick</code> run: the authors&#39; reading of the full run"));
    assert!(page.contains("At a glance</h3>") && page.contains(">Verdict</h3>"));
    assert!(!page.contains("Not drawn") && !page.contains("Too many series"));

    // Fig. 5: the last 300,000 steps. Calls help: S = 4 and S = 100 end far above flat Sarsa (S = 0),
    // and a deeper stack beats a shallower one (S = 2 above S = 1).
    let fig5 = by(&out.path().join("fig5"), "depth");
    let last = |s: u64| mean_between(&fig5[&s], 2_700_001.0, 3_000_000.0);
    assert!(last(4) > 2.0 * last(0), "S=4 {} vs S=0 {}", last(4), last(0));
    assert!(last(100) > 2.0 * last(0), "S=100 {} vs S=0 {}", last(100), last(0));
    assert!(last(2) > last(1), "S=2 {} vs S=1 {}", last(2), last(1));

    // Fig. 6: right after pre-training, longer pre-training is ahead: P = 2000 > P = 1000 > P = 0 over
    // the 300,000 steps after the longest pre-training ends.
    let fig6 = by(&out.path().join("fig6"), "pretrain");
    let after = |p: u64| mean_between(&fig6[&p], 2_010_001.0, 2_300_000.0);
    assert!(
        after(2000) > after(1000) && after(1000) > after(0),
        "{} {} {}",
        after(2000),
        after(1000),
        after(0)
    );

    // Fig. 7: the first window of the main phase: more thought episodes solve new pairs sooner, and
    // T = 100 starts near the final score ("almost zero-shot").
    let fig7 = by(&out.path().join("fig7"), "think");
    let first = |t: u64| fig7[&t].iter().find(|r| r.phase == Phase::Main).unwrap().mean;
    assert!(first(100) > first(10) && first(10) > first(1) && first(1) > first(0));
    let end = mean_between(&fig7[&100], 2_700_001.0, 3_000_000.0);
    assert!(
        first(100) > 0.8 * end,
        "T=100 starts at {} of a final {end}",
        first(100)
    );

    // The variants. Stackless with S = 100 learns much more slowly than with a stack (0.048 against
    // 0.067 at 3M steps with 10 seeds).
    let stackless = by_text(&out.path().join("stackless"), &["depth", "stack"]);
    let end = |k: &[&str]| {
        let key: Vec<String> = k.iter().map(|s| s.to_string()).collect();
        mean_between(&stackless[&key], 2_700_001.0, 3_000_000.0)
    };
    assert!(end(&["100", "false"]) < 0.9 * end(&["100", "true"]));

    // Beta annealing: S = 4 with beta rising is ahead of S = 4 at a fixed beta while both learn, and
    // does not reach the final score of S = 0 (0.069 against 0.076 with 10 seeds).
    let annealing = by_text(&out.path().join("beta-annealing"), &["depth", "beta_schedule"]);
    let curve = |d: &str, b: &str| &annealing[&vec![d.to_string(), b.to_string()]];
    let learning = |d, b| mean_between(curve(d, b), 2_000_001.0, 2_800_000.0);
    assert!(learning("4", "linear") > 1.5 * learning("4", "constant"));
    let last_million = |d, b| mean_between(curve(d, b), 5_000_001.0, 6_000_000.0);
    assert!(last_million("4", "linear") < last_million("0", "constant"));
    assert!(last_million("0", "linear") > 0.9 * 0.0797);

    // Landmark use: S = 100 calls more than S = 4, and every landmark row is there.
    let csv = std::fs::read_to_string(out.path().join("landmark-use.csv")).unwrap();
    let mut calls = BTreeMap::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        *calls.entry(f[0].to_string()).or_insert(0.0) += f[3].parse::<f64>().unwrap();
    }
    assert_eq!(csv.lines().count(), 1 + 2 * 300 * 20);
    assert!(calls["100"] > calls["4"], "{calls:?}");

    // The variants: at S = 4 the authors' Q-learning switch ends far below the Q-learning target over
    // the available actions (0.001 against 0.06 with 10 seeds); at S = 100 the two are close.
    let last = |switch: &str, depth: u64| {
        let rows = &by(&out.path().join("variants").join(switch), "depth")[&depth];
        mean_between(rows, 2_700_001.0, 3_000_000.0)
    };
    assert!(last("q-learning", 4) < 0.3 * last("q-learning-available", 4));
    assert!(last("q-learning-available", 4) > 0.5 * last("paper", 4));

    // Run again on the complete directory (as on a fresh clone of results/): it says so, runs nothing,
    // and rewrites no manifest, so that a checkout stays clean.
    let manifests: Vec<(std::path::PathBuf, Vec<u8>)> = ["fig5", "fig7", "variants/q-learning"]
        .iter()
        .map(|d| out.path().join(d).join("manifest.toml"))
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    let again = std::process::Command::new(env!("CARGO_BIN_EXE_rgoal"))
        .args(["reproduce", "--quick", "--json", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(again.status.success());
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(
        said.contains("runs already complete") && said.contains("nothing to run"),
        "{said}"
    );
    // `--json`: one object, each experiment's sweep report in it, every one already complete.
    let json: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    let experiments = json["experiments"].as_array().unwrap();
    assert!(experiments.len() >= 7, "{json}");
    assert!(
        experiments.iter().all(|e| e["sweep"]["already_complete"] == true),
        "{json}"
    );
    assert!(json["report_page"].as_str().unwrap().ends_with("report.html"));
    for key in ["out", "seconds", "threads", "wall_seconds", "efficiency"] {
        assert!(json.get(key).is_some(), "{key} in {json}");
    }
    for (path, before) in manifests {
        assert_eq!(
            std::fs::read(&path).unwrap(),
            before,
            "{} was rewritten",
            path.display()
        );
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: cargo test --release --test it reproduce::"
)]
fn the_studies_run_at_the_quick_scale_and_draw_their_figures() {
    let out = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| quick(out.path(), extra);
    assert!(run(&["--only", "sensitivity,maze-size,fig5-30m"]).success());
    for name in ["sensitivity", "maze-size", "fig5-30m"] {
        let png = std::fs::read(out.path().join(format!("{name}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{name}.png");
        assert!(out.path().join(name).join("metrics.csv").exists(), "{name}");
    }
    // The maze-size study is over generated maps: 2 sides x 3 layouts, named by their labels.
    let metrics = std::fs::read_to_string(out.path().join("maze-size/metrics.csv")).unwrap();
    for label in ["gen-s16-l12-r1", "gen-s16-l12-r3", "gen-s20-l12-r2"] {
        assert!(metrics.contains(&format!(",{label},")), "{label}");
    }
    // The paper's experiments were not run.
    assert!(!out.path().join("fig5").exists());
}

/// The cached softmax weights (issue 14) changed every result at the bit level: the quick figures must
/// still tell the story they told before. `tests/data/before-cached-weights/` holds the `metrics.csv` of
/// each quick sweep as the commit before the change wrote them (`rgoal reproduce --quick` at 8623aa9);
/// `rgoal agree` pairs the runs and finds no metric that moved beyond the seeds' noise.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: cargo test --release --test it reproduce::"
)]
fn the_quick_figures_agree_with_those_before_the_cached_weights() {
    let out = tempfile::tempdir().unwrap();
    assert!(quick(out.path(), &[]).success());
    let before = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/before-cached-weights");
    let sweeps = [
        "fig5",
        "fig6",
        "fig7",
        "stackless",
        "think-no-pretrain",
        "beta-annealing",
        "variants/paper",
        "variants/epsilon-greedy",
        "variants/max-v",
        "variants/q-learning",
        "variants/q-learning-available",
        "variants/stackless",
        "variants/start-anywhere",
    ];
    for sweep in sweeps {
        let agree = std::process::Command::new(env!("CARGO_BIN_EXE_rgoal"))
            .arg("agree")
            .arg(before.join(sweep))
            .arg(out.path().join(sweep))
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&agree.stdout);
        assert!(
            agree.status.success(),
            "{sweep}:\n{text}{}",
            String::from_utf8_lossy(&agree.stderr)
        );
        assert!(text.contains("the sweeps agree"), "{sweep}:\n{text}");
    }
}

/// The baselines' study at the quick scale: a sweep per method, its figures and their numbers, each
/// method's best beta the one whose runs have the highest mean normalized final score, and Dyna's
/// virtual updates per real step its planning.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: cargo test --release --test it reproduce::"
)]
fn the_baselines_study_runs_at_the_quick_scale_and_draws_its_figures() {
    let out = tempfile::tempdir().unwrap();
    assert!(quick(out.path(), &["--only", "baselines"]).success());
    for name in ["baselines.png", "baselines-curves.png"] {
        let png = std::fs::read(out.path().join(name)).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{name}");
        let numbers = out.path().join(name.replace(".png", ".csv"));
        assert!(
            std::fs::read_to_string(numbers).unwrap().lines().count() > 10,
            "{name}'s numbers"
        );
    }
    let dir = out.path().join("baselines");
    let table = |path: &Path| {
        let mut r = csv::Reader::from_path(path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let rows: Vec<Vec<String>> = r
            .records()
            .map(|x| x.unwrap().iter().map(str::to_string).collect())
            .collect();
        (header, rows)
    };
    let col = |header: &[String], name: &str| header.iter().position(|h| h == name).unwrap();
    // RGoal's files are written as before the baselines; a baseline's have their columns.
    let (rgoal, _) = table(&dir.join("rgoal/metrics.csv"));
    assert!(!rgoal.iter().any(|h| h == "method"), "{rgoal:?}");
    let (drawn_header, drawn) = table(&out.path().join("baselines.csv"));
    for method in ["all-goals", "dyna", "options", "maxq", "options-oracle"] {
        let (h, rows) = table(&dir.join(method).join("metrics.csv"));
        assert!(h.iter().any(|k| k == "method"), "{method}: {h:?}");
        let (beta, score) = (col(&h, "beta"), col(&h, "normalized_final"));
        let mean = |b: &str| {
            let xs: Vec<f64> = rows
                .iter()
                .filter(|r| r[beta] == b)
                .map(|r| r[score].parse().unwrap())
                .collect();
            xs.iter().sum::<f64>() / xs.len() as f64
        };
        let best = if mean("2") > mean("1") { "2" } else { "1" };
        let mine: Vec<&Vec<String>> = drawn
            .iter()
            .filter(|r| r[col(&drawn_header, "series")] == method)
            .collect();
        // A ratio per metric (final, steps to half), map (two files, one generated size) and
        // pre-training setting.
        assert_eq!(mine.len(), 12, "{method}");
        for r in mine {
            assert_eq!(r[col(&drawn_header, "beta")], best, "{method}");
            assert_eq!(r[col(&drawn_header, "statistic")], "ratio");
            assert_eq!(r[col(&drawn_header, "baseline")], "rgoal");
        }
    }
    // Dyna: 5 model updates per real step, less the rare draws of the goal's own cell.
    let (h, rows) = table(&dir.join("dyna/status.csv"));
    for r in &rows {
        let per_step = r[col(&h, "virtual_transitions")].parse::<f64>().unwrap()
            / r[col(&h, "steps_taken")].parse::<f64>().unwrap();
        assert!(per_step > 4.5 && per_step <= 5.0, "{per_step}");
    }
    let page = std::fs::read_to_string(out.path().join("report.html")).unwrap();
    assert!(page.contains("RGoal against the baselines"));
}
