//! A run with everything a report needs: the score windows, the totals, and the distribution of real
//! steps per episode in each phase. `rgoal run` and every run of a sweep go through [`run_record`], so a
//! sweep of one point and one seed gives the same curve as `rgoal run` with the same parameters and seed.

use hdrhistogram::Histogram;

use super::{GreedyScores, RunConfig, RunError, RunResult, RunSeed, run_batch};
use crate::agent::greedy::{GreedyCaps, GreedyScore, greedy_score};
use crate::agent::{AgentParams, EpisodeEnd, EpisodeOutcome, EpisodeStart, Mode, Observer, QTable};
use crate::base::rng::{seeded_stream, uniform_below};
use crate::world::{Cell, Env, Landmark};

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

/// Which (start, goal) pairs a run's greedy score is over, if it has one (the sweep's `greedy` key,
/// `rgoal run --greedy`).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum GreedyPairs {
    /// No greedy score (the default: it costs nothing).
    #[default]
    Off,
    /// Every ordered pair of distinct landmarks.
    All,
    /// This many ordered pairs of distinct landmarks, drawn with replacement from a stream of the run's
    /// seed and map of its own (the run's stream is untouched); every pair where the map has no more.
    Sample(u64),
}

impl GreedyPairs {
    /// The pairs on `env` for the run of seed index `index`.
    pub(crate) fn pairs(self, env: &Env, index: u64) -> Vec<(Cell, Landmark)> {
        let all = crate::agent::greedy::all_pairs(env);
        match self {
            GreedyPairs::Off => Vec::new(),
            GreedyPairs::All => all,
            GreedyPairs::Sample(n) if n >= all.len() as u64 => all,
            GreedyPairs::Sample(n) => {
                let mut rng = seeded_stream(GREEDY_STREAM, index, env.maze().fingerprint());
                (0..n)
                    .map(|_| all[uniform_below(&mut rng, all.len() as u32) as usize])
                    .collect()
            }
        }
    }
}

/// The base seed of the greedy score's pair draws.
const GREEDY_STREAM: u64 = 0x0006_EED7;

/// What a sweep's run records beside its result: its episode lengths, and its greedy scores where asked.
struct Recorder<'a> {
    lengths: EpisodeLengths,
    greedy: Option<GreedyEval<'a>>,
}

/// The greedy evaluation of one run: its map, agent, pairs and caps, and the scores once made.
struct GreedyEval<'a> {
    env: &'a Env,
    params: AgentParams,
    pairs: Vec<(Cell, Landmark)>,
    caps: GreedyCaps,
    end: Option<GreedyScore>,
    main: Option<GreedyScore>,
}

impl GreedyEval<'_> {
    fn score(&self, q: &QTable) -> GreedyScore {
        greedy_score(self.env, q, &self.params, &self.pairs, self.caps)
    }
}

impl Observer for Recorder<'_> {
    const TRANSITIONS: bool = false;

    fn wants_tables(&self) -> bool {
        self.greedy.is_some()
    }
    fn episode_end(&mut self, e: &EpisodeStart, out: &EpisodeOutcome) {
        self.lengths.episode_end(e, out);
    }
    fn run_end(&mut self, q: &QTable) {
        if let Some(g) = &mut self.greedy {
            g.end = Some(g.score(q));
        }
    }
    fn main_start(&mut self, q: &QTable) {
        if let Some(g) = &mut self.greedy {
            g.main = Some(g.score(q));
        }
    }
}

/// Runs one agent and records its episode lengths: a batch of one.
pub fn run_record(env: &Env, config: &RunConfig, seed: RunSeed) -> Result<RunRecord, RunError> {
    run_record_with(env, config, seed, GreedyPairs::Off)
}

/// [`run_record`], with the learned policy's greedy scores over `greedy`'s pairs.
pub fn run_record_with(
    env: &Env,
    config: &RunConfig,
    seed: RunSeed,
    greedy: GreedyPairs,
) -> Result<RunRecord, RunError> {
    let mut record = None;
    run_records(vec![(env, config, seed)], greedy, |_, r| record = Some(r));
    record.expect("a batch reports every run")
}

/// Runs several agents interleaved on this thread ([`super::run_batch`]) and hands each one's record
/// to `done` with its index as soon as it is over, with its greedy scores over `greedy`'s pairs where
/// asked. `rgoal run`, sweeps and `reproduce` all come here.
pub(crate) fn run_records<'a>(
    jobs: Vec<(&'a Env, &'a RunConfig, RunSeed)>,
    greedy: GreedyPairs,
    mut done: impl FnMut(usize, Result<RunRecord, RunError>),
) {
    let jobs = jobs
        .into_iter()
        .map(|(env, config, seed)| {
            let eval = (greedy != GreedyPairs::Off).then(|| GreedyEval {
                env,
                params: config.agent_params(),
                pairs: greedy.pairs(env, seed.index),
                caps: GreedyCaps::for_env(env),
                end: None,
                main: None,
            });
            let recorder = Recorder {
                lengths: EpisodeLengths::default(),
                greedy: eval,
            };
            (env, config, seed, recorder)
        })
        .collect();
    run_batch(jobs, |i, r| {
        done(
            i,
            r.map(|(mut result, recorder)| {
                result.greedy = recorder.greedy.as_ref().and_then(|g| {
                    let end = g.end?;
                    Some(GreedyScores {
                        pairs: end.episodes,
                        end: end.episodes_per_step,
                        end_capped: end.capped,
                        main: g.main.map(|m| m.episodes_per_step),
                        main_capped: g.main.map(|m| m.capped),
                    })
                });
                RunRecord {
                    result,
                    lengths: recorder.lengths,
                }
            }),
        )
    });
}
