//! The parsers of the flags' values and their limits: each refuses a value out of range by its flag, with
//! the range in the message.

use rgoal::analysis::compare::Metric;
use rgoal::stats::MeanInterval;
use rgoal::sweep::Shard;

/// A layout count of `coverage --maps`: 2 to 1,000.
pub(super) fn layout_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (2..=1000).contains(&n) => Ok(n),
        _ => Err(format!("{text:?} is not a layout count from 2 to 1000")),
    }
}

/// The most seeds per sample of `coverage --sizes` (a sample is drawn from a pool twice its size).
pub(super) const MAX_SIZE: usize = 100_000;
/// The most samples per cell of `coverage --replications`.
pub(super) const MAX_REPLICATIONS: usize = 1_000_000;
/// The most steps of a greedy route (`route --max-route-steps`): the route's cells are kept for the
/// picture, 8 bytes a step.
pub(super) const MAX_ROUTE_STEPS: u64 = 10_000_000;

pub(super) fn seed_count(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n < 2 => Err("an interval needs at least 2 seeds".into()),
        Ok(n) => at_most(n, MAX_SIZE),
        Err(_) => Err(format!("expected a whole number, got {text:?}")),
    }
}

pub(super) fn replication_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_REPLICATIONS)
}

/// A bootstrap's resamples: at least 1 and at most a sweep's `bootstrap` limit.
pub(super) fn resample_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, rgoal::sweep::MAX_BOOTSTRAP as usize)
}

/// Agents of `throughput`: at least 1 and at most a sweep's run limit.
pub(super) fn agent_count(text: &str) -> Result<u64, String> {
    let n: u64 = at_least_one(text)?;
    if n > rgoal::sweep::MAX_RUNS {
        return Err(format!("must be at most {}, got {n}", rgoal::sweep::MAX_RUNS));
    }
    Ok(n)
}

pub(super) fn route_steps(text: &str) -> Result<u64, String> {
    let n: u64 = at_least_one(text)?;
    if n > MAX_ROUTE_STEPS {
        return Err(format!("must be at most {MAX_ROUTE_STEPS}, got {n}"));
    }
    Ok(n)
}

/// Reads a count that must be at least 1 (threads, agents, a batch), so that 0 is refused by its flag.
pub(super) fn at_least_one<T: std::str::FromStr + PartialEq + From<u8>>(text: &str) -> Result<T, String> {
    match text.trim().parse::<T>() {
        Ok(n) if n != T::from(0) => Ok(n),
        Ok(_) => Err("must be at least 1".into()),
        Err(_) => Err(format!("expected a whole number, got {text:?}")),
    }
}

/// The most worker threads accepted: far more than any machine's cores, far fewer than would exhaust it.
pub(super) const MAX_THREADS: usize = 1024;
/// The most agents interleaved on a thread.
pub(super) const MAX_BATCH: usize = 64;

/// `K/N`, read as a sweep's `shard` is.
pub(super) fn shard(text: &str) -> Result<Shard, String> {
    text.parse::<Shard>().map_err(|e| e.message)
}

pub(super) fn thread_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_THREADS)
}

pub(super) fn batch_size(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_BATCH)
}

pub(super) fn at_most(n: usize, max: usize) -> Result<usize, String> {
    if n > max {
        return Err(format!("must be at most {max}, got {n}"));
    }
    Ok(n)
}

pub(super) fn interval_method(text: &str) -> Result<MeanInterval, String> {
    MeanInterval::ALL.into_iter().find(|m| m.name() == text).ok_or_else(|| {
        let names: Vec<&str> = MeanInterval::ALL.iter().map(|m| m.name()).collect();
        format!("{text:?} is not an interval; the intervals are {}", names.join(", "))
    })
}

pub(super) fn metric(text: &str) -> Result<Metric, String> {
    text.parse()
}

pub(super) fn key_value(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((k, v)) if !k.is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("expected KEY=VALUE such as depth=4, got {text:?}")),
    }
}
