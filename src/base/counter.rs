//! A counter-based random stream: its n-th number is a pure function of (key, n), so a table can be filled
//! in any order (all at once with SIMD, or a row at a time) and hold the same numbers.
//!
//! It exists for the initial noise of the Q table, tens of thousands of numbers per agent: drawn one after
//! another from the run's Xoshiro stream they cost as much as several thousand steps of the agent, and a
//! short run of a large sweep was mostly its set-up. One 64-bit key is drawn from the run's stream instead,
//! and entry n of the table gets the 24 high bits of `lowbias32(n ^ k)`, Chris Wellons' 32-bit integer
//! hash (a bijection of 32-bit integers with low avalanche bias, from his "hash prospector"), where `k` is
//! the key's low half xor a hash of its high half and of n's high 32 bits. Distinct entries below 2^32
//! get distinct numbers. The noise is 0.01 wide and only breaks the ties of equal initial values; a
//! bijective hash with good avalanche is more than that needs, and it runs 8 lanes at a time.

use rand_core::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The key of a counter-based stream (see the module's doc).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct CounterStream {
    key: u64,
}

impl CounterStream {
    /// The stream of `key`.
    pub fn new(key: u64) -> CounterStream {
        CounterStream { key }
    }

    /// A stream whose key is the next 64 bits of `rng`: one draw, however many numbers are then used.
    pub fn draw(rng: &mut Xoshiro256PlusPlus) -> CounterStream {
        CounterStream::new(rng.next_u64())
    }

    /// The uniform number in [0, 1) at position `n`: a multiple of 2^-24, like
    /// [`crate::base::rng::uniform_f32`].
    #[inline]
    pub fn uniform(self, n: u64) -> f32 {
        to_unit(lowbias32(n as u32 ^ self.lane_key(n >> 32)))
    }

    /// Writes `value - width * self.uniform(first + i)` into `out[i]` for every i: the same numbers as the
    /// scalar [`CounterStream::uniform`], 8 or 16 at a time (with AVX2 or AVX-512 where the processor has it; integer
    /// arithmetic and one rounded multiply and subtract either way, so the bits do not depend on it).
    pub fn fill_below(self, first: u64, value: f32, width: f32, out: &mut [f32]) {
        let mut n = first;
        let mut rest = out;
        while !rest.is_empty() {
            // A piece never crosses a multiple of 2^32, where the lane key changes.
            let to_boundary = (1u64 << 32) - (n & 0xFFFF_FFFF);
            let len = (rest.len() as u64).min(to_boundary) as usize;
            let (piece, tail) = rest.split_at_mut(len);
            fill_piece(self.lane_key(n >> 32), n as u32, value, width, piece);
            n = n.wrapping_add(len as u64);
            rest = tail;
        }
    }

    /// The key xored into the low 32 bits of positions whose high 32 bits are `high`.
    #[inline]
    fn lane_key(self, high: u64) -> u32 {
        self.key as u32 ^ lowbias32(((self.key >> 32) as u32) ^ lowbias32(high as u32 ^ (high >> 32) as u32))
    }
}

/// Chris Wellons' `lowbias32` (hash prospector, 2020): xor-shift-multiply twice.
#[inline(always)]
fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The 24 high bits of a hash as a number in [0, 1). Through `i32`, which holds them exactly, because
/// that conversion is one SIMD instruction and the unsigned one is not.
#[inline(always)]
fn to_unit(h: u32) -> f32 {
    (h >> 8) as i32 as f32 * (1.0 / 16_777_216.0)
}

/// `out[i] = value - width * unit(lowbias32((low + i) ^ key))`, for a piece that does not wrap `low`.
fn fill_piece(key: u32, low: u32, value: f32, width: f32, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F (checked just above), the only feature `fill_avx512` is
            // compiled for.
            return unsafe { fill_avx512(key, low, value, width, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above), the only feature `fill_avx2` is compiled
            // for.
            return unsafe { fill_avx2(key, low, value, width, out) };
        }
    }
    fill_scalar(key, low, value, width, out);
}

/// [`fill_scalar`] compiled for AVX-512F: 16 lanes per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn fill_avx512(key: u32, low: u32, value: f32, width: f32, out: &mut [f32]) {
    fill_scalar(key, low, value, width, out);
}

