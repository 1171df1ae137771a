//! The cached softmax weights of the landmark rows: the policy's definition wherever calls are available.
//!
//! A landmark row (a landmark cell s, any subgoal g: 8 moves and L calls) is where thought-mode and calls
//! spend their time: every virtual transition draws over it, and every call takes the expectation of
//! one. So each such row keeps, beside its Q values, an offset `c` and its weights
//! `w_a = exp(beta (Q_a - c))` (the exp of `policy::exp`). pi(a) = w_a / sum_b w_b is the softmax
//! whatever `c` is; `c` only keeps the weights in range. The rules, the same for the reference agent
//! and the kernel (both call these functions, so both hold the same bits):
//!
//! - **Rebuild** (when a row is built, and when a rule below asks for it): `c` is the row's largest
//!   finite value, and every weight is computed afresh (the largest is exactly 1).
//! - **A new beta** (a beta schedule sets one before every episode) makes every row stale: a stale row
//!   ignores updates and is rebuilt from its values when it is next read (a draw, a V term). Rows no
//!   draw reads cost nothing, so a schedule that changes beta every episode rebuilds only the rows it
//!   draws from.
//! - **Update** of one value: `x = beta (Q_new - c)`. If `x` is above `EXP_CEIL` (40: the
//!   weight would pass e^40; or `x` is NaN), the row is rebuilt. Otherwise the one weight becomes
//!   `exp(x)`; and if that weight is below `WEIGHT_FLOOR` (2^-40) and so is the row's largest weight,
//!   the row is rebuilt too (its weights were drifting towards underflow). So the largest weight of a
//!   row always lies in [2^-40, e^40], and the total of a row of n weights in [2^-40, n e^40].
//! - **Draw** ([`sample`]) and **expectation** ([`expectation`]) are the chunked definitions of
//!   [`super::draw_chunked`] and [`super::expectation_chunked`] applied to the stored weights: no exp at all.
//!
//! What the offset costs in accuracy: a weight is exp of an argument at most 40 above 0 or 127 below
//! the row's largest, with the exp's relative error of 4e-7 + 7e-8 |x| (at most 3.2e-6 at the ceiling,
//! against 4e-7 for a fresh weight of the largest entry). A weight that underflows (x < -87) while the
//! row's largest is at least 2^-40 has a probability below e^-59 of the row's total: no 24-bit uniform
//! can draw it anyway. A draw over the 8 moves alone (off landmarks, or where calls are not available)
//! computes its weights afresh instead: one SIMD exp costs less than keeping them.

use super::exp::{EXP_CEIL, exp};
use super::lanes::{larger, weights8};
use super::row::chunk;
use super::{LANES, Lanes, row_max};
use crate::world::{Landmark, N_MOVES};

/// Below this, a row's largest weight asks for a rebuild (2^-40, about 9.1e-13).
pub(crate) const WEIGHT_FLOOR: f32 = 1.0 / 1_099_511_627_776.0;

/// Eight weights, aligned so that a chunk is one SIMD load that never straddles a cache line.
#[derive(Copy, Clone, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Chunk(pub Lanes);

/// The weights of every landmark row of one agent: the row of (the cell of landmark m, subgoal g) is row
/// m * L + g, `chunks` chunks long (8 moves and L calls, padded with weight 0 to whole chunks).
#[derive(Clone, Debug, PartialEq)]
pub struct RowWeights {
    n_landmarks: usize,
    chunks: usize,
    beta: f32,
    /// How many times beta has changed; a row built at an older count is stale.
    generation: u64,
    /// Per row: the generation it was built at.
    built: Vec<u64>,
    offsets: Vec<f32>,
    weights: Vec<Chunk>,
}

/// The generation of a row never built: no generation is ever this one.
const NEVER_BUILT: u64 = u64::MAX;

/// What [`RowWeights::set`] did: stored the one weight, found the row stale (nothing to store: it is
/// rebuilt when next read), or found that the row must be rebuilt from its values (which the caller
/// holds) with [`RowWeights::rebuild`].
#[must_use]
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Stored {
    /// The one weight was stored.
    Weight,
    /// The row is stale: it is rebuilt when next read.
    Stale,
    /// The row must be rebuilt from its values now.
    RebuildRow,
}

impl RowWeights {
    /// Room for the L x L landmark rows of a map with `n_landmarks` landmarks under `beta`, every row stale:
    /// each must be [`RowWeights::rebuild`] before it is read.
    pub fn new(n_landmarks: usize, beta: f32) -> RowWeights {
        let chunks = (N_MOVES + n_landmarks).div_ceil(LANES);
        let rows = n_landmarks * n_landmarks;
        RowWeights {
            n_landmarks,
            chunks,
            beta,
            generation: 0,
            built: vec![NEVER_BUILT; rows],
            offsets: vec![0.0; rows],
            weights: vec![Chunk([0.0; LANES]); rows * chunks],
        }
    }

