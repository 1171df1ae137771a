//! One run: an agent trained on a maze under the paper's schedule, scored in windows of real steps.
//!
//! A run is a [`RunConfig`] (every parameter, declared once in `params.rs`), a map and a [`RunSeed`];
//! [`run`] gives its [`RunResult`]. The schedule (`schedule.rs`) is carried out by one driver for any
//! implementation of the agent: the fast kernel, which runs every variant, for [`run`] and, several runs
//! interleaved on a thread, for [`run_batch`]; the reference agent of Fig. 3 for [`run_reference`] (the
//! same results, slower). [`record`] adds the episode-length histograms that sweeps report.

mod batch;
mod config;
mod error;
mod memory;
pub(crate) mod param;
mod params;
pub mod record;
mod result;
mod schedule;
mod seed;

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{Agent, Learner, Observer};
use crate::kernel::Kernel;
use crate::world::Env;

pub use batch::{BATCH, run_batch};
pub use error::RunError;
pub use memory::{MemoryError, agent_bytes, check_memory, memory_need};
pub use param::{Fingerprint, Param, RawValue};
pub use params::{MAX_DEPTH, MAX_THINK, MAX_WINDOWS, PARAMS, RunConfig};
pub use result::{Counters, GreedyScores, Phase, RunMetrics, RunResult, Window, windows_from};
pub use seed::{DEFAULT_BASE_SEED, RunSeed};

/// Runs one agent with the fast kernel.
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
    run_alone(env, config, seed, observer, kernel_agent(env, config))
}

/// [`run_observed`] with the plain reference agent of [`crate::agent::Agent`]: the same result, slower.
pub fn run_reference<O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
) -> Result<RunResult, RunError> {
    let (params, init) = (config.agent_params(), config.q_init());
    run_alone(env, config, seed, observer, |rng| Agent::new(env, params, init, rng))
}

/// The fast kernel's agent of `config`, built from the run's stream.
fn kernel_agent<'e>(env: &'e Env, config: &RunConfig) -> impl FnOnce(&mut Xoshiro256PlusPlus) -> Kernel<'e> + use<'e> {
    let (params, init) = (config.agent_params(), config.q_init());
    move |rng| Kernel::new(env, params, init, rng)
}

/// Runs one run to its end, the agent made by `make` from the run's stream.
fn run_alone<L: Learner, O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: &mut O,
    make: impl FnOnce(&mut Xoshiro256PlusPlus) -> L,
) -> Result<RunResult, RunError> {
    let _in_flight = crate::base::interrupt::RunsInFlight::enter();
    let mut state = schedule::RunState::new(env, config, seed, observer, make)?;
    while !state.is_done() {
        state.advance(u64::MAX)?;
    }
    Ok(state.finish().0)
}
