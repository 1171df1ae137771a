//! Arguments and values a hostile user tried on the last round's additions (Reliability IV), through the
//! real binary: none panics, each is refused with what is wrong and how to fix it, or applied; and no
//! comparison pools what it does not say it pools. Each test is named after the case it pins.

use std::ffi::OsStr;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

use crate::common::{map, refused, rgoal, small_config, sweep};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn config(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("map = {:?}\n{text}", map("four-rooms.txt"))).unwrap();
    path
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = rgoal().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `sweep`, `merge` or `reproduce` with a non-UTF-8 `--out` or `--config` exited 101, "panicked at
/// .../env.rs" (the manifest's command line was read as UTF-8). A non-UTF-8 name is a path like any
/// other: used as the OS gives it, or refused with a message, never a panic.
#[test]
fn a_non_utf8_out_or_config_is_used_or_refused_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let bad = |name: &[u8]| dir.path().join(OsStr::from_bytes(name));
    let out = bad(b"out\xFF");
    let run = rgoal()
        .arg("sweep")
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{err}");
    let manifest = std::fs::read_to_string(out.join("manifest.toml")).unwrap();
    assert!(
        manifest.contains("out\u{FFFD}"),
        "the command line is kept, its bad byte replaced"
    );
    let merged = bad(b"merged\xFF");
    let run = rgoal()
        .arg("merge")
        .arg(&out)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let missing = bad(b"a\xFF.toml");
    let run = rgoal()
        .arg("sweep")
        .arg("--config")
        .arg(&missing)
        .arg("--out")
        .arg(bad(b"o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot read the sweep config"), "{err}");
    let file = dir.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    for args in [
        vec![
            OsStr::new("reproduce"),
            OsStr::new("--quick"),
            OsStr::new("--out"),
            file.as_os_str(),
        ],
        vec![
            OsStr::new("plot"),
            out.as_os_str(),
            OsStr::new("--out"),
            bad(b"f\xFF.png").as_os_str(),
        ],
        vec![
            OsStr::new("compare"),
            out.as_os_str(),
            OsStr::new("--by"),
            OsStr::from_bytes(b"de\xFFpth"),
        ],
    ] {
        let run = rgoal().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            !err.contains("panicked") && run.status.code() != Some(101),
            "{args:?}: {err}"
        );
    }
}

/// A run whose pre-training outlasts it (`steps = 20_000`, `pretrain = [0, 30]`) was accepted, and its
/// metrics said `final = 0, auc = 0`: data for `compare --by pretrain`. It is refused at config time.
#[test]
fn a_run_whose_pre_training_outlasts_it_is_refused_at_config_time() {
    let dir = tempfile::tempdir().unwrap();
    let c = config(
        dir.path(),
        "p.toml",
        "steps = 20_000\nbin = 2_000\nseeds = 2\npretrain = [0, 30]\n",
    );
    let err = refused(
        &["sweep", "--config", s(&c), "--out", s(&dir.path().join("o"))],
        "pretrain[1]: 30000 real steps of pre-training (P = 30 x 1000) leave no main phase in a run of 20000 steps",
    );
    assert!(err.contains("main_steps"), "{err}");
    assert!(!dir.path().join("o").exists(), "refused before anything was written");
    refused(
        &[
            "run",
            "--map",
            &map("four-rooms.txt"),
            "--pretrain",
            "18446744073709551",
            "--steps",
            "100000",
        ],
        "--pretrain: 18446744073709551000 real steps of pre-training",
    );
}

/// `pretrain = 18446744073709551` with `main_steps = 10_000`: P x 1000 + main_steps saturated at
/// u64::MAX, and the message said "use a larger bin". The overflow is refused with the key's bound.
#[test]
fn pre_training_past_64_bits_with_main_steps_is_refused_with_the_keys_bound() {
    let dir = tempfile::tempdir().unwrap();
    let c = config(
        dir.path(),
        "p.toml",
        "main_steps = 10_000\nbin = 2_000\nseeds = 2\npretrain = [0, 18446744073709551]\n",
    );
    refused(
        &["sweep", "--config", s(&c), "--out", s(&dir.path().join("o"))],
        "pretrain[1]: with main_steps = 10000, the run's steps (P x 1000 + main_steps) pass the largest step count \
         (18446744073709551615): P is at most 18446744073709541",
    );
    refused(
        &[
            "run",
            "--map",
            &map("four-rooms.txt"),
            "--pretrain",
            "18446744073709552",
        ],
        "P is at most 18446744073709551",
    );
}