    /// [`RowWeights::new`] in the memory of `self`: the same weights as `new(n_landmarks, beta)`, without
    /// allocating where `self` has room (an agent's weights reused for the next agent of a thread).
    pub fn reset(mut self, n_landmarks: usize, beta: f32) -> RowWeights {
        let chunks = (N_MOVES + n_landmarks).div_ceil(LANES);
        let rows = n_landmarks * n_landmarks;
        self.built.clear();
        self.built.resize(rows, NEVER_BUILT);
        self.offsets.clear();
        self.offsets.resize(rows, 0.0);
        self.weights.clear();
        self.weights.resize(rows * chunks, Chunk([0.0; LANES]));
        RowWeights {
            n_landmarks,
            chunks,
            beta,
            generation: 0,
            ..self
        }
    }

    /// The bytes the weights of a map with `n_landmarks` landmarks take, without building them.
    pub fn bytes_for(n_landmarks: u64) -> u64 {
        let chunks = (N_MOVES as u64 + n_landmarks).div_ceil(LANES as u64);
        // Per row: its weights, its offset and its generation.
        n_landmarks * n_landmarks * ((chunks * LANES as u64 + 1) * std::mem::size_of::<f32>() as u64 + 8)
    }

    /// The beta the weights are computed with.
    pub fn beta(&self) -> f32 {
        self.beta
    }

    /// Takes a new beta; if it differs from the old one, every row is stale from now on.
    pub fn set_beta(&mut self, beta: f32) {
        if beta.to_bits() != self.beta.to_bits() {
            self.beta = beta;
            self.generation += 1;
        }
    }

    /// Whether the row of (m, g) was built under the current beta; a stale row must be rebuilt before
    /// it is read.
    #[inline(always)]
    pub fn is_current(&self, m: Landmark, g: Landmark) -> bool {
        self.built[self.index(m, g)] == self.generation
    }

    /// Whether the row of (m, g) has never been built and beta has never changed: its weights, built
    /// now, would be those of its values when the weights were made, so a caller that builds rows on
    /// first use must build it before one of its values changes.
    #[inline(always)]
    pub fn untouched(&self, m: Landmark, g: Landmark) -> bool {
        self.generation == 0 && self.built[self.index(m, g)] == NEVER_BUILT
    }

    #[inline(always)]
    fn index(&self, m: Landmark, g: Landmark) -> usize {
        m.index() * self.n_landmarks + g.index()
    }

    /// The weights of the row of (the cell of landmark m, subgoal g), whole chunks. The row must be
    /// current ([`RowWeights::is_current`]).
    #[inline(always)]
    pub fn row(&self, m: Landmark, g: Landmark) -> &[Chunk] {
        let r = self.index(m, g);
        debug_assert_eq!(self.built[r], self.generation, "a stale row is read");
        &self.weights[r * self.chunks..(r + 1) * self.chunks]
    }

    /// The row's offset c.
    pub fn offset(&self, m: Landmark, g: Landmark) -> f32 {
        self.offsets[self.index(m, g)]
    }

    /// Rebuilds the row of (m, g) from its values `q` (8 + L of them): c = the largest finite value, every
    /// weight afresh.
    pub fn rebuild(&mut self, m: Landmark, g: Landmark, q: &[f32]) {
        debug_assert_eq!(q.len(), N_MOVES + self.n_landmarks);
        let r = self.index(m, g);
        let c = row_max(q);
        self.offsets[r] = c;
        self.built[r] = self.generation;
        let beta = self.beta;
        let row = &mut self.weights[r * self.chunks..(r + 1) * self.chunks];
        // The fresh weights, chunk by chunk: the very weights of `super::sample_with` (and lane for lane
        // those of `weight`, the exp being the same in SIMD registers).
        for (k, w) in row.iter_mut().enumerate() {
            let (lanes, len) = chunk(q, k);
            w.0 = weights8(lanes, len, c, beta);
        }
    }

    /// Records the new value `q` of column `col` of the row of (m, g): [`Stored::Weight`],
    /// [`Stored::Stale`] if a new beta made the row stale, or [`Stored::RebuildRow`] if the rules ask for
    /// it to be rebuilt (see the module's doc).
    #[inline]
    pub fn set(&mut self, m: Landmark, g: Landmark, col: usize, q: f32) -> Stored {
        let r = self.index(m, g);
        if self.built[r] != self.generation {
            return Stored::Stale;
        }
        let x = self.beta * (q - self.offsets[r]);
        // Also NaN: a non-finite value ends the run, and a rebuild keeps the row well-defined until then.
        if x > EXP_CEIL || x.is_nan() {
            return Stored::RebuildRow;
        }
        let w = exp(x);
        let row = &mut self.weights[r * self.chunks..(r + 1) * self.chunks];
        row[col / LANES].0[col % LANES] = w;
        if w < WEIGHT_FLOOR && largest(row) < WEIGHT_FLOOR {
            return Stored::RebuildRow;
        }
        Stored::Weight
    }
}

