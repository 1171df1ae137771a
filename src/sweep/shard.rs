//! Which share of a sweep's runs an invocation owns, as a Slurm array task owns its share.

use std::fmt;
use std::str::FromStr;

use crate::base::ConfigError;
use crate::run::RunId;

/// The runs with `run_id % n == k`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K: this shard's number, below N.
    pub k: u64,
    /// N: how many shards.
    pub n: u64,
}

impl Shard {
    /// Every run: the one shard of one.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// Whether the run `run_id` is this shard's.
    pub fn owns(&self, run_id: RunId) -> bool {
        run_id.0 % self.n == self.k
    }
}

/// `K/N`, as a Slurm array task id K of an array of N tasks; the error names the key `shard`.
impl FromStr for Shard {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Shard, ConfigError> {
        let bad = |m: String| ConfigError::new("shard", m);
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("expected K/N such as 0/4, got {s:?}")))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad(format!("K in K/N must be a whole number, got {k:?}")))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad(format!("N in K/N must be a whole number, got {n:?}")))?;
        if n == 0 {
            return Err(bad("N in K/N must be at least 1".into()));
        }
        if k >= n {
            return Err(bad(format!(
                "K must be below N (K runs from 0 to {}), got {k}/{n}",
                n - 1
            )));
        }
        Ok(Shard { k, n })
    }
}

/// `K/N`, as it is parsed.
impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}
