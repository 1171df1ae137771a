//! Why a run could not finish.

use crate::agent::{Action, EpisodeOutcome};
use crate::base::ConfigError;
use crate::world::Env;

/// Why a run could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A parameter value that cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(
        "Q({cell}, subgoal {subgoal}, {action}) became {value} after {step} real steps ({episodes} episodes); \
         the learning diverged: use a smaller |init_value|, |call_cost| or alpha"
    )]
    /// The learning diverged: an updated value was not finite.
    NonFinite {
        /// The cell as `line:column` of the map.
        cell: String,
        /// The subgoal of the value's row.
        subgoal: u32,
        /// The action of the value's column.
        action: String,
        /// The value it became.
        value: f32,
        /// Real steps taken when it did.
        step: u64,
        /// Episodes finished when it did.
        episodes: u64,
    },
    /// Ctrl-C stopped the run before its end; nothing of it is kept.
    #[error("interrupted (Ctrl-C) after {step} real steps")]
    Interrupted {
        /// Real steps taken when it stopped.
        step: u64,
    },
}

impl RunError {
    pub(crate) fn non_finite(env: &Env, out: &EpisodeOutcome, step: u64, episodes: u64) -> RunError {
        let (s, g, a, value) = out.fault.expect("a NonFinite episode carries its fault");
        RunError::NonFinite {
            cell: env.maze().pos(s).to_string(),
            subgoal: g.0,
            action: match a {
                Action::Move(m) => format!("move {m:?}"),
                Action::Call(l) => format!("call {}", l.0),
                Action::Ret => "RET".into(),
            },
            value,
            step: step + out.steps,
            episodes,
        }
    }
}
