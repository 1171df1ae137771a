//! One run: an agent trained on a maze under the paper's schedule, scored in windows of real steps.
//!
//! The schedule (spec, "Training schedule and metric"): first P x 1000 real steps of pre-training on
//! near landmark pairs with the 8 moves only; the phase changes at the first episode boundary after that
//! budget. Then the main phase: start and goal drawn independently and uniformly among the landmarks,
//! each real episode preceded by T thought episodes with the same pair. The run stops after exactly
//! `steps` real steps, mid-episode if need be. The score of a window of W real steps is the number of
//! real episodes that ended in it, divided by W.

use serde::{Deserialize, Serialize};

use crate::agent::{
    Agent, AgentParams, EpisodeEnd, EpisodeLimits, EpisodeOutcome, EpisodeStart, Learner, Mode, Observer,
};
use crate::env::Env;
use crate::error::ConfigError;
use crate::kernel::Kernel;
use crate::maze::{Cell, Landmark, Maze};
use crate::qtable::QInit;
use crate::seed::{Fnv1a, run_rng, uniform_below};
use crate::variant::{BetaSchedule, Policy, Start, Target, Value, Variant};

/// The largest stack depth limit S accepted. The paper's "unlimited" is S = 100.
pub const MAX_DEPTH: u32 = 100_000;

/// Every parameter of one run. The defaults are the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Real steps in the run.
    pub steps: u64,
    /// W, the window of real steps over which the score is counted.
    pub bin: u64,
    /// S, the stack depth limit.
    pub depth: u32,
    /// T, thought episodes before each real episode of the main phase.
    pub think: u32,
    /// P, pre-training length in thousands of real steps.
    pub pretrain: u64,
    /// Learning rate alpha, in (0, 1].
    pub alpha: f32,
    /// Softmax inverse temperature beta, >= 0.
    pub beta: f32,
    /// Rc, the reward of a call, <= 0.
    pub call_cost: f32,
    /// The initial value of Q where s != g (the paper's -50).
    pub init_value: f32,
    /// The width of the uniform noise subtracted from `init_value` (the authors' 0.01).
    pub init_noise: f32,
    /// Pre-training draws landmark pairs within this Euclidean distance (the paper's 8).
    pub near_distance: f64,
    /// Step cap per episode (the authors' 100,000).
    pub max_episode_steps: u64,
    /// Virtual-transition cap per episode.
    pub max_episode_virtual: u64,
    /// The paper's stack (true) or the stackless RGoal of its Sec. 2.1 (see [`crate::variant`]).
    pub stack: bool,
    pub policy: Policy,
    /// The exploration rate of the epsilon-greedy policy, in [0, 1].
    pub epsilon: f32,
    pub target: Target,
    pub value: Value,
    pub start: Start,
    /// How beta moves from `beta` to `beta_end` over the run.
    pub beta_schedule: BetaSchedule,
    /// Beta at the end of the run under a linear or geometric schedule.
    pub beta_end: f32,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            steps: 3_000_000,
            bin: 10_000,
            depth: 100,
            think: 0,
            pretrain: 0,
            alpha: 0.1,
            beta: 1.0,
            call_cost: -1.0,
            init_value: -50.0,
            init_noise: 0.01,
            near_distance: 8.0,
            max_episode_steps: 100_000,
            max_episode_virtual: 1_000_000,
            stack: true,
            policy: Policy::Softmax,
            epsilon: 0.1,
            target: Target::Sarsa,
            value: Value::Expectation,
            start: Start::Landmark,
            beta_schedule: BetaSchedule::Constant,
            beta_end: 1.0,
        }
    }
}

