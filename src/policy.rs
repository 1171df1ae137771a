//! The softmax policy over a Q-table row, and the row's expectation under it (the V term).
//!
//! pi(a) = exp(beta * (Q_a - max)) / sum_b exp(beta * (Q_b - max)) over the finite entries of the row;
//! -inf entries (masked actions) have probability 0 and take no part in any sum, so no 0 * -inf is ever
//! formed. Subtracting the row's maximum keeps every exponent at or below 0, so rows of values near
//! -1e4 are as stable as rows near 0.
//!
//! # One arithmetic, bit for bit
//!
//! Floating-point sums depend on their order, and a sampled action depends on the sums, so this module
//! fixes the order of every operation, and both the plain reference agent and the fast kernel
//! ([`crate::kernel`]) compute with these same functions. A row is cut into chunks of [`LANES`] = 8
//! entries (the last one padded with weight 0):
//!
//! - [`exp`] uses only IEEE-754 additions, multiplications and bit operations (no fused multiply-add, no
//!   libm call), the same in every lane and on every CPU;
//! - within a chunk, sums are the tree `((x7+x6)+(x5+x4)) + ((x3+x2)+(x1+x0))` ([`sum8`]) and running sums
//!   are the doubling scan [`scan8`], whose last lane is that same tree;
//! - chunk results are added in chunk order.
//!
//! The 8-lane loops are written so that the compiler turns each into a few SIMD instructions, whatever
//! the target: the results are bit-identical with SSE2, AVX2 or scalar code, so a shard run on another
//! machine gives the same bytes.

use crate::seed::uniform_f32;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The width of a chunk: the moves of a row are exactly one chunk.
pub const LANES: usize = 8;

/// Eight lanes.
pub type Lanes = [f32; LANES];

/// Below this exponent the weight is 0 (exp(-87) is near the smallest normal f32).
const EXP_FLOOR: f32 = -87.0;

/// The coefficients of 2^f on [-1/2, 1/2] (least-squares fit of the relative error, 9.2e-8 at most in
/// exact arithmetic); the constant term is exactly 1, so exp(0) = 1.
// A fitted coefficient that happens to lie near ln 2, not ln 2 itself.
#[allow(clippy::approx_constant)]
const C1: f32 = 0.693_147;
const C2: f32 = 0.240_222_42;
const C3: f32 = 0.055_507_34;
const C4: f32 = 0.009_671_477;
const C5: f32 = 0.001_326_446_9;

/// exp(x) for x <= 0, to 4e-7 + 7e-8 |x| relative (the second term is the rounding of
/// x log2 e; at x = -80 the weight is 1e-35 of the row's largest): 2^(x log2 e) split as 2^n 2^f with n an integer and
/// |f| <= 1/2, 2^f by a degree-5 polynomial evaluated in Estrin's scheme (short dependency chains), and
/// 2^n from its exponent bits. 0 below -87; exactly 1 at 0, so the row's maximum always has weight 1 and
/// a row's total weight is at least 1. Positive x is treated as 0; NaN in gives NaN out.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    // Not f32::min/max, which would turn NaN into a number.
    let x = if x > 0.0 { 0.0 } else { x };
    let y = x * std::f32::consts::LOG2_E;
    // n = round(y), exactly, by the 1.5 * 2^23 trick (ties to even, no rounding instruction needed).
    const ROUND: f32 = 12_582_912.0;
    let n = (y + ROUND) - ROUND;
    let f = y - n;
    let f2 = f * f;
    let a = 1.0 + C1 * f;
    let b = C2 + C3 * f;
    let c = C4 + C5 * f;
    let p = a + f2 * (b + f2 * c);
    // 2^n from the bits of y + ROUND, whose low mantissa bits hold n: integer lane operations only (no
    // float-to-int conversion), so 8 lanes become a few SIMD instructions. Valid for n >= -126; below
    // the floor the bits are meaningless and the result is 0 anyway.
    let n_bits = (y + ROUND).to_bits().wrapping_sub(ROUND.to_bits());
    let scale = f32::from_bits(n_bits.wrapping_add(127) << 23);
    let _ = n;
    if x < EXP_FLOOR { 0.0 } else { p * scale }
}

