//! The cluster scripts in scripts/, driven with this build's binary: each must give the files of a
//! single-machine sweep.

use std::path::Path;
use std::process::Command;

use crate::common::FILES;

fn config(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("c.toml");
    let map = format!("{}/maps/four-rooms.txt", env!("CARGO_MANIFEST_DIR"));
    std::fs::write(
        &path,
        format!("map = {map:?}\nsteps = 8000\nbin = 2000\nseeds = 3\ndepth = [0, 4]\n"),
    )
    .unwrap();
    path
}

fn single(dir: &Path, config: &Path) -> std::path::PathBuf {
    let whole = dir.join("whole");
    let ok = Command::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .arg("sweep")
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(&whole)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(ok.success());
    whole
}

fn same(a: &Path, b: &Path) {
    for f in FILES {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn parallel_script_equals_a_single_machine_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let whole = single(dir.path(), &config);
    let out = dir.path().join("par");
    let status = Command::new("bash")
        .arg("scripts/parallel-sweep.sh")
        .arg(&config)
        .arg(&out)
        .arg("3")
        .env("RGOAL", assert_cmd::cargo::cargo_bin("rgoal"))
        .status()
        .unwrap();
    assert!(status.success());
    same(&whole, &out.join("merged"));
}

#[test]
fn slurm_array_tasks_then_merge_equal_a_single_machine_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let whole = single(dir.path(), &config);
    let out = dir.path().join("slurm");
    let bin = assert_cmd::cargo::cargo_bin("rgoal");
    // What Slurm would do for `sbatch --array=0-1`: run the script once per task id.
    for k in 0..2 {
        let status = Command::new("bash")
            .arg("scripts/slurm-sweep.sh")
            .arg(&config)
            .arg(&out)
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .env("RGOAL", &bin)
            .status()
            .unwrap();
        assert!(status.success());
    }
    let merged = out.join("merged");
    let status = Command::new(&bin)
        .arg("merge")
        .arg(out.join("shard-0"))
        .arg(out.join("shard-1"))
        .arg("--out")
        .arg(&merged)
        .status()
        .unwrap();
    assert!(status.success());
    same(&whole, &merged);
}
