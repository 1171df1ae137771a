//! The agent's rules on the kernel's tables, each as the reference agent computes it (see
//! [`crate::agent::Agent`]): the choice (the softmax, or epsilon-greedy), the target of the update (Sarsa,
//! or the two Q-learning maxima) and the V term (the expectation or the max, with a stack or stackless).
//! The paper's agent takes the first arm of every match; the variants' arms read the same tables.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Code, Kernel, RET};
use crate::agent::{Policy, Target, ValueTerm};
use crate::base::rng::uniform_f32;
use crate::policy::isa::Isa;
use crate::policy::lanes::larger;
use crate::policy::{self, Lanes};
use crate::world::{Landmark, NO_LANDMARK};

impl<I: Isa> Kernel<'_, I> {
    /// Whether calls are available in s: a landmark, fewer than S open calls (the stack's, or the
    /// stackless count), and calls enabled for the episode.
    #[inline(always)]
    fn calls_available(&self, s: u32, calls_enabled: bool) -> bool {
        let open = if self.params.variant.stack {
            self.stack.len() as u64
        } else {
            u64::from(self.open_calls)
        };
        calls_enabled && self.landmark_of[s as usize] != NO_LANDMARK && open < u64::from(self.params.depth)
    }

    /// The reference's `choose`: the policy over the available actions of (s, g).
    #[inline(always)]
    pub(super) fn choose(&mut self, s: u32, g: u32, calls_enabled: bool, rng: &mut Xoshiro256PlusPlus) -> Code {
        let calls = self.calls_available(s, calls_enabled);
        if !calls {
            return self.choose_move(s, g, rng);
        }
        match self.params.variant.policy {
            Policy::Softmax => {
                let u = uniform_f32(rng);
                let m = self.landmark_of[s as usize];
                let isa = self.isa;
                isa.sample_weights(self.current_weights(m, g), u) as Code
            }
            Policy::EpsilonGreedy => {
                self.fill_scratch(s, g);
                policy::epsilon_greedy_sample(&self.scratch, self.params.variant.epsilon, rng) as Code
            }
        }
    }

    /// The choice among the 8 moves of (s, g) alone (calls not available): the softmax with its weights
    /// afresh, or epsilon-greedy.
    #[inline(always)]
    pub(super) fn choose_move(&self, s: u32, g: u32, rng: &mut Xoshiro256PlusPlus) -> Code {
        let moves: &Lanes = &self.move_row(s, g).0;
        match self.params.variant.policy {
            Policy::Softmax => self.isa.sample8(moves, self.params.beta, uniform_f32(rng)) as Code,
            Policy::EpsilonGreedy => policy::epsilon_greedy_sample(moves, self.params.variant.epsilon, rng) as Code,
        }
    }

    /// The largest finite value of the row (s, g): its 8 moves, then its calls if `with_calls` and s is a
    /// landmark, folded in the reference's order.
    #[inline(always)]
    fn row_max(&self, s: u32, g: u32, with_calls: bool) -> f32 {
        let moves = policy::row_max(&self.move_row(s, g).0);
        let m = self.landmark_of[s as usize];
        if !with_calls || m == NO_LANDMARK {
            return moves;
        }
        self.call_row(m, g)
            .iter()
            .copied()
            .filter(|q| q.is_finite())
            .fold(moves, larger)
    }

    /// The target's Q(s', g', a') of Eq. 9, as the reference's `update` takes it: Q itself under Sarsa;
    /// under the authors' Q-learning the largest value of the whole stored row (s', g'); under
    /// `q-learning-available` the largest of the actions available there. 0 when a' is RET.
    #[inline(always)]
    pub(super) fn target(&self, s2: u32, g2: u32, a2: Code, calls_enabled: bool) -> f32 {
        if a2 == RET {
            return 0.0;
        }
        match self.params.variant.target {
            Target::Sarsa => self.value(s2, g2, a2),
            Target::QLearning => self.row_max(s2, g2, true),
            Target::QLearningAvailable => self.row_max(s2, g2, self.calls_available(s2, calls_enabled)),
        }
    }

    /// [`Kernel::target`] for a move a2 between cells that are not landmarks (the fast path): the row is
    /// the 8 moves, and nothing is a call.
    #[inline(always)]
    pub(super) fn move_target(&self, s2: u32, g: u32, a2: Code) -> f32 {
        match self.params.variant.target {
            Target::Sarsa => self.move_row(s2, g).0[a2 as usize],
            Target::QLearning | Target::QLearningAvailable => policy::row_max(&self.move_row(s2, g).0),
        }
    }

    /// The value of the row (the cell of landmark x, g), every entry taking part: its expectation under
    /// the policy (the softmax's from the row's cached weights), or its max.
    fn row_value(&mut self, x: u32, g: u32) -> f32 {
        let cell = self.cell_of[x as usize];
        let v = self.params.variant;
        match (v.value, v.policy) {
            (ValueTerm::Max, _) => self.row_max(cell, g, true),
            (ValueTerm::Expectation, Policy::Softmax) => {
                self.current_weights(x, g);
                self.isa.expectation_weights(
                    self.weights.row(Landmark(x), Landmark(g)),
                    &self.move_row(cell, g).0,
                    self.call_chunks(x, g),
                )
            }
            (ValueTerm::Expectation, Policy::EpsilonGreedy) => {
                self.fill_scratch(cell, g);
                policy::epsilon_greedy_expectation(&self.scratch, v.epsilon)
            }
        }
    }

    /// The V term of a transition from subgoal g to g': 0 when g' == g; V_g(g'); stackless,
    /// V_G(g') - V_G(g) with V_G(G) = 0.
    #[inline(always)]
    pub(super) fn v_term(&mut self, g: u32, g2: u32) -> f32 {
        if g2 == g {
            return 0.0;
        }
        if self.params.variant.stack {
            return self.row_value(g2, g);
        }
        let goal = self.goal;
        let v_goal = |k: &mut Self, x: u32| if x == goal { 0.0 } else { k.row_value(x, goal) };
        v_goal(self, g2) - v_goal(self, g)
    }
}