/// [`exp`] on every lane: the definition, lane by lane.
#[inline(always)]
pub fn exp8_lanes(x: Lanes) -> Lanes {
    let mut out = [0.0; LANES];
    for i in 0..LANES {
        out[i] = exp(x[i]);
    }
    out
}

/// [`exp`] on every lane, with SIMD where there is an implementation (bit-identical to
/// [`exp8_lanes`]).
#[inline(always)]
pub fn exp8(x: Lanes) -> Lanes {
    #[cfg(target_arch = "x86_64")]
    {
        simd::exp8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        exp8_lanes(x)
    }
}

/// The larger of two numbers (written as a comparison, which is what the hardware's max does).
#[inline(always)]
fn larger(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The largest of 8 lanes, by a tree: the definition.
#[inline(always)]
pub fn max8_lanes(x: Lanes) -> f32 {
    let m4 = [
        larger(x[0], x[4]),
        larger(x[1], x[5]),
        larger(x[2], x[6]),
        larger(x[3], x[7]),
    ];
    let m2 = [larger(m4[0], m4[2]), larger(m4[1], m4[3])];
    larger(m2[0], m2[1])
}

/// [`max8_lanes`], with SIMD where there is an implementation.
#[inline(always)]
pub fn max8(x: Lanes) -> f32 {
    #[cfg(target_arch = "x86_64")]
    {
        simd::max8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        max8_lanes(x)
    }
}

/// The running sums of 8 lanes by the doubling scan: after the steps of 1, 2 and 4 lanes, lane i holds
/// the sum of lanes 0..=i, and lane 7 equals [`sum8`]. The definition.
#[inline(always)]
pub fn scan8_lanes(x: Lanes) -> Lanes {
    let mut p = x;
    for shift in [1, 2, 4] {
        let prev = p;
        for i in shift..LANES {
            p[i] = prev[i] + prev[i - shift];
        }
    }
    p
}

/// [`scan8_lanes`], with SIMD where there is an implementation (bit-identical for lanes >= 0, which
/// weights are: the SIMD version adds +0 where the definition adds nothing).
#[inline(always)]
pub fn scan8(x: Lanes) -> Lanes {
    #[cfg(target_arch = "x86_64")]
    {
        simd::scan8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        scan8_lanes(x)
    }
}

/// The sum of 8 lanes: `((x7+x6)+(x5+x4)) + ((x3+x2)+(x1+x0))`, the last lane of [`scan8`].
#[inline(always)]
pub fn sum8(x: Lanes) -> f32 {
    ((x[7] + x[6]) + (x[5] + x[4])) + ((x[3] + x[2]) + (x[1] + x[0]))
}

/// The softmax weights of one chunk: exp(beta (q - max)), 0 for -inf entries and for the lanes past
/// `len` (a short last chunk).
#[inline(always)]
pub fn weights8(q: Lanes, len: usize, max: f32, beta: f32) -> Lanes {
    let mut x = [0.0; LANES];
    for i in 0..LANES {
        x[i] = beta * (q[i] - max);
    }
    let e = exp8(x);
    let mut w = [0.0; LANES];
    for i in 0..LANES {
        w[i] = if i < len && q[i] != f32::NEG_INFINITY {
            e[i]
        } else {
            0.0
        };
    }
    w
}

/// Chunk `k` of `row`, padded with -inf, and its number of real entries.
#[inline(always)]
fn chunk(row: &[f32], k: usize) -> (Lanes, usize) {
    let part = &row[k * LANES..row.len().min((k + 1) * LANES)];
    let mut q = [f32::NEG_INFINITY; LANES];
    q[..part.len()].copy_from_slice(part);
    (q, part.len())
}

/// The largest finite entry of `row`, or -inf if there is none.
#[inline]
pub fn row_max(row: &[f32]) -> f32 {
    row.iter()
        .copied()
        .filter(|q| q.is_finite())
        .fold(f32::NEG_INFINITY, larger)
}

/// Draws a column of `row` from the softmax policy by inverse CDF with one uniform `u` in [0, 1): the
/// first live column (weight above 0) whose running sum of weights exceeds `u` times the total. Running
/// sums are [`scan8`] within a chunk plus the sum of the chunks before it, and the total is the running
/// sum at the end of the row. If rounding leaves no column above the threshold, the last live column is
/// drawn. Columns of weight 0 (masked, or underflowed) are never drawn.
pub fn sample_with(row: &[f32], beta: f32, u: f32) -> usize {
    let max = row_max(row);
    let chunks = row.len().div_ceil(LANES);
    let mut total = 0.0f32;
    for k in 0..chunks {
        let (q, len) = chunk(row, k);
        total += sum8(weights8(q, len, max, beta));
    }
    let target = u * total;
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for k in 0..chunks {
        let (q, len) = chunk(row, k);
        let w = weights8(q, len, max, beta);
        let p = scan8(w);
        for i in 0..LANES {
            if w[i] > 0.0 {
                if carry + p[i] > target {
                    return k * LANES + i;
                }
                last_live = k * LANES + i;
            }
        }
        carry += p[LANES - 1];
    }
    last_live
}

/// Draws a column of `row` from the softmax policy, taking exactly one 32-bit draw from `rng`.
#[inline]
pub fn sample(row: &[f32], beta: f32, rng: &mut Xoshiro256PlusPlus) -> usize {
    sample_with(row, beta, uniform_f32(rng))
}

/// The probabilities of the softmax policy over `row` (0 for masked entries). For tests and reports.
pub fn probabilities(row: &[f32], beta: f32) -> Vec<f32> {
    let max = row_max(row);
    let chunks = row.len().div_ceil(LANES);
    let mut w = Vec::with_capacity(chunks * LANES);
    let mut total = 0.0f32;
    for k in 0..chunks {
        let (q, len) = chunk(row, k);
        let wk = weights8(q, len, max, beta);
        total += sum8(wk);
        w.extend_from_slice(&wk);
    }
    w.truncate(row.len());
    w.iter().map(|x| x / total).collect()
}

/// The expectation of the row under its own softmax policy: sum_a pi(a) Q_a over the finite entries,
/// as (sum of w Q) / (sum of w) with both sums in the chunked order. This is V_g(g') of the update rule
/// when `row` is the row (g', g).
pub fn expectation(row: &[f32], beta: f32) -> f32 {
    let max = row_max(row);
    let mut total = 0.0f32;
    let mut weighted = 0.0f32;
    for k in 0..row.len().div_ceil(LANES) {
        let (q, len) = chunk(row, k);
        let w = weights8(q, len, max, beta);
        let mut wq = [0.0; LANES];
        for i in 0..LANES {
            // Masked and padding lanes have weight 0 and a -inf value: leave them out, never 0 * -inf.
            wq[i] = if w[i] > 0.0 { w[i] * q[i] } else { 0.0 };
        }
        total += sum8(w);
        weighted += sum8(wq);
    }
    weighted / total
}

/// The first column holding the largest finite entry of `row` (the greedy action; ties go to the lowest
/// column, so that the choice is deterministic).
pub fn argmax(row: &[f32]) -> usize {
    let max = row_max(row);
    row.iter().position(|&q| q == max).unwrap_or(0)
}

/// The mean of the finite entries of `row` (masked entries take no part), summed left to right.
pub fn mean_finite(row: &[f32]) -> f32 {
    let (sum, n) = row
        .iter()
        .filter(|q| q.is_finite())
        .fold((0.0f32, 0u32), |(s, n), &q| (s + q, n + 1));
    sum / n as f32
}

/// The expectation of `row` under the epsilon-greedy policy, as the variants issue defines it: epsilon x
/// the mean of the finite entries + (1 - epsilon) x their max.
pub fn epsilon_greedy_expectation(row: &[f32], epsilon: f32) -> f32 {
    epsilon * mean_finite(row) + (1.0 - epsilon) * row_max(row)
}

/// Draws a column of `row` epsilon-greedily: with probability epsilon (a first uniform below it) a
/// column drawn uniformly (a second draw), else [`argmax`]. Every column of `row` must be live.
pub fn epsilon_greedy_sample(row: &[f32], epsilon: f32, rng: &mut Xoshiro256PlusPlus) -> usize {
    if uniform_f32(rng) < epsilon {
        crate::seed::uniform_below(rng, row.len() as u32) as usize
    } else {
        argmax(row)
    }
}

/// SSE2 versions of the lane functions (SSE2 is part of every x86-64 CPU, so no detection is needed).
/// Each does exactly the operations of its definition, lane by lane, in the same order.
#[cfg(target_arch = "x86_64")]
pub mod simd {
    use super::{C1, C2, C3, C4, C5, EXP_FLOOR, LANES, Lanes};
    use core::arch::x86_64::*;

    const ROUND: f32 = 12_582_912.0;

    #[inline(always)]
    pub fn load(x: &Lanes) -> (__m128, __m128) {
        // SAFETY: SSE2 is always available on x86_64; the loads read 8 in-bounds floats.
        unsafe { (_mm_loadu_ps(x.as_ptr()), _mm_loadu_ps(x.as_ptr().add(4))) }
    }

    #[inline(always)]
    pub fn store(lo: __m128, hi: __m128) -> Lanes {
        let mut out = [0.0; LANES];
        // SAFETY: SSE2 is always available on x86_64; the stores write 8 in-bounds floats.
        unsafe {
            _mm_storeu_ps(out.as_mut_ptr(), lo);
            _mm_storeu_ps(out.as_mut_ptr().add(4), hi);
        }
        out
    }

    /// [`super::exp`] on 4 lanes.
    #[inline(always)]
    pub fn exp4(x: __m128) -> __m128 {
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let x = _mm_andnot_ps(_mm_cmpgt_ps(x, _mm_setzero_ps()), x);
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
    pub fn exp8(x: Lanes) -> Lanes {
        let (lo, hi) = load(&x);
        store(exp4(lo), exp4(hi))
    }

    /// The tree maximum of 8 lanes; maxps(a, b) is `if a > b { a } else { b }`, as the definition.
    #[inline(always)]
    pub fn max8v(lo: __m128, hi: __m128) -> __m128 {
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let m4 = _mm_max_ps(lo, hi);
            let m2 = _mm_max_ps(m4, _mm_movehl_ps(m4, m4));
            _mm_max_ps(m2, _mm_shuffle_ps::<0b01_01_01_01>(m2, m2))
        }
    }

    #[inline(always)]
    pub fn max8(x: Lanes) -> f32 {
        let (lo, hi) = load(&x);
        // SAFETY: SSE2 is always available on x86_64.
        unsafe { _mm_cvtss_f32(max8v(lo, hi)) }
    }

    /// The doubling scan of 8 lanes held as (lanes 0-3, lanes 4-7).
    #[inline(always)]
    pub fn scan8v(lo: __m128, hi: __m128) -> (__m128, __m128) {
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

    /// [`super::sum8`] of 8 lanes held as (lanes 0-3, lanes 4-7): the same tree, pair by pair (an IEEE
    /// sum does not depend on the order of its two terms).
    #[inline(always)]
    pub fn sum8v(lo: __m128, hi: __m128) -> f32 {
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

    /// [`super::weights8`] of a whole chunk (len = 8): exp(beta (q - max)), 0 where q is -inf.
    #[inline(always)]
    pub fn weights8v(lo: __m128, hi: __m128, max: f32, beta: f32) -> (__m128, __m128) {
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let (m, b, ninf) = (_mm_set1_ps(max), _mm_set1_ps(beta), _mm_set1_ps(f32::NEG_INFINITY));
            let wl = exp4(_mm_mul_ps(b, _mm_sub_ps(lo, m)));
            let wh = exp4(_mm_mul_ps(b, _mm_sub_ps(hi, m)));
            (
                _mm_and_ps(_mm_cmpneq_ps(lo, ninf), wl),
                _mm_and_ps(_mm_cmpneq_ps(hi, ninf), wh),
            )
        }
    }

    #[inline(always)]
    pub fn scan8(x: Lanes) -> Lanes {
        let (lo, hi) = load(&x);
        let (a, b) = scan8v(lo, hi);
        store(a, b)
    }
}

/// AVX2 versions of the weight computation: the operations of [`simd::weights8v`] and [`simd::exp4`] on
/// all 8 lanes of a chunk at once. AVX2 is not part of every x86-64 CPU, so callers check for it first
/// (see `kernel::simd_level`); the lane operations are the same IEEE ones (no FMA), so the bits are.
#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    use super::{C1, C2, C3, C4, C5, EXP_FLOOR};
    use core::arch::x86_64::*;

    const ROUND: f32 = 12_582_912.0;

    /// [`super::simd::exp4`] on 8 lanes.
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

    /// [`super::simd::weights8v`] of a whole chunk in one register.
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_is_accurate_where_weights_matter() {
        let mut x = -87.0f32;
        while x <= 0.0 {
            let want = f64::from(x).exp();
            let got = f64::from(exp(x));
            let bound = 4e-7 + 7e-8 * f64::from(-x);
            assert!(((got - want) / want).abs() < bound, "exp({x}) = {got}, want {want}");
            x += 0.000_731;
        }
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-100.0), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert!(exp(f32::NAN).is_nan());
        assert_eq!(exp(3.0), 1.0, "positive arguments are clamped to 0");
    }

    #[test]
    fn lane_helpers_agree_with_their_definitions() {
        let x = [0.5, 1.25, 3.0, 0.0, 7.5, 2.0, 0.125, 4.0];
        let p = scan8(x);
        let mut running = 0.0f64;
        for i in 0..LANES {
            running += f64::from(x[i]);
            assert_eq!(f64::from(p[i]), running, "lane {i}");
        }
        assert_eq!(p[7], sum8(x));
        assert_eq!(max8(x), 7.5);
        let e = exp8([-1.0; LANES]);
        assert!(e.iter().all(|&v| v == exp(-1.0)));
    }

    #[test]
    fn simd_lane_functions_equal_their_definitions_bit_for_bit() {
        let mut rng = crate::seed::run_rng(4, 5, 6);
        let special = [
            0.0,
            -0.0,
            -1e-30,
            -86.99,
            -87.0,
            -87.01,
            -1e4,
            f32::NEG_INFINITY,
            1.5,
            -0.5,
        ];
        for round in 0..20_000 {
            let mut x = [0.0f32; LANES];
            for v in x.iter_mut() {
                let u = uniform_f32(&mut rng);
                *v = if round % 7 == 0 {
                    special[(u * special.len() as f32) as usize]
                } else {
                    -100.0 * u * u
                };
            }
            let bits = |l: Lanes| l.map(f32::to_bits);
            assert_eq!(bits(exp8(x)), bits(exp8_lanes(x)), "exp8 {x:?}");
            assert_eq!(max8(x).to_bits(), max8_lanes(x).to_bits(), "max8 {x:?}");
            let w = exp8_lanes(x);
            assert_eq!(bits(scan8(w)), bits(scan8_lanes(w)), "scan8 {w:?}");
            assert_eq!(scan8(w)[LANES - 1].to_bits(), sum8(w).to_bits());
            let (lo, hi) = simd::load(&w);
            assert_eq!(simd::sum8v(lo, hi).to_bits(), sum8(w).to_bits(), "sum8 {w:?}");
            let (ql, qh) = simd::load(&x);
            let m = max8_lanes(x);
            let (a, b) = simd::weights8v(ql, qh, m, 0.7);
            assert_eq!(
                bits(simd::store(a, b)),
                bits(weights8(x, LANES, m, 0.7)),
                "weights8 {x:?}"
            );
        }
        // NaN stays NaN in both.
        assert!(exp8([f32::NAN; LANES]).iter().all(|v| v.is_nan()));
    }

    #[test]
    fn probabilities_sum_to_one_and_mask_is_zero() {
        let row = [
            -50.0,
            -49.5,
            -51.0,
            f32::NEG_INFINITY,
            -50.2,
            -60.0,
            -48.0,
            -50.0,
            f32::NEG_INFINITY,
            -49.0,
        ];
        for beta in [0.0, 0.001, 1.0, 10.0, 100.0] {
            let p = probabilities(&row, beta);
            assert_eq!(p.len(), row.len());
            let sum: f32 = p.iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "beta {beta}: sum {sum}");
            assert_eq!(p[3], 0.0);
            assert_eq!(p[8], 0.0);
        }
    }

    #[test]
    fn stable_for_values_near_minus_ten_thousand() {
        let row = [
            -10_000.0, -10_001.0, -10_000.5, -9_999.0, -10_002.0, -10_000.0, -10_003.0, -10_000.25,
        ];
        let p = probabilities(&row, 1.0);
        assert!(p.iter().all(|x| x.is_finite()));
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        // The same row shifted up by 10,000 has the same probabilities (to rounding of the inputs).
        let shifted: Vec<f32> = row.iter().map(|q| q + 10_000.0).collect();
        let q = probabilities(&shifted, 1.0);
        for (a, b) in p.iter().zip(&q) {
            assert!((a - b).abs() < 1e-5);
        }
        let v = expectation(&row, 1.0);
        assert!(v.is_finite() && (-10_003.0..=-9_999.0).contains(&v));
    }

    #[test]
    fn expectation_equals_explicit_sum() {
        let row = [
            -3.0,
            -1.0,
            -2.5,
            f32::NEG_INFINITY,
            -7.0,
            -1.5,
            -2.0,
            -4.0,
            -0.5,
            f32::NEG_INFINITY,
            -1.0,
        ];
        for beta in [0.0, 0.5, 1.0, 3.0] {
            let explicit: f64 = {
                let w: Vec<f64> = row
                    .iter()
                    .map(|&q| {
                        if q.is_finite() {
                            (f64::from(beta) * f64::from(q)).exp()
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let total: f64 = w.iter().sum();
                row.iter()
                    .zip(&w)
                    .filter(|(q, _)| q.is_finite())
                    .map(|(&q, &w)| f64::from(q) * w / total)
                    .sum()
            };
            let v = expectation(&row, beta);
            assert!((f64::from(v) - explicit).abs() < 1e-5, "beta {beta}: {v} vs {explicit}");
        }
    }

    #[test]
    fn sampling_follows_probabilities() {
        let row = [-1.0, -2.0, -0.5, f32::NEG_INFINITY, -3.0, -1.0, -2.0, -1.5, -0.25, -4.0];
        let p = probabilities(&row, 1.0);
        let n = 200_000;
        let mut counts = [0u32; 10];
        for i in 0..n {
            // A uniform grid of u values gives the exact CDF: counts match p to 1/n.
            let u = (i as f32 + 0.5) / n as f32;
            counts[sample_with(&row, 1.0, u)] += 1;
        }
        assert_eq!(counts[3], 0);
        for (c, p) in counts.iter().zip(&p) {
            assert!((*c as f32 / n as f32 - p).abs() < 1e-3);
        }
    }

    #[test]
    fn sample_never_picks_masked_or_underflowed_even_at_the_top_of_the_interval() {
        let row = [
            -1.0,
            f32::NEG_INFINITY,
            -1.0,
            f32::NEG_INFINITY,
            -500.0,
            -1.0,
            -1.0,
            -1.0,
            -1.0,
        ];
        for u in [0.0, 0.5, 1.0 - f32::EPSILON / 2.0] {
            let i = sample_with(&row, 1.0, u);
            assert!(![1, 3, 4].contains(&i), "u {u} drew column {i}");
        }
        assert_eq!(sample_with(&row, 1.0, 1.0 - f32::EPSILON / 2.0), 8);
    }
}
