//! The baselines (`src/baseline/`): each kind of update on hand-worked corridors with exact numbers, as
//! `update.rs` does for RGoal; the identities that tie the flat ones to RGoal at S = 0 bit for bit; the
//! invariants of every method on the paper's maze; and the refusals of RGoal's switches that do not
//! apply.

use proptest::prelude::*;

use crate::common::{CORRIDOR, L0, L1, L2, THREE, close, env, flat_table, refused};
use rgoal::agent::{
    Action, Agent, AgentParams, EpisodeEnd, EpisodeLimits, EpisodeStart, Method, Observer, OptionPolicy, Policy,
    QTable, Target, Transition, Variant,
};
use rgoal::base::rng::seeded_stream;
use rgoal::baseline::{AllGoals, Baseline, Dyna, Maxq, Options};
use rgoal::run::{RunConfig, RunSeed, run, run_observed, run_with_stream_of};
use rgoal::world::{Cell, Env, Move, N_MOVES};

const MAP: &str = "maps/paper-fig4.txt";

fn params(depth: u32) -> AgentParams {
    AgentParams {
        alpha: 0.1,
        beta: 1.0,
        call_cost: -1.0,
        depth,
        ..AgentParams::default()
    }
}

/// Greedy and deterministic: epsilon-greedy with epsilon 0 takes the row's first best column.
fn greedy(depth: u32) -> AgentParams {
    AgentParams {
        variant: Variant {
            policy: Policy::EpsilonGreedy,
            epsilon: 0.0,
            ..Variant::default()
        },
        ..params(depth)
    }
}

/// The softmax expectation of the 8 moves E = -2, the other seven -4, at beta = 1.
fn hand_expectation() -> f64 {
    let w = (-2.0f64).exp();
    (-2.0 - 4.0 * 7.0 * w) / (1.0 + 7.0 * w)
}

/// The hand row of moves: E = -2, the other seven -4.
fn hand_moves() -> [f32; N_MOVES] {
    let mut row = [-4.0; N_MOVES];
    row[Move::E.index()] = -2.0;
    row
}

const LIMITS: EpisodeLimits = EpisodeLimits {
    calls: true,
    budget: u64::MAX,
    max_steps: 1000,
    max_virtual: 1000,
};

// ---- all-goals ----

#[test]
fn all_goals_updates_a_goal_the_move_reaches_toward_the_reward_alone() {
    // (c2, E, -1, c3) in an episode toward L0: L1 is at c3 = s', so its target is r = -1:
    // Q(c2, L1, E) = -50 + 0.1 (-1 + 50) = -45.1. The episode's own goal is not touched here.
    let env = env(CORRIDOR);
    let mut b = AllGoals::new(Agent::with_table(&env, params(0), flat_table(&env)));
    assert_eq!(b.update_other_goals(Cell(2), Move::E, -1.0, Cell(3), L0), Ok(1));
    close(b.agent().q().get(Cell(2), L1, Action::Move(Move::E)), -45.1);
    assert_eq!(b.agent().q().get(Cell(2), L0, Action::Move(Move::E)), -50.0);
}

#[test]
fn all_goals_updates_another_goal_toward_its_value_at_the_next_cell() {
    // (c1, E, -1, c2) toward L1: L0 gets -1 + V_L0(c2), the softmax expectation of row (c2, L0).
    let env = env(CORRIDOR);
    let mut b = AllGoals::new(Agent::with_table(&env, params(0), flat_table(&env)));
    b.agent_mut().q_mut().row_mut(Cell(2), L0)[..N_MOVES].copy_from_slice(&hand_moves());
    assert_eq!(b.update_other_goals(Cell(1), Move::E, -1.0, Cell(2), L1), Ok(1));
    let want = -50.0 + 0.1 * (-1.0 + hand_expectation() + 50.0);
    close(b.agent().q().get(Cell(1), L0, Action::Move(Move::E)), want);

    // Under the Q-learning target V is the row's max, -2: Q = -50 + 0.1 (-3 + 50) = -45.3.
    let q_learning = AgentParams {
        variant: Variant {
            target: Target::QLearning,
            ..Variant::default()
        },
        ..params(0)
    };
    let mut b = AllGoals::new(Agent::with_table(&env, q_learning, flat_table(&env)));
    b.agent_mut().q_mut().row_mut(Cell(2), L0)[..N_MOVES].copy_from_slice(&hand_moves());
    b.update_other_goals(Cell(1), Move::E, -1.0, Cell(2), L1).unwrap();
    close(b.agent().q().get(Cell(1), L0, Action::Move(Move::E)), -45.3);
}

