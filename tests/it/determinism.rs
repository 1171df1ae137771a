//! Determinism: a run is a pure function of (base seed, parameters, seed index).

use std::path::Path;

use rgoal::run::{RunConfig, RunSeed, run};
use rgoal::world::Env;
use rgoal::world::Maze;

fn paper() -> Env {
    Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap())
}

fn config(steps: u64) -> RunConfig {
    RunConfig {
        steps,
        bin: 1_000,
        depth: 4,
        think: 2,
        pretrain: 5,
        ..RunConfig::default()
    }
}

#[test]
fn the_same_seed_gives_the_identical_curve() {
    let env = paper();
    let seed = RunSeed { base: 11, index: 4 };
    let a = run(&env, &config(40_000), seed).unwrap();
    let b = run(&env, &config(40_000), seed).unwrap();
    assert_eq!(a, b);
}

#[test]
fn another_seed_index_or_base_gives_another_curve() {
    let env = paper();
    let a = run(&env, &config(40_000), RunSeed { base: 11, index: 4 }).unwrap();
    let b = run(&env, &config(40_000), RunSeed { base: 11, index: 5 }).unwrap();
    let c = run(&env, &config(40_000), RunSeed { base: 12, index: 4 }).unwrap();
    assert_ne!(a.windows, b.windows);
    assert_ne!(a.windows, c.windows);
}

#[test]
fn another_parameter_gives_another_stream() {
    // Two grid points with the same seed index do not share random numbers.
    let env = paper();
    let seed = RunSeed { base: 11, index: 4 };
    let a = run(&env, &config(40_000), seed).unwrap();
    let b = run(
        &env,
        &RunConfig {
            alpha: 0.1000001,
            ..config(40_000)
        },
        seed,
    )
    .unwrap();
    assert_ne!(a.windows, b.windows);
}

#[test]
fn a_longer_run_continues_a_shorter_one_exactly() {
    // `steps` and `bin` are not part of the stream: the first 20 windows of a 40,000-step run are the
    // whole of a 20,000-step run (the last episode of the short run may be cut, so compare all but it).
    let env = paper();
    let seed = RunSeed { base: 5, index: 0 };
    let short = run(&env, &config(20_000), seed).unwrap();
    let long = run(&env, &config(40_000), seed).unwrap();
    assert_eq!(short.windows[..], long.windows[..20]);
}
