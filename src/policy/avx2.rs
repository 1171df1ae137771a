//! AVX2 versions of the weight computation: the operations of `sse2::weights8v` and `sse2::exp4` on all
//! 8 lanes of a chunk at once. AVX2 is not part of every x86-64 CPU, so callers check for it first (see
//! [`super::split::uses_avx2`]); the lane operations are the same IEEE ones (no FMA), so the bits are.
#![cfg(target_arch = "x86_64")]

use super::exp::{C1, C2, C3, C4, C5, EXP_FLOOR};
use core::arch::x86_64::*;

const ROUND: f32 = 12_582_912.0;

/// [`super::sse2::exp4`] on 8 lanes.
///
/// # Safety
/// The CPU must support AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn exp8v(x: __m256) -> __m256 {
    let x = _mm256_andnot_ps(_mm256_cmp_ps::<_CMP_GT_OS>(x, _mm256_setzero_ps()), x);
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
    _mm256_andnot_ps(
        _mm256_cmp_ps::<_CMP_LT_OS>(x, _mm256_set1_ps(EXP_FLOOR)),
        _mm256_mul_ps(p, scale),
    )
}

/// [`super::sse2::weights8v`] of a whole chunk in one register.
///
/// # Safety
/// The CPU must support AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn weights8w(q: __m256, max: f32, beta: f32) -> __m256 {
    let w = unsafe {
        exp8v(_mm256_mul_ps(
            _mm256_set1_ps(beta),
            _mm256_sub_ps(q, _mm256_set1_ps(max)),
        ))
    };
    _mm256_and_ps(_mm256_cmp_ps::<_CMP_NEQ_UQ>(q, _mm256_set1_ps(f32::NEG_INFINITY)), w)
}
