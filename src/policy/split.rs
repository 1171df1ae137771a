//! The kernel's draws over a row stored in two parts, its 8 moves (one aligned block) and its call row
//! padded with -inf to whole chunks: the operations of [`super::sample_with`] and [`super::expectation`]
//! on the concatenated row, lane by lane, kept in SIMD registers. [`sample8`] is the draw over 8 live
//! moves alone, the commonest choice of all.

use super::lanes::{max8_lanes, scan8_lanes, weights8};
use super::{LANES, Lanes};

/// Softmax draw over 8 live lanes with uniform `u`: [`super::sample_with`] for a row of 8 finite
/// entries, bit for bit (the total is the scan's last lane, the same tree as `sum8`, and 0 + x = x).
/// This is the definition; [`sample8`] is the same in SIMD registers.
#[inline(always)]
pub fn sample8_lanes(q: Lanes, beta: f32, u: f32) -> usize {
    let max = max8_lanes(q);
    let w = weights8(q, LANES, max, beta);
    let p = scan8_lanes(w);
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

/// [`sample8_lanes`] kept in SIMD registers from the load to the choice.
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
        sample8_lanes(*q, beta, u)
    }
}

/// The most chunks a row may have for the split-row functions to work on the stack (8 moves and up to
/// 56 calls); larger rows use the reference's functions on a scratch copy.
pub(crate) const MAX_CHUNKS: usize = 8;

/// Chunk k of the row [moves | calls] for a call row padded to whole chunks with -inf.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn split_chunk(moves: &Lanes, calls: &[f32], k: usize) -> Lanes {
    if k == 0 {
        *moves
    } else {
        calls[(k - 1) * LANES..k * LANES]
            .try_into()
            .expect("call rows are whole chunks")
    }
}

/// The chunks of [moves | calls] in SIMD registers (lanes 0-3, lanes 4-7 of each), their number, and
/// the row's maximum, combined chunk by chunk as [`super::sample_with`] combines them.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn split_load(
    moves: &Lanes,
    calls: &[f32],
) -> (
    usize,
    [core::arch::x86_64::__m128; MAX_CHUNKS],
    [core::arch::x86_64::__m128; MAX_CHUNKS],
    f32,
) {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    let chunks = 1 + calls.len() / LANES;
    // SAFETY: SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut ql, mut qh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut max = f32::NEG_INFINITY;
    for k in 0..chunks {
        (ql[k], qh[k]) = simd::load(&split_chunk(moves, calls, k));
        // SAFETY: as above.
        let m = unsafe { _mm_cvtss_f32(simd::max8v(ql[k], qh[k])) };
        max = if m > max { m } else { max };
    }
    (chunks, ql, qh, max)
}

/// The inverse-CDF choice of [`super::sample_with`] over a row's chunk weights (lanes 0-3, lanes 4-7 of
/// each) with their total: the first live column whose running sum exceeds `u` times the total, else the
/// last live column. Shared by the SSE2 and AVX2 draws, which differ only in how they get the weights.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn select_split(wl: &[core::arch::x86_64::__m128], wh: &[core::arch::x86_64::__m128], total: f32, u: f32) -> usize {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let (zero, target) = unsafe { (_mm_setzero_ps(), _mm_set1_ps(u * total)) };
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for (k, (&wl, &wh)) in wl.iter().zip(wh).enumerate() {
        let (pl, ph) = simd::scan8v(wl, wh);
        unsafe {
            let c = _mm_set1_ps(carry);
            let live_l = _mm_cmpgt_ps(wl, zero);
            let live_h = _mm_cmpgt_ps(wh, zero);
            let above_l = _mm_and_ps(live_l, _mm_cmpgt_ps(_mm_add_ps(c, pl), target));
            let above_h = _mm_and_ps(live_h, _mm_cmpgt_ps(_mm_add_ps(c, ph), target));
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

/// Whether the split-row functions use AVX2: where the CPU has it, unless the environment variable
/// `RGOAL_SIMD=sse2` asks for the baseline (the determinism check runs both). The bits are the same.
#[cfg(target_arch = "x86_64")]
pub fn uses_avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| {
        std::is_x86_feature_detected!("avx2") && std::env::var("RGOAL_SIMD").map_or(true, |v| v != "sse2")
    })
}

