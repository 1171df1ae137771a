//! The fast kernel: the same agent as [`crate::agent`] (Fig. 3, transition for transition, random draw
//! for random draw), laid out and specialised for speed. `rgoal run`, `sweep` and `reproduce` use it;
//! `tests/kernel.rs` checks that it gives bit-identical trajectories and tables to the reference.
//!
//! What differs from the reference, and why:
//! - **Layout.** The 8 move values of every (s, g) are one 32-byte aligned block at index s * L + g, so
//!   the row of the next state is one multiply-add away from (s', g') with no table lookup on the
//!   critical path, and is one SIMD load. The call values of landmark cells live in a second block,
//!   (landmark, g, m). Together they are the reference table's entries (242,560 bytes on the paper maze).
//! - **The common choice.** Off landmarks, or when calls are not available, a choice is a softmax over
//!   one 8-lane block: [`sample8`], the reference's [`policy::sample_with`] specialised to 8 live
//!   lanes, built from the same [`policy`] lane functions, so the same bits come out.
//! - **The rare paths** (a choice with calls available, the V term of a call) copy the split row into a
//!   scratch row and call the reference's own policy functions on it.

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{AgentParams, EpisodeEnd, EpisodeLimits, EpisodeOutcome, Learner, Mode, Observer, Transition};
use crate::env::{Env, Move, N_MOVES};
use crate::maze::{Cell, Landmark};
use crate::policy::{self, LANES, Lanes};
use crate::qtable::{Action, QInit, QTable};
use crate::seed::uniform_f32;

/// An episode in progress: where Fig. 3's loop stands (see [`Kernel::begin`] and [`Kernel::proceed`]).
#[derive(Clone, Debug)]
pub struct Ongoing {
    s: u32,
    g: u32,
    a: Code,
    goal_cell: u32,
    mode: Mode,
    limits: EpisodeLimits,
    out: EpisodeOutcome,
}

/// The 8 move values of one (s, g), aligned so that they are one SIMD load.
#[derive(Copy, Clone, Debug, PartialEq)]
#[repr(C, align(32))]
struct Block(Lanes);

/// An action encoded as a small integer: 0..8 the moves, 8 + m the call of landmark m, RET.
type Code = u32;
const RET: Code = u32::MAX;

/// No landmark on this cell.
const NONE: u32 = u32::MAX;

/// One agent of the fast kernel.
#[derive(Clone, Debug)]
pub struct Kernel<'e> {
    env: &'e Env,
    params: AgentParams,
    n_landmarks: usize,
    /// `moves[s * L + g]`: the move values of (s, g).
    moves: Vec<Block>,
    /// `calls[(landmark(s) * L + g) * stride + m]`: Q(s, g, C_m) for landmark cells s. Each row is padded
    /// with -inf to `stride`, a multiple of 8, so that it is whole 8-lane chunks; the reference pads its
    /// last chunk with -inf in the same way.
    calls: Vec<f32>,
    /// The padded length of a call row.
    stride: usize,
    /// Per cell: its landmark, or NONE.
    landmark_of: Vec<u32>,
    /// Per landmark: its cell.
    cell_of: Vec<u32>,
    /// `step[s * 8 + m]`: the next cell and the reward of move m from s (the environment's tables, packed
    /// together so that a move is one load).
    step: Vec<(u32, f32)>,
    stack: Vec<u32>,
    /// The stackless variant's count of calls made since the subgoal was last reset to the goal.
    open_calls: u32,
    /// The goal G of the episode in progress (the stackless variant returns to it).
    goal: u32,
    /// A whole row (moves then calls) for the rare paths that use the reference's policy functions.
    scratch: Vec<f32>,
}

/// Softmax draw over 8 live lanes with uniform `u`: [`policy::sample_with`] for a row of 8 finite
/// entries, bit for bit (the total is the scan's last lane, the same tree as `sum8`, and 0 + x = x).
/// This is the definition; [`sample8`] is the same in SIMD registers.
#[inline(always)]
pub fn sample8_lanes(q: Lanes, beta: f32, u: f32) -> usize {
    let max = policy::max8_lanes(q);
    let w = policy::weights8(q, LANES, max, beta);
    let p = policy::scan8_lanes(w);
    let target = u * p[LANES - 1];
    let mut above = 0u32;
    let mut live = 0u32;
    for i in 0..LANES {
        above |= u32::from(w[i] > 0.0 && p[i] > target) << i;
        live |= u32::from(w[i] > 0.0) << i;
    }
    if above != 0 {
        above.trailing_zeros() as usize
    } else {
        31 - live.leading_zeros() as usize
    }
}

