//! The registry of `rgoal reproduce`'s experiments: their names, which are the stems of their configs in
//! `scripts/sweeps/` and of their outputs, in the order they run, and where their configs and map are.

use std::path::{Path, PathBuf};

use super::studies::studies;

/// The paper's experiments, by the stem of their config in `scripts/sweeps/` and of their outputs.
pub(crate) const PAPER_EXPERIMENTS: [&str; 3] = ["fig5", "fig6", "fig7"];

/// The comparisons of the variants (see [`crate::agent::variant`]), drawn beside the paper's.
pub(crate) const VARIANT_EXPERIMENTS: [&str; 3] = ["stackless", "think-no-pretrain", "beta-annealing"];

/// The comparison of every switch of the authors' code with the paper's agent (see [`super::variants`]).
pub(crate) const VARIANTS: &str = "variants";

/// The heat map of landmark use: its config in `scripts/sweeps/` and its outputs' stem.
pub(crate) const LANDMARK_USE: &str = "landmark-use";

/// Every learning-curve experiment `reproduce` runs, in order.
pub fn experiments() -> impl Iterator<Item = &'static str> {
    PAPER_EXPERIMENTS.into_iter().chain(VARIANT_EXPERIMENTS)
}

/// The map of the paper's experiments.
pub(crate) const PAPER_MAP: &str = "maps/paper-fig4.txt";

/// The config file of an experiment.
pub(crate) fn config_path(configs: &Path, name: &str, quick: bool) -> PathBuf {
    configs.join(if quick {
        format!("{name}-quick.toml")
    } else {
        format!("{name}.toml")
    })
}

/// Every experiment `reproduce --only` knows, in the order it runs them: the learning-curve experiments,
/// the landmark-use heat map, the variants, the studies and the baselines.
pub fn known_experiments() -> Vec<&'static str> {
    experiments()
        .chain([LANDMARK_USE, VARIANTS])
        .chain(studies().iter().map(|s| s.name.as_str()))
        .chain([super::baselines::BASELINES])
        .collect()
}
