//! What a run gives: its score windows, its totals, and when its main phase began.

use serde::{Deserialize, Serialize};

use super::params::RunConfig;

/// The training phase.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Pre-training: episodes without calls, between near landmarks.
    Pretrain,
    /// The main phase.
    Main,
}

impl Phase {
    /// Its name in `runs.csv`'s `phase` column.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Pretrain => "pretrain",
            Phase::Main => "main",
        }
    }
}

crate::base::display_by_name!(Phase);

/// One score window.
#[non_exhaustive]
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
    /// The window's score: episodes completed per real step.
    pub fn episodes_per_step(&self) -> f64 {
        self.episodes as f64 / self.len as f64
    }
}

/// Totals over a run. Truncations are counted, never silent.
#[non_exhaustive]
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
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The score windows, in order.
    pub windows: Vec<Window>,
    /// The run's totals.
    pub counters: Counters,
    /// The real step count at which the main phase began, if it did.
    pub main_start: Option<u64>,
    /// The greedy policy's scores, where the run was asked for them (see [`crate::agent::greedy`]).
    pub greedy: Option<GreedyScores>,
}

/// The learned policy's greedy scores (no exploration, no learning): at the run's end, and when its main
/// phase began after pre-training.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GreedyScores {
    /// The (start, goal) pairs each score is over.
    pub pairs: u64,
    /// Episodes per real step at the run's end.
    pub end: f64,
    /// Of its episodes, those a cap ended before the goal.
    pub end_capped: u64,
    /// Episodes per real step when the main phase began, after pre-training (none without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub main: Option<f64>,
    /// Of those episodes, those a cap ended before the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub main_capped: Option<u64>,
}

impl RunResult {
    /// The score of the last window.
    pub fn final_episodes_per_step(&self) -> f64 {
        self.windows.last().map_or(0.0, Window::episodes_per_step)
    }

    /// The run's scalar metrics, given the best score possible on its map (main phase). Every rate is
    /// episodes over steps of whole windows, a single division of integer counts.
    pub fn metrics(&self, best_possible: Option<f64>) -> RunMetrics {
        let main: Vec<&Window> = self.windows.iter().filter(|w| w.phase == Phase::Main).collect();
        let rate = |ws: &[&Window]| {
            let (episodes, steps) = ws.iter().fold((0u64, 0u64), |(e, s), w| (e + w.episodes, s + w.len));
            if steps == 0 {
                0.0
            } else {
                episodes as f64 / steps as f64
            }
        };
        let tail = (main.len() / 10).max(1).min(main.len());
        let final_ = rate(&main[main.len() - tail..]);
        let steps_to_half =
            best_possible.and_then(|b| main.iter().find(|w| w.episodes_per_step() >= b / 2.0).map(|w| w.step));
        let main_start = self.main_start;
        RunMetrics {
            final_,
            auc: rate(&main),
            steps_to_half,
            best_possible,
            normalized_final: best_possible.filter(|b| *b > 0.0).map(|b| final_ / b),
            steps_to_half_main: steps_to_half.zip(main_start).map(|(s, m)| s - m),
            main_steps: main_start.map(|m| self.windows.last().map_or(m, |w| w.step) - m),
            greedy: self.greedy.map(|g| g.end),
            greedy_main: self.greedy.and_then(|g| g.main),
            window_mean: None,
        }
    }
}

/// A run's scalar metrics (`metrics.csv`), over its main-phase windows.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunMetrics {
    /// Episodes per step over the last 10% of the main-phase windows (at least one).
    #[serde(rename = "final")]
    pub final_: f64,
    /// Episodes per step over every main-phase window: the area under the curve over its length.
    pub auc: f64,
    /// The end step of the first main-phase window that reaches half the best possible score, if any.
    pub steps_to_half: Option<u64>,
    /// The best score possible on the run's map in the main phase (optimal routes), if known.
    pub best_possible: Option<f64>,
    /// `final` over `best_possible`.
    pub normalized_final: Option<f64>,
    /// `steps_to_half` on the main phase's clock: real steps from the first step of the main phase (the
    /// end of pre-training) to the end of that window. With no pre-training, `steps_to_half`.
    pub steps_to_half_main: Option<u64>,
    /// The main phase's length in real steps (`None` in a file of an older rgoal, which lacks it).
    pub main_steps: Option<u64>,
    /// The learned policy's greedy score at the run's end: episodes per real step with no exploration
    /// and no learning (`None` where the sweep did not ask for it, `greedy = 0`).
    pub greedy: Option<f64>,
    /// The same when the main phase began, after pre-training (`None` without pre-training).
    pub greedy_main: Option<f64>,
    /// The mean score over a span of the main phase (`--metric mean:A-B`), computed from `runs.csv` by
    /// the analysis that asks for it; never written.
    #[serde(skip)]
    pub window_mean: Option<f64>,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of 5 windows of 100 steps, the first 2 in pre-training and the last one shortened to 50.
    #[test]
    fn metrics_by_hand() {
        let config = RunConfig {
            steps: 450,
            bin: 100,
            ..RunConfig::default()
        };
        let result = RunResult {
            greedy: None,
            windows: windows_from(&config, &[9, 3, 2, 5, 4], Some(150)),
            counters: Counters::default(),
            main_start: Some(150),
        };
        // Main-phase windows: those ending at 200 (it holds step 150; 3 episodes), 300 (2), 400 (5), and
        // 450 (the last, 50 steps; 4).
        let main: Vec<(u64, u64, u64)> = result
            .windows
            .iter()
            .filter(|w| w.phase == Phase::Main)
            .map(|w| (w.step, w.len, w.episodes))
            .collect();
        assert_eq!(main, vec![(200, 100, 3), (300, 100, 2), (400, 100, 5), (450, 50, 4)]);
        let m = result.metrics(Some(0.09));
        // final: the last 10% of 4 windows is 1 window: 4 / 50.
        assert_eq!(m.final_, 0.08);
        // auc: (3 + 2 + 5 + 4) / (100 + 100 + 100 + 50).
        assert_eq!(m.auc, 14.0 / 350.0);
        // Half of 0.09 is 0.045: the window ending at 400 (0.05) is the first to reach it.
        assert_eq!(m.steps_to_half, Some(400));
        assert_eq!(m.normalized_final, Some(0.08 / 0.09));
        // On the main phase's clock, from step 150: 250 steps to half, a main phase of 300 steps.
        assert_eq!((m.steps_to_half_main, m.main_steps), (Some(250), Some(300)));
        // Without a best score, nothing relative to it.
        let m = result.metrics(None);
        assert_eq!(
            (m.steps_to_half, m.best_possible, m.normalized_final),
            (None, None, None)
        );
        // A best score never reached at half: no step.
        assert_eq!(result.metrics(Some(1.0)).steps_to_half, None);
    }
}
