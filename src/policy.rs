//! The softmax policy over a Q-table row, and the row's expectation under it (the V term).
//!
//! pi(a) = exp(beta * (Q_a - max)) / sum_b exp(beta * (Q_b - max)) over the finite entries of the row;
//! -inf entries (masked actions) have probability 0 and take no part in any sum, so no 0 * -inf is ever
//! formed. Subtracting the row's maximum keeps every exponent at or below 0, so rows of values near
//! -1e4 are as stable as rows near 0.
//!
//! [`exp`] is written here with plain IEEE-754 additions and multiplications (no fused multiply-add, no
//! libm call), so a draw is bit-identical on every x86-64 or ARM machine whatever the CPU features: a
//! shard run on another machine gives the same bytes.

use crate::seed::uniform_f32;
use rand_xoshiro::Xoshiro256PlusPlus;

/// exp(x) for x <= 0 to within about 2 ulp (Cephes' expf: Cody-Waite range reduction and a degree-6
/// polynomial); 0 below -87, where exp(x) is under the smallest normal f32. Exactly 1 at 0, so the row's
/// maximum always has weight 1 and the normaliser is at least 1. NaN in gives NaN out.
#[inline]
pub fn exp(x: f32) -> f32 {
    if x < -87.0 {
        return 0.0;
    }
    // Not f32::min, which would turn NaN into 0.
    let x = if x > 0.0 { 0.0 } else { x };
    // n = round(x / ln 2), exactly, by the 1.5 * 2^23 trick (ties to even, no rounding instruction).
    const ROUND: f32 = 12_582_912.0;
    let n = (x * std::f32::consts::LOG2_E + ROUND) - ROUND;
    let r = (x - n * 0.693_359_4) - n * -2.121_944_4e-4;
    let z = r * r;
    let p = (((((1.987_569_2e-4 * r + 1.398_2e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 1.666_666_5e-1) * r
        + 0.5)
        * z
        + r
        + 1.0;
    // 2^n for n in [-126, 0], built from its exponent bits.
    let scale = f32::from_bits(((n as i32 + 127) as u32) << 23);
    p * scale
}

/// The largest finite entry of `row`, or -inf if there is none.
#[inline]
pub fn row_max(row: &[f32]) -> f32 {
    row.iter()
        .copied()
        .filter(|q| q.is_finite())
        .fold(f32::NEG_INFINITY, f32::max)
}

/// The unnormalised softmax weight of one entry: 0 for a masked (-inf) entry.
#[inline]
fn weight(q: f32, max: f32, beta: f32) -> f32 {
    if q == f32::NEG_INFINITY {
        0.0
    } else {
        exp(beta * (q - max))
    }
}

/// Draws a column of `row` from the softmax policy by inverse CDF with one uniform `u` in [0, 1): the
/// first column whose running sum of weights exceeds `u` times the total. Columns of weight 0 are never
/// drawn.
pub fn sample_with(row: &[f32], beta: f32, u: f32) -> usize {
    let max = row_max(row);
    let total: f32 = row.iter().map(|&q| weight(q, max, beta)).sum();
    let target = u * total;
    let mut running = 0.0f32;
    let mut last = 0;
    for (i, &q) in row.iter().enumerate() {
        let w = weight(q, max, beta);
        if w > 0.0 {
            running += w;
            last = i;
            if running > target {
                return i;
            }
        }
    }
    // Only reached when rounding makes u * total equal to the total: the last live column.
    last
}

/// Draws a column of `row` from the softmax policy, taking exactly one 32-bit draw from `rng`.
#[inline]
pub fn sample(row: &[f32], beta: f32, rng: &mut Xoshiro256PlusPlus) -> usize {
    sample_with(row, beta, uniform_f32(rng))
}

/// The probabilities of the softmax policy over `row` (0 for masked entries). For tests and reports.
pub fn probabilities(row: &[f32], beta: f32) -> Vec<f32> {
    let max = row_max(row);
    let w: Vec<f32> = row.iter().map(|&q| weight(q, max, beta)).collect();
    let total: f32 = w.iter().sum();
    w.iter().map(|x| x / total).collect()
}

/// The expectation of the row under its own softmax policy: sum_a pi(a) Q_a over the finite entries.
/// This is V_g(g') of the update rule when `row` is the row (g', g).
pub fn expectation(row: &[f32], beta: f32) -> f32 {
    let max = row_max(row);
    let mut total = 0.0f32;
    let mut weighted = 0.0f32;
    for &q in row {
        let w = weight(q, max, beta);
        if w > 0.0 {
            total += w;
            weighted += w * q;
        }
    }
    weighted / total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_std_to_a_few_ulp() {
        let mut x = -87.0f32;
        while x <= 0.0 {
            let want = f64::from(x).exp();
            let got = f64::from(exp(x));
            assert!(
                ((got - want) / want).abs() < 4.0 * f64::from(f32::EPSILON),
                "exp({x}) = {got}, want {want}"
            );
            x += 0.001_37;
        }
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-100.0), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert!(exp(f32::NAN).is_nan());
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
        ];
        for beta in [0.0, 0.001, 1.0, 10.0, 100.0] {
            let p = probabilities(&row, beta);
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
        let row = [-1.0, -2.0, -0.5, f32::NEG_INFINITY, -3.0];
        let p = probabilities(&row, 1.0);
        let n = 100_000;
        let mut counts = [0u32; 5];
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
    fn sample_never_picks_masked_even_at_the_top_of_the_interval() {
        let row = [-1.0, f32::NEG_INFINITY, -1.0, f32::NEG_INFINITY];
        assert_eq!(sample_with(&row, 1.0, 0.0), 0);
        assert_eq!(sample_with(&row, 1.0, 1.0 - f32::EPSILON / 2.0), 2);
    }
}