/// [`super::sample_with`] over the row [moves | calls] (call row padded to whole chunks), in SIMD
/// registers: lane by lane the operations of [`super::sample_with`] on the concatenated row.
#[cfg(target_arch = "x86_64")]
pub fn sample_split(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    if uses_avx2() {
        // SAFETY: the CPU has AVX2.
        unsafe { sample_split_avx2(moves, calls, beta, u) }
    } else {
        sample_split_sse2(moves, calls, beta, u)
    }
}

/// [`super::expectation`] over the row [moves | calls] in SIMD registers: lane by lane its operations
/// on the concatenated row.
#[cfg(target_arch = "x86_64")]
pub fn expectation_split(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    if uses_avx2() {
        // SAFETY: the CPU has AVX2.
        unsafe { expectation_split_avx2(moves, calls, beta) }
    } else {
        expectation_split_sse2(moves, calls, beta)
    }
}

/// The chunks of [moves | calls] in AVX registers, their number and the row's maximum, as
/// [`split_load`] finds them.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn split_load_avx2(moves: &Lanes, calls: &[f32]) -> (usize, [core::arch::x86_64::__m256; MAX_CHUNKS], f32) {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    let chunks = 1 + calls.len() / LANES;
    let mut q = [_mm256_setzero_ps(); MAX_CHUNKS];
    let mut max = f32::NEG_INFINITY;
    debug_assert_eq!(calls.len() % LANES, 0);
    for (k, qk) in q.iter_mut().enumerate().take(chunks) {
        // Straight from the row (a copy first would be two half stores that one wide load cannot take
        // from the store buffer). SAFETY: chunk 0 is the 8 moves, chunk k > 0 the 8 calls at (k - 1) * 8,
        // in bounds because the call row is whole chunks.
        let from = if k == 0 {
            moves.as_ptr()
        } else {
            unsafe { calls.as_ptr().add((k - 1) * LANES) }
        };
        *qk = unsafe { _mm256_loadu_ps(from) };
        let m = _mm_cvtss_f32(simd::max8v(
            _mm256_castps256_ps128(*qk),
            _mm256_extractf128_ps::<1>(*qk),
        ));
        max = if m > max { m } else { max };
    }
    (chunks, q, max)
}

/// [`sample_split_sse2`] with the weights of each chunk computed in one AVX register: the same lane
/// operations, so the same draw.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn sample_split_avx2(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    use super::{avx2, sse2 as simd};
    use core::arch::x86_64::*;
    // SAFETY (the calls below): the CPU has AVX2, as this function's caller promised.
    let (chunks, q, max) = unsafe { split_load_avx2(moves, calls) };
    let zero = _mm_setzero_ps();
    let (mut wl, mut wh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut total = 0.0f32;
    for k in 0..chunks {
        let w = unsafe { avx2::weights8w(q[k], max, beta) };
        (wl[k], wh[k]) = (_mm256_castps256_ps128(w), _mm256_extractf128_ps::<1>(w));
        total += simd::sum8v(wl[k], wh[k]);
    }
    select_split(&wl[..chunks], &wh[..chunks], total, u)
}

/// [`expectation_split_sse2`] with weights and products in AVX registers: the same lane operations.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn expectation_split_avx2(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    use super::{avx2, sse2 as simd};
    use core::arch::x86_64::*;
    // SAFETY (the calls below): the CPU has AVX2, as this function's caller promised.
    let (chunks, q, max) = unsafe { split_load_avx2(moves, calls) };
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for &qk in &q[..chunks] {
        let w = unsafe { avx2::weights8w(qk, max, beta) };
        total += simd::sum8v(_mm256_castps256_ps128(w), _mm256_extractf128_ps::<1>(w));
        // w Q where w > 0, else 0: never 0 * -inf.
        let x = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OS>(w, _mm256_setzero_ps()),
            _mm256_mul_ps(w, qk),
        );
        weighted += simd::sum8v(_mm256_castps256_ps128(x), _mm256_extractf128_ps::<1>(x));
    }
    weighted / total
}

/// [`super::sample_with`] over the row [moves | calls] with SSE2 (every x86-64 CPU).
#[cfg(target_arch = "x86_64")]
pub fn sample_split_sse2(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    let (chunks, ql, qh, max) = split_load(moves, calls);
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut wl, mut wh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut total = 0.0f32;
    for k in 0..chunks {
        (wl[k], wh[k]) = simd::weights8v(ql[k], qh[k], max, beta);
        total += simd::sum8v(wl[k], wh[k]);
    }
    select_split(&wl[..chunks], &wh[..chunks], total, u)
}

