//! Records the git commit rgoal is built from, and whether its sources differ from that commit, for
//! sweep manifests and reports. Without git, nothing is recorded.

use std::process::Command;

/// What the build's sources are: the files that make the binary. Tests, results and docs change no run.
const SOURCES: [&str; 4] = ["src", "Cargo.toml", "Cargo.lock", "build.rs"];

fn main() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
    };
    let commit = git(&["rev-parse", "HEAD"])
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    // `git status --porcelain` prints a line per changed (or new) file; none means clean.
    let mut status = vec!["status", "--porcelain", "--"];
    status.extend(SOURCES);
    let dirty = match (&commit[..], git(&status)) {
        ("", _) | (_, None) => String::new(),
        (_, Some(o)) => (!o.stdout.is_empty()).to_string(),
    };
    println!("cargo:rustc-env=RGOAL_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=RGOAL_GIT_DIRTY={dirty}");
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs/heads");
    println!("cargo:rerun-if-changed=.git/index");
    for source in SOURCES {
        println!("cargo:rerun-if-changed={source}");
    }
}
