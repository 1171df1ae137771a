//! Which random stream a run uses. The stream itself is a pure function of (base seed, the run's
//! fingerprint, its seed index): see [`crate::base::rng::seeded_stream`].

use serde::{Deserialize, Serialize};

/// The base seed of `rgoal run` and `rgoal sweep` when none is given.
pub const DEFAULT_BASE_SEED: u64 = 2019;

/// Which seed of which base a run uses: run `index` of the sweep or command with base seed `base`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunSeed {
    /// The base seed, shared by a sweep's runs.
    pub base: u64,
    /// The seed index: run K of a grid point.
    pub index: u64,
}
