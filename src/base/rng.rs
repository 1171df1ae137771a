//! Seeded random streams and the few conversions from random bits this project uses.
//!
//! The spec's determinism rule: a run's random stream is a pure function of (base seed, the run's
//! parameters, its seed index), whatever the thread count, scheduling order or shard split. The stream of
//! a run is a Xoshiro256PlusPlus whose 256-bit state is four SplitMix64 outputs of
//! `mix(base_seed, fingerprint(parameters), seed index)`. The conversions from bits to numbers are written
//! here rather than taken from `rand`'s distributions so that a result does not change when a dependency
//! changes its sampling algorithms.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// One step of SplitMix64 (Steele, Lea, Flood 2014), the generator recommended for seeding xoshiro.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream named by three numbers, a pure function of them. A run's is named by its base seed,
/// its parameters' fingerprint and its seed index; the other streams (a generated map's, a bootstrap's)
/// by numbers of their own.
pub fn seeded_stream(base: u64, name: u64, index: u64) -> Xoshiro256PlusPlus {
    let mut state = base;
    let mut mixed = splitmix64(&mut state) ^ name;
    mixed = splitmix64(&mut mixed) ^ index;
    let mut sm = splitmix64(&mut mixed);
    let mut seed = [0u8; 32];
    for chunk in seed.chunks_exact_mut(8) {
        chunk.copy_from_slice(&splitmix64(&mut sm).to_le_bytes());
    }
    Xoshiro256PlusPlus::from_seed(seed)
}

/// A uniform `f32` in [0, 1) with 24 random bits: every value is a multiple of 2^-24.
#[inline]
pub fn uniform_f32(rng: &mut Xoshiro256PlusPlus) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// A uniform integer in [0, n), n > 0, by Lemire's multiply-shift of one 32-bit draw. The bias is below
/// n / 2^32, far under anything a learning curve can show for the landmark counts used here.
#[inline]
pub fn uniform_below(rng: &mut Xoshiro256PlusPlus, n: u32) -> u32 {
    ((u64::from(rng.next_u32()) * u64::from(n)) >> 32) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_f32_is_in_unit_interval() {
        let mut rng = seeded_stream(1, 2, 3);
        for _ in 0..10_000 {
            let u = uniform_f32(&mut rng);
            assert!((0.0..1.0).contains(&u));
        }
    }

    #[test]
    fn uniform_below_covers_range() {
        let mut rng = seeded_stream(1, 2, 3);
        let mut seen = [0u32; 7];
        for _ in 0..7_000 {
            seen[uniform_below(&mut rng, 7) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c > 800 && c < 1200), "{seen:?}");
    }

    #[test]
    fn streams_differ_by_each_input() {
        let first = |b, f, i| seeded_stream(b, f, i).next_u64();
        let base = first(1, 2, 3);
        assert_eq!(base, first(1, 2, 3));
        assert_ne!(base, first(9, 2, 3));
        assert_ne!(base, first(1, 9, 3));
        assert_ne!(base, first(1, 2, 9));
    }
}
