//! The training schedule on the paper's maze: pre-training, thought episodes, the phase change, the score.

use std::collections::HashSet;
use std::path::Path;

use rgoal::agent::Action;
use rgoal::agent::{EpisodeEnd, EpisodeOutcome, EpisodeStart, Mode, Observer, Transition};
use rgoal::run::{Phase, RunConfig, RunSeed, run_observed};
use rgoal::world::Env;
use rgoal::world::{Landmark, Maze};

fn paper() -> Env {
    Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap())
}

#[derive(Default)]
struct Episodes {
    ends: Vec<(EpisodeStart, EpisodeOutcome)>,
    current: Option<EpisodeStart>,
    pretrain_calls: u64,
}

impl Observer for Episodes {
    fn episode_start(&mut self, e: &EpisodeStart) {
        self.current = Some(*e);
    }
    fn episode_end(&mut self, e: &EpisodeStart, out: &EpisodeOutcome) {
        self.ends.push((*e, *out));
    }
    fn transition(&mut self, t: &Transition) {
        if self.current.unwrap().pretrain && matches!(t.a, Action::Call(_)) {
            self.pretrain_calls += 1;
        }
    }
}

fn observe(config: &RunConfig, seed: u64) -> (rgoal::run::RunResult, Episodes) {
    let env = paper();
    let mut obs = Episodes::default();
    let result = run_observed(&env, config, RunSeed { base: 1, index: seed }, &mut obs).unwrap();
    (result, obs)
}

/// The landmark an episode starts on (every episode does, unless starts are anywhere).
fn lm(start: rgoal::world::Cell) -> Landmark {
    static MAZE: std::sync::OnceLock<Env> = std::sync::OnceLock::new();
    MAZE.get_or_init(paper)
        .maze()
        .landmark_at(start)
        .expect("the episode starts on a landmark")
}

#[test]
fn pretraining_draws_only_near_pairs_without_calls_or_thought() {
    let config = RunConfig {
        steps: 60_000,
        bin: 10_000,
        depth: 100,
        think: 3,
        pretrain: 30,
        ..RunConfig::default()
    };
    let (result, obs) = observe(&config, 0);
    let near: HashSet<(Landmark, Landmark)> = paper().maze().near_pairs(8.0).into_iter().collect();
    let pre: Vec<_> = obs.ends.iter().filter(|(e, _)| e.pretrain).collect();
    assert!(pre.len() > 10, "only {} pre-training episodes", pre.len());
    let mut directions = HashSet::new();
    for (e, out) in &pre {
        assert_eq!(e.mode, Mode::Real, "a thought episode in pre-training");
        let pair = (lm(e.start).min(e.goal), lm(e.start).max(e.goal));
        assert!(
            near.contains(&pair),
            "pre-training drew {pair:?}, which is not a near pair"
        );
        assert_eq!(out.calls, 0);
        directions.insert(lm(e.start) < e.goal);
    }
    assert_eq!(directions.len(), 2, "both directions of the near pairs are drawn");
    assert_eq!(obs.pretrain_calls, 0);

    // The phase changes at the first episode boundary after 30,000 steps.
    let last_pre = pre.last().unwrap().0.step;
    let first_main = obs.ends.iter().find(|(e, _)| !e.pretrain).unwrap().0.step;
    assert!(last_pre < 30_000 && first_main >= 30_000);
    assert_eq!(result.main_start, Some(first_main));
    // Main phase: T = 3 thought episodes before every real one, with the same pair.
    let main: Vec<_> = obs.ends.iter().filter(|(e, _)| !e.pretrain).collect();
    for chunk in main.chunks(4).filter(|c| c.len() == 4) {
        assert!(chunk[..3].iter().all(|(e, _)| e.mode == Mode::Thought));
        assert_eq!(chunk[3].0.mode, Mode::Real);
        assert!(
            chunk
                .iter()
                .all(|(e, _)| (e.start, e.goal) == (chunk[3].0.start, chunk[3].0.goal))
        );
    }
    // Windows: the first three are pre-training (steps 1..30,000), the one where the main phase begins is main.
    let phases: Vec<Phase> = result.windows.iter().map(|w| w.phase).collect();
    assert_eq!(&phases[..3], &[Phase::Pretrain; 3]);
    assert!(phases[3..].iter().all(|&p| p == Phase::Main));
    assert_eq!(result.counters.pretrain_episodes, pre.len() as u64);
}

#[test]
fn main_phase_draws_all_pairs_and_a_start_on_the_goal_counts() {
    let config = RunConfig {
        steps: 200_000,
        bin: 10_000,
        depth: 4,
        ..RunConfig::default()
    };
    let (result, obs) = observe(&config, 3);
    let real: Vec<_> = obs.ends.iter().filter(|(e, _)| e.mode == Mode::Real).collect();
    let zero: Vec<_> = real.iter().filter(|(e, _)| lm(e.start) == e.goal).collect();
    assert!(!zero.is_empty(), "no start == goal draw in {} episodes", real.len());
    for (_, out) in &zero {
        assert_eq!((out.end, out.steps), (EpisodeEnd::Goal, 0));
    }
    // Every episode that did not run out of budget counts, the 0-step ones included.
    let counted = real.iter().filter(|(_, o)| o.end != EpisodeEnd::Budget).count() as u64;
    assert_eq!(result.counters.episodes, counted);
    assert_eq!(result.windows.iter().map(|w| w.episodes).sum::<u64>(), counted);
    // Pairs far apart are drawn too (not only near pairs).
    let near: HashSet<(Landmark, Landmark)> = paper().maze().near_pairs(8.0).into_iter().collect();
    assert!(
        real.iter()
            .any(|(e, _)| lm(e.start) != e.goal && !near.contains(&(lm(e.start).min(e.goal), lm(e.start).max(e.goal))))
    );
    assert!(result.windows.iter().all(|w| w.phase == Phase::Main));
    assert_eq!(result.counters.steps, 200_000);
}

#[test]
fn depth_zero_never_calls_and_a_partial_last_window_is_scored_on_its_length() {
    let config = RunConfig {
        steps: 25_000,
        bin: 10_000,
        depth: 0,
        ..RunConfig::default()
    };
    let (result, _) = observe(&config, 0);
    assert_eq!(result.counters.calls, 0);
    let lens: Vec<u64> = result.windows.iter().map(|w| w.len).collect();
    assert_eq!(lens, vec![10_000, 10_000, 5_000]);
    let steps: Vec<u64> = result.windows.iter().map(|w| w.step).collect();
    assert_eq!(steps, vec![10_000, 20_000, 25_000]);
    let last = result.windows[2];
    assert_eq!(last.episodes_per_step(), last.episodes as f64 / 5_000.0);
}

#[test]
fn a_step_cap_truncates_and_the_episode_still_counts() {
    let config = RunConfig {
        steps: 20_000,
        bin: 10_000,
        depth: 0,
        max_episode_steps: 50,
        ..RunConfig::default()
    };
    let (result, obs) = observe(&config, 0);
    let capped = obs.ends.iter().filter(|(_, o)| o.end == EpisodeEnd::StepCap).count() as u64;
    assert!(capped > 10);
    assert_eq!(result.counters.truncated_episodes, capped);
    assert!(obs.ends.iter().all(|(_, o)| o.steps <= 50));
    assert_eq!(
        result.windows.iter().map(|w| w.episodes).sum::<u64>(),
        result.counters.episodes
    );
}
