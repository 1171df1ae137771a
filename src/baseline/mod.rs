//! The baselines RGoal is compared with: the hierarchical and planning methods a reviewer asks for, each
//! a reference implementation that reads like its paper's pseudo-code, on RGoal's world and under its
//! schedule, through the same [`Learner`] interface as the reference agent of Fig. 3.
//!
//! - [`AllGoals`]: flat goal-conditioned Sarsa with all-goals updating (Kaelbling 1993).
//! - [`Dyna`]: flat Sarsa with a learned model and `planning` model updates per real step (Sutton 1990).
//! - [`Options`]: one level of landmark options with SMDP Q-learning and intra-option learning (Sutton,
//!   Precup & Singh 1999), or the same options following shortest paths (the oracle).
//! - [`Maxq`]: MAXQ-Q with the hierarchy Root(g) -> Navigate(m) -> moves (Dietterich 2000).
//!
//! The flat two are RGoal at S = 0 plus their extra updates, built on the reference [`Agent`] so that
//! without those updates they are RGoal at S = 0 bit for bit (`tests/it/baselines.rs`). The
//! hierarchical two keep tables of their own. `docs/baselines.md` settles what the papers leave open.

mod all_goals;
mod dyna;
mod episode;
mod flat;
mod maxq;
mod options;
mod rules;

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{
    Agent, AgentParams, EpisodeLimits, EpisodeOutcome, Learner, Method, Mode, Observer, OptionPolicy, QInit, QTable,
};
use crate::world::{Cell, Env, Landmark};

pub use all_goals::AllGoals;
pub use dyna::{Dyna, Model};
pub use maxq::Maxq;
pub use options::Options;

/// What a baseline is built from: the learning parameters (whose depth is the method's), the initial
/// values, and the settings of the method.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BaselineParams {
    /// The method (not [`Method::Rgoal`]).
    pub method: Method,
    /// The learning parameters, as RGoal's.
    pub agent: AgentParams,
    /// The initial values of every table.
    pub init: QInit,
    /// Model updates per real step of [`Method::Dyna`].
    pub planning: u32,
    /// How the options of [`Method::Options`] move.
    pub options: OptionPolicy,
}

/// One agent of a baseline method: the [`Learner`] the run schedule drives.
#[derive(Clone, Debug)]
pub enum Baseline<'e> {
    /// [`Method::AllGoals`].
    AllGoals(AllGoals<'e>),
    /// [`Method::Dyna`].
    Dyna(Dyna<'e>),
    /// [`Method::Options`].
    Options(Options<'e>),
    /// [`Method::Maxq`].
    Maxq(Maxq<'e>),
}

impl<'e> Baseline<'e> {
    /// A new agent of `params.method`, its tables drawn from `rng` as RGoal's are.
    ///
    /// # Panics
    /// If the method is RGoal, which is not a baseline.
    pub fn new(env: &'e Env, params: BaselineParams, rng: &mut Xoshiro256PlusPlus) -> Baseline<'e> {
        match params.method {
            Method::Rgoal => panic!("RGoal is the agent, not a baseline"),
            Method::AllGoals => Baseline::AllGoals(AllGoals::new(Agent::new(env, params.agent, params.init, rng))),
            Method::Dyna => Baseline::Dyna(Dyna::new(
                Agent::new(env, params.agent, params.init, rng),
                params.planning,
            )),
            Method::Options => Baseline::Options(Options::new(env, params.agent, params.init, params.options, rng)),
            Method::Maxq => Baseline::Maxq(Maxq::new(env, params.agent, params.init, rng)),
        }
    }

    /// One episode from `start` to `goal` (real: the baselines have no thought-mode).
    pub fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        match self {
            Baseline::AllGoals(b) => b.episode(start, goal, limits, rng, observer),
            Baseline::Dyna(b) => b.episode(start, goal, limits, rng, observer),
            Baseline::Options(b) => b.episode(start, goal, limits, rng, observer),
            Baseline::Maxq(b) => b.episode(start, goal, limits, rng, observer),
        }
    }
}

/// The bytes of one agent's tables and model under `method` (a baseline's, or RGoal's reference
/// agent's) on `maze`.
pub fn bytes_for(method: Method, maze: &crate::world::Maze) -> u64 {
    let table = QTable::bytes_for(maze);
    let weights = crate::policy::weights::RowWeights::bytes_for(maze.n_landmarks() as u64);
    let moves = (maze.n_cells() * crate::world::N_MOVES) as u64;
    match method {
        // The reference agent's table and its weights.
        Method::Rgoal | Method::AllGoals => table + weights,
        // ... and a model entry per (s, a), with the list of pairs tried.
        Method::Dyna => table + weights + moves * (std::mem::size_of::<Option<(f32, Cell)>>() as u64 + 4),
        Method::Options => table,
        // Two completion tables and V(a, s).
        Method::Maxq => 2 * table + moves * 4,
    }
}

/// A baseline's episode, before it is run: like the reference agent, a baseline runs a whole episode at
/// a time.
#[derive(Copy, Clone, Debug)]
pub struct PendingBaselineEpisode {
    start: Cell,
    goal: Landmark,
    limits: EpisodeLimits,
}

impl Learner for Baseline<'_> {
    type Episode = PendingBaselineEpisode;

    fn begin(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        _rng: &mut Xoshiro256PlusPlus,
    ) -> Result<PendingBaselineEpisode, EpisodeOutcome> {
        debug_assert_eq!(
            mode,
            Mode::Real,
            "the baselines have no thought-mode (think = 0 is checked)"
        );
        Ok(PendingBaselineEpisode { start, goal, limits })
    }

    fn proceed<O: Observer>(
        &mut self,
        ep: &mut PendingBaselineEpisode,
        _fast_steps: u64,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> Option<EpisodeOutcome> {
        Some(self.episode(ep.start, ep.goal, ep.limits, rng, observer))
    }

    fn table(&self) -> QTable {
        match self {
            Baseline::AllGoals(b) => b.agent().q().clone(),
            Baseline::Dyna(b) => b.agent().q().clone(),
            Baseline::Options(b) => b.q().clone(),
            Baseline::Maxq(b) => b.root_q(),
        }
    }

    fn set_beta(&mut self, beta: f32) {
        match self {
            Baseline::AllGoals(b) => b.set_beta(beta),
            Baseline::Dyna(b) => b.set_beta(beta),
            Baseline::Options(b) => b.set_beta(beta),
            Baseline::Maxq(b) => b.set_beta(beta),
        }
    }
}