/// [`sample8_lanes`] kept in SIMD registers from the load to the choice.
#[inline(always)]
pub fn sample8(q: &Lanes, beta: f32, u: f32) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::*;
        use policy::simd;
        let (lo, hi) = simd::load(q);
        // SAFETY: SSE2 is always available on x86_64.
        unsafe {
            let max = simd::max8v(lo, hi);
            let max = _mm_shuffle_ps::<0>(max, max);
            let b = _mm_set1_ps(beta);
            let wl = simd::exp4(_mm_mul_ps(b, _mm_sub_ps(lo, max)));
            let wh = simd::exp4(_mm_mul_ps(b, _mm_sub_ps(hi, max)));
            let (pl, ph) = simd::scan8v(wl, wh);
            let total = _mm_shuffle_ps::<0b11_11_11_11>(ph, ph);
            let target = _mm_mul_ps(_mm_set1_ps(u), total);
            let zero = _mm_setzero_ps();
            let live_l = _mm_cmpgt_ps(wl, zero);
            let live_h = _mm_cmpgt_ps(wh, zero);
            let above_l = _mm_and_ps(live_l, _mm_cmpgt_ps(pl, target));
            let above_h = _mm_and_ps(live_h, _mm_cmpgt_ps(ph, target));
            let above = (_mm_movemask_ps(above_l) | (_mm_movemask_ps(above_h) << 4)) as u32;
            if above != 0 {
                return above.trailing_zeros() as usize;
            }
            let live = (_mm_movemask_ps(live_l) | (_mm_movemask_ps(live_h) << 4)) as u32;
            31 - live.leading_zeros() as usize
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        sample8_lanes(*q, beta, u)
    }
}

/// The most chunks a row may have for the split-row functions to work on the stack (8 moves and up to
/// 56 calls); larger rows use the reference's functions on a scratch copy.
const MAX_CHUNKS: usize = 8;

/// Chunk k of the row [moves | calls] for a call row padded to whole chunks with -inf.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn split_chunk(moves: &Lanes, calls: &[f32], k: usize) -> Lanes {
    if k == 0 {
        *moves
    } else {
        calls[(k - 1) * LANES..k * LANES]
            .try_into()
            .expect("call rows are whole chunks")
    }
}

/// The chunks of [moves | calls] in SIMD registers (lanes 0-3, lanes 4-7 of each), their number, and
/// the row's maximum, combined chunk by chunk as [`policy::sample_with`] combines them.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn split_load(
    moves: &Lanes,
    calls: &[f32],
) -> (
    usize,
    [core::arch::x86_64::__m128; MAX_CHUNKS],
    [core::arch::x86_64::__m128; MAX_CHUNKS],
    f32,
) {
    use core::arch::x86_64::*;
    use policy::simd;
    let chunks = 1 + calls.len() / LANES;
    // SAFETY: SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut ql, mut qh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut max = f32::NEG_INFINITY;
    for k in 0..chunks {
        (ql[k], qh[k]) = simd::load(&split_chunk(moves, calls, k));
        // SAFETY: as above.
        let m = unsafe { _mm_cvtss_f32(simd::max8v(ql[k], qh[k])) };
        max = if m > max { m } else { max };
    }
    (chunks, ql, qh, max)
}

/// The inverse-CDF choice of [`policy::sample_with`] over a row's chunk weights (lanes 0-3, lanes 4-7 of
/// each) with their total: the first live column whose running sum exceeds `u` times the total, else the
/// last live column. Shared by the SSE2 and AVX2 draws, which differ only in how they get the weights.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn select_split(wl: &[core::arch::x86_64::__m128], wh: &[core::arch::x86_64::__m128], total: f32, u: f32) -> usize {
    use core::arch::x86_64::*;
    use policy::simd;
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let (zero, target) = unsafe { (_mm_setzero_ps(), _mm_set1_ps(u * total)) };
    let mut carry = 0.0f32;
    let mut last_live = 0;
    for (k, (&wl, &wh)) in wl.iter().zip(wh).enumerate() {
        let (pl, ph) = simd::scan8v(wl, wh);
        unsafe {
            let c = _mm_set1_ps(carry);
            let live_l = _mm_cmpgt_ps(wl, zero);
            let live_h = _mm_cmpgt_ps(wh, zero);
            let above_l = _mm_and_ps(live_l, _mm_cmpgt_ps(_mm_add_ps(c, pl), target));
            let above_h = _mm_and_ps(live_h, _mm_cmpgt_ps(_mm_add_ps(c, ph), target));
            let above = (_mm_movemask_ps(above_l) | (_mm_movemask_ps(above_h) << 4)) as u32;
            if above != 0 {
                return k * LANES + above.trailing_zeros() as usize;
            }
            let live = (_mm_movemask_ps(live_l) | (_mm_movemask_ps(live_h) << 4)) as u32;
            if live != 0 {
                last_live = k * LANES + 31 - live.leading_zeros() as usize;
            }
            carry += _mm_cvtss_f32(_mm_shuffle_ps::<0b11_11_11_11>(ph, ph));
        }
    }
    last_live
}

