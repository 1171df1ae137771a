//! SSE2 versions of the lane functions (SSE2 is part of every x86-64 CPU, so no detection is needed).
//! Each does exactly the operations of its definition in [`super::lanes`], lane by lane, in the same
//! order.
#![cfg(target_arch = "x86_64")]

use super::exp::{C1, C2, C3, C4, C5, EXP_CEIL, EXP_FLOOR};
use super::{LANES, Lanes};
use core::arch::x86_64::*;

const ROUND: f32 = 12_582_912.0;

#[inline(always)]
pub(crate) fn load(x: &Lanes) -> (__m128, __m128) {
    // SAFETY: SSE2 is always available on x86_64; the loads read 8 in-bounds floats.
    unsafe { (_mm_loadu_ps(x.as_ptr()), _mm_loadu_ps(x.as_ptr().add(4))) }
}

#[inline(always)]
pub(crate) fn store(lo: __m128, hi: __m128) -> Lanes {
    let mut out = [0.0; LANES];
    // SAFETY: SSE2 is always available on x86_64; the stores write 8 in-bounds floats.
    unsafe {
        _mm_storeu_ps(out.as_mut_ptr(), lo);
        _mm_storeu_ps(out.as_mut_ptr().add(4), hi);
    }
    out
}

/// [`super::exp::exp`] on 4 lanes.
#[inline(always)]
pub(crate) fn exp4(x: __m128) -> __m128 {
    // SAFETY: SSE2 is always available on x86_64.
    unsafe {
        // minps(a, b) is `if a < b { a } else { b }`: the ceiling where x is above it, x itself where x
        // is NaN, as the definition.
        let x = _mm_min_ps(_mm_set1_ps(EXP_CEIL), x);
        let y = _mm_mul_ps(x, _mm_set1_ps(std::f32::consts::LOG2_E));
        let t = _mm_add_ps(y, _mm_set1_ps(ROUND));
        let n = _mm_sub_ps(t, _mm_set1_ps(ROUND));
        let f = _mm_sub_ps(y, n);
        let f2 = _mm_mul_ps(f, f);
        let a = _mm_add_ps(_mm_set1_ps(1.0), _mm_mul_ps(_mm_set1_ps(C1), f));
        let b = _mm_add_ps(_mm_set1_ps(C2), _mm_mul_ps(_mm_set1_ps(C3), f));
        let c = _mm_add_ps(_mm_set1_ps(C4), _mm_mul_ps(_mm_set1_ps(C5), f));
        let p = _mm_add_ps(a, _mm_mul_ps(f2, _mm_add_ps(b, _mm_mul_ps(f2, c))));
        let n_bits = _mm_sub_epi32(_mm_castps_si128(t), _mm_set1_epi32(ROUND.to_bits() as i32));
        let scale = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(n_bits, _mm_set1_epi32(127)), 23));
        _mm_andnot_ps(_mm_cmplt_ps(x, _mm_set1_ps(EXP_FLOOR)), _mm_mul_ps(p, scale))
    }
}

#[inline(always)]
pub(crate) fn exp8(x: Lanes) -> Lanes {
    let (lo, hi) = load(&x);
    store(exp4(lo), exp4(hi))
}

/// The tree maximum of 8 lanes; maxps(a, b) is `if a > b { a } else { b }`, as the definition.
#[inline(always)]
pub(crate) fn max8v(lo: __m128, hi: __m128) -> __m128 {
    // SAFETY: SSE2 is always available on x86_64.
    unsafe {
        let m4 = _mm_max_ps(lo, hi);
        let m2 = _mm_max_ps(m4, _mm_movehl_ps(m4, m4));
        _mm_max_ps(m2, _mm_shuffle_ps::<0b01_01_01_01>(m2, m2))
    }
}

#[inline(always)]
pub(crate) fn max8(x: Lanes) -> f32 {
    let (lo, hi) = load(&x);
    // SAFETY: SSE2 is always available on x86_64.
    unsafe { _mm_cvtss_f32(max8v(lo, hi)) }
}

/// The doubling scan of 8 lanes held as (lanes 0-3, lanes 4-7).
#[inline(always)]
pub(crate) fn scan8v(lo: __m128, hi: __m128) -> (__m128, __m128) {
    // SAFETY: SSE2 is always available on x86_64.
    unsafe {
        let bits = |v: __m128| _mm_castps_si128(v);
        let float = |v: __m128i| _mm_castsi128_ps(v);
        // Step 1: lane i += lane i - 1 (zeros shifted in at lane 0; lane 4 takes lane 3).
        let lo1 = _mm_add_ps(lo, float(_mm_slli_si128::<4>(bits(lo))));
        let hi1 = _mm_add_ps(
            hi,
            float(_mm_or_si128(
                _mm_slli_si128::<4>(bits(hi)),
                _mm_srli_si128::<12>(bits(lo)),
            )),
        );
        // Step 2: lane i += lane i - 2.
        let lo2 = _mm_add_ps(lo1, float(_mm_slli_si128::<8>(bits(lo1))));
        let hi2 = _mm_add_ps(
            hi1,
            float(_mm_or_si128(
                _mm_slli_si128::<8>(bits(hi1)),
                _mm_srli_si128::<8>(bits(lo1)),
            )),
        );
        // Step 4: lanes 4-7 += lanes 0-3.
        (lo2, _mm_add_ps(hi2, lo2))
    }
}

/// [`super::lanes::sum8`] of 8 lanes held as (lanes 0-3, lanes 4-7): the same tree, pair by pair (an IEEE
/// sum does not depend on the order of its two terms).
#[inline(always)]
pub(crate) fn sum8v(lo: __m128, hi: __m128) -> f32 {
    // SAFETY: SSE2 is always available on x86_64.
    unsafe {
        // Lanes 0 and 2 hold x0+x1 and x2+x3 (and x4+x5, x6+x7 for the high half).
        let pl = _mm_add_ps(lo, _mm_shuffle_ps::<0b10_11_00_01>(lo, lo));
        let ph = _mm_add_ps(hi, _mm_shuffle_ps::<0b10_11_00_01>(hi, hi));
        // Lane 0: (x3+x2)+(x1+x0), and (x7+x6)+(x5+x4).
        let ql = _mm_add_ps(pl, _mm_movehl_ps(pl, pl));
        let qh = _mm_add_ps(ph, _mm_movehl_ps(ph, ph));
        _mm_cvtss_f32(_mm_add_ps(qh, ql))
    }
}

#[inline(always)]
pub(crate) fn scan8(x: Lanes) -> Lanes {
    let (lo, hi) = load(&x);
    let (a, b) = scan8v(lo, hi);
    store(a, b)
}
