//! Growing a finished (or unfinished) sweep: more seeds and values added anywhere in axes (a layout seed
//! inside a `generate` table too) run only the new runs, and the files end byte-identical to a fresh sweep of the new config; any other change is
//! refused, naming the directory's value as the directory's; a growth killed before or after its commit
//! point is undone or finished when the directory is next opened.

use std::path::{Path, PathBuf};

use crate::common::{assert_same_files, map, refused, rgoal, sweep};

/// `a.toml`: 2 points x 2 seeds; `b.toml` grows it: a third seed, a value appended to `depth`, and
/// `think` (a scalar, 0, in `a`) made a list that starts with 0.
fn configs(dir: &Path) -> (PathBuf, PathBuf) {
    let m = map("four-rooms.txt");
    let a = dir.join("a.toml");
    let b = dir.join("b.toml");
    std::fs::write(
        &a,
        format!("map = {m:?}\nsteps = 20_000\nbin = 2_000\nseeds = 2\ndepth = [0, 2]\n"),
    )
    .unwrap();
    std::fs::write(
        &b,
        format!("map = {m:?}\nsteps = 20_000\nbin = 2_000\nseeds = 3\ndepth = [0, 2, 100]\nthink = [0, 2]\n"),
    )
    .unwrap();
    (a, b)
}

#[test]
fn growing_a_sweep_runs_only_the_new_runs_and_equals_a_fresh_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = configs(dir.path());
    let (grown, fresh) = (dir.path().join("grown"), dir.path().join("fresh"));
    sweep(&a, &grown, &["--quiet"]);
    let out = sweep(&b, &grown, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("kept its 4 finished runs"), "{stderr}");
    assert!(
        stderr.contains("14 runs in this invocation (4 already done"),
        "{stderr}"
    );
    sweep(&b, &fresh, &["--quiet"]);
    assert_same_files(&grown, &fresh);
    assert!(!grown.join("journal.jsonl.grown").exists());
}

#[test]
fn an_unfinished_sweep_grows_too() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = configs(dir.path());
    let (grown, fresh) = (dir.path().join("grown"), dir.path().join("fresh"));
    sweep(&a, &grown, &["--quiet", "--limit", "3"]);
    sweep(&b, &grown, &["--quiet", "--limit", "5"]);
    sweep(&b, &grown, &["--quiet"]);
    sweep(&b, &fresh, &["--quiet"]);
    assert_same_files(&grown, &fresh);
}

#[test]
fn other_changes_are_refused_naming_each_side() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = configs(dir.path());
    let out = dir.path().join("out");
    sweep(&a, &out, &["--quiet"]);
    let before = std::fs::read(out.join("journal.jsonl")).unwrap();
    let m = map("four-rooms.txt");
    for (body, culprit) in [
        (
            "seeds = 2\ndepth = [0, 4]\n",
            "`depth` is [0, 2] in the directory but [0, 4] in this config",
        ),
        (
            "seeds = 2\ndepth = [2, 0]\n",
            "`depth` is [0, 2] in the directory but [2, 0]",
        ),
        (
            "seeds = 1\ndepth = [0, 2]\n",
            "`seeds` is 2 in the directory but 1 in this config",
        ),
        (
            "seeds = 3\ndepth = [0, 2]\nbeta = 2.0\n",
            "`beta` is 1.0 in the directory but 2.0",
        ),
    ] {
        let cfg = dir.path().join("c.toml");
        std::fs::write(&cfg, format!("map = {m:?}\nsteps = 20_000\nbin = 2_000\n{body}")).unwrap();
        let args = [
            "sweep",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        refused(&args, culprit);
    }
    assert_eq!(std::fs::read(out.join("journal.jsonl")).unwrap(), before);
    // A shard cannot grow alone: its runs would belong to other shards of the new grid.
    let shard = dir.path().join("shard");
    sweep(&a, &shard, &["--quiet", "--shard", "0/2"]);
    let (_, b) = configs(dir.path());
    let args = [
        "sweep",
        "--config",
        b.to_str().unwrap(),
        "--out",
        shard.to_str().unwrap(),
        "--shard",
        "0/2",
    ];
    refused(&args, "only a whole sweep grows");
}

