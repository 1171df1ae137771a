//! The policy over a whole row, as the reference agent calls it: the softmax draw by inverse CDF, its
//! probabilities and expectation, and the epsilon-greedy variant's draw and expectation. Rows are cut
//! into chunks of [`LANES`], combined in chunk order.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::lanes::{larger, scan8, sum8, weights8};
use super::{LANES, Lanes};
use crate::base::rng::uniform_f32;

/// Chunk `k` of `row`, padded with -inf, and its number of real entries.
#[inline(always)]
pub(crate) fn chunk(row: &[f32], k: usize) -> (Lanes, usize) {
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

/// Draws a column of `row` from the softmax policy by inverse CDF with one uniform `u` in [0, 1), with
/// the weights exp(beta (Q - max)) computed afresh: [`draw_chunked`] over them.
pub fn sample_with(row: &[f32], beta: f32, u: f32) -> usize {
    let max = row_max(row);
    draw_chunked(
        row.len().div_ceil(LANES),
        |k| {
            let (q, len) = chunk(row, k);
            weights8(q, len, max, beta)
        },
        u,
    )
}

/// The inverse-CDF draw over a row's weights, given chunk by chunk (`weights(k)` is chunk k, and may be
/// asked for twice): the first live column (weight above 0) whose running sum of weights exceeds `u`
/// times the total. Running sums are `scan8` within a chunk plus the sum of the chunks before it, and
/// the total is the running sum at the end of the row. If rounding leaves no column above the
/// threshold, the last live column is drawn. Columns of weight 0 (masked, or underflowed) are never
/// drawn. The one definition of a draw, for fresh and for cached weights.
#[inline(always)]
pub fn draw_chunked(chunks: usize, weights: impl Fn(usize) -> Lanes, u: f32) -> usize {
    let mut total = 0.0f32;
    for k in 0..chunks {
        total += sum8(weights(k));
    }
    let target = u * total;
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for k in 0..chunks {
        let w = weights(k);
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
/// with the weights computed afresh: [`expectation_chunked`] over them. This is V_g(g') of the update rule when `row`
/// is the row (g', g).
pub fn expectation(row: &[f32], beta: f32) -> f32 {
    let max = row_max(row);
    expectation_chunked(row.len().div_ceil(LANES), |k| {
        let (q, len) = chunk(row, k);
        (weights8(q, len, max, beta), q)
    })
}

/// The expectation of a row under the weights given chunk by chunk with its values (`chunk(k)` is
/// (weights, values) of chunk k): (sum of w Q) / (sum of w), both sums in the chunked order. The one
/// definition of the V term's arithmetic, for fresh and for cached weights.
#[inline(always)]
pub fn expectation_chunked(chunks: usize, chunk: impl Fn(usize) -> (Lanes, Lanes)) -> f32 {
    let mut total = 0.0f32;
    let mut weighted = 0.0f32;
    for k in 0..chunks {
        let (w, q) = chunk(k);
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
        crate::base::rng::uniform_below(rng, row.len() as u32) as usize
    } else {
        argmax(row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
