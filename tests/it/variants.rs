//! The variants (`rgoal::agent::variant`) on hand-worked examples, exact numbers for one update each, and their
//! defining properties: the stackless agent never pushes and resets to G at every subgoal; S = 0 is
//! plain Sarsa step for step.

use std::path::Path;

use crate::common::{CORRIDOR, FOUR, HAND_ROW, L0, L1, L2, L3, LIMITS, THREE, close, env, flat_table};
use rgoal::agent::{Action, QInit, QTable};
use rgoal::agent::{Agent, AgentParams, EpisodeLimits, EpisodeStart, Mode, Observer, Transition};
use rgoal::agent::{BetaSchedule, Policy, Start, Target, ValueTerm, Variant};
use rgoal::base::rng::{seeded_stream, uniform_below};
use rgoal::policy;
use rgoal::run::{RunConfig, RunSeed, run_observed, run_reference};
use rgoal::world::{Cell, Landmark, Maze};
use rgoal::world::{Env, Move, N_MOVES};

const E: Action = Action::Move(Move::E);

fn agent<'e>(env: &'e Env, depth: u32, variant: Variant) -> Agent<'e> {
    let params = AgentParams {
        depth,
        variant,
        ..AgentParams::default()
    };
    Agent::with_table(env, params, flat_table(env))
}

fn stackless() -> Variant {
    Variant {
        stack: false,
        ..Variant::default()
    }
}

#[test]
fn stackless_v_term_is_the_difference_of_values_toward_the_goal() {
    // Goal G = L2. From (c0, L1) the agent calls C_0: s' = c0 = L0's cell, so a' = RET (Q = 0), and
    // V = V_G(L0) - V_G(L1) = E[row (c0, L2)] - E[row (c2, L2)] = -6 - (-2) = -4 (rows of equal entries
    // have their value as expectation):
    //   Q = -50 + 0.1 * (-1 + 0 - (-50) + (-4)) = -45.5.
    let env = env(THREE);
    let mut a = agent(&env, 100, stackless());
    a.q_mut().row_mut(Cell(0), L2).fill(-6.0);
    a.q_mut().row_mut(Cell(2), L2).fill(-2.0);
    a.set_episode(L2, true);
    close(a.v_term(L1, L0), -4.0);
    a.update(Cell(0), L1, Action::Call(L0), -1.0, Cell(0), L0, Action::Ret);
    close(a.q().get(Cell(0), L1, Action::Call(L0)), -45.5);
    // A call toward G itself: V_G(G) = 0, so V = 0 - V_G(L1) = 2.
    close(a.v_term(L1, L2), 2.0);

    // The paper's agent on the same transition: V_{L1}(L0) = E[row (c0, L1)] = -50 (all -50):
    //   Q = -50 + 0.1 * (-1 + 0 + 50 - 50) = -50.1.
    let mut b = agent(&env, 100, Variant::default());
    b.q_mut().row_mut(Cell(0), L2).fill(-6.0);
    b.q_mut().row_mut(Cell(2), L2).fill(-2.0);
    b.set_episode(L2, true);
    b.update(Cell(0), L1, Action::Call(L0), -1.0, Cell(0), L0, Action::Ret);
    close(b.q().get(Cell(0), L1, Action::Call(L0)), -50.1);
}

/// Records every transition, and the goal of every episode.
#[derive(Default)]
struct Log {
    transitions: Vec<Transition>,
    goals: Vec<Landmark>,
    /// The goal of the episode of each transition.
    goal_of: Vec<Landmark>,
    starts: Vec<EpisodeStart>,
}

impl Observer for Log {
    fn transition(&mut self, t: &Transition) {
        self.transitions.push(*t);
        self.goal_of.push(*self.goals.last().unwrap_or(&Landmark(u32::MAX)));
    }
    fn episode_start(&mut self, e: &EpisodeStart) {
        self.goals.push(e.goal);
        self.starts.push(*e);
    }
}