#[test]
fn a_growth_killed_before_its_commit_is_undone_and_one_killed_after_is_finished() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = configs(dir.path());
    let (fresh, old) = (dir.path().join("fresh"), dir.path().join("old"));
    sweep(&b, &fresh, &["--quiet"]);
    sweep(&a, &old, &["--quiet"]);
    let copy = |from: &Path, to: &Path| {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    };
    // Before the commit: the old manifest and journal, and a grown journal beside them.
    let before = dir.path().join("before");
    copy(&old, &before);
    std::fs::copy(fresh.join("journal.jsonl"), before.join("journal.jsonl.grown")).unwrap();
    sweep(&a, &before, &["--quiet"]);
    assert!(
        !before.join("journal.jsonl.grown").exists(),
        "the uncommitted growth is undone"
    );
    for f in ["journal.jsonl", "summary.csv"] {
        assert_eq!(
            std::fs::read(before.join(f)).unwrap(),
            std::fs::read(old.join(f)).unwrap(),
            "{f}"
        );
    }
    // After the commit: the new manifest, the old journal, and the grown one not yet moved into place.
    let after = dir.path().join("after");
    copy(&old, &after);
    // The manifest a growth writes at its commit: the new config's, not yet complete.
    let manifest = std::fs::read_to_string(fresh.join("manifest.toml")).unwrap();
    assert!(manifest.contains("complete = true\n"));
    std::fs::write(
        after.join("manifest.toml"),
        manifest.replace("complete = true\n", "complete = false\n"),
    )
    .unwrap();
    std::fs::copy(fresh.join("journal.jsonl"), after.join("journal.jsonl.grown")).unwrap();
    let out = rgoal()
        .args([
            "sweep",
            "--config",
            b.to_str().unwrap(),
            "--out",
            after.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!after.join("journal.jsonl.grown").exists());
    assert_same_files(&after, &fresh);
}

/// Changing a value of a 1,000-value axis was refused in a 2,000-character line: the refusal names the
/// first value of the directory's the new list lacks, in a few words.
#[test]
fn a_refused_growth_of_a_long_axis_is_described_in_a_few_words() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<u64> = (0..1000).map(|i| 1_000_000 + 10 * i).collect();
    let mut inserted = values.clone();
    inserted[100] = 1_000_005;
    let write = |name: &str, v: &[u64]| {
        let list: Vec<String> = v.iter().map(u64::to_string).collect();
        let text = format!(
            "map = {:?}\nsteps = 2000\nbin = 1000\nseeds = 1\nmax_episode_virtual = [{}]\n",
            crate::common::map("four-rooms.txt"),
            list.join(", ")
        );
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let (old, new) = (write("old.toml", &values), write("new.toml", &inserted));
    let out = dir.path().join("out");
    crate::common::sweep(&old, &out, &["--quiet", "--limit", "1"]);
    let err = crate::common::refused(
        &[
            "sweep",
            "--config",
            new.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "`max_episode_virtual`[100] = 1001000 of the directory is not in this config's list (1000 values there, 1000 here)",
    );
    assert!(err.len() < 400, "{} characters: {err}", err.len());
}

/// Inserting 24 between 16 and 32 was refused as "not an append", and so was a layout seed added inside a
/// `generate` table: runs are keyed by their settings and seed, so both grow the sweep, run only the new
/// runs, and end byte-identical to a fresh sweep of the new config.
#[test]
fn values_inserted_mid_axis_and_a_layout_seed_inside_generate_grow_a_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, seeds: &str, depths: &str| {
        let p = dir.path().join(name);
        let text = format!(
            "map = {{ generate = {{ size = 12, landmarks = 4, room = 4, seed = [{seeds}] }} }}\nsteps = 4000\n\
             bin = 1000\nseeds = 2\ndepth = [{depths}]\n"
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    let old = write("old.toml", "1, 3", "0, 8");
    let new = write("new.toml", "1, 2, 3", "0, 4, 8");
    let (grown, fresh) = (dir.path().join("grown"), dir.path().join("fresh"));
    sweep(&old, &grown, &["--quiet"]);
    let out = sweep(&new, &grown, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("kept its 8 finished runs"), "{stderr}");
    sweep(&new, &fresh, &["--quiet"]);
    assert_same_files(&grown, &fresh);
}