/// Whether the split-row functions use AVX2: where the CPU has it, unless the environment variable
/// `RGOAL_SIMD=sse2` asks for the baseline (the determinism check runs both). The bits are the same.
#[cfg(target_arch = "x86_64")]
pub fn uses_avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| {
        std::is_x86_feature_detected!("avx2") && std::env::var("RGOAL_SIMD").map_or(true, |v| v != "sse2")
    })
}

/// [`policy::sample_with`] over the row [moves | calls] (call row padded to whole chunks), in SIMD
/// registers: lane by lane the operations of [`policy::sample_with`] on the concatenated row.
#[cfg(target_arch = "x86_64")]
pub fn sample_split(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    if uses_avx2() {
        // SAFETY: the CPU has AVX2.
        unsafe { sample_split_avx2(moves, calls, beta, u) }
    } else {
        sample_split_sse2(moves, calls, beta, u)
    }
}

/// [`policy::expectation`] over the row [moves | calls] in SIMD registers: lane by lane its operations
/// on the concatenated row.
#[cfg(target_arch = "x86_64")]
pub fn expectation_split(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    if uses_avx2() {
        // SAFETY: the CPU has AVX2.
        unsafe { expectation_split_avx2(moves, calls, beta) }
    } else {
        expectation_split_sse2(moves, calls, beta)
    }
}

/// The chunks of [moves | calls] in AVX registers, their number and the row's maximum, as
/// [`split_load`] finds them.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn split_load_avx2(moves: &Lanes, calls: &[f32]) -> (usize, [core::arch::x86_64::__m256; MAX_CHUNKS], f32) {
    use core::arch::x86_64::*;
    use policy::simd;
    let chunks = 1 + calls.len() / LANES;
    let mut q = [_mm256_setzero_ps(); MAX_CHUNKS];
    let mut max = f32::NEG_INFINITY;
    debug_assert_eq!(calls.len() % LANES, 0);
    for (k, qk) in q.iter_mut().enumerate().take(chunks) {
        // Straight from the row (a copy first would be two half stores that one wide load cannot take
        // from the store buffer). SAFETY: chunk 0 is the 8 moves, chunk k > 0 the 8 calls at (k - 1) * 8,
        // in bounds because the call row is whole chunks.
        let from = if k == 0 {
            moves.as_ptr()
        } else {
            unsafe { calls.as_ptr().add((k - 1) * LANES) }
        };
        *qk = unsafe { _mm256_loadu_ps(from) };
        let m = _mm_cvtss_f32(simd::max8v(
            _mm256_castps256_ps128(*qk),
            _mm256_extractf128_ps::<1>(*qk),
        ));
        max = if m > max { m } else { max };
    }
    (chunks, q, max)
}

/// [`sample_split_sse2`] with the weights of each chunk computed in one AVX register: the same lane
/// operations, so the same draw.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn sample_split_avx2(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    use core::arch::x86_64::*;
    use policy::{avx2, simd};
    // SAFETY (the calls below): the CPU has AVX2, as this function's caller promised.
    let (chunks, q, max) = unsafe { split_load_avx2(moves, calls) };
    let zero = _mm_setzero_ps();
    let (mut wl, mut wh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut total = 0.0f32;
    for k in 0..chunks {
        let w = unsafe { avx2::weights8w(q[k], max, beta) };
        (wl[k], wh[k]) = (_mm256_castps256_ps128(w), _mm256_extractf128_ps::<1>(w));
        total += simd::sum8v(wl[k], wh[k]);
    }
    select_split(&wl[..chunks], &wh[..chunks], total, u)
}

