//! All-goals updating (Kaelbling 1993, "Learning to achieve goals"): flat goal-conditioned learning
//! without calls, where every real move teaches every goal.
//!
//! After each real move (s, a, r, s'), the episode's goal g gets RGoal's S = 0 update (the Sarsa target
//! with the next action drawn), and every other landmark h whose cell is not s gets
//!
//! ```text
//! Q(s, h, a) <- Q(s, h, a) + alpha (r + [s' != h] V_h(s') - Q(s, h, a))
//! ```
//!
//! V_h(s') the value of the row (s', h) over the 8 moves: its expectation under the policy as in RGoal,
//! its max under the Q-learning target or `value = max`. The goals are updated in landmark order. It
//! asks whether the recursion beats plain goal sharing.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::flat::{self, Fault, Seen};
use super::rules::Rules;
use crate::agent::{Action, Agent, EpisodeLimits, EpisodeOutcome, Observer};
use crate::world::{Cell, Landmark, Move, N_MOVES};

/// A flat agent that updates every goal from every move.
#[derive(Clone, Debug)]
pub struct AllGoals<'e> {
    agent: Agent<'e>,
    /// Whether the goals other than the episode's are updated (false only to test that the method is
    /// then RGoal at S = 0).
    others: bool,
}

impl<'e> AllGoals<'e> {
    /// The method on `agent`, an agent at S = 0.
    pub fn new(agent: Agent<'e>) -> AllGoals<'e> {
        AllGoals { agent, others: true }
    }

    /// The method with the other goals' updates left out: RGoal at S = 0 (a test switch).
    pub fn without_other_goals(agent: Agent<'e>) -> AllGoals<'e> {
        AllGoals { agent, others: false }
    }

    /// The agent whose table it learns.
    pub fn agent(&self) -> &Agent<'e> {
        &self.agent
    }

    /// The agent, to set its table by hand (for hand-worked examples).
    pub fn agent_mut(&mut self) -> &mut Agent<'e> {
        &mut self.agent
    }

    /// The all-goals updates of the real move (s, a, r, s') of an episode toward `goal` (the goal's own
    /// update aside): how many goals were updated, or the entry that became NaN or infinite.
    pub fn update_other_goals(
        &mut self,
        s: Cell,
        a: Move,
        r: f32,
        s2: Cell,
        goal: Landmark,
    ) -> Result<u64, (Cell, Landmark, Action, f32)> {
        update_other_goals(&mut self.agent, Seen { s, a, r, s2, goal })
    }

    pub(crate) fn set_beta(&mut self, beta: f32) {
        self.agent.set_beta(beta);
    }

    /// One real episode from `start` to `goal`.
    pub fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        let others = self.others;
        flat::episode(&mut self.agent, start, goal, limits, rng, observer, |agent, seen, _| {
            if others { update_other_goals(agent, seen) } else { Ok(0) }
        })
    }
}

/// The all-goals updates of one real move: every landmark h other than the episode's goal, whose cell
/// is not s (Q(h, h, .) is 0 and never changes). Returns how many were made.
fn update_other_goals(agent: &mut Agent<'_>, seen: Seen) -> Result<u64, Fault> {
    let env = agent.env();
    let rules = Rules::of(agent.params());
    let mut made = 0;
    for h in env.maze().landmarks() {
        let h_cell = env.landmark_cell(h);
        if h == seen.goal || h_cell == seen.s {
            continue;
        }
        let v = if seen.s2 == h_cell {
            0.0
        } else {
            rules.value(&agent.q().row(seen.s2, h)[..N_MOVES])
        };
        let a = Action::Move(seen.a);
        let q = agent.update_toward(seen.s, h, a, seen.r + v);
        if !q.is_finite() {
            return Err((seen.s, h, a, q));
        }
        made += 1;
    }
    Ok(made)
}
