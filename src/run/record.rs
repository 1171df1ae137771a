//! A run with everything a report needs: the score windows, the totals, and the distribution of real
//! steps per episode in each phase. `rgoal run` and every run of a sweep go through [`run_record`], so a
//! sweep of one point and one seed gives the same curve as `rgoal run` with the same parameters and seed.

use hdrhistogram::Histogram;

use super::{RunConfig, RunError, RunResult, RunSeed, run_batch};
use crate::agent::{EpisodeEnd, EpisodeOutcome, EpisodeStart, Mode, Observer};
use crate::world::Env;

/// Real steps per episode, one histogram per phase (3 significant digits).
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeLengths {
    /// The lengths of the pre-training episodes, in real steps.
    pub pretrain: Histogram<u64>,
    /// The lengths of the main phase's episodes, in real steps.
    pub main: Histogram<u64>,
}

impl Default for EpisodeLengths {
    fn default() -> Self {
        EpisodeLengths {
            pretrain: new_histogram(),
            main: new_histogram(),
        }
    }
}

/// An empty auto-resizing histogram with 3 significant digits.
pub(crate) fn new_histogram() -> Histogram<u64> {
    Histogram::new(3).expect("3 significant digits is a valid precision")
}

impl Observer for EpisodeLengths {
    // Only episode ends are needed, so the kernel's fast path stays on.
    const TRANSITIONS: bool = false;

    fn episode_end(&mut self, e: &EpisodeStart, out: &EpisodeOutcome) {
        // Thought episodes take no real steps, and an episode cut by the end of the run does not count.
        if e.mode == Mode::Real && out.end != EpisodeEnd::Budget {
            let h = if e.pretrain { &mut self.pretrain } else { &mut self.main };
            h.record(out.steps)
                .expect("an auto-resizing histogram records any step count");
        }
    }
}

/// A finished run and its episode lengths.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// The run's result.
    pub result: RunResult,
    /// Its episodes' lengths.
    pub lengths: EpisodeLengths,
}

/// Runs one agent and records its episode lengths: a batch of one.
pub fn run_record(env: &Env, config: &RunConfig, seed: RunSeed) -> Result<RunRecord, RunError> {
    let mut record = None;
    run_records(vec![(env, config, seed)], |_, r| record = Some(r));
    record.expect("a batch reports every run")
}

/// Runs several agents interleaved on this thread ([`super::run_batch`]) and hands each one's record
/// to `done` with its index as soon as it is over. `rgoal run`, sweeps and `reproduce` all come here.
pub(crate) fn run_records<'a>(
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed)>,
    mut done: impl FnMut(usize, Result<RunRecord, RunError>),
) {
    let jobs = jobs
        .into_iter()
        .map(|(env, config, seed)| (env, config, seed, EpisodeLengths::default()))
        .collect();
    run_batch(jobs, |i, r| {
        done(i, r.map(|(result, lengths)| RunRecord { result, lengths }))
    });
}