impl RunConfig {
    /// Checks every value, naming the first bad one by its key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |key: &str, msg: String| Err(ConfigError::new(key, msg));
        if self.steps == 0 {
            return bad("steps", "must be at least 1".into());
        }
        if self.bin == 0 || self.bin > self.steps {
            return bad(
                "bin",
                format!(
                    "the window must be between 1 and steps ({}), got {}",
                    self.steps, self.bin
                ),
            );
        }
        if self.depth > MAX_DEPTH {
            return bad("depth", format!("must be at most {MAX_DEPTH}, got {}", self.depth));
        }
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return bad("alpha", format!("must be in (0, 1], got {}", self.alpha));
        }
        if !(self.beta.is_finite() && self.beta >= 0.0) {
            return bad("beta", format!("must be a finite number >= 0, got {}", self.beta));
        }
        if !(self.call_cost.is_finite() && self.call_cost <= 0.0) {
            return bad(
                "call_cost",
                format!(
                    "must be a finite number <= 0 (a call is a cost, not a reward), got {}",
                    self.call_cost
                ),
            );
        }
        if !self.init_value.is_finite() {
            return bad("init_value", format!("must be finite, got {}", self.init_value));
        }
        if !(self.init_noise.is_finite() && self.init_noise >= 0.0) {
            return bad(
                "init_noise",
                format!("must be a finite number >= 0, got {}", self.init_noise),
            );
        }
        if !(self.near_distance.is_finite() && self.near_distance > 0.0) {
            return bad(
                "near_distance",
                format!("must be a finite number > 0, got {}", self.near_distance),
            );
        }
        if self.pretrain.checked_mul(1000).is_none() {
            return bad("pretrain", format!("{} thousand steps is too many", self.pretrain));
        }
        if self.max_episode_steps == 0 {
            return bad("max_episode_steps", "must be at least 1".into());
        }
        if self.max_episode_virtual == 0 {
            return bad("max_episode_virtual", "must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.epsilon) {
            return bad("epsilon", format!("must be in [0, 1], got {}", self.epsilon));
        }
        if !(self.beta_end.is_finite() && self.beta_end >= 0.0) {
            return bad(
                "beta_end",
                format!("must be a finite number >= 0, got {}", self.beta_end),
            );
        }
        if self.beta_schedule == BetaSchedule::Geometric && !(self.beta > 0.0 && self.beta_end > 0.0) {
            return bad(
                "beta_schedule",
                format!(
                    "a geometric schedule needs beta > 0 and beta_end > 0, got beta = {} and beta_end = {}",
                    self.beta, self.beta_end
                ),
            );
        }
        Ok(())
    }

    /// Checks what depends on the map as well: pre-training needs at least one near pair.
    pub fn validate_for(&self, maze: &Maze) -> Result<(), ConfigError> {
        self.validate()?;
        if self.pretrain > 0 && maze.near_pairs(self.near_distance).is_empty() {
            return Err(ConfigError::new(
                "pretrain",
                format!(
                    "this map has no landmark pair within distance {}; pre-training needs one (set pretrain = 0 \
                     or a larger near_distance)",
                    self.near_distance
                ),
            ));
        }
        Ok(())
    }

    pub fn agent_params(&self) -> AgentParams {
        AgentParams {
            alpha: self.alpha,
            beta: self.beta,
            call_cost: self.call_cost,
            depth: self.depth,
            variant: self.variant(),
        }
    }

    /// The agent's variant (the paper's RGoal by default).
    pub fn variant(&self) -> Variant {
        Variant {
            stack: self.stack,
            policy: self.policy,
            epsilon: self.epsilon,
            target: self.target,
            value: self.value,
        }
    }

    /// Beta for an episode that starts after `step` real steps.
    pub fn beta_at(&self, step: u64) -> f32 {
        self.beta_schedule.at(self.beta, self.beta_end, step, self.steps)
    }

    /// The beta to set before an episode that starts after `step` real steps, or `None` when beta is
    /// constant (the agent keeps the beta it was built with).
    fn scheduled_beta(&self, step: u64) -> Option<f32> {
        (self.beta_schedule != BetaSchedule::Constant).then(|| self.beta_at(step))
    }

    pub fn q_init(&self) -> QInit {
        QInit {
            value: self.init_value,
            noise: self.init_noise,
        }
    }

    /// The fingerprint of everything that shapes a run's trajectory: the map and the learning parameters.
    /// `steps` and `bin` are left out on purpose: they only say how long to run and how to count, so a
    /// longer run continues a shorter one with the same seed exactly, step for step.
    pub fn fingerprint(&self, maze: &Maze) -> u64 {
        let mut h = Fnv1a::new();
        h.write(b"rgoal-run-v1");
        h.write_u64(maze.fingerprint());
        for v in [
            u64::from(self.depth),
            u64::from(self.think),
            self.pretrain,
            u64::from(self.alpha.to_bits()),
            u64::from(self.beta.to_bits()),
            u64::from(self.call_cost.to_bits()),
            u64::from(self.init_value.to_bits()),
            u64::from(self.init_noise.to_bits()),
            self.near_distance.to_bits(),
            self.max_episode_steps,
            self.max_episode_virtual,
        ] {
            h.write_u64(v);
        }
        // The variants enter only when they differ from the paper's RGoal, so that its runs keep their
        // random streams, and only the parameters that act (epsilon only under epsilon-greedy, beta_end
        // only under a schedule), so that a parameter without effect does not change a run.
        let variant = self.variant();
        if !variant.is_paper() || self.start != Start::Landmark || self.beta_schedule != BetaSchedule::Constant {
            h.write(b"variant-v1");
            h.write_u64(u64::from(self.stack));
            h.write(self.policy.name().as_bytes());
            if self.policy == Policy::EpsilonGreedy {
                h.write_u64(u64::from(self.epsilon.to_bits()));
            }
            h.write(self.target.name().as_bytes());
            h.write(self.value.name().as_bytes());
            h.write(self.start.name().as_bytes());
            h.write(self.beta_schedule.name().as_bytes());
            if self.beta_schedule != BetaSchedule::Constant {
                h.write_u64(u64::from(self.beta_end.to_bits()));
            }
        }
        h.finish()
    }

    /// The number of score windows: the last may be shorter than `bin` when `bin` does not divide `steps`.
    pub fn n_windows(&self) -> usize {
        self.steps.div_ceil(self.bin) as usize
    }
}