#[test]
fn stackless_episode_with_nested_calls_resets_to_the_goal_by_hand() {
    // Every row is -200 but for one entry, so every choice is certain (the others weigh exp(-100) = 0).
    let env = env(FOUR);
    let mut a = agent(&env, 2, stackless());
    let set = |a: &mut Agent, s: u32, g: Landmark, act: Action, v: f32| {
        let mut q = a.q_mut();
        let row = q.row_mut(Cell(s), g);
        row.fill(-200.0);
        row[act.column().unwrap()] = v;
    };
    set(&mut a, 0, L3, Action::Call(L2), -8.0);
    set(&mut a, 0, L2, Action::Call(L1), -6.0);
    set(&mut a, 0, L1, E, -1.5);
    set(&mut a, 1, L1, E, -0.5);
    set(&mut a, 2, L3, E, -3.0);
    set(&mut a, 3, L3, E, -2.5);
    set(&mut a, 4, L3, E, -1.8);
    set(&mut a, 5, L3, E, -0.6);
    let mut log = Log::default();
    let out = a.episode(Cell(0), L3, Mode::Real, LIMITS, &mut seeded_stream(1, 2, 3), &mut log);
    assert_eq!((out.steps, out.calls, out.virtual_transitions), (6, 2, 3));
    let seen: Vec<_> = log
        .transitions
        .iter()
        .map(|t| (t.s.0, t.g, t.a, t.s2.0, t.g2, t.depth))
        .collect();
    assert_eq!(
        seen,
        vec![
            (0, L3, Action::Call(L2), 0, L2, 0),
            (0, L2, Action::Call(L1), 0, L1, 0),
            (0, L1, E, 1, L1, 0),
            (1, L1, E, 2, L1, 0),
            // At L1 the subgoal resets to G = L3, not to L2 as a stack would pop.
            (2, L1, Action::Ret, 2, L3, 0),
            (2, L3, E, 3, L3, 0),
            (3, L3, E, 4, L3, 0),
            (4, L3, E, 5, L3, 0),
            (5, L3, E, 6, L3, 0),
        ]
    );
    let q = a.q();
    // First call: V = V_G(L2) - V_G(L3) = E[row (c4, L3)] - 0 = -1.8; a' = C_1 with Q = -6:
    //   Q = -8 + 0.1 * (-1 + (-6) - (-8) + (-1.8)) = -8.08.
    close(q.get(Cell(0), L3, Action::Call(L2)), -8.08);
    // Nested call: V = V_G(L1) - V_G(L2) = E[row (c2, L3)] - E[row (c4, L3)] = -3 - (-1.8) = -1.2:
    //   Q = -6 + 0.1 * (-1 + (-1.5) - (-6) + (-1.2)) = -5.77.
    close(q.get(Cell(0), L2, Action::Call(L1)), -5.77);
    // After the reset: Q(c2, L3, E) = -3 + 0.1 * (-1 + (-2.5) + 3) = -3.05.
    close(q.get(Cell(2), L3, E), -3.05);
}

#[test]
fn stackless_never_pushes_and_resets_to_the_goal_at_every_subgoal() {
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let config = RunConfig {
        steps: 100_000,
        bin: 10_000,
        depth: 100,
        think: 1,
        stack: false,
        ..RunConfig::default()
    };
    let mut log = Log::default();
    run_observed(&env, &config, RunSeed { base: 3, index: 0 }, &mut log).unwrap();
    let (mut rets, mut nested) = (0, 0);
    for (t, &goal) in log.transitions.iter().zip(&log.goal_of) {
        assert_eq!(t.depth, 0, "the stackless agent pushed: {t:?}");
        if t.a == Action::Ret {
            assert_eq!(t.g2, goal, "a return that did not reset to the goal: {t:?}");
            rets += 1;
        }
        if matches!(t.a, Action::Call(_)) && t.g != goal {
            nested += 1;
        }
    }
    assert!(rets > 1000 && nested > 100, "{rets} returns, {nested} nested calls");
}

/// Steps two agents through the same episodes with the same random stream and returns their
/// transitions.
fn same_stream(env: &Env, a: &mut Agent, b: &mut Agent, episodes: usize) -> (Vec<Transition>, Vec<Transition>) {
    let env_landmarks = env.n_landmarks() as u32;
    let (mut la, mut lb) = (Log::default(), Log::default());
    let (mut ra, mut rb) = (seeded_stream(5, 6, 7), seeded_stream(5, 6, 7));
    for _ in 0..episodes {
        let (s, g) = (
            uniform_below(&mut ra, env_landmarks),
            uniform_below(&mut ra, env_landmarks),
        );
        assert_eq!(
            (s, g),
            (
                uniform_below(&mut rb, env_landmarks),
                uniform_below(&mut rb, env_landmarks)
            )
        );
        let start = env.landmark_cell(Landmark(s));
        for mode in [Mode::Thought, Mode::Real] {
            a.episode(start, Landmark(g), mode, LIMITS, &mut ra, &mut la);
            b.episode(start, Landmark(g), mode, LIMITS, &mut rb, &mut lb);
        }
    }
    (la.transitions, lb.transitions)
}

