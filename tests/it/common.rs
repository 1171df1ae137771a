//! Fixtures shared by the test files: corridor maps, a flat table, a row with hand-chosen values and a
//! tolerance for the hand-worked updates (`tests/update.rs`, `tests/variants.rs`), and the check of a
//! refused command line (`tests/bad_input.rs`, `tests/cli_run.rs`, `tests/cli_sweep.rs`).
#![allow(dead_code)] // Each test file uses its own share of these.

use std::path::Path;

use rgoal::agent::EpisodeLimits;
use rgoal::agent::{QInit, QTable};
use rgoal::base::rng::run_rng;
use rgoal::world::Env;
use rgoal::world::{Landmark, Maze};

pub const L0: Landmark = Landmark(0);
pub const L1: Landmark = Landmark(1);
pub const L2: Landmark = Landmark(2);
pub const L3: Landmark = Landmark(3);

/// `#m..m#`: c0 (L0), c1, c2, c3 (L1).
pub const CORRIDOR: &str = "######\n#m..m#\n######\n";
/// `#m.m.m#`: c0 (L0), c1, c2 (L1), c3, c4 (L2).
pub const THREE: &str = "#######\n#m.m.m#\n#######\n";
/// `#m.m.m.m#`: c0 (L0), c1, c2 (L1), c3, c4 (L2), c5, c6 (L3).
pub const FOUR: &str = "#########\n#m.m.m.m#\n#########\n";

/// Row (c0, L1) of the corridor: E = -2, the other 7 moves -4, C_0 = -3, C_1 = -4.
pub const HAND_ROW: [f32; 10] = [-2.0, -4.0, -4.0, -4.0, -4.0, -4.0, -4.0, -4.0, -3.0, -4.0];

/// Limits that no hand-worked episode reaches.
pub const LIMITS: EpisodeLimits = EpisodeLimits {
    calls: true,
    budget: u64::MAX,
    max_steps: 1000,
    max_virtual: 1000,
};

pub fn env(text: &str) -> Env {
    Env::new(Maze::parse(text, Path::new("corridor.txt")).unwrap())
}

/// A table of -50 everywhere (no noise), 0 on the rows where s == g.
pub fn flat_table(env: &Env) -> QTable {
    QTable::new(
        env,
        QInit {
            value: -50.0,
            noise: 0.0,
        },
        &mut run_rng(0, 0, 0),
    )
}

pub fn close(got: f32, want: f64) {
    assert!((f64::from(got) - want).abs() < 1e-5, "got {got}, want {want}");
}

/// Runs rgoal with `args` and checks the refusal: status 2, `culprit` in the message, no panic and no
/// backtrace, nothing on stdout. Returns stderr.
pub fn refused(args: &[&str], culprit: &str) -> String {
    let out = assert_cmd::Command::cargo_bin("rgoal")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(culprit), "{args:?}: {err:?} does not name {culprit:?}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{args:?}: {err}"
    );
    assert!(out.stdout.is_empty(), "{args:?} printed a result");
    err
}
