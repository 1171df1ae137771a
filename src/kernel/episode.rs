//! Fig. 3's loop on the kernel's tables, as the [`Learner`] interface: `begin` starts an episode, `proceed` goes on
//! with it (the fast path for moves off landmarks, else one transition of the general body), so that the
//! run schedule can interleave the episodes of several agents on one thread.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Code, Kernel, RET};
use crate::agent::{Action, EpisodeEnd, EpisodeLimits, EpisodeOutcome, Learner, Mode, Observer, QTable, Transition};
use crate::base::rng::uniform_f32;
use crate::policy::isa::Isa;
use crate::world::{Cell, Landmark, N_MOVES, NO_LANDMARK};

/// The fewest transitions a thought episode takes per `proceed` call, also when runs are interleaved a
/// step at a time: interleaving hides the latency of the fast path's moves, but thought-mode is bound by
/// instructions, so its turns can be long and spare the calls.
const THOUGHT_QUANTUM: u64 = 64;

/// An episode in progress: where Fig. 3's loop stands (see [`Kernel::begin`] and [`Kernel::proceed`]).
#[derive(Clone, Debug)]
pub(crate) struct Ongoing {
    at: Position,
    course: Course,
    out: EpisodeOutcome,
    /// Whether the episode goes on with the fast path: a real episode whose action at `at` is a move off a
    /// landmark (kept up to date by every transition, so that `proceed` need not look).
    fast: bool,
}

impl<I: Isa> Kernel<'_, I> {
    /// Whether an episode of `mode` at `at` goes on with the fast path: a real episode, and a move off a
    /// landmark.
    #[inline(always)]
    fn takes_fast_path(&self, mode: Mode, at: Position) -> bool {
        mode != Mode::Thought && (at.a as usize) < N_MOVES && self.landmark_of[at.s as usize] == NO_LANDMARK
    }

    fn decode(a: Code) -> Action {
        if a == RET {
            Action::Ret
        } else {
            Action::from_column(a as usize)
        }
    }
}

/// Where Fig. 3's loop stands: the state (s, g) and the action chosen for it.
#[derive(Clone, Copy, Debug)]
struct Position {
    s: u32,
    g: u32,
    a: Code,
}

/// What does not change during an episode: its goal's cell, its mode and its limits, and the step count at
/// which the fast path must stop (the nearer of the budget and the step cap).
#[derive(Clone, Copy, Debug)]
struct Course {
    goal_cell: u32,
    mode: Mode,
    limits: EpisodeLimits,
    fast_limit: u64,
}

/// How the fast path stopped.
enum FastExit {
    /// The move at the position leads onto a landmark, at `s2` with reward `r`: the general body finishes
    /// that transition.
    Landed { s2: u32, r: f32 },
    /// `fast_steps` moves were taken; the episode goes on at the next `proceed`.
    Paused,
    /// The episode ended (budget, step cap or a non-finite value), its outcome written.
    Ended,
}

