//! The kernel's draws, kept in SIMD registers: [`sample8`], the draw over 8 live moves alone (the
//! commonest choice of all, its weights computed afresh), and over a landmark row's stored weights
//! ([`sample_weights`], [`expectation_weights`]), lane by lane the operations of the definitions in
//! [`super::weights`].

use super::lanes::{max8_scalar, scan8_scalar, weights8};
use super::weights::Chunk;
use super::{LANES, Lanes};

/// Softmax draw over 8 live lanes with uniform `u`: [`super::sample_with`] for a row of 8 finite
/// entries, bit for bit (the total is the scan's last lane, the same tree as `sum8`, and 0 + x = x).
/// This is the definition; [`sample8`] is the same in SIMD registers.
#[inline(always)]
pub fn sample8_scalar(q: Lanes, beta: f32, u: f32) -> usize {
    let max = max8_scalar(q);
    let w = weights8(q, LANES, max, beta);
    let p = scan8_scalar(w);
    let target = u * p[LANES - 1];
    let mut above = 0u32;
    let mut live = 0u32;
    for i in 0..LANES {
        above |= u32::from(w[i] > 0.0 && p[i] > target) << i;
        live |= u32::from(w[i] > 0.0) << i;
    }
    if above != 0 {
        above.trailing_zeros() as usize
    } else {
        31 - live.leading_zeros() as usize
    }
}

/// [`sample8_scalar`] kept in SIMD registers from the load to the choice.
#[inline(always)]
pub fn sample8(q: &Lanes, beta: f32, u: f32) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use super::sse2 as simd;
        use core::arch::x86_64::*;
        let (lo, hi) = simd::load(q);
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let max = simd::max8v(lo, hi);
            let max = _mm_shuffle_ps::<0>(max, max);
            let b = _mm_set1_ps(beta);
            let wl = simd::exp4(_mm_mul_ps(b, _mm_sub_ps(lo, max)));
            let wh = simd::exp4(_mm_mul_ps(b, _mm_sub_ps(hi, max)));
            let (pl, ph) = simd::scan8v(wl, wh);
            let total = _mm_shuffle_ps::<0b11_11_11_11>(ph, ph);
            let target = _mm_mul_ps(_mm_set1_ps(u), total);
            let zero = _mm_setzero_ps();
            let live_l = _mm_cmpgt_ps(wl, zero);
            let live_h = _mm_cmpgt_ps(wh, zero);
            let above_l = _mm_and_ps(live_l, _mm_cmpgt_ps(pl, target));
            let above_h = _mm_and_ps(live_h, _mm_cmpgt_ps(ph, target));
            let above = (_mm_movemask_ps(above_l) | (_mm_movemask_ps(above_h) << 4)) as u32;
            if above != 0 {
                return above.trailing_zeros() as usize;
            }
            let live = (_mm_movemask_ps(live_l) | (_mm_movemask_ps(live_h) << 4)) as u32;
            31 - live.leading_zeros() as usize
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        sample8_scalar(*q, beta, u)
    }
}

/// Chunk k of the row [moves | calls] (calls in whole chunks): what every width's expectation reads.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn split_chunk<'a>(moves: &'a Lanes, calls: &'a [f32], k: usize) -> &'a Lanes {
    if k == 0 {
        moves
    } else {
        calls[(k - 1) * LANES..k * LANES]
            .try_into()
            .expect("call rows are read in whole chunks")
    }
}

/// [`super::weights::sample`] in SIMD registers: the draw over a landmark row's stored weights, chunk by
/// chunk the same lane operations (tree sums for the total, then the doubling scan against `u` times it).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn sample_weights(w: &[Chunk], u: f32) -> usize {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    let mut total = 0.0f32;
    for c in w {
        let (lo, hi) = simd::load(&c.0);
        total += simd::sum8v(lo, hi);
    }
    // SAFETY: SSE2 is always available on x86_64 (also for the block in the loop below).
    let (zero, target) = unsafe { (_mm_setzero_ps(), _mm_set1_ps(u * total)) };
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for (k, c) in w.iter().enumerate() {
        let (wl, wh) = simd::load(&c.0);
        let (pl, ph) = simd::scan8v(wl, wh);
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let cv = _mm_set1_ps(carry);
            let live_l = _mm_cmpgt_ps(wl, zero);
            let live_h = _mm_cmpgt_ps(wh, zero);
            let above_l = _mm_and_ps(live_l, _mm_cmpgt_ps(_mm_add_ps(cv, pl), target));
            let above_h = _mm_and_ps(live_h, _mm_cmpgt_ps(_mm_add_ps(cv, ph), target));
            let above = (_mm_movemask_ps(above_l) | (_mm_movemask_ps(above_h) << 4)) as u32;
            if above != 0 {
                return k * LANES + above.trailing_zeros() as usize;
            }
            let live = (_mm_movemask_ps(live_l) | (_mm_movemask_ps(live_h) << 4)) as u32;
            if live != 0 {
                last_live = k * LANES + 31 - live.leading_zeros() as usize;
            }
            carry += _mm_cvtss_f32(_mm_shuffle_ps::<0b11_11_11_11>(ph, ph));
        }
    }
    last_live
}