#[test]
fn all_goals_leaves_the_row_of_a_goal_at_its_own_cell_alone() {
    // (c0, E, -1, c1) toward L1: the only other goal, L0, is at c0 = s, and Q(L0, L0, .) stays 0.
    let env = env(CORRIDOR);
    let mut b = AllGoals::new(Agent::with_table(&env, params(0), flat_table(&env)));
    assert_eq!(b.update_other_goals(Cell(0), Move::E, -1.0, Cell(1), L1), Ok(0));
    assert!(b.agent().q().row(Cell(0), L0).iter().all(|&v| v == 0.0));
}

// ---- dyna ----

#[test]
fn dyna_updates_a_modelled_pair_toward_the_model() {
    let env = env(CORRIDOR);
    let mut b = Dyna::new(Agent::with_table(&env, params(0), flat_table(&env)), 5);
    // Not tried yet: nothing to plan with.
    assert_eq!(b.model_update(Cell(2), Move::E, L1), None);
    b.record(Cell(2), Move::E, -1.0, Cell(3));
    // Toward L1, whose cell the pair reaches: Q(c2, L1, E) = -50 + 0.1 (-1 + 50) = -45.1.
    close(b.model_update(Cell(2), Move::E, L1).unwrap(), -45.1);
    // Toward L0: -1 + V_L0(c3), the expectation of a row all -50: Q = -50 + 0.1 (-51 + 50) = -50.1.
    close(b.model_update(Cell(2), Move::E, L0).unwrap(), -50.1);
    // A pair from the goal's own cell is never used: Q(g, g, .) never changes.
    b.record(Cell(3), Move::W, -1.0, Cell(2));
    assert_eq!(b.model_update(Cell(3), Move::W, L1), None);
    assert_eq!(b.model().len(), 2);
    b.record(Cell(2), Move::E, -1.0, Cell(3));
    assert_eq!(b.model().len(), 2, "a pair tried again is one pair");
}

// ---- options ----

#[test]
fn an_oracle_option_takes_the_smdp_update_and_the_episode_ends_inside_an_option() {
    // `#m.m.m#`: c0 (L0), c2 (L1), c4 (L2). Toward L2 from c0, greedy: o_L1 (-1) beats the moves (-50).
    // The oracle walks E, E: R = Rc - 1 - 1 = -3, and at c2 V_L2(L1) is the best of row (c2, L2) less
    // its own option: o_L2 = -2. Q(c0, L2, o_L1) = -1 + 0.1 (-3 - 2 + 1) = -1.4.
    // At c2 o_L2 (-2) is best; it walks E, E to the goal: R = -3, the target R alone:
    // Q(c2, L2, o_L2) = -2 + 0.1 (-3 + 2) = -2.1.
    let env = env(THREE);
    let mut b = Options::with_table(&env, greedy(1), OptionPolicy::Oracle, flat_table(&env));
    b.q_mut().set(Cell(0), L2, Action::Call(L1), -1.0);
    b.q_mut().set(Cell(2), L2, Action::Call(L2), -2.0);
    let mut rng = seeded_stream(1, 2, 3);
    let out = b.episode(Cell(0), L2, LIMITS, &mut rng, &mut ());
    assert_eq!((out.end, out.steps, out.calls), (EpisodeEnd::Goal, 4, 2));
    // Two calls and one return: the episode ends at its goal without one, as RGoal's does.
    assert_eq!(out.virtual_transitions, 3);
    close(b.q().get(Cell(0), L2, Action::Call(L1)), -1.4);
    close(b.q().get(Cell(2), L2, Action::Call(L2)), -2.1);
    // The oracle's moves teach the option's row nothing.
    assert_eq!(b.q().get(Cell(0), L1, Action::Move(Move::E)), -50.0);
}