#[test]
fn stackless_with_one_level_is_the_stack_with_one_level() {
    // With S = 1 a call is made only from the goal G, so a stack would pop G: the two agents coincide,
    // V terms included (V_G(m) - V_G(G) = V_G(m)).
    let env = Env::new(Maze::load(Path::new("maps/four-rooms.txt")).unwrap());
    let mut rng = seeded_stream(1, 1, 1);
    let q = QTable::new(
        &env,
        QInit {
            value: -50.0,
            noise: 0.01,
        },
        &mut rng,
    );
    let params = |stack| AgentParams {
        depth: 1,
        variant: Variant {
            stack,
            ..Variant::default()
        },
        ..AgentParams::default()
    };
    let mut a = Agent::with_table(&env, params(true), q.clone());
    let mut b = Agent::with_table(&env, params(false), q);
    let (ta, tb) = same_stream(&env, &mut a, &mut b, 300);
    assert!(ta.iter().filter(|t| matches!(t.a, Action::Call(_))).count() > 100);
    // The same transitions and updates; only the reported stack depth differs (no stack is kept).
    let strip = |t: &Transition| Transition { depth: 0, ..*t };
    assert_eq!(ta.len(), tb.len());
    assert!(ta.iter().map(strip).eq(tb.iter().map(strip)));
    assert!(tb.iter().all(|t| t.depth == 0));
    assert_eq!(a.q().values(), b.q().values());
}

/// Plain Sarsa written from scratch, with no calls at all: a table of 8 moves per (cell, goal).
struct Sarsa<'e> {
    env: &'e Env,
    q: Vec<[f32; N_MOVES]>,
    alpha: f32,
    beta: f32,
}

impl Sarsa<'_> {
    fn episode(
        &mut self,
        start: Cell,
        goal: Landmark,
        rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
    ) -> Vec<(u32, usize, u32)> {
        let (l, goal_cell) = (self.env.n_landmarks(), self.env.landmark_cell(goal));
        let idx = |s: Cell| s.index() * l + goal.index();
        let mut path = Vec::new();
        let mut s = start;
        if s == goal_cell {
            return path;
        }
        let mut a = policy::sample(&self.q[idx(s)], self.beta, rng);
        loop {
            let (s2, r) = self.env.step(s, Move::ALL[a]);
            let (a2, q_next) = if s2 == goal_cell {
                (usize::MAX, 0.0)
            } else {
                let a2 = policy::sample(&self.q[idx(s2)], self.beta, rng);
                (a2, self.q[idx(s2)][a2])
            };
            let q = &mut self.q[idx(s)][a];
            *q += self.alpha * (r + q_next - *q + 0.0);
            path.push((s.0, a, s2.0));
            if s2 == goal_cell {
                return path;
            }
            (s, a) = (s2, a2);
        }
    }
}

