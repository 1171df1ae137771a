//! AVX-512 versions of the kernel's draws: the 8-move draw with mask registers for its comparisons and
//! zero-masking permutes for its scan, and the draws over a landmark row's stored weights two chunks per
//! register. Each does exactly the operations of its definition, lane by lane, and adds in the same order
//! (within a chunk the tree and the doubling scan, chunk results one after the other in chunk order, as
//! scalars), so it gives the same bits as the SSE2 and AVX2 code and the lane loops; no fused
//! multiply-add is used.
//!
//! Every function here is compiled for AVX-512 F, VL, DQ and BW and AVX2, and may be called only where the
//! processor has them: through an [`super::isa::Avx512`] token.
#![cfg(target_arch = "x86_64")]

use core::arch::x86_64::*;

use super::avx2::{exp8v, load, max8v};
use super::simd_draws::split_chunk;
use super::weights::Chunk;
use super::{LANES, Lanes};

/// The doubling scan of 8 lanes (see [`super::avx2::scan8v`]), its shifts as zero-masking permutes.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
fn scan8v(x: __m256) -> __m256 {
    let p1 = _mm256_add_ps(
        x,
        _mm256_maskz_permutexvar_ps(0b1111_1110, _mm256_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6), x),
    );
    let p2 = _mm256_add_ps(
        p1,
        _mm256_maskz_permutexvar_ps(0b1111_1100, _mm256_setr_epi32(0, 0, 0, 1, 2, 3, 4, 5), p1),
    );
    _mm256_add_ps(
        p2,
        _mm256_maskz_permutexvar_ps(0b1111_0000, _mm256_setr_epi32(0, 0, 0, 0, 0, 1, 2, 3), p2),
    )
}

/// The doubling scan of each half (chunk) of 16 lanes on its own.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
fn scan8x2(x: __m512) -> __m512 {
    let by1 = _mm512_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6, 8, 8, 9, 10, 11, 12, 13, 14);
    let by2 = _mm512_setr_epi32(0, 0, 0, 1, 2, 3, 4, 5, 8, 8, 8, 9, 10, 11, 12, 13);
    let by4 = _mm512_setr_epi32(0, 0, 0, 0, 0, 1, 2, 3, 8, 8, 8, 8, 8, 9, 10, 11);
    let p1 = _mm512_add_ps(x, _mm512_maskz_permutexvar_ps(0xFEFE, by1, x));
    let p2 = _mm512_add_ps(p1, _mm512_maskz_permutexvar_ps(0xFCFC, by2, p1));
    _mm512_add_ps(p2, _mm512_maskz_permutexvar_ps(0xF0F0, by4, p2))
}

/// The tree sums ([`super::lanes::sum8`]) of the two chunks held in 16 lanes, in their order.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
fn sum8x2(x: __m512) -> (f32, f32) {
    // Within each group of 4 lanes: lane 0 (x0+x1), lane 2 (x2+x3); then lane 0 ((x3+x2)+(x1+x0)).
    let p = _mm512_add_ps(x, _mm512_permute_ps::<0b10_11_00_01>(x));
    let q = _mm512_add_ps(p, _mm512_permute_ps::<0b01_00_11_10>(p));
    // Lane 0 of each chunk: its high group's sum plus its low group's.
    let r = _mm512_add_ps(q, _mm512_shuffle_f32x4::<0b10_11_00_01>(q, q));
    let lo = _mm512_castps512_ps256(r);
    let hi = _mm512_extractf32x8_ps::<1>(r);
    (_mm256_cvtss_f32(lo), _mm256_cvtss_f32(hi))
}

/// Two chunks in one register.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
fn load2(a: &Lanes, b: &Lanes) -> __m512 {
    _mm512_insertf32x8::<1>(_mm512_castps256_ps512(load(a)), load(b))
}

/// [`super::simd_draws::sample8_scalar`]: the softmax draw over 8 live lanes with uniform `u`.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
pub(crate) fn sample8(q: &Lanes, beta: f32, u: f32) -> usize {
    let v = load(q);
    let max = max8v(v);
    let w = exp8v(_mm256_mul_ps(_mm256_set1_ps(beta), _mm256_sub_ps(v, max)));
    let p = scan8v(w);
    let target = _mm256_mul_ps(_mm256_set1_ps(u), _mm256_permutexvar_ps(_mm256_set1_epi32(7), p));
    let live = _mm256_cmp_ps_mask::<_CMP_GT_OQ>(w, _mm256_setzero_ps());
    let above = _mm256_mask_cmp_ps_mask::<_CMP_GT_OQ>(live, p, target);
    if above != 0 {
        return above.trailing_zeros() as usize;
    }
    7 - live.leading_zeros() as usize
}

