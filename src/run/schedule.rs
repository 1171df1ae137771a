//! The schedule of one run, and the one driver that carries it out for any implementation of the agent.
//!
//! The schedule (spec, "Training schedule and metric"): first P x 1000 real steps of pre-training on
//! near landmark pairs with the 8 moves only; the phase changes at the first episode boundary after that
//! budget. Then the main phase: start and goal drawn independently and uniformly among the landmarks,
//! each real episode preceded by T thought episodes with the same pair. The run stops after exactly
//! `steps` real steps, mid-episode if need be. The score of a window of W real steps is the number of
//! real episodes that ended in it, divided by W.
//!
//! [`RunState`] drives a run a step of progress at a time through the [`Learner`] interface, so that a
//! run alone ([`super::run_observed`]) and interleaved runs ([`super::run_batch`]) take the same path.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::error::RunError;
use super::params::RunConfig;
use super::result::{Counters, Phase, RunResult, windows_from};
use super::seed::RunSeed;
use crate::agent::{EpisodeEnd, EpisodeLimits, EpisodeOutcome, EpisodeStart, Learner, Mode, Observer, Start};
use crate::base::rng::{seeded_stream, uniform_below};
use crate::world::{Cell, Env, Landmark};

/// One run under its schedule, driven a step of progress at a time: the agent, its random stream, the
/// schedule's bookkeeping, and where the run stands (the drawn pair whose thought episodes or real
/// episode are under way, and the episode in progress).
pub(crate) struct RunState<'a, L: Learner, O: Observer> {
    learner: L,
    rng: Xoshiro256PlusPlus,
    schedule: Schedule<'a>,
    pending: Option<Pending>,
    ongoing: Option<L::Episode>,
    observer: O,
    done: bool,
}

/// A drawn episode: its start, its limits, and how many of its thought episodes are still to come.
#[derive(Copy, Clone, Debug)]
struct Pending {
    info: EpisodeStart,
    start: Cell,
    limits: EpisodeLimits,
    thoughts_left: u32,
}

impl<'a, L: Learner, O: Observer> RunState<'a, L, O> {
    /// Checks the config against the map, seeds the run's stream and builds the agent from it with
    /// `make` (which draws the table's initial noise).
    pub(crate) fn new(
        env: &'a Env,
        config: &'a RunConfig,
        seed: RunSeed,
        observer: O,
        make: impl FnOnce(&mut Xoshiro256PlusPlus) -> L,
    ) -> Result<Self, RunError> {
        let fingerprint = config.fingerprint(env.maze());
        Self::with_fingerprint(env, config, fingerprint, seed, observer, make)
    }

    /// [`RunState::new`] with the random stream of the run whose fingerprint is `fingerprint`.
    pub(crate) fn with_fingerprint(
        env: &'a Env,
        config: &'a RunConfig,
        fingerprint: u64,
        seed: RunSeed,
        mut observer: O,
        make: impl FnOnce(&mut Xoshiro256PlusPlus) -> L,
    ) -> Result<Self, RunError> {
        let maze = env.maze();
        config.validate_for(maze)?;
        let mut rng = seeded_stream(seed.base, fingerprint, seed.index);
        let learner = make(&mut rng);
        if observer.wants_tables() {
            observer.run_start(&learner.table());
        }
        Ok(RunState {
            learner,
            rng,
            schedule: Schedule::new(env, config),
            pending: None,
            ongoing: None,
            observer,
            done: false,
        })
    }

    pub(crate) fn is_done(&self) -> bool {
        self.done
    }

    /// Real steps taken so far.
    pub(crate) fn steps(&self) -> u64 {
        self.schedule.counters.steps
    }

    /// One step of progress: the episode in progress goes on (with up to `fast_steps` steps of a fast
    /// path), or the next episode starts. With `fast_steps` above 1 (a run alone on its thread) the run
    /// goes on from episode to episode until the learner pauses mid-episode or the run is done, which
    /// spares a return to the caller per episode (thought-mode makes millions of short ones). The run is
    /// done when [`RunState::is_done`] says so.
    #[inline(always)]
    pub(crate) fn advance(&mut self, fast_steps: u64) -> Result<(), RunError> {
        loop {
            if let Some(ep) = &mut self.ongoing {
                let Some(out) = self.learner.proceed(ep, fast_steps, &mut self.rng, &mut self.observer) else {
                    return Ok(());
                };
                self.ongoing = None;
                self.episode_over(&out)?;
            } else {
                self.start_next()?;
            }
            if fast_steps <= 1 || self.done {
                return Ok(());
            }
        }
    }

