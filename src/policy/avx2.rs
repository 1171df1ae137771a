//! AVX2 versions of the lane functions and of the kernel's draws: a chunk of 8 lanes in one register
//! where SSE2 takes two. Each does exactly the operations of its definition in [`super::lanes`], lane by
//! lane, and adds in the same order (the tree sum's pairs, the doubling scan's steps, chunk after chunk),
//! so it gives the same bits as the SSE2 code and the lane loops; no fused multiply-add is used.
//!
//! Every function here is compiled for AVX2 and may be called only where the processor has it: through
//! an [`super::isa::Avx2`] token, which exists only once the processor was checked.
#![cfg(target_arch = "x86_64")]

use core::arch::x86_64::*;

use super::exp::{C1, C2, C3, C4, C5, EXP_CEIL, EXP_FLOOR};
use super::simd_draws::split_chunk;
use super::weights::Chunk;
use super::{LANES, Lanes};

const ROUND: f32 = 12_582_912.0;

#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn load(x: &Lanes) -> __m256 {
    // SAFETY: the load reads the 8 floats of `x`, in bounds (unaligned loads allow any address).
    unsafe { _mm256_loadu_ps(x.as_ptr()) }
}

// The tests read registers back through it.
#[cfg(test)]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn store(x: __m256) -> Lanes {
    let mut out = [0.0; LANES];
    // SAFETY: the store writes the 8 floats of `out`, in bounds.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), x) };
    out
}

/// [`super::exp::exp`] on 8 lanes: the SSE2 version's operations, 8 lanes at a time.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn exp8v(x: __m256) -> __m256 {
    // minps(a, b) is `if a < b { a } else { b }`: the ceiling where x is above it, x itself where x is
    // NaN, as the definition.
    let x = _mm256_min_ps(_mm256_set1_ps(EXP_CEIL), x);
    let y = _mm256_mul_ps(x, _mm256_set1_ps(std::f32::consts::LOG2_E));
    let t = _mm256_add_ps(y, _mm256_set1_ps(ROUND));
    let n = _mm256_sub_ps(t, _mm256_set1_ps(ROUND));
    let f = _mm256_sub_ps(y, n);
    let f2 = _mm256_mul_ps(f, f);
    let a = _mm256_add_ps(_mm256_set1_ps(1.0), _mm256_mul_ps(_mm256_set1_ps(C1), f));
    let b = _mm256_add_ps(_mm256_set1_ps(C2), _mm256_mul_ps(_mm256_set1_ps(C3), f));
    let c = _mm256_add_ps(_mm256_set1_ps(C4), _mm256_mul_ps(_mm256_set1_ps(C5), f));
    let p = _mm256_add_ps(a, _mm256_mul_ps(f2, _mm256_add_ps(b, _mm256_mul_ps(f2, c))));
    let n_bits = _mm256_sub_epi32(_mm256_castps_si256(t), _mm256_set1_epi32(ROUND.to_bits() as i32));
    let scale = _mm256_castsi256_ps(_mm256_slli_epi32::<23>(_mm256_add_epi32(
        n_bits,
        _mm256_set1_epi32(127),
    )));
    // An ordered, quiet `x < floor`: false for NaN, as SSE2's cmpltps.
    let below = _mm256_cmp_ps::<_CMP_LT_OQ>(x, _mm256_set1_ps(EXP_FLOOR));
    _mm256_andnot_ps(below, _mm256_mul_ps(p, scale))
}

/// The tree maximum of 8 lanes, in lane 0 and broadcast to every lane: `larger(x[i], x[i + 4])`, then
/// of lanes (0, 2) and (1, 3), then of (0, 1), as the definition (maxps(a, b) is `if a > b { a } else
/// { b }`).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn max8v(x: __m256) -> __m256 {
    let hi = _mm256_permute2f128_ps::<0x01>(x, x);
    let m4 = _mm256_max_ps(x, hi);
    let m2 = _mm256_max_ps(m4, _mm256_permute_ps::<0b11_10_11_10>(m4));
    let m1 = _mm256_max_ps(m2, _mm256_permute_ps::<0b01_01_01_01>(m2));
    _mm256_broadcastss_ps(_mm256_castps256_ps128(m1))
}

