//! The definitions on one chunk of [`LANES`] entries: the exp, the maximum, the tree sum, the doubling
//! scan and the softmax weights. Each `_scalar` function is the definition written lane by lane; its
//! namesake without the suffix is the same in SIMD registers where there is an implementation.

use super::exp::exp;
use super::{LANES, Lanes};

/// [`exp`] on every lane: the definition, lane by lane.
// The definition: on x86-64 only the tests call it, beside the SIMD version they compare it with.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
pub(crate) fn exp8_scalar(x: Lanes) -> Lanes {
    let mut out = [0.0; LANES];
    for i in 0..LANES {
        out[i] = exp(x[i]);
    }
    out
}

/// [`exp`] on every lane, with SIMD where there is an implementation (bit-identical to
/// [`exp8_scalar`]).
#[inline(always)]
pub(crate) fn exp8(x: Lanes) -> Lanes {
    #[cfg(target_arch = "x86_64")]
    {
        super::sse2::exp8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        exp8_scalar(x)
    }
}

/// The larger of two numbers (written as a comparison, which is what the hardware's max does).
#[inline(always)]
pub(crate) fn larger(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The largest of 8 lanes, by a tree: the definition.
#[inline(always)]
pub(crate) fn max8_scalar(x: Lanes) -> f32 {
    let m4 = [
        larger(x[0], x[4]),
        larger(x[1], x[5]),
        larger(x[2], x[6]),
        larger(x[3], x[7]),
    ];
    let m2 = [larger(m4[0], m4[2]), larger(m4[1], m4[3])];
    larger(m2[0], m2[1])
}

/// [`max8_scalar`], with SIMD where there is an implementation.
// The definition: on x86-64 only the tests call it, beside the SIMD version they compare it with.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
pub(crate) fn max8(x: Lanes) -> f32 {
    #[cfg(target_arch = "x86_64")]
    {
        super::sse2::max8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        max8_scalar(x)
    }
}

/// The running sums of 8 lanes by the doubling scan: after the steps of 1, 2 and 4 lanes, lane i holds
/// the sum of lanes 0..=i, and lane 7 equals [`sum8`]. The definition.
#[inline(always)]
pub(crate) fn scan8_scalar(x: Lanes) -> Lanes {
    let mut p = x;
    for shift in [1, 2, 4] {
        let prev = p;
        for i in shift..LANES {
            p[i] = prev[i] + prev[i - shift];
        }
    }
    p
}

/// [`scan8_scalar`], with SIMD where there is an implementation (bit-identical for lanes >= 0, which
/// weights are: the SIMD version adds +0 where the definition adds nothing).
#[inline(always)]
pub(crate) fn scan8(x: Lanes) -> Lanes {
    #[cfg(target_arch = "x86_64")]
    {
        super::sse2::scan8(x)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        scan8_scalar(x)
    }
}

/// The sum of 8 lanes: `((x7+x6)+(x5+x4)) + ((x3+x2)+(x1+x0))`, the last lane of [`scan8`].
#[inline(always)]
pub(crate) fn sum8(x: Lanes) -> f32 {
    ((x[7] + x[6]) + (x[5] + x[4])) + ((x[3] + x[2]) + (x[1] + x[0]))
}

/// The softmax weights of one chunk: exp(beta (q - max)), 0 for -inf entries and for the lanes past
/// `len` (a short last chunk).
#[inline(always)]
pub(crate) fn weights8(q: Lanes, len: usize, max: f32, beta: f32) -> Lanes {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::{seeded_stream, uniform_f32};
    use crate::policy::exp::exp;
    use crate::policy::sse2 as simd;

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
        let mut x = 0.0f32;
        while x <= 40.0 {
            let (want, got) = (f64::from(x).exp(), f64::from(exp(x)));
            assert!(
                ((got - want) / want).abs() < 4e-7 + 7e-8 * f64::from(x),
                "exp({x}) = {got}, want {want}"
            );
            x += 0.000_731;
        }
        assert_eq!(exp(100.0), exp(40.0), "arguments above the ceiling are clamped to it");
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
        let mut rng = seeded_stream(4, 5, 6);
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
            39.9,
            40.0,
            40.1,
            1e4,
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
            assert_eq!(bits(exp8(x)), bits(exp8_scalar(x)), "exp8 {x:?}");
            assert_eq!(max8(x).to_bits(), max8_scalar(x).to_bits(), "max8 {x:?}");
            let w = exp8_scalar(x);
            assert_eq!(bits(scan8(w)), bits(scan8_scalar(w)), "scan8 {w:?}");
            assert_eq!(scan8(w)[LANES - 1].to_bits(), sum8(w).to_bits());
            let (lo, hi) = simd::load(&w);
            assert_eq!(simd::sum8v(lo, hi).to_bits(), sum8(w).to_bits(), "sum8 {w:?}");
        }
        // NaN stays NaN in both.
        assert!(exp8([f32::NAN; LANES]).iter().all(|v| v.is_nan()));
    }
}
