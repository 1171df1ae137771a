//! The fast kernel against the plain reference: identical trajectories, scores and final tables for the
//! same random stream, on the kernel's fast path (no observer of transitions) and on its general path.

use std::path::Path;

use proptest::prelude::*;

use rgoal::agent::{Observer, Transition};
use rgoal::env::Env;
use rgoal::mapgen::{MapSpec, generate};
use rgoal::maze::Maze;
use rgoal::qtable::QTable;
use rgoal::run::{RunConfig, RunSeed, run_observed, run_reference};

/// Keeps the final table; with `TRANSITIONS = false` the kernel takes its fast path.
#[derive(Default)]
struct FinalTable(Option<QTable>);

impl Observer for FinalTable {
    const TRANSITIONS: bool = false;
    fn wants_tables(&self) -> bool {
        true
    }
    fn run_end(&mut self, q: &QTable) {
        self.0 = Some(q.clone());
    }
}

/// Records every transition (which turns the kernel's fast path off) and the final table.
#[derive(Default)]
struct Everything(Vec<Transition>, Option<QTable>);

impl Observer for Everything {
    fn wants_tables(&self) -> bool {
        true
    }
    fn transition(&mut self, t: &Transition) {
        self.0.push(*t);
    }
    fn run_end(&mut self, q: &QTable) {
        self.1 = Some(q.clone());
    }
}

fn bits(q: &QTable) -> Vec<u32> {
    q.values().iter().map(|v| v.to_bits()).collect()
}

fn check(env: &Env, config: &RunConfig, seed: RunSeed) {
    let (mut fast, mut slow) = (FinalTable::default(), FinalTable::default());
    let kernel = run_observed(env, config, seed, &mut fast).unwrap();
    let reference = run_reference(env, config, seed, &mut slow).unwrap();
    assert_eq!(kernel, reference, "scores differ for {config:?}");
    assert_eq!(
        bits(fast.0.as_ref().unwrap()),
        bits(slow.0.as_ref().unwrap()),
        "tables differ for {config:?}"
    );

    let (mut k, mut r) = (Everything::default(), Everything::default());
    let kernel = run_observed(env, config, seed, &mut k).unwrap();
    let reference = run_reference(env, config, seed, &mut r).unwrap();
    assert_eq!(kernel, reference);
    assert_eq!(k.0.len(), r.0.len());
    assert!(k.0 == r.0, "transitions differ for {config:?}");
    assert_eq!(bits(k.1.as_ref().unwrap()), bits(r.1.as_ref().unwrap()));
}

#[test]
fn paper_maze_settings_of_the_three_experiments() {
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    for (depth, think, pretrain) in [
        (0, 0, 0),
        (1, 0, 0),
        (4, 0, 0),
        (100, 0, 0),
        (100, 0, 20),
        (100, 10, 20),
        (100, 100, 20),
    ] {
        let config = RunConfig {
            steps: 40_000,
            bin: 5_000,
            depth,
            think,
            pretrain,
            ..RunConfig::default()
        };
        check(
            &env,
            &config,
            RunSeed {
                base: 3,
                index: u64::from(depth + think),
            },
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn random_maps_and_parameters(
        map_seed in 0u64..10_000,
        side in 12u32..24,
        // Up to 30 landmarks: rows of 8 + 30 entries span 5 chunks.
        landmarks in 2u32..31,
        depth in prop_oneof![Just(0u32), 1u32..5, Just(100u32)],
        think in prop_oneof![Just(0u32), 1u32..4, Just(30u32)],
        pretrain in 0u64..2,
        beta in prop_oneof![Just(0.0f32), 0.001f32..0.1, 0.1f32..10.0, Just(100.0f32)],
        alpha in 0.01f32..1.0,
        call_cost in -5.0f32..0.0,
        seed in 0u64..1_000_000,
    ) {
        let text = generate(&MapSpec { width: side, height: side, landmarks, room: 6, wall_density: 0.1, seed: map_seed })
            .unwrap();
        let env = Env::new(Maze::parse(&text, Path::new("generated.txt")).unwrap());
        let config = RunConfig {
            steps: 4_000,
            bin: 1_000,
            depth,
            think,
            pretrain,
            beta,
            alpha,
            call_cost,
            near_distance: 1e6,
            max_episode_steps: 3_000,
            max_episode_virtual: 20_000,
            ..RunConfig::default()
        };
        check(&env, &config, RunSeed { base: 9, index: seed });
    }
}