/// [`expectation_split_sse2`] with weights and products in AVX registers: the same lane operations.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn expectation_split_avx2(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    use core::arch::x86_64::*;
    use policy::{avx2, simd};
    // SAFETY (the calls below): the CPU has AVX2, as this function's caller promised.
    let (chunks, q, max) = unsafe { split_load_avx2(moves, calls) };
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for &qk in &q[..chunks] {
        let w = unsafe { avx2::weights8w(qk, max, beta) };
        total += simd::sum8v(_mm256_castps256_ps128(w), _mm256_extractf128_ps::<1>(w));
        // w Q where w > 0, else 0: never 0 * -inf.
        let x = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OS>(w, _mm256_setzero_ps()),
            _mm256_mul_ps(w, qk),
        );
        weighted += simd::sum8v(_mm256_castps256_ps128(x), _mm256_extractf128_ps::<1>(x));
    }
    weighted / total
}

/// [`policy::sample_with`] over the row [moves | calls] with SSE2 (every x86-64 CPU).
#[cfg(target_arch = "x86_64")]
pub fn sample_split_sse2(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    use core::arch::x86_64::*;
    use policy::simd;
    let (chunks, ql, qh, max) = split_load(moves, calls);
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut wl, mut wh) = ([zero; MAX_CHUNKS], [zero; MAX_CHUNKS]);
    let mut total = 0.0f32;
    for k in 0..chunks {
        (wl[k], wh[k]) = simd::weights8v(ql[k], qh[k], max, beta);
        total += simd::sum8v(wl[k], wh[k]);
    }
    select_split(&wl[..chunks], &wh[..chunks], total, u)
}

/// [`policy::expectation`] over the row [moves | calls] with SSE2 (every x86-64 CPU).
#[cfg(target_arch = "x86_64")]
pub fn expectation_split_sse2(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    use core::arch::x86_64::*;
    use policy::simd;
    let (chunks, ql, qh, max) = split_load(moves, calls);
    // SAFETY (all intrinsics below): SSE2 is always available on x86_64.
    let zero = unsafe { _mm_setzero_ps() };
    let (mut total, mut weighted) = (0.0f32, 0.0f32);
    for k in 0..chunks {
        let (wl, wh) = simd::weights8v(ql[k], qh[k], max, beta);
        total += simd::sum8v(wl, wh);
        unsafe {
            // w Q where w > 0, else 0: never 0 * -inf.
            let xl = _mm_and_ps(_mm_cmpgt_ps(wl, zero), _mm_mul_ps(wl, ql[k]));
            let xh = _mm_and_ps(_mm_cmpgt_ps(wh, zero), _mm_mul_ps(wh, qh[k]));
            weighted += simd::sum8v(xl, xh);
        }
    }
    weighted / total
}

/// On other CPUs: the reference's own functions on the row [moves | calls]. The call row's -inf
/// padding only adds chunks of weight 0 (sums of +0), so the bits are the reference's.
#[cfg(not(target_arch = "x86_64"))]
pub fn sample_split(moves: &Lanes, calls: &[f32], beta: f32, u: f32) -> usize {
    policy::sample_with(&[&moves[..], calls].concat(), beta, u)
}

#[cfg(not(target_arch = "x86_64"))]
pub fn expectation_split(moves: &Lanes, calls: &[f32], beta: f32) -> f32 {
    policy::expectation(&[&moves[..], calls].concat(), beta)
}

