//! The fast kernel: the same agent as [`crate::agent::Agent`] (Fig. 3, transition for transition, random draw
//! for random draw), laid out and specialised for speed. `rgoal run`, `sweep` and `reproduce` use it;
//! `tests/it/kernel.rs` checks that it gives bit-identical trajectories and tables to the reference.
//!
//! What differs from the reference, and why:
//! - **Layout.** The 8 move values of every (s, g) are one 32-byte aligned block at index s * L + g, so
//!   the row of the next state is one multiply-add away from (s', g') with no table lookup on the
//!   critical path, and is one SIMD load. The call values of landmark cells live in a second block,
//!   (landmark, g, m). Together they are the reference table's entries (242,592 bytes on the paper maze,
//!   with 32 bytes of zeros at the end), and the weights of the landmark rows add 56,000.
//! - **The common choice.** Off landmarks, or when calls are not available, a choice is a softmax over
//!   one 8-lane block: [`crate::policy::simd_draws::sample8`], the reference's [`crate::policy::sample_with`] specialised to 8 live
//!   lanes, built from the same [`crate::policy`] lane functions, so the same bits come out.
//! - **Lanes as wide as the processor.** The kernel is generic over the instruction set of its draws
//!   ([`crate::policy::isa::Isa`]: SSE2, AVX2 or AVX-512, the same bits on each); `run` and `run_batch`
//!   choose one when the runs start and compile the whole loop for it.
//! - **The landmark rows** keep their softmax weights beside them, by the one definition of
//!   [`crate::policy::weights`] (the reference keeps the same ones): a choice with calls available and the
//!   V term of a call are a scan of stored weights and a dot product of them with the row
//!   ([`crate::policy::simd_draws::sample_weights`], [`crate::policy::simd_draws::expectation_weights`]), and an
//!   update on a landmark cell recomputes one weight.
//!
//! This file holds the tables and their layout; `episode.rs` holds Fig. 3's loop over them, and
//! `rules.rs` the agent's rules on them (choice, target, V term: the paper's and the variants').

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::agent::{AgentParams, EntryNumbers, Policy, QInit, QTable, Target};
use crate::base::counter::CounterStream;
use crate::policy::isa::{Isa, Portable};
use crate::policy::weights::{RowWeights, Stored};
use crate::policy::{LANES, Lanes};
use crate::world::{Cell, Env, Landmark, Maze, N_MOVES};

mod episode;
mod rules;
mod spare;

/// The 8 move values of one (s, g), aligned so that they are one SIMD load.
#[derive(Copy, Clone, Debug, PartialEq)]
#[repr(C, align(32))]
struct Block(Lanes);

/// The values of `blocks` as one slice, in order: what the initial values are written through.
fn flat_mut(blocks: &mut [Block]) -> &mut [f32] {
    const { assert!(std::mem::size_of::<Block>() == LANES * std::mem::size_of::<f32>()) };
    // SAFETY: a `Block` is `repr(C)` around `[f32; LANES]` and, by the assertion above, has no padding, so
    // `blocks` is `blocks.len() * LANES` initialised `f32`s in a row, borrowed mutably for the result's life.
    unsafe { std::slice::from_raw_parts_mut(blocks.as_mut_ptr().cast::<f32>(), blocks.len() * LANES) }
}

/// An action encoded as a small integer: 0..8 the moves, 8 + m the call of landmark m, RET.
type Code = u32;
const RET: Code = u32::MAX;