/// The largest weight of a row (exact, so its order does not matter).
fn largest(row: &[Chunk]) -> f32 {
    row.iter().flat_map(|c| c.0).fold(0.0, larger)
}

/// Draws a column from a row's stored weights with one uniform `u` in [0, 1): [`super::draw_chunked`] over them.
pub fn sample(w: &[Chunk], u: f32) -> usize {
    super::draw_chunked(w.len(), |k| w[k].0, u)
}

/// The expectation of the row `q` (its values, `width` of them) under its stored weights `w`:
/// [`super::expectation_chunked`] over them.
pub fn expectation(w: &[Chunk], q: &[f32]) -> f32 {
    super::expectation_chunked(w.len(), |k| (w[k].0, chunk(q, k).0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy;

    const M: Landmark = Landmark(1);
    const G: Landmark = Landmark(0);

    /// The weights of a map with `q.len() - 8` landmarks, whose row (M, G) holds `q`.
    fn cache(q: &[f32], beta: f32) -> RowWeights {
        let mut w = RowWeights::new(q.len() - N_MOVES, beta);
        w.rebuild(M, G, q);
        w
    }

    /// Sets column `col` of `q` to `v` as an agent does: the value, then its weight (rebuilding if asked).
    fn set(w: &mut RowWeights, q: &mut [f32], col: usize, v: f32) -> Stored {
        q[col] = v;
        let stored = w.set(M, G, col, v);
        if stored == Stored::RebuildRow {
            w.rebuild(M, G, q);
        }
        stored
    }

    #[test]
    fn a_rebuilt_row_holds_the_fresh_weights_and_draws_as_the_fresh_policy() {
        let q: Vec<f32> = (0..28).map(|i| -50.0 + (i as f32 * 0.37).sin() * 3.0).collect();
        for beta in [0.0, 0.001, 0.5, 1.0, 3.0, 100.0] {
            let w = cache(&q, beta);
            assert_eq!(w.offset(M, G), row_max(&q));
            for u in [0.0, 0.1, 0.5, 0.77, 0.999_999_9] {
                assert_eq!(
                    sample(w.row(M, G), u),
                    policy::sample_with(&q, beta, u),
                    "beta {beta} u {u}"
                );
            }
            assert_eq!(
                expectation(w.row(M, G), &q).to_bits(),
                policy::expectation(&q, beta).to_bits()
            );
        }
    }

    #[test]
    fn updates_keep_the_policy_of_the_values() {
        // A long random walk of values: after every update the cached probabilities equal the fresh ones
        // to the exp's accuracy, and the expectation likewise.
        let mut rng = crate::base::rng::seeded_stream(3, 1, 4);
        for beta in [0.001, 0.1, 1.0, 10.0, 100.0] {
            let mut q = vec![-50.0f32; 20];
            let mut w = cache(&q, beta);
            let mut rebuilds = 0;
            for step in 0..20_000 {
                let col = crate::base::rng::uniform_below(&mut rng, 20) as usize;
                let drift = if step < 10_000 { 0.3 } else { -0.3 };
                let v = q[col] + drift + (crate::base::rng::uniform_f32(&mut rng) - 0.5) / beta.max(0.1);
                rebuilds += usize::from(set(&mut w, &mut q, col, v) == Stored::RebuildRow);
                let total: f64 = w.row(M, G).iter().flat_map(|c| c.0).map(f64::from).sum();
                let fresh = policy::probabilities(&q, beta);
                let largest = fresh.iter().copied().fold(0.0, f32::max);
                for (i, p) in fresh.iter().enumerate() {
                    let cached = f64::from(w.row(M, G)[i / LANES].0[i % LANES]) / total;
                    assert!(
                        (cached - f64::from(*p)).abs() <= 1e-5 * f64::from(largest) + 1e-12,
                        "beta {beta} step {step} column {i}: cached {cached}, fresh {p}"
                    );
                }
                let (e, f) = (expectation(w.row(M, G), &q), policy::expectation(&q, beta));
                assert!(
                    (e - f).abs() <= 1e-4 * f.abs().max(1.0),
                    "beta {beta} step {step}: {e} vs {f}"
                );
            }
            // The walk takes each value ~300 up and back down: for beta >= 1 that is past the ceiling
            // and the floor, so the rules must have fired, but for few of the 20,000 updates (778 at
            // beta 100, 8 at beta 1).
            assert!(rebuilds < 1_000, "beta {beta}: {rebuilds} rebuilds");
            assert!(beta < 1.0 || rebuilds > 0, "beta {beta}: no rebuild");
        }
    }

    #[test]
    fn a_weight_past_the_ceiling_rebuilds_the_row() {
        let mut q = vec![-50.0f32; 12];
        let mut w = cache(&q, 1.0);
        assert_eq!(set(&mut w, &mut q, 3, -10.5), Stored::Weight, "x = 39.5 is kept");
        assert_eq!(w.offset(M, G), -50.0);
        assert_eq!(
            set(&mut w, &mut q, 4, -9.0),
            Stored::RebuildRow,
            "x = 41 is past the ceiling"
        );
        assert_eq!(w.offset(M, G), -9.0);
        assert_eq!(w.row(M, G)[0].0[4], 1.0);
        // NaN rebuilds as well, and nothing panics.
        assert_eq!(set(&mut w, &mut q, 5, f32::NAN), Stored::RebuildRow);
    }

    #[test]
    fn a_row_whose_largest_weight_falls_below_the_floor_is_rebuilt() {
        let mut q = vec![
            -50.0f32, -60.0, -70.0, -200.0, -200.0, -200.0, -200.0, -200.0, -200.0, -200.0,
        ];
        let mut w = cache(&q, 1.0);
        // Column 0 falls, but column 1 keeps a weight of e^-10: no rebuild.
        assert_eq!(set(&mut w, &mut q, 0, -90.0), Stored::Weight);
        // Column 1 falls too: the largest weight is now e^-20, still above 2^-40 (e^-27.7).
        assert_eq!(set(&mut w, &mut q, 1, -70.0), Stored::Weight);
        assert_eq!(set(&mut w, &mut q, 2, -80.0), Stored::Weight);
        // And once every weight is below 2^-40, the row is rebuilt at the new largest value.
        assert_eq!(set(&mut w, &mut q, 1, -95.0), Stored::RebuildRow);
        assert_eq!(w.offset(M, G), -80.0);
        assert_eq!(w.row(M, G)[0].0[2], 1.0);
    }

    #[test]
    fn a_reset_table_equals_a_new_one() {
        let q: Vec<f32> = (0..28).map(|i| -50.0 + i as f32 * 0.25).collect();
        let mut used = RowWeights::new(20, 1.0);
        used.rebuild(Landmark(3), Landmark(4), &q);
        used.set_beta(2.0);
        assert_eq!(used.clone().reset(20, 0.5), RowWeights::new(20, 0.5));
        assert_eq!(used.clone().reset(7, 1.0), RowWeights::new(7, 1.0));
        assert_eq!(RowWeights::new(3, 1.0).reset(30, 1.0), RowWeights::new(30, 1.0));
    }

    #[test]
    fn a_new_beta_makes_every_row_stale_until_it_is_rebuilt() {
        let mut q = vec![-1.0; 10];
        let mut w = cache(&q, 1.0);
        w.set_beta(1.0);
        assert!(w.is_current(M, G), "the same beta changes nothing");
        w.set_beta(2.0);
        assert_eq!(w.beta(), 2.0);
        assert!(!w.is_current(M, G));
        // An update of a stale row leaves it stale; its rebuild uses the new beta.
        assert_eq!(set(&mut w, &mut q, 0, -2.0), Stored::Stale);
        assert!(!w.is_current(M, G));
        w.rebuild(M, G, &q);
        assert!(w.is_current(M, G));
        assert_eq!(w.offset(M, G), -1.0);
        assert_eq!(w.row(M, G)[0].0[0], exp(-2.0));
        // The paper's maze: 400 rows of 28 weights in 4 chunks, an offset and a generation each.
        assert_eq!(RowWeights::bytes_for(20), 400 * (33 * 4 + 8));
        // A new row is stale, and untouched until it is built or beta changes.
        let (m, g) = (Landmark(19), Landmark(19));
        let mut fresh = RowWeights::new(20, 1.0);
        assert!(!fresh.is_current(m, g) && fresh.untouched(m, g));
        fresh.rebuild(m, g, &[-1.0; 28]);
        assert!(fresh.is_current(m, g) && !fresh.untouched(m, g));
        assert_eq!(fresh.row(m, g).len(), 4);
        let mut annealed = RowWeights::new(20, 1.0);
        annealed.set_beta(2.0);
        assert!(
            !annealed.untouched(m, g),
            "after a new beta a row is stale, as a built one would be"
        );
    }
}