impl<'e> Kernel<'e> {
    /// A new agent whose table is initialised exactly as the reference's, from the same draws.
    pub fn new(env: &'e Env, params: AgentParams, init: QInit, rng: &mut Xoshiro256PlusPlus) -> Kernel<'e> {
        Kernel::from_table(env, params, &QTable::new(env, init, rng))
    }

    /// An agent with the values of a reference-layout table.
    pub fn from_table(env: &'e Env, params: AgentParams, q: &QTable) -> Kernel<'e> {
        let maze = env.maze();
        let l = maze.n_landmarks();
        let stride = l.div_ceil(LANES) * LANES;
        let mut moves = Vec::with_capacity(maze.n_cells() * l);
        let mut calls = Vec::with_capacity(l * l * stride);
        for s in maze.cells() {
            for g in maze.landmarks() {
                let row = q.row(s, g);
                moves.push(Block(row[..N_MOVES].try_into().expect("a row starts with the 8 moves")));
                if maze.landmark_at(s).is_some() {
                    calls.extend_from_slice(&row[N_MOVES..]);
                    calls.extend(std::iter::repeat_n(f32::NEG_INFINITY, stride - l));
                }
            }
        }
        Kernel {
            env,
            params,
            n_landmarks: l,
            moves,
            calls,
            stride,
            landmark_of: maze
                .cells()
                .map(|c| maze.landmark_at(c).map_or(NONE, |l| l.0))
                .collect(),
            cell_of: maze.landmarks().map(|l| maze.landmark_cell(l).0).collect(),
            step: maze
                .cells()
                .flat_map(|c| Move::ALL.map(|m| env.step(c, m)))
                .map(|(c, r)| (c.0, r))
                .collect(),
            stack: Vec::with_capacity(params.depth.min(1024) as usize),
            open_calls: 0,
            goal: 0,
            scratch: Vec::with_capacity(N_MOVES + l),
        }
    }

    /// The values in the reference layout.
    pub fn to_table(&self) -> QTable {
        let maze = self.env.maze();
        let mut q = QTable::new(
            self.env,
            QInit { value: 0.0, noise: 0.0 },
            &mut crate::seed::run_rng(0, 0, 0),
        );
        for s in maze.cells() {
            for g in maze.landmarks() {
                let row = q.row_mut(s, g);
                row[..N_MOVES].copy_from_slice(&self.moves[self.block(s.0, g.0)].0);
                if let Some(lm) = maze.landmark_at(s) {
                    row[N_MOVES..].copy_from_slice(self.call_row(lm.0, g.0));
                }
            }
        }
        q
    }

    #[inline(always)]
    fn block(&self, s: u32, g: u32) -> usize {
        s as usize * self.n_landmarks + g as usize
    }

    /// The move values of (s, g).
    #[inline(always)]
    fn move_row(&self, s: u32, g: u32) -> &Block {
        let b = self.block(s, g);
        debug_assert!(b < self.moves.len());
        // SAFETY: every s the kernel holds is a cell of the map (from `step` or `cell_of`, both built from
        // it) and every g a landmark (< L), so s * L + g < cells * L = moves.len().
        unsafe { self.moves.get_unchecked(b) }
    }

    #[inline(always)]
    fn move_row_mut(&mut self, s: u32, g: u32) -> &mut Block {
        let b = self.block(s, g);
        debug_assert!(b < self.moves.len());
        // SAFETY: as in `move_row`.
        unsafe { self.moves.get_unchecked_mut(b) }
    }

    /// The call values of (landmark lm, g), without the padding.
    #[inline(always)]
    fn call_row(&self, lm: u32, g: u32) -> &[f32] {
        &self.padded_call_row(lm, g)[..self.n_landmarks]
    }

    /// The call values of (landmark lm, g) with their -inf padding: whole chunks.
    #[inline(always)]
    fn padded_call_row(&self, lm: u32, g: u32) -> &[f32] {
        let o = (lm as usize * self.n_landmarks + g as usize) * self.stride;
        &self.calls[o..o + self.stride]
    }

    /// Q(s, g, a) for an encoded action (RET is 0).
    #[inline(always)]
    fn value(&self, s: u32, g: u32, a: Code) -> f32 {
        if a == RET {
            0.0
        } else if (a as usize) < N_MOVES {
            self.move_row(s, g).0[a as usize]
        } else {
            self.call_row(self.landmark_of[s as usize], g)[a as usize - N_MOVES]
        }
    }

    #[inline(always)]
    fn value_mut(&mut self, s: u32, g: u32, a: Code) -> &mut f32 {
        if (a as usize) < N_MOVES {
            let b = self.block(s, g);
            &mut self.moves[b].0[a as usize]
        } else {
            let o = (self.landmark_of[s as usize] as usize * self.n_landmarks + g as usize) * self.stride;
            &mut self.calls[o + a as usize - N_MOVES]
        }
    }

    /// Copies the whole row (s, g) of a landmark cell into the scratch row.
    fn fill_scratch(&mut self, s: u32, g: u32) {
        let lm = self.landmark_of[s as usize];
        let b = self.block(s, g);
        let o = (lm as usize * self.n_landmarks + g as usize) * self.stride;
        self.scratch.clear();
        self.scratch.extend_from_slice(&self.moves[b].0);
        self.scratch.extend_from_slice(&self.calls[o..o + self.n_landmarks]);
    }

    /// The reference's `choose`: the softmax over the available actions of (s, g).
    #[inline(always)]
    fn choose(&mut self, s: u32, g: u32, calls_enabled: bool, rng: &mut Xoshiro256PlusPlus) -> Code {
        let u = uniform_f32(rng);
        let open = if self.params.variant.stack {
            self.stack.len() as u64
        } else {
            u64::from(self.open_calls)
        };
        let calls = calls_enabled && self.landmark_of[s as usize] != NONE && open < u64::from(self.params.depth);
        if !calls {
            return sample8(&self.move_row(s, g).0, self.params.beta, u) as Code;
        }
        if self.n_landmarks.div_ceil(LANES) < MAX_CHUNKS {
            let lm = self.landmark_of[s as usize];
            return sample_split(&self.move_row(s, g).0, self.padded_call_row(lm, g), self.params.beta, u) as Code;
        }
        self.fill_scratch(s, g);
        policy::sample_with(&self.scratch, self.params.beta, u) as Code
    }

    /// V_g(g'), as the reference computes it.
    fn v_term(&mut self, g: u32, g2: u32) -> f32 {
        if g2 == g {
            return 0.0;
        }
        let cell = self.cell_of[g2 as usize];
        if self.n_landmarks.div_ceil(LANES) < MAX_CHUNKS {
            return expectation_split(&self.move_row(cell, g).0, self.padded_call_row(g2, g), self.params.beta);
        }
        self.fill_scratch(cell, g);
        policy::expectation(&self.scratch, self.params.beta)
    }

    /// The stackless variant's V term, as the reference computes it: V_G(g') - V_G(g), with V_G(G) = 0.
    fn v_term_stackless(&mut self, g: u32, g2: u32) -> f32 {
        if g2 == g {
            return 0.0;
        }
        let goal = self.goal;
        self.v_term(goal, g2) - self.v_term(goal, g)
    }

    fn decode(a: Code) -> Action {
        if a == RET {
            Action::Ret
        } else {
            Action::from_column(a as usize)
        }
    }

    /// Starts Fig. 3's EPISODE(S, G, think-flag): the episode in progress, or its outcome if it ends before
    /// its first transition (a start on the goal).
    pub fn begin(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<Ongoing, EpisodeOutcome> {
        let goal_cell = self.cell_of[goal.index()];
        let out = EpisodeOutcome {
            end: EpisodeEnd::Goal,
            steps: 0,
            virtual_transitions: 0,
            calls: 0,
            fault: None,
        };
        self.stack.clear();
        self.open_calls = 0;
        self.goal = goal.0;
        if start.0 == goal_cell {
            return Err(out);
        }
        let a = self.choose(start.0, goal.0, limits.calls, rng);
        Ok(Ongoing {
            s: start.0,
            g: goal.0,
            a,
            goal_cell,
            mode,
            limits,
            out,
        })
    }

    /// Goes on with an episode: at most `fast_steps` steps of the fast path, or one transition of the
    /// general body. The episode's outcome when it ended, else `None` with `ep` saved where it stands.
    /// Either way the transitions are those of Fig. 3's loop, one after the other.
    #[inline(always)]
    pub fn proceed<O: Observer>(
        &mut self,
        ep: &mut Ongoing,
        fast_steps: u64,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> Option<EpisodeOutcome> {
        let Ongoing {
            s: ep_s,
            g: ep_g,
            a: ep_a,
            goal_cell,
            mode,
            limits,
            out,
        } = ep;
        let (goal_cell, mode, limits) = (*goal_cell, *mode, *limits);
        let think = mode == Mode::Thought;
        let (alpha, call_cost) = (self.params.alpha, self.params.call_cost);
        // The outcome is updated in place; the state is kept in locals and saved on the way out.
        let (mut s, mut g, mut a) = (*ep_s, *ep_g, *ep_a);
        // The common case first: real moves between cells that are not landmarks. There g, the stack
        // and the available actions cannot change, no virtual transition happens, and only the budget
        // and the step cap can end the episode, so this loop does just that. A move onto a landmark
        // leaves it with the move taken, for the general body to finish.
        let mut landed = None;
        if !O::TRANSITIONS && !think && (a as usize) < N_MOVES {
            let beta = self.params.beta;
            let mut fast = 0u64;
            loop {
                let i = s as usize * N_MOVES + a as usize;
                debug_assert!(i < self.step.len());
                // SAFETY: s is a cell of the map and a < 8, so i < cells * 8 = step.len().
                let (s2, r) = unsafe { *self.step.get_unchecked(i) };
                out.steps += 1;
                if self.landmark_of[s2 as usize] != NONE {
                    landed = Some((s2, r));
                    break;
                }
                // The choice sees the values before this step's update (Fig. 3), also after a wall hit.
                let a2 = sample8(&self.move_row(s2, g).0, beta, uniform_f32(rng)) as Code;
                // Eq. (9) exactly as the general body computes it (V = 0 for a move).
                let q_next = self.move_row(s2, g).0[a2 as usize];
                let q_sa = self.move_row(s, g).0[a as usize];
                let q = q_sa + alpha * (r + q_next - q_sa + 0.0);
                self.move_row_mut(s, g).0[a as usize] = q;
                if !q.is_finite() {
                    out.end = EpisodeEnd::NonFinite;
                    out.fault = Some((Cell(s), Landmark(g), Self::decode(a), q));
                    return Some(*out);
                }
                (s, a) = (s2, a2);
                if out.steps >= limits.budget {
                    out.end = EpisodeEnd::Budget;
                    return Some(*out);
                }
                if out.steps >= limits.max_steps {
                    out.end = EpisodeEnd::StepCap;
                    return Some(*out);
                }
                fast += 1;
                if fast >= fast_steps {
                    (*ep_s, *ep_a) = (s, a);
                    return None;
                }
            }
        }
        // # Take action.
        let (s2, g2, r) = if let Some((s2, r)) = landed {
            (s2, g, r)
        } else if a == RET {
            out.virtual_transitions += 1;
            if self.params.variant.stack {
                (
                    s,
                    self.stack.pop().expect("RET is chosen only inside a subroutine"),
                    0.0,
                )
            } else {
                // The stackless RGoal: the subgoal resets to the episode's goal.
                self.open_calls = 0;
                (s, self.goal, 0.0)
            }
        } else if (a as usize) >= N_MOVES {
            out.virtual_transitions += 1;
            out.calls += 1;
            if self.params.variant.stack {
                self.stack.push(g);
            } else {
                self.open_calls += 1;
            }
            (s, a - N_MOVES as u32, call_cost)
        } else {
            out.steps += 1;
            if think {
                out.virtual_transitions += 1;
                (self.cell_of[g as usize], g, 0.0)
            } else {
                let i = s as usize * N_MOVES + a as usize;
                debug_assert!(i < self.step.len());
                // SAFETY: s is a cell of the map and a < 8 here, so i < cells * 8 = step.len().
                let (s2, r) = unsafe { *self.step.get_unchecked(i) };
                (s2, g, r)
            }
        };
        // # Choose action.
        let a2 = if s2 == self.cell_of[g2 as usize] {
            RET
        } else {
            self.choose(s2, g2, limits.calls, rng)
        };
        // # Update.
        let is_call = a != RET && (a as usize) >= N_MOVES;
        let updated = !(s == self.cell_of[g as usize] || (think && !is_call));
        if updated {
            let q_next = self.value(s2, g2, a2);
            let v = if self.params.variant.stack {
                self.v_term(g, g2)
            } else {
                self.v_term_stackless(g, g2)
            };
            let q_sa = self.value(s, g, a);
            let td = r + q_next - q_sa + v;
            let q = q_sa + alpha * td;
            *self.value_mut(s, g, a) = q;
            if !q.is_finite() {
                out.end = EpisodeEnd::NonFinite;
                out.fault = Some((Cell(s), Landmark(g), Self::decode(a), q));
                return Some(*out);
            }
        }
        if O::TRANSITIONS {
            observer.transition(&Transition {
                mode,
                s: Cell(s),
                g: Landmark(g),
                a: Self::decode(a),
                r,
                s2: Cell(s2),
                g2: Landmark(g2),
                a2: Self::decode(a2),
                depth: self.stack.len(),
                updated,
            });
        }
        (s, g, a) = (s2, g2, a2);

        if s == goal_cell {
            out.end = EpisodeEnd::Goal;
            return Some(*out);
        }
        if !think && out.steps >= limits.budget {
            out.end = EpisodeEnd::Budget;
            return Some(*out);
        }
        if out.steps >= limits.max_steps {
            out.end = EpisodeEnd::StepCap;
            return Some(*out);
        }
        if out.virtual_transitions >= limits.max_virtual {
            out.end = EpisodeEnd::VirtualCap;
            return Some(*out);
        }
        (*ep_s, *ep_g, *ep_a) = (s, g, a);
        None
    }

    /// Fig. 3's EPISODE(S, G, think-flag), as [`crate::agent::Agent::episode`].
    #[inline(never)]
    pub fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        match self.begin(start, goal, mode, limits, rng) {
            Err(out) => out,
            Ok(mut ep) => loop {
                if let Some(out) = self.proceed(&mut ep, u64::MAX, rng, observer) {
                    return out;
                }
            },
        }
    }

    /// The bytes of Q values a kernel agent holds on `maze`, without building one: 8 moves per (cell,
    /// landmark), and a call row padded to a multiple of 8 per (landmark, landmark).
    pub fn bytes_for(maze: &crate::maze::Maze) -> u64 {
        let (n, l) = (maze.n_cells() as u64, maze.n_landmarks() as u64);
        (n * l * LANES as u64 + l * l * l.div_ceil(LANES as u64) * LANES as u64) * std::mem::size_of::<f32>() as u64
    }
}

impl Learner for Kernel<'_> {
    fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        Kernel::episode(self, start, goal, mode, limits, rng, observer)
    }

    fn table(&self) -> QTable {
        self.to_table()
    }

    fn set_beta(&mut self, beta: f32) {
        self.params.beta = beta;
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use rand::RngExt;

    /// Random rows of 8 moves and 1 to 7 call chunks, with masked entries, wide ranges and ties.
    fn rows(n: usize) -> Vec<(Lanes, Vec<f32>, f32)> {
        let mut rng = crate::seed::run_rng(7, 7, 7);
        (0..n)
            .map(|i| {
                let chunks = 1 + i % 7;
                let value = |rng: &mut Xoshiro256PlusPlus| match rng.random_range(0..10) {
                    0 => f32::NEG_INFINITY,
                    1 => -50.0,
                    2 => rng.random_range(-1e4f32..0.0),
                    _ => rng.random_range(-60f32..0.0),
                };
                let moves: Lanes = std::array::from_fn(|_| value(&mut rng));
                let mut moves = moves;
                moves[0] = moves[0].max(-60.0); // a move is never masked
                let calls: Vec<f32> = (0..chunks * LANES).map(|_| value(&mut rng)).collect();
                let beta = [0.0, 0.001, 0.5, 1.0, 3.0, 100.0][i % 6];
                (moves, calls, beta)
            })
            .collect()
    }

    #[test]
    fn avx2_split_functions_equal_the_sse2_ones_bit_for_bit() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        let mut rng = crate::seed::run_rng(1, 2, 3);
        for (moves, calls, beta) in rows(3000) {
            let (a, b) = (
                expectation_split_sse2(&moves, &calls, beta),
                // SAFETY: checked above.
                unsafe { expectation_split_avx2(&moves, &calls, beta) },
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{moves:?} {calls:?} {beta}");
            for _ in 0..8 {
                let u = uniform_f32(&mut rng);
                let (a, b) = (sample_split_sse2(&moves, &calls, beta, u), unsafe {
                    sample_split_avx2(&moves, &calls, beta, u)
                });
                assert_eq!(a, b, "{moves:?} {calls:?} {beta} {u}");
            }
            // And both are the reference's functions on the concatenated row.
            let row = [&moves[..], &calls[..]].concat();
            assert_eq!(a.to_bits(), policy::expectation(&row, beta).to_bits());
        }
        // The exp itself on every kind of input, masks and NaN included.
        let inputs = [
            0.0f32,
            -0.0,
            1.0,
            -1e-30,
            -0.5,
            -1.0,
            -10.0,
            -80.0,
            -86.9,
            -87.5,
            -1e4,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        for chunk in inputs
            .chunks(4)
            .map(|c| std::array::from_fn::<f32, 8, _>(|i| c[i % c.len()]))
        {
            let lanes = policy::exp8_lanes(chunk);
            // SAFETY: checked above.
            let wide = unsafe {
                use core::arch::x86_64::*;
                let mut out = [0f32; 8];
                _mm256_storeu_ps(out.as_mut_ptr(), policy::avx2::exp8v(_mm256_loadu_ps(chunk.as_ptr())));
                out
            };
            assert_eq!(lanes.map(f32::to_bits), wide.map(f32::to_bits), "{chunk:?}");
        }
    }
}
