//! `format = "parquet"`: a sweep's per-window rows in `runs.parquet` instead of `runs.csv`. With the
//! `parquet` feature (the default): the file holds
//! the rows of the CSV twin, its bytes are the same across threads, interruptions, shards and merges,
//! rgoal's own readers read it, and pyarrow, polars and DuckDB read it with its types (where Python has
//! them; the test says SKIPPED otherwise). Without it (`cargo test --no-default-features --test it parquet`,
//! in `.ci/run`): the config is refused before any run.

use std::path::{Path, PathBuf};

/// The small sweep of `common::small_config` (6 points x 3 seeds), in `format`.
fn config(dir: &Path, name: &str, format: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!("{}format = \"{format}\"\n", crate::common::small_config_text());
    std::fs::write(&path, text).unwrap();
    path
}

#[cfg(not(feature = "parquet"))]
#[test]
fn parquet_without_the_feature_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path(), "p.toml", "parquet");
    let out = dir.path().join("out");
    let err = crate::common::refused(
        &[
            "sweep",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "--no-default-features",
    );
    assert!(err.contains("format"), "{err}");
    assert!(!out.join("journal.jsonl").exists());
}

#[test]
fn a_format_that_is_neither_is_refused_by_key() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path(), "x.toml", "xlsx");
    let err = crate::common::refused(
        &["sweep", "--config", config.to_str().unwrap(), "--out", "unused"],
        "format",
    );
    assert!(err.contains("\"csv\" or \"parquet\""), "{err}");
}

#[cfg(feature = "parquet")]
mod with_the_feature {
    use super::*;
    use crate::common::{rgoal, sweep};
    use rgoal::export::parquet::parse_parquet_rows;
    use rgoal::export::parse_rows;
    use rgoal::export::sweep::RunsRow;

    /// The files besides the rows, which a Parquet sweep writes as its CSV twin does.
    const OTHERS: [&str; 5] = [
        "journal.jsonl",
        "summary.csv",
        "episodes.csv",
        "status.csv",
        "metrics.csv",
    ];

    fn parquet_rows(dir: &Path) -> Vec<RunsRow> {
        parse_parquet_rows(std::fs::read(dir.join("runs.parquet")).unwrap(), "runs.parquet").unwrap()
    }

    fn same_outputs(a: &Path, b: &Path) {
        for f in OTHERS.iter().chain(&["runs.parquet"]) {
            let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
            assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
        }
    }

    #[test]
    fn a_parquet_sweep_holds_the_rows_of_its_csv_twin_and_its_other_files_are_the_same() {
        let dir = tempfile::tempdir().unwrap();
        let (csv, parquet) = (dir.path().join("csv"), dir.path().join("parquet"));
        sweep(&config(dir.path(), "c.toml", "csv"), &csv, &["--quiet"]);
        sweep(&config(dir.path(), "p.toml", "parquet"), &parquet, &["--quiet"]);
        assert!(!parquet.join("runs.csv").exists());
        let from_csv: Vec<RunsRow> = parse_rows(&std::fs::read(csv.join("runs.csv")).unwrap(), "runs.csv").unwrap();
        assert_eq!(from_csv.len(), 18 * 10);
        assert_eq!(parquet_rows(&parquet), from_csv);
        for f in OTHERS {
            assert!(
                std::fs::read(csv.join(f)).unwrap() == std::fs::read(parquet.join(f)).unwrap(),
                "{f} differs"
            );
        }
        // The manifest says the format, so that a resume, a merge and the analysis know it.
        let manifest = std::fs::read_to_string(parquet.join("manifest.toml")).unwrap();
        assert!(manifest.contains("format = \"parquet\""), "{manifest}");
        // rgoal's own reader of the rows (the span-mean metric) reads either file alike.
        let compare = |d: &Path| {
            rgoal()
                .args([
                    "compare",
                    d.to_str().unwrap(),
                    "--by",
                    "depth",
                    "--metric",
                    "mean:0-10k",
                    "--json",
                ])
                .output()
                .unwrap()
        };
        let (a, b) = (compare(&csv), compare(&parquet));
        assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
        let strip = |o: &std::process::Output| {
            let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            v.as_object_mut().unwrap().remove("dirs");
            v
        };
        assert_eq!(strip(&a), strip(&b));
    }