impl<I: Isa> Kernel<'_, I> {
    /// The fast path: real moves between cells that are not landmarks, from `ep.at` (a move off a
    /// landmark). There g, the stack and the available actions cannot change, no virtual transition
    /// happens, and only the budget and the step cap can end the episode, so this loop does just that. A
    /// move onto a landmark leaves it with the move taken, for the general body to finish.
    #[inline(always)]
    fn fast_moves(&mut self, ep: &mut Ongoing, fast_steps: u64, rng: &mut Xoshiro256PlusPlus) -> FastExit {
        let alpha = self.params.alpha;
        let Position { mut s, g, mut a } = ep.at;
        let paper = self.paper_fast;
        let beta = self.params.beta;
        let mut steps = ep.out.steps;
        let mut fast = 0u64;
        let exit = loop {
            let i = s as usize * N_MOVES + a as usize;
            debug_assert!(i < self.step.len());
            // SAFETY: s is a cell of the map and a < 8, so i < cells * 8 = step.len().
            let (s2, r) = unsafe { *self.step.get_unchecked(i) };
            steps += 1;
            if self.landmark_of[s2 as usize] != NO_LANDMARK {
                break FastExit::Landed { s2, r };
            }
            // The choice sees the values before this step's update (Fig. 3), also after a wall hit.
            let a2 = if paper {
                self.isa.sample8(&self.move_row(s2, g).0, beta, uniform_f32(rng)) as Code
            } else {
                self.choose_move(s2, g, rng)
            };
            // Eq. (9) exactly as the general body computes it (V = 0 for a move).
            let q_next = if paper {
                self.move_row(s2, g).0[a2 as usize]
            } else {
                self.move_target(s2, g, a2)
            };
            let q_sa = self.move_row(s, g).0[a as usize];
            let q = q_sa + alpha * (r + q_next - q_sa + 0.0);
            self.move_row_mut(s, g).0[a as usize] = q;
            if !q.is_finite() {
                ep.out.end = EpisodeEnd::NonFinite;
                ep.out.fault = Some((Cell(s), Landmark(g), Self::decode(a), q));
                break FastExit::Ended;
            }
            (s, a) = (s2, a2);
            if steps >= ep.course.fast_limit {
                let limits = ep.course.limits;
                ep.out.end = if steps >= limits.budget {
                    EpisodeEnd::Budget
                } else {
                    EpisodeEnd::StepCap
                };
                break FastExit::Ended;
            }
            fast += 1;
            if fast >= fast_steps {
                break FastExit::Paused;
            }
        };
        ep.out.steps = steps;
        (ep.at.s, ep.at.a) = (s, a);
        exit
    }

    /// Fig. 3's "take action" for the action at `at`: the next state (s', g') and the reward. A move the
    /// fast path took (`landed`) is finished; RET pops the stack (or, stackless, resets the subgoal to the
    /// episode's goal); a call pushes it; in thought-mode a move jumps to the subgoal's cell.
    #[inline(always)]
    fn take_action(
        &mut self,
        at: Position,
        landed: Option<(u32, f32)>,
        think: bool,
        out: &mut EpisodeOutcome,
    ) -> (u32, u32, f32) {
        let Position { s, g, a } = at;
        if let Some((s2, r)) = landed {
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
            (s, a - N_MOVES as u32, self.params.call_cost)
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
        }
    }

    /// One transition of Fig. 3's loop, in its three parts (take the action, choose the next, update),
    /// from `at`, which it moves on; `landed` is a move the fast path took and this transition finishes.
    /// Whether the episode ended, its outcome written.
    #[inline(always)]
    fn transition<O: Observer>(
        &mut self,
        at: &mut Position,
        landed: Option<(u32, f32)>,
        course: &Course,
        out: &mut EpisodeOutcome,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> bool {
        let Position { s, g, a } = *at;
        let (mode, limits) = (course.mode, course.limits);
        let think = mode == Mode::Thought;
        // # Take action.
        let (s2, g2, r) = self.take_action(*at, landed, think, out);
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
            let q_next = self.target(s2, g2, a2, limits.calls);
            let v = self.v_term(g, g2);
            let q_sa = self.value(s, g, a);
            let td = r + q_next - q_sa + v;
            let q = q_sa + self.params.alpha * td;
            let m = self.landmark_of[s as usize];
            if m != NO_LANDMARK {
                self.build_untouched_row(m, g);
            }
            *self.value_mut(s, g, a) = q;
            if m != NO_LANDMARK {
                self.record_weight(m, g, a, q);
            }
            if !q.is_finite() {
                out.end = EpisodeEnd::NonFinite;
                out.fault = Some((Cell(s), Landmark(g), Self::decode(a), q));
                return true;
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
        *at = Position { s: s2, g: g2, a: a2 };
        out.end = if s2 == course.goal_cell {
            EpisodeEnd::Goal
        } else if !think && out.steps >= limits.budget {
            EpisodeEnd::Budget
        } else if out.steps >= limits.max_steps {
            EpisodeEnd::StepCap
        } else if out.virtual_transitions >= limits.max_virtual {
            EpisodeEnd::VirtualCap
        } else {
            return false;
        };
        true
    }
}

impl<I: Isa> Learner for Kernel<'_, I> {
    type Episode = Ongoing;

    /// Starts Fig. 3's EPISODE(S, G, think-flag): the episode in progress, or its outcome if it ends before
    /// its first transition (a start on the goal).
    fn begin(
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
        let at = Position {
            s: start.0,
            g: goal.0,
            a,
        };
        Ok(Ongoing {
            at,
            course: Course {
                goal_cell,
                mode,
                limits,
                fast_limit: limits.budget.min(limits.max_steps),
            },
            out,
            fast: self.takes_fast_path(mode, at),
        })
    }

    /// Goes on with an episode: at most `fast_steps` steps of the fast path, or one transition of the
    /// general body (a thought episode: up to `fast_steps` of them, and at least [`THOUGHT_QUANTUM`]). The
    /// episode's outcome when it ended, else `None` with `ep` saved where it stands.
    /// Either way the transitions are those of Fig. 3's loop, one after the other.
    #[inline(always)]
    fn proceed<O: Observer>(
        &mut self,
        ep: &mut Ongoing,
        fast_steps: u64,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> Option<EpisodeOutcome> {
        let think = ep.course.mode == Mode::Thought;
        // The common case first: real moves between cells that are not landmarks (see `fast_moves`).
        // (From a landmark the general body takes the move: its update changes the row's weights.)
        let mut landed = None;
        if !O::TRANSITIONS && ep.fast {
            match self.fast_moves(ep, fast_steps, rng) {
                FastExit::Landed { s2, r } => landed = Some((s2, r)),
                FastExit::Paused => return None,
                FastExit::Ended => return Some(ep.out),
            }
        }
        // Thought episodes go on here for up to `fast_steps` transitions, and at least THOUGHT_QUANTUM
        // (they have no fast path, and a return to the caller per transition costs about as much as a
        // transition); a real episode returns after one, to take the fast path again.
        let mut left = if think {
            fast_steps.max(THOUGHT_QUANTUM)
        } else {
            fast_steps
        };
        loop {
            if self.transition(&mut ep.at, landed.take(), &ep.course, &mut ep.out, rng, observer) {
                return Some(ep.out);
            }
            left = left.saturating_sub(1);
            if !think || left == 0 {
                ep.fast = self.takes_fast_path(ep.course.mode, ep.at);
                return None;
            }
        }
    }

    fn table(&self) -> QTable {
        self.to_table()
    }

    fn set_beta(&mut self, beta: f32) {
        self.params.beta = beta;
        self.weights.set_beta(beta);
    }
}
