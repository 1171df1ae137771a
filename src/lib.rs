//! rgoal: the RGoal architecture (Ichisugi et al., ICANN 2019) — hierarchical reinforcement learning with
//! unlimited recursive subroutine calls — as a benchmark harness.
//!
//! The folders are the layers, and data flows up through them; each imports only from the layers
//! listed before it:
//!
//! | layer | its job |
//! |---|---|
//! | [`base`] | seeded random streams, stable hashes, safe file writes, OS facts, the Ctrl-C flag |
//! | [`stats`] | statistics over seeds |
//! | [`world`] | the maze: map parsing and its errors, cells and landmarks, moves, the environment, map generation, optimal routes |
//! | [`plot`] | PNG and SVG figures: learning curves, final scores, effects, heat maps, the maze and a route |
//! | [`policy`] | the canonical softmax arithmetic, bit for bit: scalar definitions, the landmark rows' cached weights, SSE2, the kernel's draws, and their AVX2 and AVX-512 versions chosen at run time |
//! | [`agent`] | the Q table, the reference agent of Fig. 3, its variants, the episode vocabulary |
//! | `kernel` | the fast agent, every variant, proven bit-identical to the reference (`tests/it/kernel.rs`) |
//! | [`baseline`] | the methods RGoal is compared with: all-goals, Dyna, landmark options, MAXQ-Q |
//! | [`run`](mod@run) | the run parameters (declared once), the schedule and its one driver, batches, results |
//! | [`export`] | every CSV as typed rows, and one run's reports |
//! | [`sweep`](mod@sweep) | grids of seeded runs in parallel: spec, journal, manifest, files, shards and merge |
//! | [`analysis`] | a sweep directory's files read and checked against its journal, per-run metrics, comparisons, interactions, agreement, coverage |
//! | [`figures`] | the figures of a sweep's data: learning curves, final scores, heat maps, effects, a comparison's profiles |
//! | [`probes`] | what a trained agent does: its greedy route and calls, the landmarks it uses, its throughput |
//! | [`experiments`] | the experiments of `reproduce`: the paper's, the studies beyond it, the variants, the baselines |
//! | [`report`] | a report of sweep directories: one self-contained HTML page, or Markdown with its figures beside |
//!
//! The `rgoal` command line is the binary's (`src/cli/`), a client of these layers like any other. What
//! the layers make public is deliberate (`unreachable_pub` is refused; see `docs/architecture.md`).
//!
//! Used as a library: load a map, pick the parameters, run, read the curve.
//!
//! ```
//! use rgoal::{Env, Maze, RunConfig, RunSeed, run};
//!
//! let maze = Maze::parse("#######\n#m...m#\n#.....#\n#m...m#\n#######\n", "inline.txt".as_ref())?;
//! let env = Env::new(maze);
//! let config = RunConfig { steps: 20_000, bin: 5_000, depth: 4, ..RunConfig::default() };
//! let result = run(&env, &config, RunSeed { base: 2019, index: 0 })?;
//! assert_eq!(result.windows.len(), 4);
//! assert_eq!(result.counters.steps, 20_000);
//! // The same seed gives the same run, bit for bit.
//! assert_eq!(result, run(&env, &config, RunSeed { base: 2019, index: 0 })?);
//! println!("final score: {:.4} episodes per step", result.final_episodes_per_step());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod agent;
pub mod analysis;
pub mod base;
pub mod baseline;
pub mod experiments;
pub mod export;
pub mod figures;
pub(crate) mod kernel;
pub mod plot;
pub mod policy;
pub mod probes;
pub mod report;
pub mod run;
pub mod stats;
pub mod sweep;
pub mod world;

pub use agent::{Agent, Observer, QTable};
pub use run::{RunConfig, RunError, RunResult, RunSeed, run};
pub use sweep::{SweepError, SweepOptions, SweepReport, SweepSpec, sweep};
pub use world::{Env, MapError, Maze};

/// What the benchmarks time that is not public API: the kernel's lane-level draws. Not for other use;
/// it may change without notice.
#[doc(hidden)]
pub mod __bench {
    pub use crate::policy::simd_draws::{expectation_weights, sample_weights, sample8, sample8_scalar};
}