    /// Starts the next thought episode of the pending draw, or its real episode, or draws the next pair.
    /// Ctrl-C is looked at here, before every episode.
    fn start_next(&mut self) -> Result<(), RunError> {
        let mut p = match self.pending {
            Some(p) => p,
            None => {
                if self.schedule.finished() {
                    self.done = true;
                    return Ok(());
                }
                let was = self.schedule.phase;
                let (info, start, limits) = self.schedule.next_episode(&mut self.rng);
                if was == Phase::Pretrain && self.schedule.phase == Phase::Main && self.observer.wants_tables() {
                    self.observer.main_start(&self.learner.table());
                }
                if let Some(beta) = self.schedule.config.scheduled_beta(info.step) {
                    self.learner.set_beta(beta);
                }
                let p = Pending {
                    info,
                    start,
                    limits,
                    thoughts_left: self.schedule.thought_episodes(),
                };
                self.pending = Some(p);
                p
            }
        };
        let mode = if p.thoughts_left > 0 {
            Mode::Thought
        } else {
            p.info.mode = Mode::Real;
            p.limits = self.schedule.real_limits(p.limits);
            self.pending = Some(p);
            Mode::Real
        };
        if crate::base::interrupt::requested() {
            return Err(RunError::Interrupted { step: self.steps() });
        }
        self.observer.episode_start(&p.info);
        match self.learner.begin(p.start, p.info.goal, mode, p.limits, &mut self.rng) {
            Ok(ep) => {
                self.ongoing = Some(ep);
                Ok(())
            }
            Err(out) => self.episode_over(&out),
        }
    }

    /// Books an episode that is over, thought or real.
    fn episode_over(&mut self, out: &EpisodeOutcome) -> Result<(), RunError> {
        let p = self.pending.as_mut().expect("an episode belongs to a drawn pair");
        self.observer.episode_end(&p.info, out);
        if p.thoughts_left > 0 {
            p.thoughts_left -= 1;
            return self.schedule.thought_done(out);
        }
        self.pending = None;
        if !self.schedule.real_done(out)? {
            self.done = true;
        }
        Ok(())
    }

    /// The run's result and its observer, once [`RunState::is_done`].
    /// Runs the run to its end, as a run alone goes (no other run to interleave with), and finishes it.
    #[inline(always)]
    pub(crate) fn run_to_end(mut self) -> Result<(RunResult, O), RunError> {
        while !self.is_done() {
            self.advance(u64::MAX)?;
        }
        Ok(self.finish())
    }

    pub(crate) fn finish(mut self) -> (RunResult, O) {
        if self.observer.wants_tables() {
            self.observer.run_end(&self.learner.table());
        }
        (self.schedule.result(), self.observer)
    }
}

/// The bookkeeping of one run's schedule: the phase, the episode draws, the totals and the score
/// windows.
struct Schedule<'a> {
    env: &'a Env,
    config: &'a RunConfig,
    near: Vec<(Landmark, Landmark)>,
    pretrain_budget: u64,
    counters: Counters,
    window_episodes: Vec<u64>,
    phase: Phase,
    main_start: Option<u64>,
}

