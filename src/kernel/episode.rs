//! Fig. 3's loop on the kernel's tables, as the [`Learner`] interface: `begin` starts an episode, `proceed` goes on
//! with it (the fast path for moves off landmarks, else one transition of the general body), so that the
//! run schedule can interleave the episodes of several agents on one thread.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Code, Kernel, RET};
use crate::agent::{Action, EpisodeEnd, EpisodeLimits, EpisodeOutcome, Learner, Mode, Observer, QTable, Transition};
use crate::agent::{Policy, Target};
use crate::base::rng::uniform_f32;
use crate::policy::split::sample8;
use crate::world::{Cell, Landmark, N_MOVES, NO_LANDMARK};

/// The fewest transitions a thought episode takes per `proceed` call, also when runs are interleaved a
/// step at a time: interleaving hides the latency of the fast path's moves, but thought-mode is bound by
/// instructions, so its turns can be long and spare the calls.
const THOUGHT_QUANTUM: u64 = 64;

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

impl Kernel<'_> {
    fn decode(a: Code) -> Action {
        if a == RET {
            Action::Ret
        } else {
            Action::from_column(a as usize)
        }
    }
}

impl Learner for Kernel<'_> {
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
        // (From a landmark the general body takes the move: its update changes the row's weights.)
        if !O::TRANSITIONS && !think && (a as usize) < N_MOVES && self.landmark_of[s as usize] == NO_LANDMARK {
            let mut fast = 0u64;
            // The paper's choice and target, tested once here so that the loop is specialised to them
            // (a loop-invariant condition, which the compiler hoists out of the loop).
            let v = self.params.variant;
            let paper = v.policy == Policy::Softmax && v.target == Target::Sarsa;
            let beta = self.params.beta;
            loop {
                let i = s as usize * N_MOVES + a as usize;
                debug_assert!(i < self.step.len());
                // SAFETY: s is a cell of the map and a < 8, so i < cells * 8 = step.len().
                let (s2, r) = unsafe { *self.step.get_unchecked(i) };
                out.steps += 1;
                if self.landmark_of[s2 as usize] != NO_LANDMARK {
                    landed = Some((s2, r));
                    break;
                }
                // The choice sees the values before this step's update (Fig. 3), also after a wall hit.
                let a2 = if paper {
                    sample8(&self.move_row(s2, g).0, beta, uniform_f32(rng)) as Code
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
        // Thought episodes go on here for up to `fast_steps` transitions, and at least THOUGHT_QUANTUM
        // (they have no fast path, and a return to the caller per transition costs about as much as a
        // transition); a real episode returns after one, to take the fast path again.
        let mut left = if think {
            fast_steps.max(THOUGHT_QUANTUM)
        } else {
            fast_steps
        };
        loop {
            // # Take action.
            let (s2, g2, r) = if let Some((s2, r)) = landed.take() {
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
                let q_next = self.target(s2, g2, a2, limits.calls);
                let v = self.v_term(g, g2);
                let q_sa = self.value(s, g, a);
                let td = r + q_next - q_sa + v;
                let q = q_sa + alpha * td;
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
            left = left.saturating_sub(1);
            if !think || left == 0 {
                (*ep_s, *ep_g, *ep_a) = (s, g, a);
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