#[test]
fn a_learned_option_learns_its_row_from_each_move() {
    // o_L1 from c0 toward L2, its row (x, L1) greedy: E from c0 (-3) and from c1 (-1.5).
    //   c0 -E-> c1: Q(c0, L1, E) = -3 + 0.1 (-1 + Q(c1, L1, E) + 3) = -3 + 0.1 (-1 - 1.5 + 3) = -2.95
    //   c1 -E-> c2 = L1: Q(c1, L1, E) = -1.5 + 0.1 (-1 + 0 + 1.5) = -1.45
    // and the option ends at L1: Q(c0, L2, o_L1) = -1 + 0.1 (-3 + (-2) + 1) = -1.4. The budget of 2
    // steps ends the episode there.
    let env = env(THREE);
    let mut b = Options::with_table(&env, greedy(1), OptionPolicy::Learned, flat_table(&env));
    b.q_mut().set(Cell(0), L2, Action::Call(L1), -1.0);
    b.q_mut().set(Cell(2), L2, Action::Call(L2), -2.0);
    b.q_mut().set(Cell(0), L1, Action::Move(Move::E), -3.0);
    b.q_mut().set(Cell(1), L1, Action::Move(Move::E), -1.5);
    let limits = EpisodeLimits { budget: 2, ..LIMITS };
    let out = b.episode(Cell(0), L2, limits, &mut seeded_stream(1, 2, 3), &mut ());
    assert_eq!(
        (out.end, out.steps, out.calls, out.virtual_transitions),
        (EpisodeEnd::Budget, 2, 1, 2)
    );
    close(b.q().get(Cell(0), L1, Action::Move(Move::E)), -2.95);
    close(b.q().get(Cell(1), L1, Action::Move(Move::E)), -1.45);
    close(b.q().get(Cell(0), L2, Action::Call(L1)), -1.4);
}

#[test]
fn an_option_is_not_offered_in_pre_training_nor_toward_the_landmark_it_starts_on() {
    // With calls off, the greedy top row is the 8 moves even where an option's value is best.
    let env = env(THREE);
    let mut b = Options::with_table(&env, greedy(1), OptionPolicy::Oracle, flat_table(&env));
    b.q_mut().set(Cell(0), L2, Action::Call(L1), -1.0);
    b.q_mut().set(Cell(0), L2, Action::Move(Move::E), -40.0);
    let limits = EpisodeLimits {
        calls: false,
        budget: 1,
        ..LIMITS
    };
    let out = b.episode(Cell(0), L2, limits, &mut seeded_stream(1, 2, 3), &mut ());
    assert_eq!((out.calls, out.steps), (0, 1));
    // Its own landmark's option is never drawn, however good it looks.
    let mut b = Options::with_table(&env, greedy(1), OptionPolicy::Oracle, flat_table(&env));
    b.q_mut().set(Cell(0), L2, Action::Call(L0), 10.0);
    b.q_mut().set(Cell(0), L2, Action::Call(L2), -1.0);
    let out = b.episode(Cell(0), L2, LIMITS, &mut seeded_stream(1, 2, 3), &mut ());
    assert_eq!((out.end, out.steps, out.calls), (EpisodeEnd::Goal, 4, 1));
}

// ---- MAXQ-Q ----

/// The corridor's MAXQ tables: every completion -50 (Root's Navigates 0, as a fresh agent has them).
fn maxq_tables(env: &Env) -> (QTable, QTable) {
    let mut root = flat_table(env);
    // The landmark rows toward the other landmark: (c0, L1) and (c3, L0).
    root.row_mut(Cell(0), L1)[N_MOVES..].fill(0.0);
    root.row_mut(Cell(3), L0)[N_MOVES..].fill(0.0);
    (root, flat_table(env))
}

