//! What a run gives: its score windows, its totals, and when its main phase began.

use serde::{Deserialize, Serialize};

use super::params::RunConfig;

/// The training phase.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    Pretrain,
    Main,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Pretrain => "pretrain",
            Phase::Main => "main",
        }
    }
}

/// One score window.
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
    pub fn episodes_per_step(&self) -> f64 {
        self.episodes as f64 / self.len as f64
    }
}

/// Totals over a run. Truncations are counted, never silent.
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
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub windows: Vec<Window>,
    pub counters: Counters,
    /// The real step count at which the main phase began, if it did.
    pub main_start: Option<u64>,
}

impl RunResult {
    /// The score of the last window.
    pub fn final_episodes_per_step(&self) -> f64 {
        self.windows.last().map_or(0.0, Window::episodes_per_step)
    }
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
