//! One run: an agent trained on a maze under the paper's schedule, scored in windows of real steps.
//!
//! A run is a [`RunConfig`] (every parameter, declared once in `params.rs`), a map and a [`RunSeed`];
//! [`run`] gives its [`RunResult`]. The schedule (`schedule.rs`) is carried out by one driver for any
//! implementation of the agent: the fast kernel, which runs every variant, for [`run`] and, several runs
//! interleaved on a thread, for [`run_batch`]; the reference agent of Fig. 3 for [`run_reference`] (the
//! same results, slower); and a baseline's implementation (`crate::baseline`) wherever the config's
//! `method` is not RGoal. [`record`] adds the episode-length histograms that sweeps report.

mod batch;
mod config;
mod error;
mod id;
mod memory;
pub(crate) mod param;
mod params;
pub mod record;
mod result;
mod schedule;
mod seed;

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{Agent, Learner, Method, Observer};
use crate::baseline::Baseline;
use crate::kernel::Kernel;
use crate::policy::isa::{Isa, LaneWidth, WithIsa, dispatch};
use crate::world::Env;

pub use batch::{BATCH, run_batch, run_batch_on};
pub use error::RunError;
pub use id::RunId;
pub use memory::{MemoryError, agent_bytes, check_memory, memory_need};
pub use param::Presence;
pub use param::{Fingerprint, Group, Param, RawValue};
pub use params::{MAX_DEPTH, MAX_PLANNING, MAX_THINK, MAX_WINDOWS, PARAMS, RunConfig};
pub use result::{Counters, GreedyScores, Phase, RunMetrics, RunResult, Window, windows_from};
pub use seed::{DEFAULT_BASE_SEED, RunSeed};

/// Runs one agent: RGoal with the fast kernel, a baseline with its reference implementation.
/// The config must be valid for the map (see [`RunConfig::validate_for`]).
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
    run_observed_on(LaneWidth::selected(), env, config, seed, observer)
}

/// [`run_observed`] with the kernel's draws on the lanes of `width` (which must be available): every
/// width gives the same results (see [`crate::policy::isa`]).
#[doc(hidden)]
pub fn run_observed_on<O: Observer>(
    width: LaneWidth,
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    if config.method != Method::Rgoal {
        return run_alone(env, config, seed, observer, baseline_agent(env, config));
    }
    struct Alone<'a, O> {
        env: &'a Env,
        config: &'a RunConfig,
        seed: RunSeed,
        observer: &'a mut O,
    }
    impl<O: Observer> WithIsa for Alone<'_, O> {
        type Output = Result<RunResult, RunError>;
        #[inline(always)]
        fn call<I: Isa>(self, isa: I) -> Self::Output {
            run_alone(
                self.env,
                self.config,
                self.seed,
                self.observer,
                kernel_agent(isa, self.env, self.config),
            )
        }
    }
    dispatch(
        width,
        Alone {
            env,
            config,
            seed,
            observer,
        },
    )
}

/// [`run_observed`] with the plain reference agent of [`crate::agent::Agent`]: the same result, slower.
/// A baseline has only its reference implementation, so it runs as [`run_observed`] runs it.
pub fn run_reference<O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    if config.method != Method::Rgoal {
        return run_alone(env, config, seed, observer, baseline_agent(env, config));
    }
    let (params, init) = (config.agent_params(), config.q_init());
    run_alone(env, config, seed, observer, |rng| Agent::new(env, params, init, rng))
}

/// Runs `config` with the learner `make` builds, its random stream that of a run of `stream_of`: what
/// shows that two implementations take the same trajectory from the same stream (a baseline reduced
/// to RGoal at S = 0, say). Both configs must be valid for the map.
#[doc(hidden)]
pub fn run_with_stream_of<L: Learner>(
    env: &Env,
    config: &RunConfig,
    stream_of: &RunConfig,
    seed: RunSeed,
    make: impl FnOnce(&mut Xoshiro256PlusPlus) -> L,
) -> Result<RunResult, RunError> {
    stream_of.validate_for(env.maze())?;
    let fingerprint = stream_of.fingerprint(env.maze());
    let state = schedule::RunState::with_fingerprint(env, config, fingerprint, seed, (), make)?;
    Ok(state.run_to_end()?.0)
}

/// The fast kernel's agent of `config`, built from the run's stream.
fn kernel_agent<'e, I: Isa>(
    isa: I,
    env: &'e Env,
    config: &RunConfig,
) -> impl FnOnce(&mut Xoshiro256PlusPlus) -> Kernel<'e, I> + use<'e, I> {
    let (params, init) = (config.agent_params(), config.q_init());
    move |rng| Kernel::new(isa, env, params, init, rng)
}

/// The baseline agent of `config`, built from the run's stream.
fn baseline_agent<'e>(
    env: &'e Env,
    config: &RunConfig,
) -> impl FnOnce(&mut Xoshiro256PlusPlus) -> Baseline<'e> + use<'e> {
    let params = config.baseline_params();
    move |rng| Baseline::new(env, params, rng)
}

/// Runs one run to its end, the agent made by `make` from the run's stream.
#[inline(always)]
fn run_alone<L: Learner, O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
    make: impl FnOnce(&mut Xoshiro256PlusPlus) -> L,
) -> Result<RunResult, RunError> {
    let _in_flight = crate::base::interrupt::RunsInFlight::enter();
    Ok(schedule::RunState::new(env, config, seed, observer, make)?
        .run_to_end()?
        .0)
}