#[test]
fn maxq_learns_the_completions_of_a_navigate_and_of_the_root() {
    // `#m..m#` toward L1 from c0, greedy. Navigate(L1)'s completions: E = -10 (c0), -5 (c1), -2 (c2),
    // the rest -50, so V(Navigate(L1), c0) = -10 and Q(Root, c0, Navigate(L1)) = -10 + 0 beats the
    // moves (0 + -50). Inside, each move is E, r = -1, V(E, x) = 0 + 0.1 (-1 - 0) = -0.1, and
    //   C(Nav, c0, E) = -10 + 0.1 (V(Nav, c1) + 10) = -10 + 0.1 (-5 + 10) = -9.5
    //   C(Nav, c1, E) = -5 + 0.1 (-2 + 5) = -4.7
    //   C(Nav, c2, E) = -2 + 0.1 (0 + 2) = -1.8           (c3 is L1: V(Nav, c3) = 0)
    // The goal is reached inside: Root's completion is toward Rc alone, C(Root, c0, Nav) = 0.1 x -1.
    let env = env(CORRIDOR);
    let (root, mut nav) = maxq_tables(&env);
    nav.set(Cell(0), L1, Action::Move(Move::E), -10.0);
    nav.set(Cell(1), L1, Action::Move(Move::E), -5.0);
    nav.set(Cell(2), L1, Action::Move(Move::E), -2.0);
    let mut b = Maxq::with_tables(&env, greedy(1), root, nav);
    let out = b.episode(Cell(0), L1, LIMITS, &mut seeded_stream(1, 2, 3), &mut ());
    assert_eq!(
        (out.end, out.steps, out.calls, out.virtual_transitions),
        (EpisodeEnd::Goal, 3, 1, 1)
    );
    for x in [Cell(0), Cell(1), Cell(2)] {
        close(b.move_value(x, Move::E), -0.1);
    }
    close(b.navigate_completion(Cell(0), L1, Move::E), -9.5);
    close(b.navigate_completion(Cell(1), L1, Move::E), -4.7);
    close(b.navigate_completion(Cell(2), L1, Move::E), -1.8);
    close(b.root_completion(Cell(0), L1, Action::Call(L1)), -0.1);
}

#[test]
fn maxq_learns_the_root_completion_of_a_move() {
    // In pre-training (no Navigate) from c1 toward L1, greedy, C(Root, c1, E) = -3, C(Root, c2, E) = -1:
    //   c1 -E-> c2: C(Root, c1, E) = -3 + 0.1 (V(Root, c2) + 3) = -3 + 0.1 (-0.0 - 1 + 3) = -2.8
    //   c2 -E-> c3: C(Root, c2, E) = -1 + 0.1 (0 + 1) = -0.9
    // V(Root, c2) is Q(Root, c2, E) = V(E, c2) + C = 0 - 1 when it is read (V(E, c2) is still 0).
    let env = env(CORRIDOR);
    let (mut root, nav) = maxq_tables(&env);
    root.set(Cell(1), L1, Action::Move(Move::E), -3.0);
    root.set(Cell(2), L1, Action::Move(Move::E), -1.0);
    let mut b = Maxq::with_tables(&env, greedy(1), root, nav);
    let limits = EpisodeLimits { calls: false, ..LIMITS };
    let out = b.episode(Cell(1), L1, limits, &mut seeded_stream(1, 2, 3), &mut ());
    assert_eq!((out.end, out.steps, out.calls), (EpisodeEnd::Goal, 2, 0));
    close(b.root_completion(Cell(1), L1, Action::Move(Move::E)), -2.8);
    close(b.root_completion(Cell(2), L1, Action::Move(Move::E)), -0.9);
    close(b.move_value(Cell(1), Move::E), -0.1);
}

// ---- identities ----

/// RGoal at S = 0 with pre-training, a variant, and the baseline `method` of the same learning.
fn flat_pair(method: Method) -> (RunConfig, RunConfig) {
    let rgoal = RunConfig {
        steps: 40_000,
        bin: 5_000,
        depth: 0,
        pretrain: 10,
        ..RunConfig::default()
    };
    let baseline = RunConfig {
        method,
        ..rgoal.clone()
    };
    (rgoal, baseline)
}

