//! Several sweeps in one work queue (`sweep_queue`, what `reproduce` runs): each sweep's files are those
//! of the sweep run alone, `done` is called once for each as it ends, and the efficiency is a fraction.

use std::sync::Mutex;

use rgoal::sweep::{SweepOptions, SweepSpec, sweep, sweep_queue};

use crate::common::{FILES, map};

fn spec(text: &str) -> SweepSpec {
    SweepSpec::parse(
        &format!("map = {:?}\n{text}", map("four-rooms.txt")),
        std::path::Path::new(""),
    )
    .unwrap()
}

#[test]
fn sweeps_in_one_queue_write_the_files_each_writes_alone() {
    let dir = tempfile::tempdir().unwrap();
    let a = spec("steps = 20_000\nbin = 2_000\nseeds = 3\ndepth = [0, 4]\n");
    // Longer runs with thought-mode: the queue starts them first.
    let b = spec("steps = 40_000\nbin = 4_000\nseeds = 2\ndepth = [2, 100]\nthink = [0, 2]\n");
    let opts = |name: &str| SweepOptions::new(dir.path().join(name));
    let (qa, qb) = (opts("queue-a"), opts("queue-b"));
    let ended = Mutex::new(Vec::new());
    let queue = sweep_queue(&[(&a, &qa), (&b, &qb)], Some(2), &(), |i, r| {
        ended.lock().unwrap().push((i, r.complete));
    })
    .unwrap();
    let mut ended = ended.into_inner().unwrap();
    ended.sort();
    assert_eq!(ended, [(0, true), (1, true)]);
    assert_eq!(queue.reports.len(), 2);
    assert_eq!((queue.reports[0].ran, queue.reports[1].ran), (6, 8));
    let e = queue.efficiency();
    assert!(e > 0.0 && e <= 1.05, "efficiency {e}");
    sweep(&a, &opts("alone-a")).unwrap();
    sweep(&b, &opts("alone-b")).unwrap();
    for (q, alone) in [("queue-a", "alone-a"), ("queue-b", "alone-b")] {
        for f in FILES {
            let x = std::fs::read(dir.path().join(q).join(f)).unwrap();
            let y = std::fs::read(dir.path().join(alone).join(f)).unwrap();
            assert!(x == y, "{f} differs between {q} and {alone}");
        }
    }
    // Again: both complete, nothing runs, and each is reported as already complete.
    let again = sweep_queue(&[(&a, &qa), (&b, &qb)], Some(2), &(), |_, _| {}).unwrap();
    assert!(again.reports.iter().all(|r| r.already_complete && r.ran == 0));
}
