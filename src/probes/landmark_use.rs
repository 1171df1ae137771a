//! Which subroutines an agent comes to share: how often each landmark is called per window of real
//! steps, averaged over seeds. Calls of real episodes are counted (thought episodes rehearse, they do
//! not act), at the real step at which they are made.

use rayon::prelude::*;

use crate::agent::{Action, EpisodeStart, Mode, Observer, Transition};
use crate::analysis::StudyError;
use crate::figures::figure::point_label;
use crate::plot::{LandmarkUseFigure, LandmarkUsePanel, render_heatmap};
use crate::run::{RunConfig, RunError, RunSeed, run_observed};
use crate::sweep::SweepSpec;
use crate::world::Env;

/// Counts one run's calls per (window, landmark).
#[derive(Clone, Debug)]
pub(crate) struct CallCounts {
    bin: u64,
    n_landmarks: usize,
    /// Real steps taken before the transition being seen.
    step: u64,
    /// `counts[window * n_landmarks + m]`: calls of landmark m made in the window.
    pub counts: Vec<u64>,
}

impl CallCounts {
    pub(crate) fn new(config: &RunConfig, n_landmarks: usize) -> CallCounts {
        CallCounts {
            bin: config.bin,
            n_landmarks,
            step: 0,
            counts: vec![0; config.n_windows() * n_landmarks],
        }
    }
}

impl Observer for CallCounts {
    fn episode_start(&mut self, e: &EpisodeStart) {
        self.step = e.step;
    }

    fn transition(&mut self, t: &Transition) {
        if t.mode != Mode::Real {
            return;
        }
        match t.a {
            Action::Move(_) => self.step += 1,
            Action::Call(m) => {
                let windows = self.counts.len() / self.n_landmarks;
                let w = ((self.step / self.bin) as usize).min(windows - 1);
                self.counts[w * self.n_landmarks + m.index()] += 1;
            }
            Action::Ret => {}
        }
    }
}

/// Calls per window and landmark, the mean over seeds, of one setting.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LandmarkUse {
    pub config: RunConfig,
    pub seeds: u64,
    pub n_landmarks: usize,
    /// `mean[window * n_landmarks + m]`.
    pub mean: Vec<f64>,
}

impl LandmarkUse {
    pub(crate) fn n_windows(&self) -> usize {
        self.mean.len() / self.n_landmarks
    }

    /// The mean calls of landmark `m` in window `w`.
    pub(crate) fn at(&self, w: usize, m: usize) -> f64 {
        self.mean[w * self.n_landmarks + m]
    }

    /// Each landmark's share of all calls over the run, in percent.
    pub(crate) fn shares(&self) -> Vec<f64> {
        let total: f64 = self.mean.iter().sum();
        (0..self.n_landmarks)
            .map(|m| {
                let calls: f64 = (0..self.n_windows()).map(|w| self.at(w, m)).sum();
                100.0 * calls / total.max(1e-12)
            })
            .collect()
    }
}

/// Runs `seeds` seeds of `config` (seed indices 0..seeds under `base_seed`, the streams of a sweep's
/// runs) in parallel on the current rayon pool and averages their call counts.
pub(crate) fn landmark_use(env: &Env, config: &RunConfig, seeds: u64, base_seed: u64) -> Result<LandmarkUse, RunError> {
    let l = env.n_landmarks();
    let runs: Vec<CallCounts> = (0..seeds)
        .into_par_iter()
        .map(|index| {
            let mut counts = CallCounts::new(config, l);
            run_observed(env, config, RunSeed { base: base_seed, index }, &mut counts)?;
            Ok(counts)
        })
        .collect::<Result<_, RunError>>()?;
    let mut mean = vec![0.0; config.n_windows() * l];
    for run in &runs {
        for (m, &c) in mean.iter_mut().zip(&run.counts) {
            *m += c as f64 / seeds as f64;
        }
    }
    Ok(LandmarkUse {
        config: config.clone(),
        seeds,
        n_landmarks: l,
        mean,
    })
}