/// One agent of the fast kernel.
#[derive(Clone, Debug)]
pub(crate) struct Kernel<'e, I: Isa = Portable> {
    /// The instruction set of the draws (see [`crate::policy::isa`]).
    isa: I,
    env: &'e Env,
    params: AgentParams,
    n_landmarks: usize,
    /// `moves[s * L + g]`: the move values of (s, g).
    moves: Vec<Block>,
    /// `calls[(landmark(s) * L + g) * L + m]`: Q(s, g, C_m) for landmark cells s, then [`LANES`] zeros so
    /// that a row can be read in whole 8-lane chunks (see [`Kernel::call_chunks`]).
    calls: Vec<f32>,
    /// The softmax weights of the landmark rows (landmark, g), kept as the values change.
    weights: RowWeights,
    /// Per cell: its landmark, or [`crate::world::NO_LANDMARK`] (the map's, shared by every agent on it: [`Env`]).
    landmark_of: &'e [u32],
    /// Per landmark: its cell.
    cell_of: &'e [u32],
    /// `step[s * 8 + m]`: the next cell and the reward of move m from s (the environment's tables, packed
    /// together so that a move is one load).
    step: &'e [(u32, f32)],
    stack: Vec<u32>,
    /// Whether the fast path draws with the paper's softmax and takes the Sarsa target (tested once, so
    /// that the path is specialised to them).
    paper_fast: bool,
    /// The stackless variant's count of calls made since the subgoal was last reset to the goal.
    open_calls: u32,
    /// The goal G of the episode in progress (the stackless variant returns to it).
    goal: u32,
    /// A whole landmark row (moves then calls): what a row's weights are rebuilt from, and what the
    /// epsilon-greedy draw and expectation read.
    scratch: Vec<f32>,
}

impl<'e, I: Isa> Kernel<'e, I> {
    /// A new agent whose table is initialised exactly as the reference's, from the same draw.
    ///
    /// The table is built in the kernel's layout straight away: each of its two arrays is one run of the
    /// initial values' numbering ([`EntryNumbers`]), filled in one pass, and then the rows where s == g
    /// are zeroed. The landmark rows' weights are built on first use (a row is read to choose an action
    /// before it is first updated, so they are those of its initial values, as if built here).
    pub(crate) fn new(
        isa: I,
        env: &'e Env,
        params: AgentParams,
        init: QInit,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Kernel<'e, I> {
        let maze = env.maze();
        let l = maze.n_landmarks();
        let (noise, numbers) = (CounterStream::draw(rng), EntryNumbers::of(maze));
        // The tables of this thread's last finished agent, if any (see `spare`): every value is written
        // below, so what they held does not matter.
        let (mut moves, mut calls, weights) = match spare::take() {
            Some(t) => (t.moves, t.calls, t.weights.reset(l, params.beta)),
            None => (Vec::new(), Vec::new(), RowWeights::new(l, params.beta)),
        };
        moves.resize(maze.n_cells() * l, Block([0.0; LANES]));
        init.fill(noise, numbers.moves(Cell(0), Landmark(0)), flat_mut(&mut moves));
        calls.resize(l * l * l + LANES, 0.0);
        let (values, padding) = calls.split_at_mut(l * l * l);
        init.fill(noise, numbers.calls(Landmark(0), Landmark(0)), values);
        padding.fill(0.0);
        for g in maze.landmarks() {
            let s = maze.landmark_cell(g);
            moves[s.index() * l + g.index()] = Block([0.0; LANES]);
            let o = (g.index() * l + g.index()) * l;
            calls[o..o + l].fill(0.0);
        }
        Kernel {
            isa,
            env,
            params,
            n_landmarks: l,
            moves,
            calls,
            weights,
            landmark_of: env.landmark_codes(),
            cell_of: env.landmark_cells(),
            step: env.step_table(),
            stack: Vec::with_capacity(params.depth.min(1024) as usize),
            paper_fast: params.variant.policy == Policy::Softmax && params.variant.target == Target::Sarsa,
            open_calls: 0,
            goal: 0,
            scratch: Vec::with_capacity(N_MOVES + l),
        }
    }

    /// The weights of the row (landmark m, g), rebuilt first if a new beta made them stale.
    #[inline(always)]
    pub(super) fn current_weights(&mut self, m: u32, g: u32) -> &[crate::policy::weights::Chunk] {
        if !self.weights.is_current(Landmark(m), Landmark(g)) {
            self.rebuild_row(m, g);
        }
        self.weights.row(Landmark(m), Landmark(g))
    }