#[test]
fn depth_zero_is_plain_sarsa_step_for_step() {
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let mut rng = seeded_stream(9, 9, 9);
    let params = AgentParams {
        depth: 0,
        ..AgentParams::default()
    };
    let mut rgoal = Agent::new(&env, params, QInit::default(), &mut rng);
    let l = env.n_landmarks();
    let mut sarsa = Sarsa {
        env: &env,
        q: (0..env.n_cells() * l)
            .map(|i| {
                let row = rgoal.q().row(Cell((i / l) as u32), Landmark((i % l) as u32));
                row[..N_MOVES].try_into().unwrap()
            })
            .collect(),
        alpha: params.alpha,
        beta: params.beta,
    };
    let (mut ra, mut rb) = (rng.clone(), rng);
    let mut steps = 0;
    for _ in 0..200 {
        let (s, g) = (uniform_below(&mut ra, l as u32), uniform_below(&mut ra, l as u32));
        uniform_below(&mut rb, l as u32);
        uniform_below(&mut rb, l as u32);
        let start = env.landmark_cell(Landmark(s));
        let mut log = Log::default();
        let limits = EpisodeLimits {
            max_steps: u64::MAX,
            max_virtual: u64::MAX,
            ..LIMITS
        };
        rgoal.episode(start, Landmark(g), Mode::Real, limits, &mut ra, &mut log);
        let theirs: Vec<(u32, usize, u32)> = log
            .transitions
            .iter()
            .map(|t| match t.a {
                Action::Move(m) => (t.s.0, m.index(), t.s2.0),
                other => panic!("S = 0 took {other:?}"),
            })
            .collect();
        assert_eq!(theirs, sarsa.episode(start, Landmark(g), &mut rb));
        steps += theirs.len();
    }
    assert!(steps > 10_000, "{steps} steps");
    for i in 0..env.n_cells() * l {
        let row = rgoal.q().row(Cell((i / l) as u32), Landmark((i % l) as u32));
        assert_eq!(&row[..N_MOVES], &sarsa.q[i][..]);
    }
}

#[test]
fn epsilon_greedy_v_term_and_choice_by_hand() {
    // V under epsilon-greedy with epsilon = 0.1 of the hand row: the mean of its 10 entries is -3.7, its
    // max -2, so V = 0.1 * -3.7 + 0.9 * -2 = -2.17. The call C_0 from (c0, L1) returns at once:
    //   Q = -3 + 0.1 * (-1 + 0 - (-3) + (-2.17)) = -3.017.
    let env = env(CORRIDOR);
    let variant = Variant {
        policy: Policy::EpsilonGreedy,
        epsilon: 0.1,
        ..Variant::default()
    };
    let mut a = agent(&env, 100, variant);
    a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    close(a.v_term(L1, L0), -2.17);
    a.update(Cell(0), L1, Action::Call(L0), -1.0, Cell(0), L0, Action::Ret);
    close(a.q().get(Cell(0), L1, Action::Call(L0)), -3.017);

    // With epsilon = 0 the choice is the argmax (E); with epsilon = 1 every available action is drawn.
    let mut greedy = agent(
        &env,
        100,
        Variant {
            epsilon: 0.0,
            ..variant
        },
    );
    greedy.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    let mut rng = seeded_stream(1, 2, 3);
    assert!((0..200).all(|_| greedy.choose(Cell(0), L1, true, &mut rng) == E));
    let mut uniform = agent(
        &env,
        100,
        Variant {
            epsilon: 1.0,
            ..variant
        },
    );
    uniform.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    let mut seen = [0u32; 10];
    for _ in 0..5000 {
        seen[uniform.choose(Cell(0), L1, true, &mut rng).column().unwrap()] += 1;
    }
    // Each of the 10 available actions is drawn about 500 times.
    assert!(seen.iter().all(|&n| (400..600).contains(&n)), "{seen:?}");
}

#[test]
fn q_learning_available_target_is_the_best_available_action_by_hand() {
    let env = env(CORRIDOR);
    let variant = Variant {
        target: Target::QLearningAvailable,
        ..Variant::default()
    };
    // (c1, L1) --E--> (c2, L1), the next action drawn is W (Q = -50), but E from c2 has Q = -1:
    //   Sarsa:      Q = -50 + 0.1 * (-1 + (-50) + 50) = -50.1
    //   Q-learning: Q = -50 + 0.1 * (-1 + (-1) + 50) = -45.2
    let w = Action::Move(Move::W);
    for (variant, want) in [(Variant::default(), -50.1), (variant, -45.2)] {
        let mut a = agent(&env, 100, variant);
        a.q_mut().row_mut(Cell(2), L1)[0] = -1.0;
        a.update(Cell(1), L1, E, -1.0, Cell(2), L1, w);
        close(a.q().get(Cell(1), L1, E), want);
    }
    // The max is over the available actions: on a landmark with calls available it includes them
    // (C_0 = -0.5 here), with S = 0 it does not (the best move, E = -2).
    for (depth, want) in [
        (1, -50.0 + 0.1 * (-1.0 - 0.5 + 50.0)),
        (0, -50.0 + 0.1 * (-1.0 - 2.0 + 50.0)),
    ] {
        let mut a = agent(&env, depth, variant);
        let mut row = HAND_ROW;
        row[8] = -0.5;
        a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&row);
        a.set_episode(L1, true);
        a.update(Cell(1), L1, w, -1.0, Cell(0), L1, E);
        close(a.q().get(Cell(1), L1, w), want);
    }
    // A move into the subgoal still has the target 0 (RET): -50 + 0.1 * (-1 + 0 + 50) = -45.1.
    let mut a = agent(&env, 100, variant);
    a.update(Cell(2), L1, E, -1.0, Cell(3), L1, Action::Ret);
    close(a.q().get(Cell(2), L1, E), -45.1);
}

