//! The variants of RGoal: the switches of the authors' code that the paper mentions only in passing
//! (spec, "Variants"), and a beta schedule beyond it. The defaults are the paper's RGoal.
//!
//! Each is a run parameter (a flag of `rgoal run`, a key of a sweep config, so a grid axis). Both agents
//! run every variant, bit for bit alike (`tests/it/kernel.rs`): the reference in its Fig. 3 loop, the fast
//! kernel in `kernel/rules.rs`, one match per rule (choice, target, V term) whose first arm is the
//! paper's. The kernel's fast path (moves between cells that are not landmarks, where no call or return
//! can happen) tests the paper's choice and target once when it is entered.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Its literals joined by `|`, as one literal: `"a|b|c"`.
macro_rules! bar_joined {
    ($first:literal $(, $rest:literal)*) => {
        concat!($first $(, "|", $rest)*)
    };
}

/// Declares a choice enum with its spelling in configs, flags and CSV columns.
macro_rules! choice {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $text)] $variant),+
        }

        impl $name {
            /// Every choice, as written.
            pub const CHOICES: &'static [&'static str] = &[$($text),+];
            /// Every choice, as written, joined by `|` (a flag's value name in `--help`).
            pub const NAMES: &'static str = bar_joined!($($text),+);

            /// Its spelling in configs, flags and CSV columns.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        crate::base::display_by_name!($name);

        impl FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($text => Ok($name::$variant),)+
                    other => Err(format!(
                        "expected one of {}, got {other:?}",
                        $name::CHOICES.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", ")
                    )),
                }
            }
        }
    };
}

choice! {
    /// How actions are drawn from a row.
    Policy {
        /// Softmax with inverse temperature beta (the paper's).
        #[default]
        Softmax = "softmax",
        /// The row's best available action, except with probability epsilon a uniformly drawn one.
        EpsilonGreedy = "epsilon-greedy",
    }
}

choice! {
    /// The value of the next state in the update's target.
    Target {
        /// Q(s', g', a') of the action a' actually drawn next (the paper's).
        #[default]
        Sarsa = "sarsa",
        /// The authors' off-policy switch: the largest Q(s', g', a) over the whole stored row (s', g'),
        /// every finite entry, so on a landmark the calls too, even where they are not available (the
        /// stack is full, or calls are off in pre-training).
        QLearning = "q-learning",
        /// The textbook Q-learning target: the largest Q(s', g', a) over the actions available in
        /// (s', g'), the ones the policy could draw there.
        QLearningAvailable = "q-learning-available",
    }
}

choice! {
    /// How V_g(g') of the update is computed from the row (g', g).
    ValueTerm {
        /// The row's expectation under the policy (the paper's Eq. 6).
        #[default]
        Expectation = "expectation",
        /// The row's largest finite entry.
        Max = "max",
    }
}

choice! {
    /// Where the episodes of the main phase start.
    Start {
        /// On a landmark drawn uniformly (the paper's).
        #[default]
        Landmark = "landmark",
        /// On any free cell, drawn uniformly.
        Anywhere = "anywhere",
    }
}

choice! {
    /// How beta changes over a run, from `beta` at step 0 to `beta_end` at the last step.
    BetaSchedule {
        /// beta throughout (the paper's).
        #[default]
        Constant = "constant",
        /// beta + (beta_end - beta) x f, f the fraction of the run's real steps taken.
        Linear = "linear",
        /// beta x (beta_end / beta)^f: the same ratio in every equal stretch of the run.
        Geometric = "geometric",
    }
}

choice! {
    /// The learning method: the paper's RGoal, or one of the baselines it is compared with
    /// (`docs/baselines.md` settles each one's details).
    Method {
        /// The paper's RGoal (recursive subroutine calls with the value decomposition).
        #[default]
        Rgoal = "rgoal",
        /// Flat goal-conditioned Sarsa with all-goals updating (Kaelbling 1993).
        AllGoals = "all-goals",
        /// Flat Sarsa with a learned model and `planning` model updates per real step (Sutton 1990).
        Dyna = "dyna",
        /// One level of landmark options with SMDP Q-learning (Sutton, Precup & Singh 1999).
        Options = "options",
        /// MAXQ-Q with the hierarchy Root(g) -> Navigate(m) -> moves (Dietterich 2000).
        Maxq = "maxq",
    }
}

