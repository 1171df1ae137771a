//! The greedy score: what the agent has learned, apart from how it explores. The learned table's policy
//! is run with no exploration and no learning: at each (s, g) it takes the row's best available action
//! (ties to the first), with the run's stack depth and variant; a call pushes the subgoal, RET pops it
//! (the stackless agent resets to the goal), and the episode ends at the goal, also inside a
//! subroutine, or at a cap. Its score is episodes per real step over a set of (start, goal) pairs,
//! comparable across exploration rules (epsilon-greedy is scored without its random moves) and variants.
//! No random number is drawn: the run's stream is untouched.

use super::qtable::{Action, QTable};
use super::reference::AgentParams;
use crate::world::{Cell, Env, Landmark, N_MOVES};

/// A greedy episode's real steps, and whether it reached the goal (else a cap ended it).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct GreedyEpisode {
    /// Real steps taken (wall hits included).
    pub steps: u64,
    /// Whether the goal was reached.
    pub reached: bool,
}

/// The greedy policy's score over some pairs: episodes per real step (every episode counted, a capped
/// one at its cap), and how many a cap ended.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct GreedyScore {
    /// Episodes over their real steps together.
    pub episodes_per_step: f64,
    /// The episodes run.
    pub episodes: u64,
    /// The episodes a cap ended before the goal.
    pub capped: u64,
}

/// The caps of a greedy episode: real steps (a policy that loops never reaches its goal) and virtual
/// transitions (calls and returns that loop without a step).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct GreedyCaps {
    /// The most real steps of one episode.
    pub steps: u64,
    /// The most calls and returns of one episode.
    pub virtual_transitions: u64,
}

impl GreedyCaps {
    /// The caps on `env`: 4 steps per free cell (no route is longer than the cells, so a policy past that
    /// loops), and as many virtual transitions.
    pub fn for_env(env: &Env) -> GreedyCaps {
        let steps = 4 * env.n_cells() as u64;
        GreedyCaps {
            steps,
            virtual_transitions: steps,
        }
    }
}

/// One greedy episode of `table`'s policy from `start` to `goal`.
pub fn greedy_episode(
    env: &Env,
    table: &QTable,
    params: &AgentParams,
    start: Cell,
    goal: Landmark,
    caps: GreedyCaps,
) -> GreedyEpisode {
    let goal_cell = env.landmark_cell(goal);
    let (mut s, mut g) = (start, goal);
    let mut stack: Vec<Landmark> = Vec::new();
    // The stackless agent keeps the number of calls since its subgoal was reset to the goal.
    let mut open_calls: u32 = 0;
    let (mut steps, mut virtual_transitions) = (0u64, 0u64);
    while s != goal_cell {
        if steps >= caps.steps || virtual_transitions >= caps.virtual_transitions {
            return GreedyEpisode { steps, reached: false };
        }
        // RET: the subgoal is reached.
        if s == env.landmark_cell(g) {
            virtual_transitions += 1;
            g = match params.variant.stack {
                true => stack.pop().unwrap_or(goal),
                false => goal,
            };
            open_calls = 0;
            continue;
        }
        let depth = if params.variant.stack {
            stack.len() as u32
        } else {
            open_calls
        };
        let calls = env.landmark_at(s).is_some() && depth < params.depth;
        match best_action(table, s, g, calls) {
            Action::Call(m) => {
                virtual_transitions += 1;
                if params.variant.stack {
                    stack.push(g);
                }
                open_calls += 1;
                g = m;
            }
            Action::Move(m) => {
                steps += 1;
                s = env.step(s, m).0;
            }
            Action::Ret => unreachable!("RET is taken where s == g, above"),
        }
    }
    GreedyEpisode { steps, reached: true }
}

/// The best action of row (s, g): its largest value among the 8 moves and, where `calls`, the calls
/// (a call from a cell that is not a landmark is -inf and never taken); the first of equals.
fn best_action(table: &QTable, s: Cell, g: Landmark, calls: bool) -> Action {
    let row = table.row(s, g);
    let width = if calls { row.len() } else { N_MOVES };
    let mut best = 0;
    for (k, v) in row[..width].iter().enumerate().skip(1) {
        if *v > row[best] {
            best = k;
        }
    }
    Action::from_column(best)
}