/// [`super::expectation`] over the row [moves | calls] with SSE2 (every x86-64 CPU).
#[cfg(target_arch = "x86_64")]
pub fn expectation_split_sse2(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    use super::sse2 as simd;
    use core::arch::x86_64::*;
    let (chunks, ql, qh, max) = split_load(moves, calls);
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for k in 0..chunks {
        let (wl, wh) = simd::weights8v(ql[k], qh[k], max, beta);
        total += simd::sum8v(wl, wh);
        unsafe {
            // w Q where w > 0, else 0: never 0 * -inf.
            let xl = _mm_and_ps(_mm_cmpgt_ps(wl, zero), _mm_mul_ps(wl, ql[k]));
            let xh = _mm_and_ps(_mm_cmpgt_ps(wh, zero), _mm_mul_ps(wh, qh[k]));
            weighted += simd::sum8v(xl, xh);
        }
    }
    weighted / total
}

/// On other CPUs: the reference's own functions on the row [moves | calls]. The call row's -inf
/// padding only adds chunks of weight 0 (sums of +0), so the bits are the reference's.
#[cfg(not(target_arch = "x86_64"))]
pub fn sample_split(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    super::sample_with(&[&moves[..], calls].concat(), beta, u)
}

#[cfg(not(target_arch = "x86_64"))]
pub fn expectation_split(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    super::expectation(&[&moves[..], calls].concat(), beta)
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::base::rng::{run_rng, uniform_f32};
    use crate::policy;
    use rand::RngExt;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Random rows of 8 moves and 1 to 7 call chunks, with masked entries, wide ranges and ties.
    fn rows(n: usize) -> Vec<(Lanes, Vec<f32>, f32)> {
        let mut rng = run_rng(7, 7, 7);
        (0..n)
            .map(|i| {
                let chunks = 1 + i % 7;
                let value = |rng: &mut Xoshiro256PlusPlus| match rng.random_range(0..10) {
                    0 => f32::NEG_INFINITY,
                    1 => -50.0,
                    2 => rng.random_range(-1e4f32..0.0),
                    _ => rng.random_range(-60f32..0.0),
                };
                let moves: Lanes = std::array::from_fn(|_| value(&mut rng));
                let mut moves = moves;
                moves[0] = moves[0].max(-60.0); // a move is never masked
                let calls: Vec<f32> = (0..chunks * LANES).map(|_| value(&mut rng)).collect();
                let beta = [0.0, 0.001, 0.5, 1.0, 3.0, 100.0][i % 6];
                (moves, calls, beta)
            })
            .collect()
    }

    #[test]
    fn avx2_split_functions_equal_the_sse2_ones_bit_for_bit() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        let mut rng = run_rng(1, 2, 3);
        for (moves, calls, beta) in rows(3000) {
            let (a, b) = (
                expectation_split_sse2(&moves, &calls, beta),
                // SAFETY: checked above.
                unsafe { expectation_split_avx2(&moves, &calls, beta) },
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{moves:?} {calls:?} {beta}");
            for _ in 0..8 {
                let u = uniform_f32(&mut rng);
                let (a, b) = (sample_split_sse2(&moves, &calls, beta, u), unsafe {
                    sample_split_avx2(&moves, &calls, beta, u)
                });
                assert_eq!(a, b, "{moves:?} {calls:?} {beta} {u}");
            }
            // And both are the reference's functions on the concatenated row.
            let row = [&moves[..], &calls[..]].concat();
            assert_eq!(a.to_bits(), policy::expectation(&row, beta).to_bits());
        }
        // The exp itself on every kind of input, masks and NaN included.
        let inputs = [
            0.0f32,
            -0.0,
            1.0,
            -1e-30,
            -0.5,
            -1.0,
            -10.0,
            -80.0,
            -86.9,
            -87.5,
            -1e4,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        for chunk in inputs
            .chunks(4)
            .map(|c| std::array::from_fn::<f32, 8, _>(|i| c[i % c.len()]))
        {
            let lanes = policy::lanes::exp8_lanes(chunk);
            // SAFETY: checked above.
            let wide = unsafe {
                use core::arch::x86_64::*;
                let mut out = [0f32; 8];
                _mm256_storeu_ps(out.as_mut_ptr(), policy::avx2::exp8v(_mm256_loadu_ps(chunk.as_ptr())));
                out
            };
            assert_eq!(lanes.map(f32::to_bits), wide.map(f32::to_bits), "{chunk:?}");
        }
    }
}
