//! One run: an agent trained on a maze under the paper's schedule, scored in windows of real steps.
//!
//! The schedule (spec, "Training schedule and metric"): first P x 1000 real steps of pre-training on
//! near landmark pairs with the 8 moves only; the phase changes at the first episode boundary after that
//! budget. Then the main phase: start and goal drawn independently and uniformly among the landmarks,
//! each real episode preceded by T thought episodes with the same pair. The run stops after exactly
//! `steps` real steps, mid-episode if need be. The score of a window of W real steps is the number of
//! real episodes that ended in it, divided by W.

use serde::{Deserialize, Serialize};

use crate::agent::{Agent, AgentParams, EpisodeEnd, EpisodeLimits, EpisodeStart, Learner, Mode, Observer};
use crate::env::Env;
use crate::error::ConfigError;
use crate::kernel::Kernel;
use crate::maze::{Landmark, Maze};
use crate::qtable::QInit;
use crate::seed::{Fnv1a, run_rng, uniform_below};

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
        }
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
    let near = maze.near_pairs(config.near_distance);
    let n_landmarks = maze.n_landmarks() as u32;
    let pretrain_budget = config.pretrain * 1000;

    let mut counters = Counters::default();
    let mut window_episodes = vec![0u64; config.n_windows()];
    let mut phase = if pretrain_budget > 0 {
        Phase::Pretrain
    } else {
        Phase::Main
    };
    let mut main_start = (phase == Phase::Main).then_some(0);

    while counters.steps < config.steps {
        if phase == Phase::Pretrain && counters.steps >= pretrain_budget {
            phase = Phase::Main;
            main_start = Some(counters.steps);
        }
        let (start, goal) = match phase {
            Phase::Pretrain => {
                let (a, b) = near[uniform_below(&mut rng, near.len() as u32) as usize];
                if uniform_below(&mut rng, 2) == 0 {
                    (a, b)
                } else {
                    (b, a)
                }
            }
            Phase::Main => (
                Landmark(uniform_below(&mut rng, n_landmarks)),
                Landmark(uniform_below(&mut rng, n_landmarks)),
            ),
        };
        let mut info = EpisodeStart {
            mode: Mode::Thought,
            pretrain: phase == Phase::Pretrain,
            start,
            goal,
            step: counters.steps,
        };
        let start = env.landmark_cell(start);
        let mut limits = EpisodeLimits {
            calls: phase == Phase::Main,
            budget: u64::MAX,
            max_steps: config.max_episode_steps,
            max_virtual: config.max_episode_virtual,
        };
        if phase == Phase::Main {
            for _ in 0..config.think {
                observer.episode_start(&info);
                let out = agent.episode(start, goal, Mode::Thought, limits, &mut rng, observer);
                observer.episode_end(&info, &out);
                if out.end == EpisodeEnd::NonFinite {
                    return Err(RunError::non_finite(env, &out, counters.steps, counters.episodes));
                }
                counters.thought_episodes += 1;
                counters.virtual_transitions += out.virtual_transitions;
                counters.calls += out.calls;
                if out.end != EpisodeEnd::Goal {
                    counters.truncated_thought_episodes += 1;
                }
            }
        }
        limits.budget = config.steps - counters.steps;
        info.mode = Mode::Real;
        observer.episode_start(&info);
        let out = agent.episode(start, goal, Mode::Real, limits, &mut rng, observer);
        observer.episode_end(&info, &out);
        counters.steps += out.steps;
        counters.virtual_transitions += out.virtual_transitions;
        counters.calls += out.calls;
        match out.end {
            EpisodeEnd::Budget => break,
            EpisodeEnd::StepCap => counters.truncated_episodes += 1,
            EpisodeEnd::VirtualCap => counters.virtual_capped_episodes += 1,
            EpisodeEnd::Goal => {}
            EpisodeEnd::NonFinite => {
                return Err(RunError::non_finite(env, &out, counters.steps, counters.episodes));
            }
        }
        counters.episodes += 1;
        if phase == Phase::Pretrain {
            counters.pretrain_episodes += 1;
        }
        // An episode that ended after step c belongs to the window holding step c (window 0 for c = 0).
        let window = (counters.steps.max(1) - 1) / config.bin;
        window_episodes[window as usize] += 1;
    }

    if observer.wants_tables() {
        observer.run_end(&agent.table());
    }
    Ok(RunResult {
        windows: windows_from(config, &window_episodes, main_start),
        counters,
        main_start,
    })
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
