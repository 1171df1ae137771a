//! How a baseline draws an action from a row and values a row: the RGoal switches that apply to every
//! method (softmax or epsilon-greedy, Sarsa or Q-learning target, V by expectation or max), with the
//! same arithmetic as RGoal's rows of 8 moves (`crate::policy`).

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{AgentParams, Policy, Target, ValueTerm};
use crate::policy;

/// The policy and value of a baseline's rows, from its learning parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Rules {
    policy: Policy,
    epsilon: f32,
    beta: f32,
    /// The value of a row is its max (a Q-learning target or `value = max`), else its expectation under
    /// the policy.
    max_value: bool,
    /// The target of an update toward a drawn next action takes that action's value (Sarsa), else the
    /// row's max.
    sarsa: bool,
}

impl Rules {
    pub(crate) fn of(params: &AgentParams) -> Rules {
        let v = params.variant;
        Rules {
            policy: v.policy,
            epsilon: v.epsilon,
            beta: params.beta,
            max_value: v.value == ValueTerm::Max || v.target != Target::Sarsa,
            sarsa: v.target == Target::Sarsa,
        }
    }

    pub(crate) fn set_beta(&mut self, beta: f32) {
        self.beta = beta;
    }

    /// Draws a column of `row` from the policy.
    pub(crate) fn draw(&self, row: &[f32], rng: &mut Xoshiro256PlusPlus) -> usize {
        match self.policy {
            Policy::Softmax => policy::sample(row, self.beta, rng),
            Policy::EpsilonGreedy => policy::epsilon_greedy_sample(row, self.epsilon, rng),
        }
    }

    /// The value of `row`: its expectation under the policy, or its max.
    pub(crate) fn value(&self, row: &[f32]) -> f32 {
        if self.max_value {
            return policy::row_max(row);
        }
        match self.policy {
            Policy::Softmax => policy::expectation(row, self.beta),
            Policy::EpsilonGreedy => policy::epsilon_greedy_expectation(row, self.epsilon),
        }
    }

    /// The value of the next row in a target, given the column drawn there: that column's value under
    /// Sarsa, the row's max under Q-learning.
    pub(crate) fn next(&self, row: &[f32], drawn: usize) -> f32 {
        if self.sarsa { row[drawn] } else { policy::row_max(row) }
    }
}

/// The values and columns of a row less one column (the option of the landmark the agent stands on),
/// kept between steps so that drawing from such a row allocates nothing.
#[derive(Clone, Debug, Default)]
pub(crate) struct RowBuf {
    pub(crate) values: Vec<f32>,
    pub(crate) columns: Vec<usize>,
}

impl RowBuf {
    /// Fills the buffer with the entries of `row` for which `keep(column)` holds.
    pub(crate) fn fill(&mut self, row: impl Iterator<Item = f32>, keep: impl Fn(usize) -> bool) {
        self.values.clear();
        self.columns.clear();
        for (c, v) in row.enumerate() {
            if keep(c) {
                self.values.push(v);
                self.columns.push(c);
            }
        }
    }
}