    /// Rebuilds the weights of the row (landmark m, g) from its values.
    fn rebuild_row(&mut self, m: u32, g: u32) {
        self.fill_scratch(self.cell_of[m as usize], g);
        self.weights.rebuild(Landmark(m), Landmark(g), &self.scratch);
    }

    /// Builds the weights of the row (landmark m, g) if it has not been built yet and beta has not changed,
    /// before one of its values changes: they are then the weights of its initial values, which a row
    /// built when the agent was made would hold (a choice that leaves the calls out, at a full stack,
    /// updates a row without reading its weights).
    #[inline(always)]
    pub(super) fn build_untouched_row(&mut self, m: u32, g: u32) {
        if self.weights.untouched(Landmark(m), Landmark(g)) {
            self.rebuild_row(m, g);
        }
    }

    /// Records the new value q of action a in the row (s, g) of landmark m in the row's weights.
    #[inline(always)]
    pub(super) fn record_weight(&mut self, m: u32, g: u32, a: Code, q: f32) {
        if self.weights.set(Landmark(m), Landmark(g), a as usize, q) == Stored::RebuildRow {
            self.rebuild_row(m, g);
        }
    }

    /// The values in the reference layout.
    pub(crate) fn to_table(&self) -> QTable {
        let maze = self.env.maze();
        let mut q = QTable::new(
            self.env,
            QInit { value: 0.0, noise: 0.0 },
            &mut crate::base::rng::seeded_stream(0, 0, 0),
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

    /// Where the call values of (landmark lm, g) start in `calls`.
    #[inline(always)]
    fn call_offset(&self, lm: u32, g: u32) -> usize {
        (lm as usize * self.n_landmarks + g as usize) * self.n_landmarks
    }

    /// The call values of (landmark lm, g).
    #[inline(always)]
    fn call_row(&self, lm: u32, g: u32) -> &[f32] {
        let o = self.call_offset(lm, g);
        &self.calls[o..o + self.n_landmarks]
    }

    /// The call values of (landmark lm, g) in whole chunks: the row's L values, then as many of the values
    /// that follow it (the next row's, or the zeros at the end) as fill its last chunk. Those lanes have
    /// weight 0 in the row's weights, so the V term leaves them out as it leaves out the reference's
    /// -inf padding.
    #[inline(always)]
    fn call_chunks(&self, lm: u32, g: u32) -> &[f32] {
        let o = self.call_offset(lm, g);
        &self.calls[o..o + self.n_landmarks.div_ceil(LANES) * LANES]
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
            let o = self.call_offset(self.landmark_of[s as usize], g);
            &mut self.calls[o + a as usize - N_MOVES]
        }
    }

    /// Copies the whole row (s, g) of a landmark cell into the scratch row.
    fn fill_scratch(&mut self, s: u32, g: u32) {
        let lm = self.landmark_of[s as usize];
        let b = self.block(s, g);
        let o = self.call_offset(lm, g);
        self.scratch.clear();
        self.scratch.extend_from_slice(&self.moves[b].0);
        self.scratch.extend_from_slice(&self.calls[o..o + self.n_landmarks]);
    }
}

impl Kernel<'_> {
    /// The bytes of Q values and cached weights a kernel agent holds on `maze`, without building one: 8
    /// moves per (cell, landmark), L calls per (landmark, landmark) and 8 zeros after them, and the
    /// weights of the landmark rows.
    pub(crate) fn bytes_for(maze: &Maze) -> u64 {
        let (n, l) = (maze.n_cells() as u64, maze.n_landmarks() as u64);
        (n * l * LANES as u64 + l * l * l + LANES as u64) * std::mem::size_of::<f32>() as u64 + RowWeights::bytes_for(l)
    }
}

/// A finished agent leaves its tables to the next agent built on its thread (see `spare`).
impl<I: Isa> Drop for Kernel<'_, I> {
    fn drop(&mut self) {
        spare::give(spare::Tables {
            moves: std::mem::take(&mut self.moves),
            calls: std::mem::take(&mut self.calls),
            weights: std::mem::replace(&mut self.weights, RowWeights::new(0, 1.0)),
        });
    }
}