choice! {
    /// How the landmark options of `method = options` move inside an option.
    OptionPolicy {
        /// The softmax over the moves of the table's row (s, m), learned from each move (intra-option
        /// learning).
        #[default]
        Learned = "learned",
        /// A shortest path to m, given, not learned: an upper bound on what learned options can give.
        Oracle = "oracle",
    }
}

impl Method {
    /// The stack depth S that describes the method's hierarchy: 0 for the flat methods, 1 for the two
    /// with one level of subtasks; `None` for RGoal, whose S is a parameter.
    pub fn fixed_depth(self) -> Option<u32> {
        match self {
            Method::Rgoal => None,
            Method::AllGoals | Method::Dyna => Some(0),
            Method::Options | Method::Maxq => Some(1),
        }
    }
}

impl BetaSchedule {
    /// Beta after `step` of `steps` real steps. The schedule is applied at the start of every episode
    /// (thought and real), so beta is constant within an episode.
    pub fn at(self, start: f32, end: f32, step: u64, steps: u64) -> f32 {
        let f = (step as f64 / steps.max(1) as f64).min(1.0);
        let (b0, b1) = (f64::from(start), f64::from(end));
        let beta = match self {
            BetaSchedule::Constant => return start,
            BetaSchedule::Linear => b0 + (b1 - b0) * f,
            BetaSchedule::Geometric => b0 * (b1 / b0).powf(f),
        };
        beta as f32
    }
}

/// The agent's variant: what the reference agent does differently from the paper's RGoal.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Variant {
    /// The paper's stack of subgoals (true), or the stackless ("old") RGoal of its Sec. 2.1: reaching a
    /// subgoal resets the subgoal to the episode's goal G, and the V term is V_G(g') - V_G(g).
    pub stack: bool,
    /// How an action is drawn from a row.
    pub policy: Policy,
    /// The exploration rate of [`Policy::EpsilonGreedy`].
    pub epsilon: f32,
    /// The value of the next state in the update's target.
    pub target: Target,
    /// How V_g(g') of the update is computed.
    pub value: ValueTerm,
}

impl Default for Variant {
    fn default() -> Self {
        Variant {
            stack: true,
            policy: Policy::Softmax,
            epsilon: 0.1,
            target: Target::Sarsa,
            value: ValueTerm::Expectation,
        }
    }
}

impl Variant {
    /// Whether this is the paper's agent.
    pub fn is_paper(&self) -> bool {
        self.stack
            && self.policy == Policy::Softmax
            && self.target == Target::Sarsa
            && self.value == ValueTerm::Expectation
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_round_trip_and_errors_list_them() {
        for &c in Policy::CHOICES {
            assert_eq!(c.parse::<Policy>().unwrap().name(), c);
        }
        let e = "greedy".parse::<Policy>().unwrap_err();
        assert_eq!(e, "expected one of \"softmax\", \"epsilon-greedy\", got \"greedy\"");
    }

    #[test]
    fn beta_schedules_by_hand() {
        assert_eq!(BetaSchedule::Constant.at(1.0, 9.0, 500, 1000), 1.0);
        assert_eq!(BetaSchedule::Linear.at(1.0, 9.0, 0, 1000), 1.0);
        assert_eq!(BetaSchedule::Linear.at(1.0, 9.0, 250, 1000), 3.0);
        assert_eq!(BetaSchedule::Linear.at(1.0, 9.0, 1000, 1000), 9.0);
        assert_eq!(BetaSchedule::Geometric.at(1.0, 9.0, 500, 1000), 3.0);
        assert_eq!(BetaSchedule::Geometric.at(0.5, 8.0, 750, 1000), 4.0);
        // Past the end (an episode that started on the last step) it stays at the end value.
        assert_eq!(BetaSchedule::Linear.at(1.0, 9.0, 2000, 1000), 9.0);
    }

    #[test]
    fn only_the_papers_agent_is_the_paper() {
        assert!(Variant::default().is_paper());
        assert!(
            !Variant {
                stack: false,
                ..Variant::default()
            }
            .is_paper()
        );
        assert!(
            !Variant {
                value: ValueTerm::Max,
                ..Variant::default()
            }
            .is_paper()
        );
        // epsilon alone changes nothing while the policy is softmax.
        assert!(
            Variant {
                epsilon: 0.5,
                ..Variant::default()
            }
            .is_paper()
        );
    }
}
