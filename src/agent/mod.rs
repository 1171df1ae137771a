//! The agent of the paper: its [`QTable`] (one flat contiguous array indexed by (s, g, action)), the
//! [`Agent`] that runs Fig. 3 line by line over it, the variants of the authors' code, and the episode
//! vocabulary ([`Mode`], [`EpisodeLimits`], [`EpisodeOutcome`], [`Transition`], [`Observer`],
//! [`Learner`]) that the fast kernel and the run schedule share with it.

mod episode;
pub mod greedy;
mod qtable;
mod reference;
pub mod variant;

pub use episode::{EpisodeEnd, EpisodeLimits, EpisodeOutcome, EpisodeStart, Learner, Mode, Observer, Transition};
pub use qtable::{Action, EntryNumbers, QInit, QTable};
pub use reference::{Agent, AgentParams, PendingEpisode, QEdit};
pub use variant::{BetaSchedule, Method, OptionPolicy, Policy, Start, Target, ValueTerm, Variant};