/// Which seed of which base a run uses: run `index` of the sweep or command with base seed `base`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunSeed {
    pub base: u64,
    pub index: u64,
}

/// The training phase.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    Pretrain,
    Main,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Pretrain => "pretrain",
            Phase::Main => "main",
        }
    }
}

/// One score window.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Window {
    /// `main` if any of the window's steps was taken in the main phase, else `pretrain`.
    pub phase: Phase,
    /// The real step count at the window's end.
    pub step: u64,
    /// The window's length in real steps (W, or less for a last partial window).
    pub len: u64,
    /// Real episodes that ended in the window.
    pub episodes: u64,
}

impl Window {
    pub fn episodes_per_step(&self) -> f64 {
        self.episodes as f64 / self.len as f64
    }
}

/// Totals over a run. Truncations are counted, never silent.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Real steps taken (moves and wall hits).
    pub steps: u64,
    /// Real episodes ended (truncated ones included), over both phases.
    pub episodes: u64,
    /// Real episodes of the pre-training phase.
    pub pretrain_episodes: u64,
    /// Real episodes ended by the step cap.
    pub truncated_episodes: u64,
    /// Real episodes ended by the virtual-transition cap.
    pub virtual_capped_episodes: u64,
    /// Thought episodes run.
    pub thought_episodes: u64,
    /// Thought episodes ended by either cap.
    pub truncated_thought_episodes: u64,
    /// Calls, returns and teleports, real and thought episodes together.
    pub virtual_transitions: u64,
    /// Subroutine calls, real and thought episodes together.
    pub calls: u64,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub windows: Vec<Window>,
    pub counters: Counters,
    /// The real step count at which the main phase began, if it did.
    pub main_start: Option<u64>,
}

impl RunResult {
    /// The score of the last window.
    pub fn final_episodes_per_step(&self) -> f64 {
        self.windows.last().map_or(0.0, Window::episodes_per_step)
    }
}

/// Runs one agent with the fast kernel. The config must be valid for the map (see
/// [`RunConfig::validate_for`]).
pub fn run(env: &Env, config: &RunConfig, seed: RunSeed) -> Result<RunResult, RunError> {
    run_observed(env, config, seed, &mut ())
}

/// [`run`], showing every transition of every episode to `observer`.
pub fn run_observed<O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    if !config.variant().on_kernel() {
        return run_reference(env, config, seed, observer);
    }
    run_with(env, config, seed, observer, |rng| {
        Kernel::new(env, config.agent_params(), config.q_init(), rng)
    })
}

