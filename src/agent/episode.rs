//! What an agent's episodes are made of, shared by the reference agent, the fast kernel and the run
//! schedule that drives either: the mode, the limits, the outcome, one transition, an [`Observer`] that
//! sees them, and the [`Learner`] interface of an agent implementation.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::qtable::{Action, QTable};
use crate::world::{Cell, Landmark};

/// Whether an episode is lived in the maze or simulated in thought-mode.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Real episodes: primitive moves act on the maze and are steps.
    Real,
    /// Thought-mode: a primitive move teleports s to the current subgoal with no update; calls and
    /// returns behave and update as in real episodes.
    Thought,
}

/// What bounds one episode.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct EpisodeLimits {
    /// Whether calls may be chosen at all (false in pre-training).
    pub calls: bool,
    /// Real steps left in the run's budget; the episode stops when it has taken them.
    pub budget: u64,
    /// The per-episode step cap (thought episodes count their teleports against it).
    pub max_steps: u64,
    /// The per-episode cap on virtual transitions (calls, returns and teleports).
    pub max_virtual: u64,
}

/// Why an episode ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum EpisodeEnd {
    /// s reached the goal G.
    Goal,
    /// The step cap was hit: the episode is truncated (and still counts in the score).
    StepCap,
    /// The virtual-transition cap was hit: the episode is truncated (and still counts in the score).
    VirtualCap,
    /// The run's step budget ran out mid-episode: the run is over and the episode does not count.
    Budget,
    /// An update made a Q value NaN or infinite (see [`EpisodeOutcome::fault`]); the run must stop.
    NonFinite,
}

/// What one episode did.
#[non_exhaustive]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EpisodeOutcome {
    /// How the episode ended.
    pub end: EpisodeEnd,
    /// Real steps (moves and wall hits); in thought-mode, teleports.
    pub steps: u64,
    /// Calls, returns and teleports.
    pub virtual_transitions: u64,
    /// Subroutine calls made.
    pub calls: u64,
    /// With [`EpisodeEnd::NonFinite`]: the entry that became NaN or infinite, and its value.
    pub fault: Option<(Cell, Landmark, Action, f32)>,
}

/// One transition (s, g, a) -> (s', g', a') with its reward, as Fig. 3 takes it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Transition {
    /// Real or thought.
    pub mode: Mode,
    /// s, the cell before the transition.
    pub s: Cell,
    /// g, the subgoal before the transition.
    pub g: Landmark,
    /// a, the action taken.
    pub a: Action,
    /// r, the reward.
    pub r: f32,
    /// s', the cell after the transition.
    pub s2: Cell,
    /// g', the subgoal after the transition.
    pub g2: Landmark,
    /// a', the action chosen next.
    pub a2: Action,
    /// The stack depth after the transition.
    pub depth: usize,
    /// Whether Q(s, g, a) was updated.
    pub updated: bool,
}

/// Where an episode begins, as the run's schedule drew it.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct EpisodeStart {
    /// Real or thought.
    pub mode: Mode,
    /// True in the pre-training phase.
    pub pretrain: bool,
    /// The start cell: a landmark's, unless main-phase episodes start anywhere.
    pub start: Cell,
    /// The episode's goal landmark.
    pub goal: Landmark,
    /// Real steps taken in the run before this episode.
    pub step: u64,
}

/// Sees what an agent does: every transition, every episode's start and end, and the table at the start
/// and end of a run. Every method does nothing by default, and `()` is the observer that sees nothing and
/// costs nothing (the calls compile away).
pub trait Observer {
    /// Whether [`Observer::transition`] wants to be called. `()` says no, so that the fast kernel does not
    /// even build the transitions.
    const TRANSITIONS: bool = true;

    /// Whether [`Observer::run_start`] and [`Observer::run_end`] want the table (a copy is made for them).
    #[inline]
    fn wants_tables(&self) -> bool {
        false
    }
    /// Called after every transition of Fig. 3's loop, real or virtual.
    #[inline]
    fn transition(&mut self, _t: &Transition) {}
    /// Called when an episode starts.
    #[inline]
    fn episode_start(&mut self, _e: &EpisodeStart) {}
    /// Called when an episode ends, with how it ended.
    #[inline]
    fn episode_end(&mut self, _e: &EpisodeStart, _outcome: &EpisodeOutcome) {}
    /// Called before the first step, with the initial table (if [`Observer::wants_tables`]).
    #[inline]
    fn run_start(&mut self, _q: &QTable) {}
    /// Called after the last step, with the final table (if [`Observer::wants_tables`]).
    #[inline]
    fn run_end(&mut self, _q: &QTable) {}
    /// Called when the main phase begins after pre-training, before its first episode, with the table
    /// pre-training left (if [`Observer::wants_tables`]).
    #[inline]
    fn main_start(&mut self, _q: &QTable) {}
}

impl Observer for () {
    const TRANSITIONS: bool = false;
}

/// Forwards to the observer behind the reference, so that a caller can lend its observer to a run.
impl<O: Observer> Observer for &mut O {
    const TRANSITIONS: bool = O::TRANSITIONS;

    #[inline]
    fn wants_tables(&self) -> bool {
        (**self).wants_tables()
    }
    #[inline]
    fn transition(&mut self, t: &Transition) {
        (**self).transition(t)
    }
    #[inline]
    fn episode_start(&mut self, e: &EpisodeStart) {
        (**self).episode_start(e)
    }
    #[inline]
    fn episode_end(&mut self, e: &EpisodeStart, outcome: &EpisodeOutcome) {
        (**self).episode_end(e, outcome)
    }
    #[inline]
    fn run_start(&mut self, q: &QTable) {
        (**self).run_start(q)
    }
    #[inline]
    fn run_end(&mut self, q: &QTable) {
        (**self).run_end(q)
    }
    #[inline]
    fn main_start(&mut self, q: &QTable) {
        (**self).main_start(q)
    }
}

/// An implementation of the agent that the run schedule can drive: the plain reference
/// [`super::Agent`] or the fast kernel, which give the same trajectories. An episode is begun, then
/// proceeded with until it is over, so that the schedule can interleave several agents' episodes on one
/// thread; an implementation may take any number of transitions per `proceed`.
pub trait Learner {
    /// An episode in progress.
    type Episode;

    /// Starts Fig. 3's EPISODE(S, G, think-flag): the episode in progress, or its outcome if it is over
    /// before its first transition.
    fn begin(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<Self::Episode, EpisodeOutcome>;

    /// Goes on with an episode: at most `fast_steps` real steps of a fast path, or at least one
    /// transition. Its outcome when it is over, else `None`.
    fn proceed<O: Observer>(
        &mut self,
        ep: &mut Self::Episode,
        fast_steps: u64,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> Option<EpisodeOutcome>;

    /// The Q values, in the reference layout.
    fn table(&self) -> QTable;

    /// Sets beta for the episodes to come (a beta schedule changes it between episodes).
    fn set_beta(&mut self, beta: f32);
}
