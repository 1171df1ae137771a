//! The tables of an agent that has finished, kept on its thread for the next agent built there.
//!
//! Why: an agent's tables on the paper maze are about 300 KB, allocated when it is built and freed when
//! its run ends. glibc's allocator gives a thread's freed top of heap back to the system and takes fresh
//! pages for the next agent, so every agent's set-up paid some 50 page faults, each a zeroed page from
//! the kernel. In a sweep of short runs that was most of the set-up: 30,000 agents of one step each took
//! 7.3 s with 1.5 M page faults, against 1.55 s and 1,529 faults with the allocator told never to trim.
//! Reusing the tables makes that so whatever the allocator does, and the kernel then writes each table once
//! (no zeroing before the initial values).
//!
//! A thread keeps at most [`KEPT`] sets. A thread of `run_batch` builds a batch, runs it and drops it
//! before building the next, so the sets kept never add to the tables that were in use at once: the
//! memory check's count (`run::memory`) stays an upper bound.

use std::cell::RefCell;

use super::Block;
use crate::policy::weights::RowWeights;

/// One agent's tables, in whatever state it left them.
pub(super) struct Tables {
    pub(super) moves: Vec<Block>,
    pub(super) calls: Vec<f32>,
    pub(super) weights: RowWeights,
}

/// The sets a thread keeps at most: a batch of runs (`run::BATCH`, 3) and one more.
const KEPT: usize = 4;

thread_local! {
    static SPARE: RefCell<Vec<Tables>> = const { RefCell::new(Vec::new()) };
}

/// A set kept on this thread, if there is one.
pub(super) fn take() -> Option<Tables> {
    SPARE.with(|s| s.borrow_mut().pop())
}

/// Keeps `tables` for the next agent of this thread, or frees them if the thread keeps enough already.
pub(super) fn give(tables: Tables) {
    // During a thread's exit its thread-locals may already be gone; the tables are then simply freed.
    let _ = SPARE.try_with(|s| {
        let mut s = s.borrow_mut();
        if s.len() < KEPT {
            s.push(tables);
        }
    });
}
