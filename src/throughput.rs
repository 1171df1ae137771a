//! `rgoal throughput`: N independent agents of M real steps each on a pool of threads, one agent per
//! task (agent-major, so each table stays in its core's cache), and the speed they ran at.

use rayon::prelude::*;
use serde::Serialize;

use crate::env::Env;
use crate::run::{Counters, RunConfig, RunError, RunSeed, run, run_reference};

/// Which implementation of the agent to time.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The fast kernel that `run`, `sweep` and `reproduce` use.
    Kernel,
    /// The plain reference of `agent.rs`.
    Reference,
}

/// What a throughput measurement found.
#[derive(Clone, Debug, Serialize)]
pub struct ThroughputReport {
    pub engine: Engine,
    pub agents: u64,
    pub threads: usize,
    pub steps_per_agent: u64,
    pub steps: u64,
    pub virtual_transitions: u64,
    pub episodes: u64,
    pub wall_seconds: f64,
    pub steps_per_second: f64,
    pub steps_per_second_per_thread: f64,
    pub virtual_transitions_per_second: f64,
    pub q_table_bytes_per_agent: u64,
    pub peak_rss_bytes: Option<u64>,
}

/// Runs `agents` agents (seed indices 0..agents under `base_seed`) with `config` on `threads` threads
/// (`None`: rayon's default) and times them, table set-up included.
pub fn throughput(
    env: &Env,
    config: &RunConfig,
    agents: u64,
    threads: Option<usize>,
    engine: Engine,
    base_seed: u64,
) -> Result<ThroughputReport, RunError> {
    config.validate_for(env.maze())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .expect("a thread pool of a valid size builds");
    let threads = pool.current_num_threads();
    let t0 = std::time::Instant::now();
    let totals = pool.install(|| {
        (0..agents)
            .into_par_iter()
            .map(|index| {
                let seed = RunSeed { base: base_seed, index };
                let result = match engine {
                    Engine::Kernel => run(env, config, seed)?,
                    Engine::Reference => run_reference(env, config, seed, &mut ())?,
                };
                Ok(result.counters)
            })
            .collect::<Result<Vec<Counters>, RunError>>()
    })?;
    let wall = t0.elapsed().as_secs_f64().max(1e-9);
    let steps: u64 = totals.iter().map(|c| c.steps).sum();
    let virtual_transitions: u64 = totals.iter().map(|c| c.virtual_transitions).sum();
    let q_bytes = match engine {
        Engine::Kernel => crate::kernel::Kernel::bytes_for(env.maze()),
        Engine::Reference => crate::qtable::QTable::bytes_for(env.maze()),
    };
    Ok(ThroughputReport {
        engine,
        agents,
        threads,
        steps_per_agent: config.steps,
        steps,
        virtual_transitions,
        episodes: totals.iter().map(|c| c.episodes).sum(),
        wall_seconds: wall,
        steps_per_second: steps as f64 / wall,
        steps_per_second_per_thread: steps as f64 / wall / threads as f64,
        virtual_transitions_per_second: virtual_transitions as f64 / wall,
        q_table_bytes_per_agent: q_bytes,
        peak_rss_bytes: crate::sys::peak_rss_bytes(),
    })
}

impl ThroughputReport {
    pub fn to_human(&self) -> String {
        let rss = self
            .peak_rss_bytes
            .map_or("unknown".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        format!(
            "throughput ({:?}): {} agents x {} real steps on {} thread(s) in {:.3} s\n  \
             {:.2} M real steps/s ({:.2} M per thread), {:.2} M virtual transitions/s\n  \
             Q table {:.1} KiB per agent, peak memory {rss}\n",
            self.engine,
            self.agents,
            self.steps_per_agent,
            self.threads,
            self.wall_seconds,
            self.steps_per_second / 1e6,
            self.steps_per_second_per_thread / 1e6,
            self.virtual_transitions_per_second / 1e6,
            self.q_table_bytes_per_agent as f64 / 1024.0
        )
    }
}