/// The doubling scan of 8 lanes: lane i += lane i - 1, then lane i - 2, then lane i - 4, where those
/// lanes exist (+0 where they do not, which leaves a lane >= 0 as it is, as the definition).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn scan8v(x: __m256) -> __m256 {
    let zero = _mm256_setzero_ps();
    let by1 = _mm256_blend_ps::<0b0000_0001>(
        _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6)),
        zero,
    );
    let p1 = _mm256_add_ps(x, by1);
    let by2 = _mm256_blend_ps::<0b0000_0011>(
        _mm256_permutevar8x32_ps(p1, _mm256_setr_epi32(0, 0, 0, 1, 2, 3, 4, 5)),
        zero,
    );
    let p2 = _mm256_add_ps(p1, by2);
    // Lanes 4-7 take lanes 0-3; lanes 0-3 take zeros.
    let by4 = _mm256_permute2f128_ps::<0x08>(p2, p2);
    _mm256_add_ps(p2, by4)
}

/// [`super::lanes::sum8`]: `((x7+x6)+(x5+x4)) + ((x3+x2)+(x1+x0))`, pair by pair (an IEEE sum does not
/// depend on the order of its two terms), in lane 0.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn sum8v(x: __m256) -> f32 {
    // Lanes 0 and 2 of each half hold x0+x1 and x2+x3 (x4+x5 and x6+x7).
    let p = _mm256_add_ps(x, _mm256_permute_ps::<0b10_11_00_01>(x));
    // Lane 0 of each half: (x3+x2)+(x1+x0), and (x7+x6)+(x5+x4).
    let q = _mm256_add_ps(p, _mm256_permute_ps::<0b01_00_11_10>(p));
    let lo = _mm256_castps256_ps128(q);
    let hi = _mm256_extractf128_ps::<1>(q);
    _mm_cvtss_f32(_mm_add_ss(hi, lo))
}

/// Lane 7, broadcast.
#[target_feature(enable = "avx2")]
#[inline]
fn last_lane(x: __m256) -> __m256 {
    _mm256_permutevar8x32_ps(x, _mm256_set1_epi32(7))
}

/// [`super::simd_draws::sample8_scalar`]: the softmax draw over 8 live lanes with uniform `u`.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn sample8(q: &Lanes, beta: f32, u: f32) -> usize {
    let v = load(q);
    let max = max8v(v);
    let w = exp8v(_mm256_mul_ps(_mm256_set1_ps(beta), _mm256_sub_ps(v, max)));
    let p = scan8v(w);
    let target = _mm256_mul_ps(_mm256_set1_ps(u), last_lane(p));
    let live = _mm256_cmp_ps::<_CMP_GT_OQ>(w, _mm256_setzero_ps());
    let above = _mm256_and_ps(live, _mm256_cmp_ps::<_CMP_GT_OQ>(p, target));
    let above = _mm256_movemask_ps(above) as u32;
    if above != 0 {
        return above.trailing_zeros() as usize;
    }
    let live = _mm256_movemask_ps(live) as u32;
    31 - live.leading_zeros() as usize
}

/// [`super::weights::sample`]: the draw over a landmark row's stored weights.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn sample_weights(w: &[Chunk], u: f32) -> usize {
    let mut total = 0.0f32;
    for c in w {
        total += sum8v(load(&c.0));
    }
    let (zero, target) = (_mm256_setzero_ps(), _mm256_set1_ps(u * total));
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for (k, c) in w.iter().enumerate() {
        let wv = load(&c.0);
        let p = scan8v(wv);
        let live = _mm256_cmp_ps::<_CMP_GT_OQ>(wv, zero);
        let above = _mm256_and_ps(
            live,
            _mm256_cmp_ps::<_CMP_GT_OQ>(_mm256_add_ps(_mm256_set1_ps(carry), p), target),
        );
        let above = _mm256_movemask_ps(above) as u32;
        if above != 0 {
            return k * LANES + above.trailing_zeros() as usize;
        }
        let live = _mm256_movemask_ps(live) as u32;
        if live != 0 {
            last_live = k * LANES + 31 - live.leading_zeros() as usize;
        }
        carry += _mm_cvtss_f32(_mm256_castps256_ps128(last_lane(p)));
    }
    last_live
}

/// [`super::weights::expectation`] over a row stored as its 8 moves and its calls in whole chunks (see
/// [`super::simd_draws::expectation_weights`]).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn expectation_weights(w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
    debug_assert_eq!(calls.len(), (w.len() - 1) * LANES);
    let zero = _mm256_setzero_ps();
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for (k, c) in w.iter().enumerate() {
        let wv = load(&c.0);
        let q = load(split_chunk(moves, calls, k));
        total += sum8v(wv);
        // w Q where w > 0, else 0: never 0 * -inf.
        weighted += sum8v(_mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OQ>(wv, zero),
            _mm256_mul_ps(wv, q),
        ));
    }
    weighted / total
}
