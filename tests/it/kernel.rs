//! The fast kernel against the plain reference: identical trajectories, scores and final tables for the
//! same random stream, on the kernel's fast path (no observer of transitions) and on its general path.

use std::path::Path;

use proptest::prelude::*;

use rgoal::agent::QTable;
use rgoal::agent::{Observer, Transition};
use rgoal::policy::isa::LaneWidth;
use rgoal::run::{RunConfig, RunSeed, run_batch_on, run_observed_on, run_reference};
use rgoal::world::Env;
use rgoal::world::Maze;
use rgoal::world::mapgen::{MapSpec, generate};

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

/// The kernel, on every lane width this processor has, against the reference: the same scores and final
/// table on its fast path, and the same transitions on its general path.
fn check(env: &Env, config: &RunConfig, seed: RunSeed) {
    let mut slow = FinalTable::default();
    let reference = run_reference(env, config, seed, &mut slow).unwrap();
    let mut r = Everything::default();
    let reference_all = run_reference(env, config, seed, &mut r).unwrap();
    assert_eq!(reference, reference_all);
    for width in LaneWidth::available() {
        let mut fast = FinalTable::default();
        let kernel = run_observed_on(width, env, config, seed, &mut fast).unwrap();
        assert_eq!(kernel, reference, "scores differ on {width:?} for {config:?}");
        assert_eq!(
            bits(fast.0.as_ref().unwrap()),
            bits(slow.0.as_ref().unwrap()),
            "tables differ on {width:?} for {config:?}"
        );

        let mut k = Everything::default();
        let kernel = run_observed_on(width, env, config, seed, &mut k).unwrap();
        assert_eq!(kernel, reference_all, "{width:?}");
        assert_eq!(k.0.len(), r.0.len(), "{width:?}");
        assert!(k.0 == r.0, "transitions differ on {width:?} for {config:?}");
        assert_eq!(bits(k.1.as_ref().unwrap()), bits(r.1.as_ref().unwrap()), "{width:?}");
    }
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
        stack in prop_oneof![3 => Just(true), 1 => Just(false)],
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
            stack,
            ..RunConfig::default()
        };
        check(&env, &config, RunSeed { base: 9, index: seed });
    }
}

/// Keeps the episode ends and the final table, with the fast path on.
#[derive(Default)]
struct Ends(
    Vec<(rgoal::agent::EpisodeStart, rgoal::agent::EpisodeOutcome)>,
    Option<QTable>,
);

impl Observer for Ends {
    const TRANSITIONS: bool = false;
    fn wants_tables(&self) -> bool {
        true
    }
    fn episode_end(&mut self, e: &rgoal::agent::EpisodeStart, out: &rgoal::agent::EpisodeOutcome) {
        self.0.push((*e, *out));
    }
    fn run_end(&mut self, q: &QTable) {
        self.1 = Some(q.clone());
    }
}

/// The variants the kernel runs (stackless, any start rule, any beta schedule) give the reference's
/// trajectories.
#[test]
fn start_anywhere_and_beta_schedules_on_the_kernel() {
    use rgoal::agent::{BetaSchedule, Start};
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    for (i, (start, schedule, beta, beta_end, think)) in [
        (Start::Anywhere, BetaSchedule::Constant, 1.0, 1.0, 0),
        (Start::Anywhere, BetaSchedule::Constant, 1.0, 1.0, 3),
        (Start::Landmark, BetaSchedule::Linear, 0.2, 5.0, 0),
        (Start::Landmark, BetaSchedule::Geometric, 5.0, 0.5, 2),
        (Start::Anywhere, BetaSchedule::Geometric, 0.1, 10.0, 1),
    ]
    .into_iter()
    .enumerate()
    {
        for stack in [true, false] {
            let config = RunConfig {
                steps: 40_000,
                bin: 5_000,
                depth: 4,
                think,
                pretrain: 10,
                start,
                beta,
                beta_schedule: schedule,
                beta_end,
                stack,
                ..RunConfig::default()
            };
            check(
                &env,
                &config,
                RunSeed {
                    base: 5,
                    index: i as u64,
                },
            );
        }
    }
}