/// [`run_observed`] with the plain reference agent of [`crate::agent`]: the same result, slower.
pub fn run_reference<O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    run_with(env, config, seed, observer, |rng| {
        Agent::new(env, config.agent_params(), config.q_init(), rng)
    })
}

/// The schedule, for any implementation of the agent.
fn run_with<O: Observer, L: Learner>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
    make: impl FnOnce(&mut rand_xoshiro::Xoshiro256PlusPlus) -> L,
) -> Result<RunResult, RunError> {
    let maze = env.maze();
    config.validate_for(maze)?;
    let mut rng = run_rng(seed.base, config.fingerprint(maze), seed.index);
    let mut agent = make(&mut rng);
    if observer.wants_tables() {
        observer.run_start(&agent.table());
    }
    let mut schedule = Schedule::new(env, config);
    while !schedule.finished() {
        if crate::interrupt::requested() {
            return Err(RunError::Interrupted {
                step: schedule.counters.steps,
            });
        }
        let (mut info, start, limits) = schedule.next_episode(&mut rng);
        if let Some(beta) = config.scheduled_beta(info.step) {
            agent.set_beta(beta);
        }
        for _ in 0..schedule.thought_episodes() {
            observer.episode_start(&info);
            let out = agent.episode(start, info.goal, Mode::Thought, limits, &mut rng, observer);
            observer.episode_end(&info, &out);
            schedule.thought_done(&out)?;
        }
        info.mode = Mode::Real;
        let limits = schedule.real_limits(limits);
        observer.episode_start(&info);
        let out = agent.episode(start, info.goal, Mode::Real, limits, &mut rng, observer);
        observer.episode_end(&info, &out);
        if !schedule.real_done(&out)? {
            break;
        }
    }
    if observer.wants_tables() {
        observer.run_end(&agent.table());
    }
    Ok(schedule.result())
}

/// The bookkeeping of one run's schedule: the phase, the episode draws, the totals and the score
/// windows. Both drivers use it: [`run_with`], one episode after another, and [`BatchRun`], one step
/// at a time.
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
            near: env.maze().near_pairs(config.near_distance),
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
    fn next_episode(&mut self, rng: &mut rand_xoshiro::Xoshiro256PlusPlus) -> (EpisodeStart, Cell, EpisodeLimits) {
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

    fn thought_done(&mut self, out: &EpisodeOutcome) -> Result<(), RunError> {
        if out.end == EpisodeEnd::NonFinite {
            return Err(RunError::non_finite(
                self.env,
                out,
                self.counters.steps,
                self.counters.episodes,
            ));
        }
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
        if out.end == EpisodeEnd::NonFinite {
            return Err(RunError::non_finite(
                self.env,
                out,
                self.counters.steps,
                self.counters.episodes,
            ));
        }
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
        }
    }
}

/// How many agents [`run_batch`] interleaves on one thread. One agent's steps form a single dependency
/// chain (the action drawn picks the next row to draw from), so a core sits mostly idle waiting on it;
/// the steps of independent agents overlap. Measured on the paper maze (2-core EPYC): 1 agent 29-32 M
/// steps/s, 2 agents 42-57, 3 agents 44-61, 4 agents 43-54 (a stand-alone copy of the fast loop).
pub const BATCH: usize = 3;

/// Refuses `maze` (read from `file`) before any Q table is allocated if `agents` tables of it, plus its
/// transition tables, would not fit in `available` bytes (the system's free memory, when it is known).
/// Without this, a huge map would be met by the allocator's abort instead of a message.
pub fn check_memory(
    maze: &Maze,
    file: &std::path::Path,
    agents: u64,
    available: Option<u64>,
) -> Result<(), crate::MapError> {
    let per_agent = Kernel::bytes_for(maze);
    // The transition and reward tables, shared by all agents: 8 moves x (a cell and an f32) per cell.
    let env_bytes = maze.n_cells() as u64 * 8 * 8;
    let need = per_agent.saturating_mul(agents.max(1)).saturating_add(env_bytes);
    let limit = available.unwrap_or(isize::MAX as u64).min(isize::MAX as u64);
    if need <= limit {
        return Ok(());
    }
    Err(crate::MapError {
        file: file.to_path_buf(),
        line: None,
        column: None,
        kind: crate::error::MapErrorKind::TooMuchMemory {
            cells: maze.n_cells(),
            landmarks: maze.n_landmarks(),
            per_agent,
            agents: agents.max(1),
            available: limit,
        },
    })
}

