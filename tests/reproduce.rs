//! `rgoal reproduce --quick` end to end, and the paper's orderings that its summaries show with 3 seeds.
//! About 30 s in release; in a debug build it is skipped. Run it with:
//!     cargo test --release --test reproduce

use std::collections::BTreeMap;
use std::path::Path;

use rgoal::figures::{SummaryRow, parse_summary};
use rgoal::sweep::config::param_header;

/// Summary rows by the value of the column `key`.
fn by(dir: &Path, key: &str) -> BTreeMap<u64, Vec<SummaryRow>> {
    let rows = parse_summary(&std::fs::read(dir.join("summary.csv")).unwrap(), "summary.csv").unwrap();
    let col = param_header().iter().position(|h| *h == key).unwrap();
    let mut out: BTreeMap<u64, Vec<SummaryRow>> = BTreeMap::new();
    for r in rows {
        out.entry(r.params[col].parse().unwrap()).or_default().push(r);
    }
    out
}

/// The mean score over the windows whose end step is in [from, to].
fn mean_between(rows: &[SummaryRow], from: f64, to: f64) -> f64 {
    let w: Vec<f64> = rows
        .iter()
        .filter(|r| r.step >= from && r.step <= to)
        .map(|r| r.mean)
        .collect();
    w.iter().sum::<f64>() / w.len() as f64
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test reproduce")]
fn quick_reproduce_shows_the_orderings_that_hold_at_its_scale() {
    let out = tempfile::tempdir().unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_rgoal"))
        .args(["reproduce", "--quick", "--quiet", "--out"])
        .arg(out.path())
        .status()
        .unwrap();
    assert!(status.success());
    for png in ["fig5.png", "fig6.png", "fig7.png", "maze.png", "route.png"] {
        let bytes = std::fs::read(out.path().join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 20_000, "{png}");
    }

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
    let first = |t: u64| fig7[&t].iter().find(|r| r.main).unwrap().mean;
    assert!(first(100) > first(10) && first(10) > first(1) && first(1) > first(0));
    let end = mean_between(&fig7[&100], 2_700_001.0, 3_000_000.0);
    assert!(
        first(100) > 0.8 * end,
        "T=100 starts at {} of a final {end}",
        first(100)
    );
}