/// The authors' switch takes the max over the whole stored row: on a landmark its calls count even when
/// the stack is full (S = 1 with one subgoal pushed) or calls are off (pre-training), where the
/// available-actions target leaves them out.
#[test]
fn q_learning_target_is_the_max_of_the_whole_row_even_where_calls_are_not_available() {
    let env = env(CORRIDOR);
    let (authors, available) = (
        Variant {
            target: Target::QLearning,
            ..Variant::default()
        },
        Variant {
            target: Target::QLearningAvailable,
            ..Variant::default()
        },
    );
    let w = Action::Move(Move::W);
    // Row (c0, L1): the best move is E = -2, the call C_0 = -0.5 (a landmark cell's row).
    let mut row = HAND_ROW;
    row[8] = -0.5;
    // (c1, L1) --W--> (c0, L1), the next action E:
    //   authors' target:  -50 + 0.1 * (-1 + (-0.5) + 50) = -45.15 (the call counts)
    //   available target: -50 + 0.1 * (-1 + (-2) + 50)   = -45.3  (no call available)
    let full = |variant: Variant| {
        // S = 1 and one subgoal on the stack: the stack is full, no call is available at c0.
        let mut a = agent(&env, 1, variant);
        a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&row);
        a.set_episode(L1, true);
        a.push_subgoal(L0);
        assert!(!a.calls_available(Cell(0), true));
        a
    };
    for (variant, want) in [(authors, -45.15), (available, -45.3)] {
        let mut a = full(variant);
        a.update(Cell(1), L1, w, -1.0, Cell(0), L1, E);
        close(a.q().get(Cell(1), L1, w), want);
    }
    // Calls off (pre-training), S = 100: the same difference.
    for (variant, want) in [(authors, -45.15), (available, -45.3)] {
        let mut a = agent(&env, 100, variant);
        a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&row);
        a.set_episode(L1, false);
        a.update(Cell(1), L1, w, -1.0, Cell(0), L1, E);
        close(a.q().get(Cell(1), L1, w), want);
    }
    // Off a landmark the row holds only moves, and both agree: (c1, L1) -> (c2, L1) with E = -1 at c2.
    for variant in [authors, available] {
        let mut a = agent(&env, 100, variant);
        a.q_mut().row_mut(Cell(2), L1)[0] = -1.0;
        a.update(Cell(1), L1, E, -1.0, Cell(2), L1, w);
        close(a.q().get(Cell(1), L1, E), -45.2);
    }
    // And RET is still 0.
    let mut a = agent(&env, 100, authors);
    a.update(Cell(2), L1, E, -1.0, Cell(3), L1, Action::Ret);
    close(a.q().get(Cell(2), L1, E), -45.1);
}

#[test]
fn max_v_term_by_hand() {
    // V = the row's max, -2: Q = -3 + 0.1 * (-1 + 0 - (-3) + (-2)) = -3.
    let env = env(CORRIDOR);
    let mut a = agent(
        &env,
        100,
        Variant {
            value: ValueTerm::Max,
            ..Variant::default()
        },
    );
    a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    close(a.v_term(L1, L0), -2.0);
    a.update(Cell(0), L1, Action::Call(L0), -1.0, Cell(0), L0, Action::Ret);
    close(a.q().get(Cell(0), L1, Action::Call(L0)), -3.0);
    // Max with epsilon-greedy is still the max.
    let b = agent(
        &env,
        100,
        Variant {
            value: ValueTerm::Max,
            policy: Policy::EpsilonGreedy,
            ..Variant::default()
        },
    );
    let mut b = b;
    b.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    close(b.v_term(L1, L0), -2.0);
}