/// The greedy score of `table` over `pairs` (start cell, goal), each episode capped by `caps`.
pub fn greedy_score(
    env: &Env,
    table: &QTable,
    params: &AgentParams,
    pairs: &[(Cell, Landmark)],
    caps: GreedyCaps,
) -> GreedyScore {
    let (mut steps, mut capped) = (0u64, 0u64);
    for &(start, goal) in pairs {
        let e = greedy_episode(env, table, params, start, goal, caps);
        steps += e.steps;
        capped += u64::from(!e.reached);
    }
    let episodes = pairs.len() as u64;
    GreedyScore {
        episodes_per_step: if steps == 0 {
            0.0
        } else {
            episodes as f64 / steps as f64
        },
        episodes,
        capped,
    }
}

/// Every ordered pair of distinct landmarks, as (start cell, goal): the greedy score's tasks.
pub fn all_pairs(env: &Env) -> Vec<(Cell, Landmark)> {
    let l = env.n_landmarks() as u32;
    (0..l)
        .flat_map(|a| {
            (0..l)
                .filter(move |b| *b != a)
                .map(move |b| (env.landmark_cell(Landmark(a)), Landmark(b)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::{QInit, QTable};
    use crate::base::rng::seeded_stream;
    use crate::world::{Maze, Move};

    /// The map `text` and a table of every value -50, with no noise.
    fn flat_table(text: &str) -> (Env, QTable) {
        let env = Env::new(Maze::parse(text, std::path::Path::new("t.txt")).unwrap());
        let init = QInit {
            value: -50.0,
            noise: 0.0,
        };
        let q = QTable::new(&env, init, &mut seeded_stream(0, 0, 0));
        (env, q)
    }

    /// `#m..m#`: c0 (L0), c1, c2, c3 (L1), with a table that goes east to L1 and west to L0.
    fn corridor() -> (Env, QTable) {
        let (env, mut q) = flat_table("######\n#m..m#\n######\n");
        for c in 0..4 {
            q.set(Cell(c), Landmark(1), Action::Move(Move::E), -1.0);
            q.set(Cell(c), Landmark(0), Action::Move(Move::W), -1.0);
        }
        (env, q)
    }

    #[test]
    fn the_greedy_score_of_a_corridor_is_one_over_its_route_length() {
        let (env, q) = corridor();
        let pairs = all_pairs(&env);
        assert_eq!(pairs.len(), 2);
        let s = greedy_score(&env, &q, &AgentParams::default(), &pairs, GreedyCaps::for_env(&env));
        assert_eq!(s.episodes_per_step, 1.0 / 3.0);
        assert_eq!((s.episodes, s.capped), (2, 0));
    }

    /// A table that walks into the wall never reaches its goal: the cap ends the episode, counted.
    #[test]
    fn a_policy_that_loops_is_capped_and_counted() {
        let (env, mut q) = corridor();
        q.set(Cell(0), Landmark(1), Action::Move(Move::W), 0.0);
        let caps = GreedyCaps::for_env(&env);
        let e = greedy_episode(&env, &q, &AgentParams::default(), Cell(0), Landmark(1), caps);
        assert_eq!(
            e,
            GreedyEpisode {
                steps: caps.steps,
                reached: false
            }
        );
    }

    /// A call is taken where it is the row's best: its route is the subroutine's, and the stack returns
    /// to the goal (no real step is a call's).
    #[test]
    fn a_call_is_followed_by_its_subroutine_then_the_goal() {
        let (env, mut q) = flat_table("#######\n#m.m.m#\n#######\n");
        for c in 0..5 {
            q.set(Cell(c), Landmark(1), Action::Move(Move::E), -1.0);
            q.set(Cell(c), Landmark(2), Action::Move(Move::E), -2.0);
        }
        // From L0 toward L2, calling L1 looks best.
        q.set(Cell(0), Landmark(2), Action::Call(Landmark(1)), -0.5);
        let e = greedy_episode(
            &env,
            &q,
            &AgentParams::default(),
            Cell(0),
            Landmark(2),
            GreedyCaps::for_env(&env),
        );
        assert_eq!(
            e,
            GreedyEpisode {
                steps: 4,
                reached: true
            }
        );
        // With S = 0 no call is available: the moves alone.
        let flat = AgentParams {
            depth: 0,
            ..AgentParams::default()
        };
        let e = greedy_episode(&env, &q, &flat, Cell(0), Landmark(2), GreedyCaps::for_env(&env));
        assert_eq!(
            e,
            GreedyEpisode {
                steps: 4,
                reached: true
            }
        );
    }
}