impl<'a> Schedule<'a> {
    fn new(env: &'a Env, config: &'a RunConfig) -> Schedule<'a> {
        let pretrain_budget = config.pretrain * 1000;
        let phase = if pretrain_budget > 0 {
            Phase::Pretrain
        } else {
            Phase::Main
        };
        Schedule {
            env,
            config,
            // Only pre-training draws near pairs; a run without it does not look for them.
            near: if pretrain_budget > 0 {
                env.maze().near_pairs(config.near_distance)
            } else {
                Vec::new()
            },
            pretrain_budget,
            counters: Counters::default(),
            window_episodes: vec![0u64; config.n_windows()],
            phase,
            main_start: (phase == Phase::Main).then_some(0),
        }
    }

    fn finished(&self) -> bool {
        self.counters.steps >= self.config.steps
    }

    /// Changes phase at the first episode boundary after the pre-training budget, and draws the next
    /// episode: its start (for a thought episode first), its start cell, and its limits.
    fn next_episode(&mut self, rng: &mut Xoshiro256PlusPlus) -> (EpisodeStart, Cell, EpisodeLimits) {
        if self.phase == Phase::Pretrain && self.counters.steps >= self.pretrain_budget {
            self.phase = Phase::Main;
            self.main_start = Some(self.counters.steps);
        }
        let (start, goal) = match self.phase {
            Phase::Pretrain => {
                let (a, b) = self.near[uniform_below(rng, self.near.len() as u32) as usize];
                let (a, b) = if uniform_below(rng, 2) == 0 { (a, b) } else { (b, a) };
                (self.env.landmark_cell(a), b)
            }
            Phase::Main => {
                let l = self.env.n_landmarks() as u32;
                let start = match self.config.start {
                    Start::Landmark => self.env.landmark_cell(Landmark(uniform_below(rng, l))),
                    Start::Anywhere => Cell(uniform_below(rng, self.env.n_cells() as u32)),
                };
                (start, Landmark(uniform_below(rng, l)))
            }
        };
        let info = EpisodeStart {
            mode: Mode::Thought,
            pretrain: self.phase == Phase::Pretrain,
            start,
            goal,
            step: self.counters.steps,
        };
        let limits = EpisodeLimits {
            calls: self.phase == Phase::Main,
            budget: u64::MAX,
            max_steps: self.config.max_episode_steps,
            max_virtual: self.config.max_episode_virtual,
        };
        (info, start, limits)
    }

    /// How many thought episodes come before this real episode: T in the main phase, none in pre-training.
    fn thought_episodes(&self) -> u32 {
        if self.phase == Phase::Main {
            self.config.think
        } else {
            0
        }
    }

    /// A run whose learning diverged stops: the error names the entry and the step.
    fn check_finite(&self, out: &EpisodeOutcome) -> Result<(), RunError> {
        if out.end == EpisodeEnd::NonFinite {
            let c = &self.counters;
            return Err(RunError::non_finite(self.env, out, c.steps, c.episodes));
        }
        Ok(())
    }

    fn thought_done(&mut self, out: &EpisodeOutcome) -> Result<(), RunError> {
        self.check_finite(out)?;
        self.counters.thought_episodes += 1;
        self.counters.virtual_transitions += out.virtual_transitions;
        self.counters.calls += out.calls;
        if out.end != EpisodeEnd::Goal {
            self.counters.truncated_thought_episodes += 1;
        }
        Ok(())
    }

    /// The real episode's limits: the steps left in the run are its budget.
    fn real_limits(&self, limits: EpisodeLimits) -> EpisodeLimits {
        EpisodeLimits {
            budget: self.config.steps - self.counters.steps,
            ..limits
        }
    }

    /// Records a real episode; `false` when the run's budget ended it (the run is over and it does not
    /// count).
    fn real_done(&mut self, out: &EpisodeOutcome) -> Result<bool, RunError> {
        self.check_finite(out)?;
        let c = &mut self.counters;
        c.steps += out.steps;
        c.virtual_transitions += out.virtual_transitions;
        c.calls += out.calls;
        match out.end {
            EpisodeEnd::Budget => return Ok(false),
            EpisodeEnd::StepCap => c.truncated_episodes += 1,
            EpisodeEnd::VirtualCap => c.virtual_capped_episodes += 1,
            EpisodeEnd::Goal | EpisodeEnd::NonFinite => {}
        }
        c.episodes += 1;
        if self.phase == Phase::Pretrain {
            c.pretrain_episodes += 1;
        }
        // An episode that ended after step c belongs to the window holding step c (window 0 for c = 0).
        let window = (c.steps.max(1) - 1) / self.config.bin;
        self.window_episodes[window as usize] += 1;
        Ok(true)
    }

    fn result(self) -> RunResult {
        RunResult {
            windows: windows_from(self.config, &self.window_episodes, self.main_start),
            counters: self.counters,
            main_start: self.main_start,
            greedy: None,
        }
    }
}
