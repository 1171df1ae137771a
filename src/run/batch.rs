//! Several runs interleaved on one thread, a step of each in turn.

use super::error::RunError;
use super::params::RunConfig;
use super::result::RunResult;
use super::schedule::RunState;
use super::seed::RunSeed;
use crate::agent::{Method, Observer};
use crate::kernel::Kernel;
use crate::policy::isa::{Isa, LaneWidth, WithIsa, dispatch};
use crate::world::Env;

/// How many agents [`run_batch`] interleaves on one thread. One agent's steps form a single dependency
/// chain (the action drawn picks the next row to draw from), so a core sits mostly idle waiting on it;
/// the steps of independent agents overlap. Measured on the paper maze (2-core EPYC): 1 agent 29-32 M
/// steps/s, 2 agents 42-57, 3 agents 44-61, 4 agents 43-54 (a stand-alone copy of the fast loop).
pub const BATCH: usize = 3;

/// One run of a batch: its place in the job list, its state, and why it stopped early if it did.
type Slot<'a, I, O> = (usize, RunState<'a, Kernel<'a, I>, O>, Option<RunError>);

/// Runs several runs interleaved on this thread, a step of each in turn (see [`BATCH`]), and hands each
/// one's outcome to `done` with its index as soon as it is over (a baseline's run alone, first: it takes
/// a whole episode per step of progress). Every run gives exactly what
/// [`super::run_observed`] gives it alone: the same driver takes the same transitions in the same order,
/// only their interleaving with other runs differs.
pub fn run_batch<'a, O: Observer>(
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed, O)>,
    done: impl FnMut(usize, Result<(RunResult, O), RunError>),
) {
    run_batch_on(LaneWidth::selected(), jobs, done);
}

/// [`run_batch`] with the kernel's draws on the lanes of `width` (which must be available): every width
/// gives the same results (see [`crate::policy::isa`]).
#[doc(hidden)]
pub fn run_batch_on<'a, O: Observer>(
    width: LaneWidth,
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed, O)>,
    done: impl FnMut(usize, Result<(RunResult, O), RunError>),
) {
    struct Batch<'a, O, D> {
        jobs: Vec<(&'a Env, &'a RunConfig, RunSeed, O)>,
        done: D,
    }
    impl<'a, O: Observer, D: FnMut(usize, Result<(RunResult, O), RunError>)> WithIsa for Batch<'a, O, D> {
        type Output = ();
        #[inline(always)]
        fn call<I: Isa>(self, isa: I) {
            interleave(isa, self.jobs, self.done);
        }
    }
    dispatch(width, Batch { jobs, done });
}

/// [`run_batch`] on the lanes of `isa`: compiled once per width, the whole loop inlined into it.
#[inline(always)]
fn interleave<'a, I: Isa, O: Observer>(
    isa: I,
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed, O)>,
    mut done: impl FnMut(usize, Result<(RunResult, O), RunError>),
) {
    // A first signal asks these runs to stop (see `base::interrupt`) rather than ending the process.
    let _in_flight = crate::base::interrupt::RunsInFlight::enter();
    let mut runs: Vec<Slot<'a, I, O>> = Vec::with_capacity(jobs.len());
    for (i, (env, config, seed, observer)) in jobs.into_iter().enumerate() {
        if config.method != Method::Rgoal {
            // A baseline runs alone, with its reference implementation: a whole episode per step of
            // progress leaves nothing to interleave.
            done(i, run_baseline(env, config, seed, observer));
            continue;
        }
        match RunState::new(env, config, seed, observer, super::kernel_agent(isa, env, config)) {
            Ok(r) => runs.push((i, r, None)),
            Err(e) => done(i, Err(e)),
        }
    }
    while !runs.is_empty() {
        // A run left alone takes the fast path a thousand steps at a time.
        let fast_steps = if runs.len() == 1 { 1024 } else { 1 };
        // Runs end once in millions of steps: a round is a plain pass, and only a round in which one
        // ended looks for it.
        let mut ended = false;
        for (_, r, failure) in runs.iter_mut() {
            if let Err(e) = r.advance(fast_steps) {
                *failure = Some(e);
            }
            ended |= r.is_done() || failure.is_some();
        }
        if ended {
            let mut k = 0;
            while k < runs.len() {
                let (_, r, failure) = &runs[k];
                if failure.is_none() && !r.is_done() {
                    k += 1;
                    continue;
                }
                let (i, r, failure) = runs.swap_remove(k);
                match failure {
                    Some(e) => done(i, Err(e)),
                    None => done(i, Ok(r.finish())),
                }
            }
        }
    }
}

/// Runs a baseline's run to its end, handing back its observer.
fn run_baseline<O: Observer>(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    observer: O,
) -> Result<(RunResult, O), RunError> {
    RunState::new(env, config, seed, observer, super::baseline_agent(env, config))?.run_to_end()
}