#[test]
fn dyna_without_planning_is_rgoal_at_depth_0_bit_for_bit() {
    let env = Env::new(rgoal::Maze::load(MAP.as_ref()).unwrap());
    let (rgoal, dyna) = flat_pair(Method::Dyna);
    for index in 0..3 {
        let seed = RunSeed { base: 2019, index };
        let want = run(&env, &rgoal, seed).unwrap();
        let params = dyna.baseline_params();
        let got = run_with_stream_of(&env, &dyna, &rgoal, seed, |rng| Baseline::new(&env, params, rng)).unwrap();
        assert_eq!(got, want, "seed {index}");
    }
}

#[test]
fn all_goals_without_the_other_goals_is_rgoal_at_depth_0_bit_for_bit() {
    let env = Env::new(rgoal::Maze::load(MAP.as_ref()).unwrap());
    let (rgoal, all_goals) = flat_pair(Method::AllGoals);
    for target in [Target::Sarsa, Target::QLearning] {
        let rgoal = RunConfig {
            target,
            ..rgoal.clone()
        };
        let all_goals = RunConfig {
            target,
            ..all_goals.clone()
        };
        let seed = RunSeed { base: 7, index: 1 };
        let want = run(&env, &rgoal, seed).unwrap();
        let (p, init) = (all_goals.agent_params(), all_goals.q_init());
        let got = run_with_stream_of(&env, &all_goals, &rgoal, seed, |rng| {
            Baseline::AllGoals(AllGoals::without_other_goals(Agent::new(&env, p, init, rng)))
        })
        .unwrap();
        assert_eq!(got, want, "{target}");
        // And with them it learns something else from the same stream.
        let p = all_goals.baseline_params();
        let other = run_with_stream_of(&env, &all_goals, &rgoal, seed, |rng| Baseline::new(&env, p, rng)).unwrap();
        assert_ne!(other.windows, want.windows);
    }
}

// ---- invariants ----

/// Sees every transition and the final table, and checks as it goes that no option (or Navigate) is
/// started inside another, and that a move inside one heads for its landmark.
#[derive(Default)]
struct Watch {
    inside: Option<rgoal::world::Landmark>,
    landmark_cells: Vec<Cell>,
    moves: std::collections::BTreeSet<(u32, usize)>,
    last: Option<QTable>,
    transitions: u64,
}

impl Observer for Watch {
    fn wants_tables(&self) -> bool {
        true
    }
    fn episode_start(&mut self, _e: &EpisodeStart) {
        self.inside = None;
    }
    fn transition(&mut self, t: &Transition) {
        self.transitions += 1;
        match t.a {
            Action::Call(m) => {
                assert_eq!(self.inside, None, "an option started inside an option: {t:?}");
                assert!(
                    self.landmark_cells.contains(&t.s),
                    "an option started off a landmark: {t:?}"
                );
                self.inside = Some(m);
            }
            Action::Move(mv) => {
                self.moves.insert((t.s.0, mv.index()));
                if t.depth == 1 {
                    assert_eq!(
                        self.inside,
                        Some(t.g),
                        "a move inside an option toward another landmark"
                    );
                    if self.landmark_cells[t.g.index()] == t.s2 {
                        self.inside = None;
                    }
                } else {
                    assert_eq!(self.inside, None, "a top-level move inside an option: {t:?}");
                }
            }
            Action::Ret => panic!("no baseline takes RET: {t:?}"),
        }
    }
    fn run_end(&mut self, q: &QTable) {
        self.last = Some(q.clone());
    }
}