/// The agent variants (epsilon-greedy, the two Q-learning targets, the max V, alone and together, with a
/// stack or stackless, with and without thought-mode and pre-training) give the reference's trajectories
/// and tables on the kernel too.
#[test]
fn every_agent_variant_on_the_kernel_equals_the_reference() {
    use rgoal::agent::{Policy, Target, ValueTerm};
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let variants = [
        (Policy::EpsilonGreedy, Target::Sarsa, ValueTerm::Expectation, true),
        (Policy::EpsilonGreedy, Target::Sarsa, ValueTerm::Expectation, false),
        (Policy::Softmax, Target::QLearning, ValueTerm::Expectation, true),
        (Policy::Softmax, Target::QLearning, ValueTerm::Expectation, false),
        (
            Policy::Softmax,
            Target::QLearningAvailable,
            ValueTerm::Expectation,
            true,
        ),
        (Policy::Softmax, Target::Sarsa, ValueTerm::Max, true),
        (Policy::Softmax, Target::Sarsa, ValueTerm::Max, false),
        (Policy::EpsilonGreedy, Target::QLearning, ValueTerm::Max, true),
        (
            Policy::EpsilonGreedy,
            Target::QLearningAvailable,
            ValueTerm::Expectation,
            false,
        ),
    ];
    for (i, (policy, target, value, stack)) in variants.into_iter().enumerate() {
        for (depth, think, pretrain) in [(4, 0, 0), (2, 2, 10), (100, 1, 0)] {
            let config = RunConfig {
                steps: 30_000,
                bin: 5_000,
                depth,
                think,
                pretrain,
                policy,
                epsilon: 0.2,
                target,
                value,
                stack,
                ..RunConfig::default()
            };
            check(
                &env,
                &config,
                RunSeed {
                    base: 9,
                    index: i as u64,
                },
            );
        }
    }
}

#[test]
fn interleaved_runs_equal_the_same_runs_alone() {
    let paper = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let rooms = Env::new(Maze::load(Path::new("maps/four-rooms.txt")).unwrap());
    let base = RunConfig {
        steps: 30_000,
        bin: 3_000,
        ..RunConfig::default()
    };
    let configs = [
        RunConfig {
            depth: 4,
            ..base.clone()
        },
        RunConfig {
            depth: 0,
            steps: 7_000,
            bin: 1_000,
            ..base.clone()
        },
        RunConfig {
            depth: 100,
            think: 5,
            pretrain: 10,
            ..base.clone()
        },
        RunConfig {
            depth: 2,
            beta: 3.0,
            alpha: 0.5,
            // Variants the kernel runs.
            start: rgoal::agent::Start::Anywhere,
            beta_schedule: rgoal::agent::BetaSchedule::Linear,
            beta_end: 8.0,
            ..base.clone()
        },
        RunConfig {
            depth: 4,
            think: 2,
            stack: false,
            ..base.clone()
        },
        // One the kernel leaves to the reference agent.
        RunConfig {
            depth: 4,
            target: rgoal::agent::Target::QLearning,
            ..base.clone()
        },
        // This one fails at its first update: its failure must not disturb the others.
        RunConfig {
            init_value: -3.4e38,
            ..base.clone()
        },
    ];
    let envs = [&paper, &rooms, &paper, &rooms, &rooms, &rooms, &paper];
    let seeds: Vec<RunSeed> = (0..7).map(|i| RunSeed { base: 17, index: i }).collect();
    // Interleaved on every lane width this processor has, each against the runs alone on the portable one.
    for width in LaneWidth::available() {
        let jobs = (0..7)
            .map(|i| (envs[i], &configs[i], seeds[i], Ends::default()))
            .collect();
        let mut batched: Batched = (0..7).map(|_| None).collect();
        run_batch_on(width, jobs, |i, r| batched[i] = Some(r));
        check_batch(&envs, &configs, &seeds, batched);
    }
}

type Batched = Vec<Option<Result<(rgoal::run::RunResult, Ends), rgoal::run::RunError>>>;

fn check_batch(envs: &[&Env], configs: &[RunConfig], seeds: &[RunSeed], mut batched: Batched) {
    for i in 0..batched.len() {
        let mut alone = Ends::default();
        let single = run_observed_on(LaneWidth::Portable, envs[i], &configs[i], seeds[i], &mut alone);
        match (batched[i].take().expect("every run is reported"), single) {
            (Ok((result, ends)), Ok(expected)) => {
                assert_eq!(result, expected, "run {i}");
                assert_eq!(ends.0, alone.0, "episodes of run {i}");
                assert_eq!(
                    bits(ends.1.as_ref().unwrap()),
                    bits(alone.1.as_ref().unwrap()),
                    "table of run {i}"
                );
            }
            (Err(e), Err(f)) => assert_eq!(e.to_string(), f.to_string(), "run {i}"),
            (a, b) => panic!("run {i}: batched {:?} but alone {:?}", a.map(|r| r.0), b),
        }
    }
}

#[test]
fn rows_too_wide_for_the_stack_path_use_the_scratch_fallback_and_still_match() {
    // 60 landmarks: a landmark row is 8 moves + 64 padded calls, 9 chunks, past the kernel's 8-chunk
    // stack path, so choices and V terms with calls go through the scratch copy (as on large-200).
    let text = generate(&MapSpec {
        width: 40,
        height: 40,
        landmarks: 60,
        room: 8,
        wall_density: 0.1,
        seed: 5,
    })
    .unwrap();
    let env = Env::new(Maze::parse(&text, Path::new("wide.txt")).unwrap());
    for (depth, think) in [(4, 0), (100, 3)] {
        let config = RunConfig {
            steps: 20_000,
            bin: 2_000,
            depth,
            think,
            max_episode_steps: 5_000,
            ..RunConfig::default()
        };
        check(
            &env,
            &config,
            RunSeed {
                base: 2,
                index: u64::from(think),
            },
        );
    }
}
