//! The exp of the softmax weights: the definition, and the constants its SIMD versions share.

/// Below this exponent the weight is 0 (exp(-87) is near the smallest normal f32).
pub(crate) const EXP_FLOOR: f32 = -87.0;

/// Above this exponent the exp is clamped (e^40 = 2.4e17, so a row of a million such weights still sums
/// to a finite f32). Fresh weights never need more than 0; the cached weights of [`super::weights`] reach
/// up to it, and a row is rebuilt before any of its weights would pass it.
pub(crate) const EXP_CEIL: f32 = 40.0;

/// The coefficients of 2^f on [-1/2, 1/2] (least-squares fit of the relative error, 9.2e-8 at most in
/// exact arithmetic); the constant term is exactly 1, so exp(0) = 1.
// A fitted coefficient that happens to lie near ln 2, not ln 2 itself.
#[allow(clippy::approx_constant)]
pub(crate) const C1: f32 = 0.693_147;
pub(crate) const C2: f32 = 0.240_222_42;
pub(crate) const C3: f32 = 0.055_507_34;
pub(crate) const C4: f32 = 0.009_671_477;
pub(crate) const C5: f32 = 0.001_326_446_9;

/// exp(x) for x <= [`EXP_CEIL`], to 4e-7 + 7e-8 |x| relative (the second term is the rounding of
/// x log2 e; at x = -80 the weight is 1e-35 of the row's largest): 2^(x log2 e) split as 2^n 2^f with n an integer and
/// |f| <= 1/2, 2^f by a degree-5 polynomial evaluated in Estrin's scheme (short dependency chains), and
/// 2^n from its exponent bits. 0 below -87; exactly 1 at 0, so the row's maximum always has weight 1 and
/// a row's fresh total weight is at least 1. Above [`EXP_CEIL`] x is treated as the ceiling; NaN in gives
/// NaN out.
// On x86-64 only the lane-by-lane definition calls it (the SIMD version runs instead).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
pub(crate) fn exp(x: f32) -> f32 {
    // Not f32::min/max, which would turn NaN into a number.
    let x = if x > EXP_CEIL { EXP_CEIL } else { x };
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
