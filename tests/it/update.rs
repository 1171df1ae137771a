//! The update rule (Eq. 9) on hand-worked examples: exact numbers for a primitive step, a call with its
//! V term, and a return, first through `Agent::update` and then through whole episodes.

use crate::common::{CORRIDOR, HAND_ROW, L0, L1, L2, LIMITS, THREE, close, env, flat_table};
use rgoal::agent::Action;
use rgoal::agent::{Agent, AgentParams, EpisodeEnd, Mode, Observer, Transition};
use rgoal::base::rng::seeded_stream;
use rgoal::world::Move;
use rgoal::world::{Cell, Landmark};

fn params(depth: u32) -> AgentParams {
    AgentParams {
        alpha: 0.1,
        beta: 1.0,
        call_cost: -1.0,
        depth,
        ..AgentParams::default()
    }
}

#[test]
fn initial_table_of_the_corridor() {
    let env = env(CORRIDOR);
    let q = flat_table(&env);
    // Landmark rows are 8 moves + 2 calls wide, the others 8: (2 * 10 + 2 * 8) * 2 subgoals.
    assert_eq!(q.values().len(), 72);
    assert!(q.row(Cell(0), L0).iter().all(|&v| v == 0.0));
    assert!(q.row(Cell(3), L1).iter().all(|&v| v == 0.0));
    assert!(q.row(Cell(1), L1).iter().all(|&v| v == -50.0));
    assert_eq!(q.get(Cell(1), L1, Action::Call(L0)), f32::NEG_INFINITY);
    assert_eq!(q.get(Cell(1), L1, Action::Ret), 0.0);
}

#[test]
fn primitive_step_into_the_subgoal() {
    // (c2, L1) --E--> (c3, L1) = the subgoal, so a' = RET with Q = 0:
    // Q = -50 + 0.1 * (-1 + 0 - (-50) + 0) = -45.1.
    let env = env(CORRIDOR);
    let mut agent = Agent::with_table(&env, params(100), flat_table(&env));
    agent.update(Cell(2), L1, Action::Move(Move::E), -1.0, Cell(3), L1, Action::Ret);
    close(agent.q().get(Cell(2), L1, Action::Move(Move::E)), -45.1);
}

#[test]
fn primitive_step_between_floor_cells() {
    // (c1, L1) --E--> (c2, L1), a' = E with Q = -50: Q = -50 + 0.1 * (-1 - 50 + 50 + 0) = -50.1.
    let env = env(CORRIDOR);
    let mut agent = Agent::with_table(&env, params(100), flat_table(&env));
    let e = Action::Move(Move::E);
    agent.update(Cell(1), L1, e, -1.0, Cell(2), L1, e);
    close(agent.q().get(Cell(1), L1, e), -50.1);
}

/// Row (c0, L1) of the hand-worked call: E = -2, the other 7 moves -4, C_0 = -3, C_1 = -4.
fn hand_row(agent: &mut Agent) {
    let mut q = agent.q_mut();
    let row = q.row_mut(Cell(0), L1);
    row.copy_from_slice(&HAND_ROW);
}

#[test]
fn call_with_its_v_term() {
    // In (c0, L1) the agent calls C_0, the landmark it stands on: s' = c0, g' = L0, so a' = RET (Q = 0)
    // and V_{L1}(L0) is the softmax expectation of row (c0, L1) itself, beta = 1:
    //   weights relative to the max -2: 1 (E), 7 x e^-2 (moves), e^-1 (C_0), e^-2 (C_1)
    //   V = (-2 - 4 * 8e^-2 - 3e^-1) / (1 + 8e^-2 + e^-1) = -3.0337401
    //   Q = -3 + 0.1 * (-1 + 0 - (-3) + V) = -3.1033740.
    let env = env(CORRIDOR);
    let mut agent = Agent::with_table(&env, params(100), flat_table(&env));
    hand_row(&mut agent);
    close(agent.v_term(L1, L0), -3.033_740_128);
    agent.update(Cell(0), L1, Action::Call(L0), -1.0, Cell(0), L0, Action::Ret);
    close(agent.q().get(Cell(0), L1, Action::Call(L0)), -3.103_374_013);
}

#[test]
fn call_of_the_current_subgoal_has_no_v_term() {
    // C_1 from (c0, L1): g' = L1 = g, so V = 0; a' = E in (c0, L1) with Q = -2:
    // Q = -4 + 0.1 * (-1 + (-2) - (-4) + 0) = -3.9.
    let env = env(CORRIDOR);
    let mut agent = Agent::with_table(&env, params(100), flat_table(&env));
    hand_row(&mut agent);
    assert_eq!(agent.v_term(L1, L1), 0.0);
    agent.update(Cell(0), L1, Action::Call(L1), -1.0, Cell(0), L1, Action::Move(Move::E));
    close(agent.q().get(Cell(0), L1, Action::Call(L1)), -3.9);
}

/// Records every transition.
#[derive(Default)]
struct Log(Vec<Transition>);

impl Observer for Log {
    fn transition(&mut self, t: &Transition) {
        self.0.push(*t);
    }
}

