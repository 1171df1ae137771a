//! Invariants of the agent, by property tests over random maps, seeds and parameters.

use std::path::Path;

use proptest::prelude::*;

use rgoal::agent::{Action, QTable};
use rgoal::agent::{Agent, EpisodeLimits, EpisodeOutcome, EpisodeStart, Mode, Observer, Transition};
use rgoal::base::rng::seeded_stream;
use rgoal::run::{RunConfig, RunSeed, run_observed};
use rgoal::world::mapgen::{MapSpec, generate};
use rgoal::world::{Env, N_MOVES};
use rgoal::world::{Landmark, Maze};

/// Checks every transition against the invariants as it happens, and keeps the tables at both ends.
struct Checker<'e> {
    env: &'e Env,
    depth: u32,
    episode: Option<EpisodeStart>,
    first: Option<QTable>,
    last: Option<QTable>,
    calls: u64,
    transitions: u64,
}

impl Observer for Checker<'_> {
    fn wants_tables(&self) -> bool {
        true
    }

    fn episode_start(&mut self, e: &EpisodeStart) {
        if e.pretrain {
            assert_eq!(e.mode, Mode::Real, "a thought episode in pre-training");
        }
        self.episode = Some(*e);
    }

    fn episode_end(&mut self, e: &EpisodeStart, out: &EpisodeOutcome) {
        if e.pretrain {
            assert_eq!(out.calls, 0, "calls in pre-training");
        }
    }

    fn transition(&mut self, t: &Transition) {
        self.transitions += 1;
        let episode = self.episode.expect("a transition outside an episode");
        assert!(
            t.depth <= self.depth as usize,
            "stack depth {} above S = {}",
            t.depth,
            self.depth
        );
        if let Action::Call(_) = t.a {
            self.calls += 1;
            assert!(self.depth > 0, "S = 0 made a call");
            assert!(
                self.env.landmark_at(t.s).is_some(),
                "a call from a cell that is not a landmark"
            );
            assert!(!episode.pretrain, "a call in pre-training");
        }
        if t.updated {
            assert_ne!(t.s, self.env.landmark_cell(t.g), "Q(g, g, .) was updated");
            if t.mode == Mode::Thought {
                assert!(matches!(t.a, Action::Call(_)), "thought-mode updated a primitive move");
            }
        }
        assert_eq!(
            t.a == Action::Ret,
            t.s == self.env.landmark_cell(t.g),
            "RET exactly when s == g"
        );
    }

    fn run_start(&mut self, q: &QTable) {
        self.first = Some(q.clone());
    }

    fn run_end(&mut self, q: &QTable) {
        self.last = Some(q.clone());
    }
}

fn small_maze(seed: u64, side: u32, landmarks: u32, room: u32) -> Maze {
    let text = generate(&MapSpec {
        width: side,
        height: side,
        landmarks,
        room,
        wall_density: 0.1,
        seed,
    })
    .unwrap();
    Maze::parse(&text, Path::new("generated.txt")).unwrap()
}

fn check_tables(env: &Env, first: &QTable, last: &QTable) {
    let maze = env.maze();
    for g in maze.landmarks() {
        let cell = maze.landmark_cell(g);
        assert!(first.row(cell, g).iter().all(|&v| v == 0.0));
        assert_eq!(first.row(cell, g), last.row(cell, g), "Q(g, g, .) changed");
    }
    for s in maze.cells() {
        for g in maze.landmarks() {
            let row = last.row(s, g);
            // The mask: calls from a cell that is not a landmark are -inf (not stored), and stay so.
            let calls_stored = maze.landmark_at(s).is_some();
            assert_eq!(
                row.len(),
                if calls_stored {
                    N_MOVES + maze.n_landmarks()
                } else {
                    N_MOVES
                }
            );
            if !calls_stored {
                assert_eq!(last.get(s, g, Action::Call(Landmark(0))), f32::NEG_INFINITY);
            }
            assert!(row.iter().all(|v| v.is_finite()), "a stored entry is not finite");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn runs_keep_every_invariant(
        map_seed in 0u64..1000,
        side in 7u32..14,
        landmarks in 2u32..6,
        room in 4u32..8,
        depth in prop_oneof![Just(0u32), 1u32..5, Just(100u32)],
        think in 0u32..3,
        pretrain in 0u64..2,
        beta in prop_oneof![Just(0.0f32), 0.01f32..5.0],
        alpha in 0.01f32..1.0,
        seed in 0u64..1_000_000,
    ) {
        let env = Env::new(small_maze(map_seed, side, landmarks, room));
        let config = RunConfig {
            steps: 3000,
            bin: 500,
            depth,
            think,
            pretrain,
            alpha,
            beta,
            // Small maps may have no near pair: use a distance that always has one.
            near_distance: 1e6,
            max_episode_steps: 2000,
            ..RunConfig::default()
        };
        let mut checker = Checker { env: &env, depth, episode: None, first: None, last: None, calls: 0, transitions: 0 };
        let result = run_observed(&env, &config, RunSeed { base: 7, index: seed }, &mut checker).unwrap();
        prop_assert_eq!(result.counters.steps, 3000);
        prop_assert_eq!(result.counters.calls, checker.calls);
        prop_assert!(checker.transitions >= 3000, "the observer saw {} transitions", checker.transitions);
        prop_assert_eq!(result.windows.iter().map(|w| w.episodes).sum::<u64>(), result.counters.episodes);
        check_tables(&env, checker.first.as_ref().unwrap(), checker.last.as_ref().unwrap());
    }

    #[test]
    fn thought_episodes_change_only_call_entries(
        map_seed in 0u64..1000,
        side in 7u32..14,
        landmarks in 2u32..6,
        depth in 1u32..6,
        seed in 0u64..1_000_000,
        episodes in 1usize..20,
    ) {
        let env = Env::new(small_maze(map_seed, side, landmarks, 5));
        let mut rng = seeded_stream(3, 4, seed);
        let config = RunConfig { depth, ..RunConfig::default() };
        let mut agent = Agent::new(&env, config.agent_params(), config.q_init(), &mut rng);
        let limits = EpisodeLimits { calls: true, budget: u64::MAX, max_steps: 1000, max_virtual: 10_000 };
        let maze = env.maze();
        for _ in 0..episodes {
            let start = Landmark(rng_below(&mut rng, maze.n_landmarks()));
            let goal = Landmark(rng_below(&mut rng, maze.n_landmarks()));
            let before = agent.q().clone();
            agent.episode(maze.landmark_cell(start), goal, Mode::Thought, limits, &mut rng, &mut ());
            for s in maze.cells() {
                for g in maze.landmarks() {
                    prop_assert_eq!(&before.row(s, g)[..N_MOVES], &agent.q().row(s, g)[..N_MOVES]);
                }
            }
        }
    }
}

fn rng_below(rng: &mut rand_xoshiro::Xoshiro256PlusPlus, n: usize) -> u32 {
    rgoal::base::rng::uniform_below(rng, n as u32)
}