fn method_config(method: Method, options: OptionPolicy, planning: u32) -> RunConfig {
    RunConfig {
        steps: 6_000,
        bin: 2_000,
        pretrain: 2,
        depth: method.fixed_depth().unwrap(),
        method,
        options,
        planning,
        ..RunConfig::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Every method, any seed: Q(g, g, .) never changes from 0, no option or Navigate nests, and the
    /// run is the same run again.
    #[test]
    fn every_baseline_keeps_its_invariants(seed in 0u64..1_000_000, which in 0usize..5) {
        let env = Env::new(rgoal::Maze::load(MAP.as_ref()).unwrap());
        let (method, options, planning) = [
            (Method::AllGoals, OptionPolicy::Learned, 0),
            (Method::Dyna, OptionPolicy::Learned, 3),
            (Method::Options, OptionPolicy::Learned, 0),
            (Method::Options, OptionPolicy::Oracle, 0),
            (Method::Maxq, OptionPolicy::Learned, 0),
        ][which];
        let config = method_config(method, options, planning);
        let cells: Vec<Cell> = env.maze().landmarks().map(|l| env.landmark_cell(l)).collect();
        let mut watch = Watch { landmark_cells: cells.clone(), ..Watch::default() };
        let seed = RunSeed { base: seed, index: 0 };
        let result = run_observed(&env, &config, seed, &mut watch).unwrap();
        prop_assert_eq!(result.counters.steps, 6_000);
        let q = watch.last.take().unwrap();
        for (g, &cell) in cells.iter().enumerate() {
            let g = rgoal::world::Landmark(g as u32);
            prop_assert!(q.row(cell, g).iter().all(|&v| v == 0.0), "Q(g, g, .) changed for {:?}", g);
        }
        prop_assert!(watch.transitions > 0);
        prop_assert_eq!(result, run(&env, &config, seed).unwrap());
    }

    /// Dyna's model holds exactly the pairs tried, each with what the maze gave.
    #[test]
    fn the_model_holds_only_what_was_seen(seed in 0u64..1_000_000) {
        let env = Env::new(rgoal::Maze::load(MAP.as_ref()).unwrap());
        let mut rng = seeded_stream(seed, 1, 0);
        let mut b = Dyna::new(Agent::new(&env, params(0), rgoal::agent::QInit::default(), &mut rng), 2);
        let cells: Vec<Cell> = env.maze().landmarks().map(|l| env.landmark_cell(l)).collect();
        let mut watch = Watch { landmark_cells: cells, ..Watch::default() };
        let limits = EpisodeLimits { calls: false, budget: 400, ..LIMITS };
        for k in 0..3u32 {
            let (start, goal) = (Cell(k * 7 % env.n_cells() as u32), rgoal::world::Landmark(k % 3));
            b.episode(start, goal, limits, &mut rng, &mut watch);
        }
        let tried: std::collections::BTreeSet<(u32, usize)> =
            b.model().tried().map(|(s, a)| (s.0, a.index())).collect();
        prop_assert_eq!(&tried, &watch.moves);
        for (s, a) in b.model().tried() {
            let (s2, r) = env.step(s, a);
            prop_assert_eq!(b.model().get(s, a), Some((r, s2)));
        }
    }
}

// ---- refusals ----

#[test]
fn a_baseline_refuses_the_rgoal_switches_that_do_not_apply_by_name() {
    let map = crate::common::map("paper-fig4.txt");
    let run = |extra: &[&str], culprit: &str| {
        let mut args = vec!["run", "--map", map.as_str(), "--steps", "1000", "--bin", "1000"];
        args.extend_from_slice(extra);
        refused(&args, culprit);
    };
    run(&["--method", "dyna"], "set depth = 0");
    run(&["--method", "options", "--depth", "1", "--think", "3"], "think = 3");
    run(
        &["--method", "maxq", "--depth", "1", "--stack", "false"],
        "stack = false",
    );
    run(
        &["--method", "all-goals", "--depth", "0", "--call-cost", "-2"],
        "call_cost = -2",
    );
    run(&["--planning", "4"], "planning = 4");
    run(
        &["--method", "dyna", "--depth", "0", "--options", "oracle"],
        "options = oracle",
    );
    run(
        &["--method", "maxq", "--depth", "1", "--target", "q-learning"],
        "target",
    );
    run(&["--method", "maxq", "--depth", "1", "--greedy", "5"], "greedy");
    run(
        &[
            "--method",
            "options",
            "--depth",
            "1",
            "--options",
            "oracle",
            "--greedy",
            "all",
        ],
        "greedy",
    );
}