/// One run driven a step at a time, so that several can be interleaved on one thread. The same
/// schedule, the same kernel and the same random stream as [`run_observed`], in the same order: the
/// same result.
pub struct BatchRun<'a, O: Observer> {
    kernel: Kernel<'a>,
    rng: rand_xoshiro::Xoshiro256PlusPlus,
    schedule: Schedule<'a>,
    /// The drawn episode whose thought episodes or real episode are under way.
    pending: Option<Pending>,
    /// The thought or real episode in progress.
    ongoing: Option<crate::kernel::Ongoing>,
    observer: O,
    done: bool,
    /// Why the run stopped early, for [`run_batch`].
    failure: Option<RunError>,
}

/// A drawn episode: its start, its limits, and how many of its thought episodes are still to come.
#[derive(Copy, Clone, Debug)]
struct Pending {
    info: EpisodeStart,
    start: Cell,
    limits: EpisodeLimits,
    thoughts_left: u32,
}

impl<'a, O: Observer> BatchRun<'a, O> {
    pub fn new(env: &'a Env, config: &'a RunConfig, seed: RunSeed, mut observer: O) -> Result<Self, RunError> {
        let maze = env.maze();
        config.validate_for(maze)?;
        let mut rng = run_rng(seed.base, config.fingerprint(maze), seed.index);
        let kernel = Kernel::new(env, config.agent_params(), config.q_init(), &mut rng);
        if observer.wants_tables() {
            observer.run_start(&kernel.to_table());
        }
        Ok(BatchRun {
            kernel,
            rng,
            schedule: Schedule::new(env, config),
            pending: None,
            ongoing: None,
            observer,
            done: false,
            failure: None,
        })
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// One step of progress: one transition (or, with `fast_steps` above 1, that many fast-path steps)
    /// of the episode in progress, or the start of the next episode. `done` is set when the run is over.
    #[inline(always)]
    pub fn advance(&mut self, fast_steps: u64) -> Result<(), RunError> {
        if let Some(ep) = &mut self.ongoing {
            let Some(out) = self.kernel.proceed(ep, fast_steps, &mut self.rng, &mut self.observer) else {
                return Ok(());
            };
            self.ongoing = None;
            return self.episode_over(&out);
        }
        self.start_next()
    }

    /// Starts the next thought episode of the pending draw, or its real episode, or draws the next.
    fn start_next(&mut self) -> Result<(), RunError> {
        let mut p = match self.pending {
            Some(p) => p,
            None => {
                if self.schedule.finished() {
                    self.done = true;
                    return Ok(());
                }
                let (info, start, limits) = self.schedule.next_episode(&mut self.rng);
                if let Some(beta) = self.schedule.config.scheduled_beta(info.step) {
                    self.kernel.set_beta(beta);
                }
                let thoughts_left = self.schedule.thought_episodes();
                let p = Pending {
                    info,
                    start,
                    limits,
                    thoughts_left,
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
        self.observer.episode_start(&p.info);
        match self.kernel.begin(p.start, p.info.goal, mode, p.limits, &mut self.rng) {
            Ok(ep) => {
                self.ongoing = Some(ep);
                Ok(())
            }
            Err(out) => self.episode_over(&out),
        }
    }

    /// Books an episode that is over, thought or real, as `run_with` does.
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

    /// The run's result and its observer, once [`BatchRun::is_done`].
    pub fn finish(mut self) -> (RunResult, O) {
        if self.observer.wants_tables() {
            self.observer.run_end(&self.kernel.to_table());
        }
        (self.schedule.result(), self.observer)
    }
}

/// Runs several runs interleaved on this thread, a step of each in turn (see [`BATCH`]), and hands each
/// one's outcome to `done` with its index as soon as it is over. Every run gives exactly what
/// [`run_observed`] gives it alone.
pub fn run_batch<'a, O: Observer>(
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed, O)>,
    mut done: impl FnMut(usize, Result<(RunResult, O), RunError>),
) {
    let mut runs: Vec<(usize, BatchRun<'a, O>)> = Vec::with_capacity(jobs.len());
    for (i, (env, config, seed, mut observer)) in jobs.into_iter().enumerate() {
        // The agent variants run on the reference agent, one at a time (see `crate::variant`).
        if !config.variant().on_kernel() {
            done(
                i,
                run_reference(env, config, seed, &mut observer).map(|r| (r, observer)),
            );
            continue;
        }
        match BatchRun::new(env, config, seed, observer) {
            Ok(r) => runs.push((i, r)),
            Err(e) => done(i, Err(e)),
        }
    }
    let mut rounds: u32 = 0;
    while !runs.is_empty() {
        // Ctrl-C is looked at every 1,024 rounds: within about a million steps, a few milliseconds.
        rounds = rounds.wrapping_add(1);
        if rounds.is_multiple_of(1024) && crate::interrupt::requested() {
            for (i, r) in runs.drain(..) {
                done(
                    i,
                    Err(RunError::Interrupted {
                        step: r.schedule.counters.steps,
                    }),
                );
            }
            return;
        }
        // A run left alone takes the fast path a thousand steps at a time.
        let fast_steps = if runs.len() == 1 { 1024 } else { 1 };
        // Runs end once in millions of steps: a round is a plain pass, and only a round in which one
        // ended looks for it.
        let mut ended = false;
        for (_, r) in runs.iter_mut() {
            if let Err(e) = r.advance(fast_steps) {
                r.failure = Some(e);
                r.done = true;
            }
            ended |= r.done;
        }
        if ended {
            let mut k = 0;
            while k < runs.len() {
                if runs[k].1.done {
                    let (i, mut r) = runs.swap_remove(k);
                    match r.failure.take() {
                        Some(e) => done(i, Err(e)),
                        None => done(i, Ok(r.finish())),
                    }
                } else {
                    k += 1;
                }
            }
        }
    }
}

/// The score windows of a run from its episode counts per window and the step at which its main phase
/// began: a window is `main` if its last step came after the main phase began.
pub fn windows_from(config: &RunConfig, episodes: &[u64], main_start: Option<u64>) -> Vec<Window> {
    episodes
        .iter()
        .enumerate()
        .map(|(i, &episodes)| {
            let begin = i as u64 * config.bin;
            let end = (begin + config.bin).min(config.steps);
            let phase = match main_start {
                Some(m) if m < end => Phase::Main,
                _ => Phase::Pretrain,
            };
            Window {
                phase,
                step: end,
                len: end - begin,
                episodes,
            }
        })
        .collect()
}

/// Why a run could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error(
        "Q({cell}, subgoal {subgoal}, {action}) became {value} after {step} real steps ({episodes} episodes); \
         the learning diverged: use a smaller |init_value|, |call_cost| or alpha"
    )]
    NonFinite {
        /// The cell as `line:column` of the map.
        cell: String,
        subgoal: u32,
        action: String,
        value: f32,
        step: u64,
        episodes: u64,
    },
    /// A sweep stopped by `--fail-fast`: the failed run and its error.
    #[error("stopped at the first failure (--fail-fast): {0}")]
    Failed(String),
    /// Ctrl-C stopped the run before its end; nothing of it is kept.
    #[error("interrupted (Ctrl-C) after {step} real steps")]
    Interrupted { step: u64 },
}

impl RunError {
    fn non_finite(env: &Env, out: &crate::agent::EpisodeOutcome, step: u64, episodes: u64) -> RunError {
        let (s, g, a, value) = out.fault.expect("a NonFinite episode carries its fault");
        RunError::NonFinite {
            cell: env.maze().pos(s).to_string(),
            subgoal: g.0,
            action: match a {
                crate::qtable::Action::Move(m) => format!("move {m:?}"),
                crate::qtable::Action::Call(l) => format!("call {}", l.0),
                crate::qtable::Action::Ret => "RET".into(),
            },
            value,
            step: step + out.steps,
            episodes,
        }
    }
}
