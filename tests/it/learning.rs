//! Learning on the paper's maze: with S = 4 the agent gets several times better over 3,000,000 steps.
//! About 0.5 s in release; `cargo test` in debug runs it too (a few seconds).

use std::path::Path;

use rgoal::run::{RunConfig, RunSeed, run};
use rgoal::world::Env;
use rgoal::world::Maze;

#[test]
fn depth_four_learns_on_the_paper_maze() {
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let config = RunConfig {
        depth: 4,
        ..RunConfig::default()
    };
    let result = run(
        &env,
        &config,
        RunSeed {
            base: rgoal::run::DEFAULT_BASE_SEED,
            index: 0,
        },
    )
    .unwrap();
    let w = &result.windows;
    assert_eq!(w.len(), 300);
    let mean = |s: &[rgoal::run::Window]| s.iter().map(|w| w.episodes_per_step()).sum::<f64>() / s.len() as f64;
    let first = mean(&w[..30]);
    let last = mean(&w[270..]);
    assert!(last > 5.0 * first, "first 30 windows {first:.5}, last 30 {last:.5}");
    // Near the best possible (about 1 / 13 episodes per step on this maze): the agent really learned routes.
    assert!(last > 0.03, "last 30 windows {last:.5}");
    assert_eq!(result.counters.truncated_episodes, 0);
}