#[test]
fn beta_changes_the_v_term_as_a_schedule_sets_it() {
    // The hand row's expectation at beta = 2, by hand: weights relative to the max -2 are 1 (E),
    // 8 x e^-4 (7 moves and C_1), e^-2 (C_0).
    let env = env(CORRIDOR);
    let mut a = agent(&env, 100, Variant::default());
    a.q_mut().row_mut(Cell(0), L1).copy_from_slice(&HAND_ROW);
    let (e2, e4) = ((-2.0f64).exp(), (-4.0f64).exp());
    let v2 = (-2.0 - 4.0 * 8.0 * e4 - 3.0 * e2) / (1.0 + 8.0 * e4 + e2);
    a.set_beta(2.0);
    close(a.v_term(L1, L0), v2);
    // The schedule's beta at a step (linear from 0.5 to 2 over 1000 steps: 2 at step 1000).
    assert_eq!(BetaSchedule::Linear.at(0.5, 2.0, 1000, 1000), 2.0);
    assert_eq!(BetaSchedule::Linear.at(0.5, 2.0, 500, 1000), 1.25);
}

#[test]
fn a_start_anywhere_episode_by_hand_and_in_a_run() {
    // From c1, a floor cell, toward L1 (c3), with E certain: the first update is a move between floor
    // cells, Q(c1, L1, E) = -1 + 0.1 * (-1 + (-1) - (-1)) = -1.1.
    let env = env(CORRIDOR);
    let mut a = agent(&env, 100, Variant::default());
    for c in [1, 2] {
        let mut q = a.q_mut();
        let row = q.row_mut(Cell(c), L1);
        row.fill(-300.0);
        row[0] = -1.0;
    }
    let mut log = Log::default();
    let out = a.episode(Cell(1), L1, Mode::Real, LIMITS, &mut seeded_stream(1, 1, 1), &mut log);
    assert_eq!(out.steps, 2);
    close(a.q().get(Cell(1), L1, E), -1.1);

    // In a run: main-phase episodes start on floor cells too, pre-training still on landmarks.
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let config = RunConfig {
        steps: 60_000,
        bin: 10_000,
        depth: 4,
        pretrain: 20,
        start: Start::Anywhere,
        ..RunConfig::default()
    };
    let mut log = Log::default();
    run_observed(&env, &config, RunSeed { base: 1, index: 0 }, &mut log).unwrap();
    let on_landmark = |e: &EpisodeStart| env.maze().landmark_at(e.start).is_some();
    let main: Vec<_> = log.starts.iter().filter(|e| !e.pretrain).collect();
    assert!(log.starts.iter().filter(|e| e.pretrain).all(on_landmark));
    let off = main.iter().filter(|e| !on_landmark(e)).count();
    // 20 of 329 cells are landmarks: about 94% of the starts are elsewhere.
    assert!(
        off * 100 > main.len() * 85,
        "{off} of {} starts off landmarks",
        main.len()
    );
}

#[test]
fn variant_runs_are_deterministic_and_differ_from_the_paper_agent() {
    let env = Env::new(Maze::load(Path::new("maps/four-rooms.txt")).unwrap());
    let base = RunConfig {
        steps: 30_000,
        bin: 3_000,
        depth: 4,
        think: 1,
        ..RunConfig::default()
    };
    let seed = RunSeed { base: 1, index: 0 };
    let paper = run_observed(&env, &base, seed, &mut ()).unwrap();
    for config in [
        RunConfig {
            stack: false,
            ..base.clone()
        },
        RunConfig {
            policy: Policy::EpsilonGreedy,
            epsilon: 0.2,
            ..base.clone()
        },
        RunConfig {
            target: Target::QLearningAvailable,
            ..base.clone()
        },
        RunConfig {
            target: Target::QLearning,
            ..base.clone()
        },
        RunConfig {
            value: ValueTerm::Max,
            ..base.clone()
        },
        RunConfig {
            start: Start::Anywhere,
            ..base.clone()
        },
        RunConfig {
            beta_schedule: BetaSchedule::Geometric,
            beta: 0.5,
            beta_end: 4.0,
            ..base.clone()
        },
    ] {
        let a = run_observed(&env, &config, seed, &mut ()).unwrap();
        let b = run_reference(&env, &config, seed, &mut ()).unwrap();
        assert_eq!(a, b, "{config:?}");
        assert_eq!(a.counters.steps, 30_000);
        assert_ne!(a, paper, "{config:?} gave the paper agent's run");
    }
    // epsilon has no effect under softmax, and does not change the run (nor its random stream).
    let same = run_observed(
        &env,
        &RunConfig {
            epsilon: 0.7,
            ..base.clone()
        },
        seed,
        &mut (),
    )
    .unwrap();
    assert_eq!(same, paper);
}

