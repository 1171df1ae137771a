//! One run's exports: its score windows as CSV (`rgoal run --out`) and its summary as JSON or text.

use serde::Serialize;

use crate::run::{Counters, RunConfig, RunResult, RunSeed, Window};

/// The columns of a score window, in a run's window CSV and at the end of `runs.csv`.
pub(crate) const WINDOWS_HEADER: [&str; 4] = ["phase", "step", "episodes", "episodes_per_step"];

/// The values of the [`WINDOWS_HEADER`] columns of a window.
pub(crate) fn window_fields(w: &Window) -> [String; 4] {
    [
        w.phase.name().to_string(),
        w.step.to_string(),
        w.episodes.to_string(),
        w.episodes_per_step().to_string(),
    ]
}

/// A run's score windows as CSV: `phase,step,episodes,episodes_per_step`, one row per window.
pub fn windows_csv(result: &RunResult) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(WINDOWS_HEADER).expect("writing to memory cannot fail");
    for win in &result.windows {
        w.write_record(window_fields(win))
            .expect("writing to memory cannot fail");
    }
    w.into_inner().expect("writing to memory cannot fail")
}

/// What `rgoal run` reports about one run, as JSON (`--json`) or as a short human summary.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// The map's name.
    pub map: String,
    /// The base seed.
    pub base_seed: u64,
    /// The seed index.
    pub seed: u64,
    /// The run's parameters.
    pub config: RunConfig,
    /// The run's totals.
    #[serde(flatten)]
    pub counters: Counters,
    /// The real step count at which the main phase began, if it did.
    pub main_start: Option<u64>,
    /// The score of the last window.
    pub final_episodes_per_step: f64,
    /// The mean score of the last 10% of windows (at least one).
    pub final_mean_episodes_per_step: f64,
    /// The bytes of one agent's Q table.
    pub q_table_bytes: usize,
    /// The run's wall time.
    pub wall_seconds: f64,
    /// Real steps per second of wall time.
    pub steps_per_second: f64,
    /// Virtual transitions (calls, returns, thought) per second of wall time.
    pub virtual_transitions_per_second: f64,
    /// The learned policy's greedy scores, where asked (`--greedy`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub greedy: Option<crate::run::GreedyScores>,
}

impl RunSummary {
    /// The summary of `result`, a run of `config` with `seed` on the map named `map`.
    pub fn new(
        map: String,
        config: RunConfig,
        seed: RunSeed,
        result: &RunResult,
        q_table_bytes: usize,
        wall_seconds: f64,
    ) -> RunSummary {
        let n = result.windows.len();
        let tail = &result.windows[n - (n / 10).max(1)..];
        let final_mean = tail.iter().map(|w| w.episodes_per_step()).sum::<f64>() / tail.len() as f64;
        let per_second = |x: u64| {
            if wall_seconds > 0.0 {
                x as f64 / wall_seconds
            } else {
                0.0
            }
        };
        RunSummary {
            map,
            base_seed: seed.base,
            seed: seed.index,
            config,
            counters: result.counters,
            main_start: result.main_start,
            final_episodes_per_step: result.final_episodes_per_step(),
            final_mean_episodes_per_step: final_mean,
            q_table_bytes,
            wall_seconds,
            steps_per_second: per_second(result.counters.steps),
            virtual_transitions_per_second: per_second(result.counters.virtual_transitions),
            greedy: result.greedy,
        }
    }

    /// One JSON object on one line.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a summary always serialises")
    }

    /// A few lines for a person at a terminal.
    pub fn to_human(&self) -> String {
        let c = &self.config;
        let k = &self.counters;
        let mut s = String::new();
        s.push_str(&format!(
            "rgoal run: {} | S={} T={} P={} alpha={} beta={} Rc={} | seed {} (base {})\n",
            self.map, c.depth, c.think, c.pretrain, c.alpha, c.beta, c.call_cost, self.seed, self.base_seed
        ));
        if let Some(variant) = c.describe_variant() {
            s.push_str(&format!("  variant: {variant}\n"));
        }
        s.push_str(&format!(
            "  {} real steps, {} episodes ({} in pre-training), {} thought episodes, {} calls\n",
            k.steps, k.episodes, k.pretrain_episodes, k.thought_episodes, k.calls
        ));
        s.push_str(&format!(
            "  score: last window {:.6} episodes/step, mean of last {} windows {:.6}\n",
            self.final_episodes_per_step,
            (c.n_windows() / 10).max(1),
            self.final_mean_episodes_per_step
        ));
        if let Some(g) = &self.greedy {
            let main = match (g.main, g.main_capped) {
                (Some(m), Some(c)) => format!("; {m:.6} when the main phase began ({c} capped)"),
                _ => String::new(),
            };
            s.push_str(&format!(
                "  greedy: {:.6} episodes/step over {} pairs, no exploration ({} capped){main}\n",
                g.end, g.pairs, g.end_capped
            ));
        }
        let truncated = k.truncated_episodes + k.virtual_capped_episodes + k.truncated_thought_episodes;
        if truncated > 0 {
            s.push_str(&format!(
                "  truncated: {} episodes hit the step cap, {} the virtual-transition cap, {} thought episodes\n",
                k.truncated_episodes, k.virtual_capped_episodes, k.truncated_thought_episodes
            ));
        }
        s.push_str(&format!(
            "  {:.3} s, {:.2} M steps/s, {:.2} M virtual transitions/s, Q table and weights {:.1} KiB\n",
            self.wall_seconds,
            self.steps_per_second / 1e6,
            self.virtual_transitions_per_second / 1e6,
            self.q_table_bytes as f64 / 1024.0
        ));
        s
    }
}