/// `compare A B --by depth` where depth 100 ran only in B, at 30k steps, and A's runs are 20k: the
/// difference and ratio pooled A's 20k-step baseline runs in, while P(improvement) on the same row used
/// the strata. Every number of a row is computed on the strata it shares with the baseline, and the
/// strata left out are said.
#[test]
fn compare_over_directories_whose_strata_differ_computes_each_row_on_the_shared_strata() {
    let dir = tempfile::tempdir().unwrap();
    let a = config(
        dir.path(),
        "a.toml",
        "steps = 20_000\nbin = 2_000\nseeds = 3\ndepth = [0, 4]\n",
    );
    let b = config(
        dir.path(),
        "b.toml",
        "steps = 30_000\nbin = 2_000\nseeds = 3\ndepth = [0, 4, 100]\n",
    );
    let (da, db) = (dir.path().join("a"), dir.path().join("b"));
    sweep(&a, &da, &["--quiet"]);
    sweep(&b, &db, &["--quiet"]);
    let both = json(&["compare", s(&da), s(&db), "--by", "depth", "--json"]);
    let within = json(&[
        "compare",
        s(&da),
        s(&db),
        "--by",
        "depth",
        "--filter",
        "steps=30000",
        "--json",
    ]);
    let row = |v: &serde_json::Value, depth: &str| {
        v["values"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["value"] == depth)
            .unwrap()
            .clone()
    };
    let (pooled, alone) = (row(&both, "100"), row(&within, "100"));
    for statistic in ["difference", "ratio"] {
        assert_eq!(
            pooled[statistic]["estimate"], alone[statistic]["estimate"],
            "{statistic}: the row uses the stratum both have"
        );
    }
    assert_eq!(pooled["p_improvement"], alone["p_improvement"]);
    assert_eq!(pooled["paired_strata"], 1);
    assert_eq!(pooled["unpaired"], serde_json::json!(["steps=20000"]));
    assert_eq!(row(&both, "4")["paired_strata"], 2);
    let out = rgoal()
        .args(["compare", s(&da), s(&db), "--by", "depth"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(
            "note: depth = 100: compared with the baseline within the 1 strata both have; left out, with no \
                       run of the other side beside them: steps=20000"
        ),
        "{text}"
    );
}

/// `--metric mean:A-B` past the end of the main phase was cut to it without a word, and a span with no
/// whole window gave neither the window's size nor the main phase's length.
#[test]
fn a_span_past_the_main_phase_or_with_no_window_is_refused_naming_both_lengths() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    sweep(&small_config(dir.path()), &out, &["--quiet"]);
    refused(
        &["compare", s(&out), "--by", "depth", "--metric", "mean:0-50k"],
        "mean:0-50000: the span ends past the main phase, which is 20000 steps long in run 0 (the shortest here; its \
         windows are 2000 steps)",
    );
    refused(
        &[
            "plot",
            s(&out),
            "--kind",
            "final",
            "--x",
            "depth",
            "--metric",
            "mean:0-21k",
            "--out",
            s(&dir.path().join("f.png")),
        ],
        "end the span at 20000 at most",
    );
    refused(
        &["compare", s(&out), "--by", "depth", "--metric", "mean:19k-19.5k"],
        "no whole main-phase window lies in main-phase steps [19000, 19500) (the windows are 2000 steps, the main \
         phase 20000 steps long)",
    );
    json(&[
        "compare",
        s(&out),
        "--by",
        "depth",
        "--metric",
        "mean:18k-20k",
        "--json",
    ]);
}

/// Four of `plot`'s refusals that said the wrong thing or nothing.
#[test]
fn plot_refusals_name_the_right_key_and_the_right_way_out() {
    let dir = tempfile::tempdir().unwrap();
    // A heat map on a main_steps sweep asked for a filter of steps, which follows pretrain there.
    let c = config(
        dir.path(),
        "m.toml",
        "main_steps = 10_000\nbin = 2_000\nseeds = 2\npretrain = [0, 5]\ndepth = [0, 4]\nthink = [0, 1]\n",
    );
    let ms = dir.path().join("ms");
    sweep(&c, &ms, &["--quiet"]);
    let png = dir.path().join("h.png");
    let err = refused(
        &[
            "plot",
            s(&ms),
            "--kind",
            "heatmap",
            "--x",
            "depth",
            "--y",
            "think",
            "--out",
            s(&png),
        ],
        "the axis pretrain has 2 values here (0, 5)",
    );
    assert!(!err.contains("steps"), "{err}");
    // A heat map of a key against itself was drawn.
    refused(
        &[
            "plot",
            s(&ms),
            "--kind",
            "heatmap",
            "--x",
            "depth",
            "--y",
            "depth",
            "--out",
            s(&png),
        ],
        "--y: is the key of x (depth)",
    );
    // --log-y on curves advised drawing an effect as a ratio.
    let err = refused(&["plot", s(&ms), "--log-y", "--out", s(&png)], "--log-y");
    assert!(
        err.contains("draw the curves on a linear axis") && !err.contains("ratio"),
        "{err}"
    );
    // --data and --out on one file: the figure's file was called an input, and through a link the
    // numbers were written over the figure.
    std::fs::write(dir.path().join("d.csv"), "").unwrap();
    let link = dir.path().join("numbers.csv");
    std::os::unix::fs::symlink(dir.path().join("fig.png"), &link).unwrap();
    refused(
        &[
            "plot",
            s(&ms),
            "--data",
            s(&link),
            "--out",
            s(&dir.path().join("fig.png")),
        ],
        "numbers.csv is also the figure's file (--out)",
    );
    assert!(!dir.path().join("fig.png").exists());
}

/// `coverage --simulated --sizes 3,3` measured a size twice; `--steps 5` with `--simulated` was ignored;
/// `--sizes 100000 --replications 1000000 --resamples 100000` ran for hours without a word.
#[test]
fn coverage_refuses_a_size_twice_an_option_that_does_not_apply_and_work_past_its_bound() {
    refused(
        &["coverage", "--simulated", "--sizes", "3,3"],
        "--sizes: 3 is given twice",
    );
    refused(&["coverage", "--simulated", "--steps", "5"], "cannot be used with");
    let err = refused(
        &[
            "coverage",
            "--simulated",
            "--sizes",
            "100000",
            "--replications",
            "1000000",
            "--resamples",
            "100000",
        ],
        "--replications: ",
    );
    assert!(err.contains("draws, more than the 1e11 one measurement takes"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    sweep(&small_config(dir.path()), &out, &["--quiet"]);
    refused(
        &["coverage", s(&out), "--steps", "20000,20000", "--sizes", "2"],
        "--steps: 20000 is given twice",
    );
}