/// Why the authors' Q-learning switch stalls at S = 4 (the README's account, measured): with the stack
/// full, a landmark's calls cannot be taken, but their values still enter the target through the max over
/// the whole row, so a landmark looks as good as its best call, which the agent cannot make: the moves
/// that lead into landmarks are overvalued, and the agent is drawn to landmarks it cannot call from. Release only (1M steps of the reference agent per target):
///     cargo test --release --test it -- variants::why --nocapture
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: cargo test --release --test it -- variants::why"
)]
fn why_the_authors_q_learning_target_stalls_with_a_shallow_stack() {
    /// Counts updates whose next state is a landmark with a full stack, and keeps the final table.
    #[derive(Default)]
    struct FullStack {
        env_landmarks: Vec<bool>,
        depth: usize,
        updates: u64,
        into_full_landmark: u64,
        table: Option<QTable>,
    }
    impl Observer for FullStack {
        fn wants_tables(&self) -> bool {
            true
        }
        fn transition(&mut self, t: &Transition) {
            if t.updated {
                self.updates += 1;
                if self.env_landmarks[t.s2.index()] && t.depth >= self.depth {
                    self.into_full_landmark += 1;
                }
            }
        }
        fn run_end(&mut self, q: &QTable) {
            self.table = Some(q.clone());
        }
    }
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let maze = env.maze();
    let landmarks: Vec<bool> = maze.cells().map(|c| maze.landmark_at(c).is_some()).collect();
    let mut seen = Vec::new();
    for target in [Target::QLearning, Target::QLearningAvailable] {
        let config = RunConfig {
            steps: 3_000_000,
            depth: 4,
            target,
            ..RunConfig::default()
        };
        let mut o = FullStack {
            env_landmarks: landmarks.clone(),
            depth: 4,
            ..FullStack::default()
        };
        let result = run_observed(&env, &config, RunSeed { base: 2019, index: 0 }, &mut o).unwrap();
        let q = o.table.unwrap();
        // Over the landmark rows (s a landmark, s != g): how far the best call is above the best move.
        let (mut gap, mut rows, mut call_is_max) = (0.0f64, 0u32, 0u32);
        for s in maze.cells().filter(|&c| maze.landmark_at(c).is_some()) {
            for g in maze.landmarks().filter(|&g| maze.landmark_cell(g) != s) {
                let row = q.row(s, g);
                let best_move = row[..N_MOVES].iter().copied().fold(f32::NEG_INFINITY, f32::max);
                let best_call = row[N_MOVES..].iter().copied().fold(f32::NEG_INFINITY, f32::max);
                gap += f64::from(best_call - best_move);
                call_is_max += u32::from(best_call > best_move);
                rows += 1;
            }
        }
        let share = o.into_full_landmark as f64 / o.updates as f64;
        eprintln!(
            "{target}: {} episodes in 3M steps, {} calls; {:.1}% of updates lead into a landmark with a full stack; \
             in the final table the best call is above the best move in {:.0}% of landmark rows, by {:.1} on average",
            result.counters.episodes,
            result.counters.calls,
            100.0 * share,
            100.0 * f64::from(call_is_max) / f64::from(rows),
            gap / f64::from(rows)
        );
        seen.push((
            result.counters.episodes,
            share,
            f64::from(call_is_max) / f64::from(rows),
        ));
    }
    let (authors, available) = (seen[0], seen[1]);
    // The authors' target makes landmark rows look as good as their best call, so its agent is drawn
    // into landmarks it cannot call from (a full stack) far more often, and ends far fewer episodes.
    assert!(authors.1 > 3.0 * available.1, "{seen:?}");
    assert!(authors.2 > available.2, "{seen:?}");
    assert!(authors.0 * 5 < available.0, "{seen:?}");
}