/// [`super::weights::sample`]: the draw over a landmark row's stored weights, two chunks at a time.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
pub(crate) fn sample_weights(w: &[Chunk], u: f32) -> usize {
    let (pairs, tail) = w.as_chunks::<2>();
    let mut total = 0.0f32;
    for [a, b] in pairs {
        let (sa, sb) = sum8x2(load2(&a.0, &b.0));
        total += sa;
        total += sb;
    }
    for c in tail {
        total += super::avx2::sum8v(load(&c.0));
    }
    let (zero, target) = (_mm512_setzero_ps(), _mm512_set1_ps(u * total));
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for (k, [a, b]) in pairs.iter().enumerate() {
        let wv = load2(&a.0, &b.0);
        let p = scan8x2(wv);
        // Chunk b's carry is chunk a's added to its last running sum, as the chunks one after the other.
        let carry_b = carry + _mm512_cvtss_f32(_mm512_permutexvar_ps(_mm512_set1_epi32(7), p));
        let cv = _mm512_insertf32x8::<1>(_mm512_set1_ps(carry), _mm256_set1_ps(carry_b));
        let live = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(wv, zero);
        let above = _mm512_mask_cmp_ps_mask::<_CMP_GT_OQ>(live, _mm512_add_ps(cv, p), target);
        if above != 0 {
            return 2 * k * LANES + above.trailing_zeros() as usize;
        }
        if live != 0 {
            last_live = 2 * k * LANES + 15 - live.leading_zeros() as usize;
        }
        carry = carry_b + _mm512_cvtss_f32(_mm512_permutexvar_ps(_mm512_set1_epi32(15), p));
    }
    if let [c] = tail {
        let k = 2 * pairs.len();
        let wv = load(&c.0);
        let p = scan8v(wv);
        let live = _mm256_cmp_ps_mask::<_CMP_GT_OQ>(wv, _mm256_setzero_ps());
        let cp = _mm256_add_ps(_mm256_set1_ps(carry), p);
        let above = _mm256_mask_cmp_ps_mask::<_CMP_GT_OQ>(live, cp, _mm512_castps512_ps256(target));
        if above != 0 {
            return k * LANES + above.trailing_zeros() as usize;
        }
        if live != 0 {
            last_live = k * LANES + 7 - live.leading_zeros() as usize;
        }
    }
    last_live
}

/// [`super::weights::expectation`] over a row stored as its 8 moves and its calls in whole chunks (see
/// [`super::simd_draws::expectation_weights`]), two chunks at a time.
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw")]
#[inline]
pub(crate) fn expectation_weights(w: &[Chunk], moves: &Lanes, calls: &[f32]) -> f32 {
    debug_assert_eq!(calls.len(), (w.len() - 1) * LANES);
    let zero = _mm512_setzero_ps();
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    let (pairs, tail) = w.as_chunks::<2>();
    for (k, [a, b]) in pairs.iter().enumerate() {
        let wv = load2(&a.0, &b.0);
        let q = load2(split_chunk(moves, calls, 2 * k), split_chunk(moves, calls, 2 * k + 1));
        // w Q where w > 0, else 0: never 0 * -inf.
        let x = _mm512_maskz_mul_ps(_mm512_cmp_ps_mask::<_CMP_GT_OQ>(wv, zero), wv, q);
        let ((ta, tb), (xa, xb)) = (sum8x2(wv), sum8x2(x));
        total += ta;
        weighted += xa;
        total += tb;
        weighted += xb;
    }
    if let [c] = tail {
        let wv = load(&c.0);
        let q = load(split_chunk(moves, calls, 2 * pairs.len()));
        let x = _mm256_maskz_mul_ps(_mm256_cmp_ps_mask::<_CMP_GT_OQ>(wv, _mm256_setzero_ps()), wv, q);
        total += super::avx2::sum8v(wv);
        weighted += super::avx2::sum8v(x);
    }
    weighted / total
}
