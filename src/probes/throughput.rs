//! `rgoal throughput`: N independent agents of M real steps each on a pool of threads, one agent per
//! task (agent-major, so each table stays in its core's cache), and the speed they ran at.

use rayon::prelude::*;
use serde::Serialize;

use crate::agent::{Method, QTable};
use crate::kernel::Kernel;
use crate::policy::isa::LaneWidth;
use crate::policy::weights::RowWeights;
use crate::run::{Counters, RunConfig, RunError, RunSeed, run_batch, run_reference};
use crate::world::Env;

/// Which implementation of the agent to time.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// The fast kernel that `run`, `sweep` and `reproduce` use.
    Kernel,
    /// The plain reference of `agent.rs`.
    Reference,
    /// A baseline method's implementation (it has only its reference one).
    Baseline,
}

/// What a throughput measurement found.
#[non_exhaustive]
#[derive(Clone, Debug, Serialize)]
pub struct ThroughputReport {
    /// The method that ran: RGoal or a baseline.
    pub method: Method,
    /// The agent that ran: the kernel or the reference (RGoal), or the baseline's implementation.
    pub engine: Engine,
    /// Agents run.
    pub agents: u64,
    /// Worker threads.
    pub threads: usize,
    /// Agents interleaved per thread (the kernel only).
    pub batch: usize,
    /// The lane width of the kernel's draws (`portable`, `avx2` or `avx512`; see
    /// [`crate::policy::isa`]): the widest this processor has unless `RGOAL_LANES` asks for another. The
    /// reference and the baselines always run the portable code.
    pub lanes: &'static str,
    /// Real steps each agent took.
    pub steps_per_agent: u64,
    /// Real steps in all.
    pub steps: u64,
    /// Virtual transitions in all.
    pub virtual_transitions: u64,
    /// Episodes in all.
    pub episodes: u64,
    /// The wall time.
    pub wall_seconds: f64,
    /// Real steps per second of wall time.
    pub steps_per_second: f64,
    /// Real steps per second per thread.
    pub steps_per_second_per_thread: f64,
    /// Virtual transitions per second of wall time.
    pub virtual_transitions_per_second: f64,
    /// The bytes of one agent's tables.
    pub q_table_bytes_per_agent: u64,
    /// The process's peak resident memory, where the system reports it.
    pub peak_rss_bytes: Option<u64>,
}

/// Runs `agents` agents (seed indices 0..agents under `base_seed`) with `config` on `threads` threads
/// (`None`: rayon's default), the kernel's `batch` at a time interleaved on a thread, and times them,
/// table set-up included.
pub fn throughput(
    env: &Env,
    config: &RunConfig,
    agents: u64,
    threads: Option<usize>,
    engine: Engine,
    batch: usize,
    base_seed: u64,
) -> Result<ThroughputReport, RunError> {
    config.validate_for(env.maze())?;
    // A baseline has one implementation, which both engines of RGoal's run as it is.
    let engine = if config.method == Method::Rgoal {
        engine
    } else {
        Engine::Baseline
    };
    let pool = crate::base::pool::thread_pool(threads)?;
    let threads = pool.current_num_threads();
    let t0 = std::time::Instant::now();
    let totals = pool.install(|| {
        let seeds: Vec<u64> = (0..agents).collect();
        let batch = if engine == Engine::Kernel { batch.max(1) } else { 1 };
        seeds
            .par_chunks(batch)
            .map(|chunk| {
                let mut counters = Vec::with_capacity(chunk.len());
                match engine {
                    Engine::Kernel => {
                        let jobs = chunk
                            .iter()
                            .map(|&index| (env, config, RunSeed { base: base_seed, index }, ()))
                            .collect();
                        let mut failure = None;
                        run_batch(jobs, |_, r| match r {
                            Ok((result, ())) => counters.push(result.counters),
                            Err(e) => failure = Some(e),
                        });
                        if let Some(e) = failure {
                            return Err(e);
                        }
                    }
                    Engine::Reference | Engine::Baseline => {
                        for &index in chunk {
                            let seed = RunSeed { base: base_seed, index };
                            counters.push(run_reference(env, config, seed, &mut ())?.counters);
                        }
                    }
                }
                Ok(counters)
            })
            .collect::<Result<Vec<Vec<Counters>>, RunError>>()
            .map(|v| v.into_iter().flatten().collect::<Vec<Counters>>())
    })?;
    let wall = t0.elapsed().as_secs_f64().max(1e-9);
    let steps: u64 = totals.iter().map(|c| c.steps).sum();
    let virtual_transitions: u64 = totals.iter().map(|c| c.virtual_transitions).sum();
    let q_bytes = match engine {
        Engine::Kernel => Kernel::bytes_for(env.maze()),
        Engine::Reference => QTable::bytes_for(env.maze()) + RowWeights::bytes_for(env.maze().n_landmarks() as u64),
        Engine::Baseline => crate::baseline::bytes_for(config.method, env.maze()),
    };
    Ok(ThroughputReport {
        method: config.method,
        engine,
        agents,
        threads,
        batch: if engine == Engine::Kernel { batch.max(1) } else { 1 },
        lanes: match engine {
            Engine::Kernel => LaneWidth::selected().name(),
            Engine::Reference | Engine::Baseline => LaneWidth::Portable.name(),
        },
        steps_per_agent: config.steps,
        steps,
        virtual_transitions,
        episodes: totals.iter().map(|c| c.episodes).sum(),
        wall_seconds: wall,
        steps_per_second: steps as f64 / wall,
        steps_per_second_per_thread: steps as f64 / wall / threads as f64,
        virtual_transitions_per_second: virtual_transitions as f64 / wall,
        q_table_bytes_per_agent: q_bytes,
        peak_rss_bytes: crate::base::os::peak_rss_bytes(),
    })
}

impl ThroughputReport {
    /// The report as the lines `rgoal throughput` prints.
    pub fn to_human(&self) -> String {
        let rss = self
            .peak_rss_bytes
            .map_or("unknown".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        format!(
            "throughput ({}, {} on {} lanes, {} interleaved per thread): {} agents x {} real steps on {} thread(s) in {:.3} s\n  \
             {:.2} M real steps/s ({:.2} M per thread), {:.2} M virtual transitions/s\n  \
             tables {:.1} KiB per agent, peak memory {rss}\n",
            self.method,
            match self.engine {
                Engine::Kernel => "kernel",
                Engine::Reference => "reference",
                Engine::Baseline => "its reference implementation",
            },
            self.lanes,
            self.batch,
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
