//! A run's number in its sweep, and the one formula that makes it.

use std::fmt;
use std::num::ParseIntError;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// The number of a run in its sweep: seed `seed` of grid point `point`, in a sweep of `seeds` seeds
/// per point, is run `point × seeds + seed`. Every file of a sweep directory names a run by it, rows
/// come in its order, and shard `K/N` owns the runs whose number is `K` modulo `N`. Make one with
/// [`RunId::of`] (or `SweepSpec::run_id`), not by hand, so that the formula stays in one place; the
/// field is public for the readers, which take the number a file wrote and check it against the grid.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RunId(pub u64);

impl RunId {
    /// Seed `seed` of grid point `point` in a sweep of `seeds` seeds per point.
    pub fn of(point: usize, seed: u64, seeds: u64) -> RunId {
        RunId(point as u64 * seeds + seed)
    }

    /// The grid point of this run in a sweep of `seeds` seeds per point.
    pub fn point(self, seeds: u64) -> usize {
        (self.0 / seeds) as usize
    }

    /// The seed index of this run (its [`RunSeed::index`](super::RunSeed::index)) in a sweep of
    /// `seeds` seeds per point.
    pub fn seed(self, seeds: u64) -> u64 {
        self.0 % seeds
    }

    /// This run's place in a list of a sweep's runs in order.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl FromStr for RunId {
    type Err = ParseIntError;

    fn from_str(s: &str) -> Result<RunId, ParseIntError> {
        s.parse().map(RunId)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_id_is_its_point_times_the_seeds_plus_its_seed_and_back() {
        let id = RunId::of(4, 2, 3);
        assert_eq!(id, RunId(14));
        assert_eq!((id.point(3), id.seed(3)), (4, 2));
        assert_eq!(id.to_string(), "14");
        assert_eq!("14".parse::<RunId>(), Ok(id));
        assert!("-1".parse::<RunId>().is_err());
    }

    #[test]
    fn a_run_id_is_written_to_json_as_its_bare_number() {
        assert_eq!(serde_json::to_string(&RunId(7)).unwrap(), "7");
        assert_eq!(serde_json::from_str::<RunId>("7").unwrap(), RunId(7));
    }
}