    #[test]
    fn its_bytes_are_the_same_across_threads_interruptions_shards_and_merges() {
        let dir = tempfile::tempdir().unwrap();
        let config = config(dir.path(), "p.toml", "parquet");
        let whole = dir.path().join("whole");
        sweep(&config, &whole, &["--quiet", "--threads", "1"]);

        let resumed = dir.path().join("resumed");
        sweep(&config, &resumed, &["--quiet", "--limit", "5", "--threads", "2"]);
        // A stopped sweep's file holds the runs done so far.
        assert_eq!(parquet_rows(&resumed).len(), 5 * 10);
        sweep(&config, &resumed, &["--quiet", "--threads", "2"]);
        same_outputs(&whole, &resumed);

        let (_, merged) = crate::common::shards_merged(&config, dir.path(), 2);
        same_outputs(&whole, &merged);
    }

    /// A finished CSV sweep given `format = "parquet"` runs nothing, writes `runs.parquet` and removes
    /// `runs.csv` (a stale copy of the same rows), and back.
    #[test]
    fn changing_the_format_of_a_finished_sweep_rewrites_its_rows_and_runs_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        sweep(&config(dir.path(), "c.toml", "csv"), &out, &["--quiet"]);
        let csv = std::fs::read(out.join("runs.csv")).unwrap();
        let journal = std::fs::read(out.join("journal.jsonl")).unwrap();
        let said = sweep(&config(dir.path(), "p.toml", "parquet"), &out, &[]);
        let said = String::from_utf8_lossy(&said.stderr);
        assert!(!out.join("runs.csv").exists(), "{said}");
        let rows: Vec<RunsRow> = parse_rows(&csv, "runs.csv").unwrap();
        assert_eq!(parquet_rows(&out), rows);
        assert_eq!(std::fs::read(out.join("journal.jsonl")).unwrap(), journal);
        sweep(&config(dir.path(), "c.toml", "csv"), &out, &["--quiet"]);
        assert!(!out.join("runs.parquet").exists());
        assert_eq!(std::fs::read(out.join("runs.csv")).unwrap(), csv);
    }

    /// pyarrow, polars and DuckDB read the file directly, with its types: what the format is for.
    #[test]
    fn pyarrow_polars_and_duckdb_read_it_with_its_types() {
        let script = r#"
import sys, pyarrow.parquet as pq, polars as pl, duckdb
path = sys.argv[1]
t = pq.read_table(path)
types = {f.name: str(f.type) for f in t.schema}
assert types["run_id"] == "int64" and types["alpha"] == "double" and types["stack"] == "bool", types
assert types["map"] == "string" and types["phase"] == "string" and types["episodes_per_step"] == "double", types
df = pl.read_parquet(path)
assert df.height == 180, df.height
assert df["depth"].unique().sort().to_list() == [0, 2, 100]
n, total = duckdb.sql(f"select count(*), sum(episodes) from '{path}' where phase = 'main'").fetchall()[0]
print(n, total)
"#;
        let python = std::process::Command::new("python3")
            .args(["-c", "import pyarrow, polars, duckdb"])
            .output();
        if !python.is_ok_and(|o| o.status.success()) {
            return crate::common::skip("python3 with pyarrow, polars and duckdb is not installed");
        }
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("p");
        sweep(&config(dir.path(), "p.toml", "parquet"), &out, &["--quiet"]);
        let file = out.join("runs.parquet");
        let run = std::process::Command::new("python3")
            .arg("-c")
            .arg(script)
            .arg(&file)
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let rows = parquet_rows(&out);
        let episodes: u64 = rows.iter().map(|r| r.window.episodes).sum();
        assert_eq!(
            String::from_utf8_lossy(&run.stdout).trim(),
            format!("{} {episodes}", rows.len())
        );
    }
}
