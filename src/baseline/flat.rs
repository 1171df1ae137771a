//! The episode of the flat baselines: Fig. 3 at S = 0 (goal-conditioned Sarsa over the 8 moves), with a
//! method's extra updates after each real move's own. It takes the reference agent's draws in the
//! reference agent's order, so that with no extra updates it is RGoal at S = 0 bit for bit.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::episode::{Step, begun, see};
use crate::agent::{Action, Agent, EpisodeEnd, EpisodeLimits, EpisodeOutcome, Observer};
use crate::world::{Cell, Landmark, Move};

/// A real move as the flat loop saw it: (s, a, r, s') toward the episode's goal.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Seen {
    pub(crate) s: Cell,
    pub(crate) a: Move,
    pub(crate) r: f32,
    pub(crate) s2: Cell,
    pub(crate) goal: Landmark,
}

/// An entry that became NaN or infinite, and its value.
pub(crate) type Fault = (Cell, Landmark, Action, f32);

/// One real episode of flat Sarsa on `agent` (whose depth is 0), calling `extra` after each move's own
/// update; `extra` returns how many updates it made (counted as virtual), or the entry it broke.
pub(crate) fn episode<O: Observer>(
    agent: &mut Agent<'_>,
    start: Cell,
    goal: Landmark,
    limits: EpisodeLimits,
    rng: &mut Xoshiro256PlusPlus,
    observer: &mut O,
    mut extra: impl FnMut(&mut Agent<'_>, Seen, &mut Xoshiro256PlusPlus) -> Result<u64, Fault>,
) -> EpisodeOutcome {
    debug_assert_eq!(agent.params().depth, 0, "the flat baselines learn at S = 0");
    let env = agent.env();
    let goal_cell = env.landmark_cell(goal);
    let mut out = begun();
    agent.set_episode(goal, limits.calls);
    let mut s = start;
    if s == goal_cell {
        return out;
    }
    // Choose a from s, g using the policy derived from Q.
    let mut a = agent.choose(s, goal, limits.calls, rng);
    loop {
        // # Take action.
        let Action::Move(mv) = a else {
            unreachable!("at S = 0 only moves are drawn")
        };
        out.steps += 1;
        let (s2, r) = env.step(s, mv);
        // # Choose action.
        let a2 = if s2 == goal_cell {
            Action::Ret
        } else {
            agent.choose(s2, goal, limits.calls, rng)
        };
        // # Update: RGoal's at S = 0, then the method's own.
        let q = agent.update(s, goal, a, r, s2, goal, a2);
        if !q.is_finite() {
            out.end = EpisodeEnd::NonFinite;
            out.fault = Some((s, goal, a, q));
            return out;
        }
        match extra(agent, Seen { s, a: mv, r, s2, goal }, rng) {
            Ok(n) => out.virtual_transitions += n,
            Err(fault) => {
                out.end = EpisodeEnd::NonFinite;
                out.fault = Some(fault);
                return out;
            }
        }
        let step = Step {
            s,
            g: goal,
            a,
            r,
            s2,
            g2: goal,
            a2,
            depth: 0,
            updated: true,
        };
        see(observer, step);
        (s, a) = (s2, a2);
        if s == goal_cell {
            out.end = EpisodeEnd::Goal;
            return out;
        }
        if out.steps >= limits.budget {
            out.end = EpisodeEnd::Budget;
            return out;
        }
        if out.steps >= limits.max_steps {
            out.end = EpisodeEnd::StepCap;
            return out;
        }
        // The extra updates are not transitions of the episode: the virtual cap is RGoal's, on calls.
    }
}