/// [`fill_scalar`] compiled for AVX2: 8 lanes of 32-bit multiplies per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fill_avx2(key: u32, low: u32, value: f32, width: f32, out: &mut [f32]) {
    fill_scalar(key, low, value, width, out);
}

/// The portable loop, written so that the compiler vectorises it.
#[inline(always)]
fn fill_scalar(key: u32, low: u32, value: f32, width: f32, out: &mut [f32]) {
    for (i, v) in out.iter_mut().enumerate() {
        *v = value - width * to_unit(lowbias32(low.wrapping_add(i as u32) ^ key));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bulk_fill_equals_the_scalar_numbers_at_any_offset() {
        let s = CounterStream::new(0x0123_4567_89ab_cdef);
        for (first, len) in [
            (0u64, 1usize),
            (3, 77),
            (1000, 8),
            ((1 << 32) - 5, 13),
            (u64::MAX - 20, 21),
        ] {
            let mut out = vec![0.0f32; len];
            s.fill_below(first, -50.0, 0.01, &mut out);
            for (i, v) in out.iter().enumerate() {
                let u = s.uniform(first + i as u64);
                assert_eq!(v.to_bits(), (-50.0f32 - 0.01 * u).to_bits(), "{first} + {i}");
            }
        }
    }

    #[test]
    fn the_portable_loop_equals_the_simd_ones() {
        let mut a = vec![0.0f32; 1003];
        let mut b = a.clone();
        fill_scalar(0xdead_beef, 17, -50.0, 0.01, &mut a);
        fill_piece(0xdead_beef, 17, -50.0, 0.01, &mut b);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        #[cfg(target_arch = "x86_64")]
        for (feature, present, fill) in [
            (
                "avx2",
                std::arch::is_x86_feature_detected!("avx2"),
                fill_avx2 as unsafe fn(u32, u32, f32, f32, &mut [f32]),
            ),
            ("avx512f", std::arch::is_x86_feature_detected!("avx512f"), fill_avx512),
        ] {
            if !present {
                continue;
            }
            let mut c = vec![0.0f32; 1003];
            // SAFETY: the processor has the feature (checked just above).
            unsafe { fill(0xdead_beef, 17, -50.0, 0.01, &mut c) };
            assert!(a.iter().zip(&c).all(|(x, y)| x.to_bits() == y.to_bits()), "{feature}");
        }
    }

    #[test]
    fn numbers_are_uniform_and_differ_by_key_and_position() {
        let s = CounterStream::new(7);
        let n = 100_000;
        let mut bins = [0u32; 10];
        for i in 0..n {
            let u = s.uniform(i);
            assert!((0.0..1.0).contains(&u));
            bins[(u * 10.0) as usize] += 1;
        }
        // Each bin holds 10,000 +- 3 sigma (sigma = 95).
        assert!(bins.iter().all(|&c| (9_700..10_300).contains(&c)), "{bins:?}");
        assert_ne!(s.uniform(5), CounterStream::new(8).uniform(5));
        assert_ne!(s.uniform(5), s.uniform(5 + (1 << 32)));
    }

    #[test]
    fn neighbouring_positions_are_uncorrelated() {
        let s = CounterStream::new(0x9e37_79b9_7f4a_7c15);
        let n = 100_000u64;
        let xs: Vec<f64> = (0..n).map(|i| f64::from(s.uniform(i)) - 0.5).collect();
        let lag1: f64 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n as f64 / 12.0);
        // The lag-1 correlation of independent uniforms is 0 +- 3 / sqrt(n) = 0.0095.
        assert!(lag1.abs() < 0.0095, "{lag1}");
    }

    proptest::proptest! {
        /// Every SIMD version the processor has writes the portable loop's bits, for any key, start,
        /// length, value and width.
        #[test]
        fn every_simd_fill_equals_the_portable_loop(
            key: u32,
            low: u32,
            len in 0usize..300,
            value in -1e6f32..1e6,
            width in 0f32..100.0,
        ) {
            let len = len.min((u32::MAX - low) as usize + 1);
            let mut want = vec![0.0f32; len];
            fill_scalar(key, low, value, width, &mut want);
            let mut got = vec![0.0f32; len];
            fill_piece(key, low, value, width, &mut got);
            proptest::prop_assert!(want.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}