/// The CSV of several settings' landmark use: `depth,step,landmark,mean_calls`, one row per setting,
/// window and landmark (`step` is the window's last real step).
pub(crate) fn landmark_use_csv(uses: &[LandmarkUse]) -> Vec<u8> {
    let mut out = String::from("depth,step,landmark,mean_calls\n");
    for u in uses {
        for w in 0..u.n_windows() {
            let step = ((w as u64 + 1) * u.config.bin).min(u.config.steps);
            for m in 0..u.n_landmarks {
                out.push_str(&format!("{},{step},{m},{}\n", u.config.depth, u.at(w, m)));
            }
        }
    }
    out.into_bytes()
}

/// The landmark-use heat map of a config's grid points (one panel each, on its first map): the CSV of
/// the mean calls and the PNG.
pub(crate) fn landmark_use_figure(spec: &SweepSpec, threads: Option<usize>) -> Result<(Vec<u8>, Vec<u8>), StudyError> {
    let env = Env::new(spec.map_sources[0].load()?);
    let pool = crate::base::pool::thread_pool(threads)?;
    let uses = pool.install(|| {
        spec.points()
            .map(|p| landmark_use(&env, &p.config, spec.seeds, spec.base_seed))
            .collect::<Result<Vec<_>, _>>()
    });
    let uses = uses.map_err(|e| match e {
        RunError::Interrupted { .. } => {
            StudyError::Interrupted("the landmark-use runs are not kept; run the same command again".into())
        }
        other => StudyError::from(other),
    })?;
    let panels = uses
        .iter()
        .zip(spec.points())
        .map(|(u, point)| {
            let shares = u.shares();
            let mut top: Vec<usize> = (0..u.n_landmarks).collect();
            top.sort_by(|&a, &b| shares[b].total_cmp(&shares[a]));
            let most: Vec<String> = top
                .iter()
                .take(3)
                .map(|&m| format!("{m} ({:.0}%)", shares[m]))
                .collect();
            LandmarkUsePanel {
                label: format!(
                    "{}: {:.0} calls per run; most called landmarks {}",
                    point_label(spec, &point),
                    u.mean.iter().sum::<f64>(),
                    most.join(", ")
                ),
                rows: u.n_landmarks,
                bin: u.config.bin,
                values: u.mean.clone(),
            }
        })
        .collect();
    let title = spec
        .plot
        .as_ref()
        .and_then(|p| p.title.clone())
        .unwrap_or("Landmark use".into());
    let fig = LandmarkUseFigure {
        title: format!("{title} ({} seeds)", spec.seeds),
        row_label: "landmark called".into(),
        value_label: "calls per window (mean over seeds)".into(),
        panels,
        width: 1600,
        height: 1100,
    };
    Ok((landmark_use_csv(&uses), render_heatmap(&fig)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_the_calls_a_run_makes() {
        let env = Env::new(crate::world::Maze::load(std::path::Path::new("maps/paper-fig4.txt")).unwrap());
        let config = RunConfig {
            steps: 50_000,
            bin: 10_000,
            depth: 4,
            think: 1,
            ..RunConfig::default()
        };
        let mut counts = CallCounts::new(&config, env.n_landmarks());
        let result = run_observed(&env, &config, RunSeed { base: 1, index: 0 }, &mut counts).unwrap();
        let counted: u64 = counts.counts.iter().sum();
        // Every call of a real episode is counted once; the run's total also holds thought episodes'.
        assert!(
            counted > 0 && counted < result.counters.calls,
            "{counted} of {}",
            result.counters.calls
        );
        let u = landmark_use(&env, &config, 1, 1).unwrap();
        assert_eq!(u.mean.iter().sum::<f64>(), counted as f64);
        assert!((u.shares().iter().sum::<f64>() - 100.0).abs() < 1e-9);
        let csv = String::from_utf8(landmark_use_csv(&[u])).unwrap();
        assert_eq!(csv.lines().count(), 1 + 5 * 20);
        assert!(csv.lines().nth(1).unwrap().starts_with("4,10000,0,"));
    }

    #[test]
    fn depth_zero_calls_nothing() {
        let env = Env::new(crate::world::Maze::load(std::path::Path::new("maps/four-rooms.txt")).unwrap());
        let config = RunConfig {
            steps: 20_000,
            bin: 5_000,
            depth: 0,
            ..RunConfig::default()
        };
        let u = landmark_use(&env, &config, 2, 1).unwrap();
        assert!(u.mean.iter().all(|&c| c == 0.0));
    }
}
