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
//! (`crate::kernel`, with the draws of `simd_draws`) compute with these same functions. A row is cut into chunks of `LANES` = 8
//! entries (the last one padded with weight 0):
//!
//! - `exp` uses only IEEE-754 additions, multiplications and bit operations (no fused multiply-add, no
//!   libm call), the same in every lane and on every CPU;
//! - within a chunk, sums are the tree `((x7+x6)+(x5+x4)) + ((x3+x2)+(x1+x0))` (`sum8`) and running sums
//!   are the doubling scan `scan8`, whose last lane is that same tree;
//! - chunk results are added in chunk order;
//! - a draw is [`draw_chunked`] and an expectation [`expectation_chunked`] over a row's weights, whether the weights
//!   are computed afresh (`row`) or kept beside a landmark row (`weights`).
//!
//! The 8-lane loops are written so that the compiler turns each into a few SIMD instructions, whatever
//! the target, and the kernel's draws are also written by hand for SSE2, AVX2 and AVX-512: the results are
//! bit-identical with any of them or scalar code, so a shard run on another machine gives the same bytes.
//!
//! The files: `exp` holds the exp, `lanes` the definitions on one chunk (the tree sum, the doubling
//! scan, the weights),
//! `row` the functions on a whole row that the reference agent calls, `weights` the cached weights of
//! the landmark rows (their rules of offset, rebuild, underflow and overflow, and the draw and
//! expectation over them), `sse2` the same lane operations in SIMD registers, `simd_draws`
//! the kernel's draws on them (over 8 moves, and over a landmark row's stored weights), `avx2` and
//! `avx512` the same draws on wider registers, and `isa` the choice among the three at run time (one
//! token per instruction set, and the dispatch that compiles the kernel's loop once per width).

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;
pub(crate) mod exp;
pub mod isa;
pub(crate) mod lanes;
mod row;
pub(crate) mod simd_draws;
pub(crate) mod sse2;
pub mod weights;

/// The width of a chunk: the moves of a row are exactly one chunk.
pub(crate) const LANES: usize = 8;

/// Eight lanes.
pub(crate) type Lanes = [f32; LANES];

pub use row::{
    argmax, draw_chunked, epsilon_greedy_expectation, epsilon_greedy_sample, expectation, expectation_chunked,
    mean_finite, probabilities, row_max, sample, sample_with,
};