/// `#m.m.m#`: c0 (L0), c1, c2 (L1), c3, c4 (L2). The rows are set so that every choice is certain:
/// the chosen action leads its row by at least 100, so every other weight is exp(-100) = 0 exactly.
fn certain_corridor(agent: &mut Agent) {
    let set = |agent: &mut Agent, s: u32, g: Landmark, a: Action, v: f32| {
        let mut q = agent.q_mut();
        let row = q.row_mut(Cell(s), g);
        row.fill(-200.0);
        row[a.column().unwrap()] = v;
    };
    let e = Action::Move(Move::E);
    set(agent, 0, L2, Action::Call(L1), -5.0);
    set(agent, 0, L1, e, -1.5);
    set(agent, 1, L1, e, -0.5);
    set(agent, 2, L2, e, -2.0);
    set(agent, 3, L2, e, -0.7);
}

#[test]
fn episode_with_a_call_and_a_return() {
    let env = env(THREE);
    let mut agent = Agent::with_table(&env, params(1), flat_table(&env));
    certain_corridor(&mut agent);
    let mut log = Log::default();
    let out = agent.episode(Cell(0), L2, Mode::Real, LIMITS, &mut seeded_stream(1, 2, 3), &mut log);
    assert_eq!(out.end, EpisodeEnd::Goal);
    assert_eq!((out.steps, out.calls, out.virtual_transitions), (4, 1, 2));

    let e = Action::Move(Move::E);
    let seen: Vec<_> = log
        .0
        .iter()
        .map(|t| (t.s.0, t.g, t.a, t.s2.0, t.g2, t.a2, t.depth, t.updated))
        .collect();
    assert_eq!(
        seen,
        vec![
            // The call pushes L2; at depth 1 = S no further call is available in (c0, L1).
            (0, L2, Action::Call(L1), 0, L1, e, 1, true),
            (0, L1, e, 1, L1, e, 1, true),
            (1, L1, e, 2, L1, Action::Ret, 1, true),
            // The return pops L2 and updates nothing (s == g).
            (2, L1, Action::Ret, 2, L2, e, 0, false),
            (2, L2, e, 3, L2, e, 0, true),
            (3, L2, e, 4, L2, Action::Ret, 0, true),
        ]
    );
    let q = agent.q();
    // Call: V_{L2}(L1) = E[row (c2, L2)] = -2 exactly (all other weights are 0):
    //   Q = -5 + 0.1 * (-1 + (-1.5) - (-5) + (-2)) = -4.95.
    close(q.get(Cell(0), L2, Action::Call(L1)), -4.95);
    // Q(c0, L1, E) = -1.5 + 0.1 * (-1 + (-0.5) - (-1.5)) = -1.5; it was updated before (c1, L1, E) changed.
    close(q.get(Cell(0), L1, e), -1.5);
    // Into the subgoal: Q(c1, L1, E) = -0.5 + 0.1 * (-1 + 0 + 0.5) = -0.55.
    close(q.get(Cell(1), L1, e), -0.55);
    // After the return: Q(c2, L2, E) = -2 + 0.1 * (-1 + (-0.7) + 2) = -1.97.
    close(q.get(Cell(2), L2, e), -1.97);
    // Into the goal: Q(c3, L2, E) = -0.7 + 0.1 * (-1 + 0 + 0.7) = -0.73.
    close(q.get(Cell(3), L2, e), -0.73);
}

#[test]
fn thought_episode_teleports_and_updates_only_the_call() {
    let env = env(THREE);
    let mut agent = Agent::with_table(&env, params(1), flat_table(&env));
    certain_corridor(&mut agent);
    let before = agent.q().clone();
    let mut log = Log::default();
    let out = agent.episode(
        Cell(0),
        L2,
        Mode::Thought,
        LIMITS,
        &mut seeded_stream(1, 2, 3),
        &mut log,
    );
    assert_eq!(out.end, EpisodeEnd::Goal);
    // Call, teleport to L1, return, teleport to L2: 2 teleports count as the episode's steps.
    assert_eq!((out.steps, out.calls, out.virtual_transitions), (2, 1, 4));
    let e = Action::Move(Move::E);
    let seen: Vec<_> = log
        .0
        .iter()
        .map(|t| (t.s.0, t.g, t.a, t.s2.0, t.g2, t.updated))
        .collect();
    assert_eq!(
        seen,
        vec![
            (0, L2, Action::Call(L1), 0, L1, true),
            (0, L1, e, 2, L1, false),
            (2, L1, Action::Ret, 2, L2, false),
            (2, L2, e, 4, L2, false),
        ]
    );
    // Only the call entry changed, by the same update as in the real episode: -4.95.
    close(agent.q().get(Cell(0), L2, Action::Call(L1)), -4.95);
    let changed: Vec<usize> = (0..before.values().len())
        .filter(|&i| before.values()[i] != agent.q().values()[i])
        .collect();
    assert_eq!(changed.len(), 1);
}

#[test]
fn start_on_the_goal_is_an_episode_of_zero_steps() {
    let env = env(CORRIDOR);
    let mut agent = Agent::with_table(&env, params(100), flat_table(&env));
    let mut log = Log::default();
    let out = agent.episode(Cell(3), L1, Mode::Real, LIMITS, &mut seeded_stream(1, 2, 3), &mut log);
    assert_eq!((out.end, out.steps, out.virtual_transitions), (EpisodeEnd::Goal, 0, 0));
    assert!(log.0.is_empty());
}