/// [`super::weights::expectation`] in SIMD registers, over the row stored as its 8 moves and its calls
/// in whole chunks, with the row's stored weights `w` (one chunk more than `calls` has): (sum of w Q) /
/// (sum of w), chunk by chunk the same lane operations. Lanes past the row's end may hold any finite
/// values: their weight is 0, so they are left out as the reference leaves out its -inf padding.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn expectation_weights(w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    debug_assert_eq!(calls.len(), (w.len() - 1) * LANES);
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for (k, c) in w.iter().enumerate() {
        let (wl, wh) = simd::load(&c.0);
        let (ql, qh) = simd::load(split_chunk(moves, calls, k));
        total += simd::sum8v(wl, wh);
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            // w Q where w > 0, else 0: never 0 * -inf.
            let zero = _mm_setzero_ps();
            let xl = _mm_and_ps(_mm_cmpgt_ps(wl, zero), _mm_mul_ps(wl, ql));
            let xh = _mm_and_ps(_mm_cmpgt_ps(wh, zero), _mm_mul_ps(wh, qh));
            weighted += simd::sum8v(xl, xh);
        }
    }
    weighted / total
}

#[cfg(not(target_arch = "x86_64"))]
pub fn sample_weights(w: &[Chunk], u: f32) -> usize {
    super::weights::sample(w, u)
}

#[cfg(not(target_arch = "x86_64"))]
pub fn expectation_weights(w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
    super::weights::expectation(w, &[&moves[..], calls].concat())
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::base::rng::{seeded_stream, uniform_f32};
    use crate::policy::weights::{self, RowWeights};
    use crate::world::Landmark;
    use rand::RngExt;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn the_simd_draws_over_stored_weights_equal_their_definitions_bit_for_bit() {
        let mut rng = seeded_stream(7, 7, 7);
        for i in 0..3000 {
            // Rows of 8 moves and 2 to 50 calls with wide ranges and ties, as updated values leave them
            // (offsets above and below the row's maximum), under betas across 0-100.
            let l = 2 + i % 49;
            let value = |rng: &mut Xoshiro256PlusPlus| match rng.random_range(0..10) {
                0 => -50.0,
                1 => rng.random_range(-1e4f32..0.0),
                _ => rng.random_range(-60f32..0.0),
            };
            let mut row: Vec<f32> = (0..8 + l).map(|_| value(&mut rng)).collect();
            let beta = [0.0, 0.001, 0.5, 1.0, 3.0, 100.0][i % 6];
            let (m, g) = (Landmark(1), Landmark(0));
            let mut w = RowWeights::new(l, beta);
            w.rebuild(m, g, &row);
            for _ in 0..4 {
                let col = rng.random_range(0..8 + l);
                row[col] += rng.random_range(-30f32..30.0) / beta.max(1.0);
                if w.set(m, g, col, row[col]) == weights::Stored::RebuildRow {
                    w.rebuild(m, g, &row);
                }
            }
            let moves: Lanes = row[..8].try_into().unwrap();
            // The kernel's layout: the calls, then other finite values up to whole chunks.
            let mut calls = row[8..].to_vec();
            calls.resize(l.div_ceil(LANES) * LANES, -7.0);
            let (a, b) = (
                expectation_weights(w.row(m, g), &moves, &calls),
                weights::expectation(w.row(m, g), &row),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{row:?} {beta}");
            for _ in 0..8 {
                let u = uniform_f32(&mut rng);
                assert_eq!(
                    sample_weights(w.row(m, g), u),
                    weights::sample(w.row(m, g), u),
                    "{row:?} {beta} {u}"
                );
            }
        }
    }
}
