//! MAXQ-Q (Dietterich 2000, "Hierarchical reinforcement learning with the MAXQ value function
//! decomposition", Table 4) with the hierarchy Root(g) -> Navigate(m) -> the 8 moves, on RGoal's
//! landmarks.
//!
//! The value of a subtask is decomposed into the value of the child it calls and the completion of the
//! subtask after that child:
//!
//! ```text
//! Q(i, s, a) = V(a, s) + C(i, s, a)
//! V(a, s)    = the expected reward of move a in s                  (a primitive)
//! V(i, s)    = max_a Q(i, s, a), and 0 where i is over             (i composite)
//! ```
//!
//! Root(g) may take the 8 moves anywhere, and Navigate(m) on a landmark cell for every landmark m whose
//! cell is not s (where RGoal may call; not in pre-training). Navigate(m) takes the 8 moves and is over
//! at m. After a child a of subtask i, called in s, returns in s':
//!
//! ```text
//! V(a, s)    <- V(a, s) + alpha (r - V(a, s))                       (a primitive)
//! C(i, s, a) <- C(i, s, a) + alpha (c + V(i, s') - C(i, s, a))
//! ```
//!
//! c the cost Rc of calling a Navigate from Root (RGoal's call cost; 0 for a move). The
//! pseudo-reward of Navigate(m) is 0 at m, its only terminal, so the completion learned for its own
//! choices is the one its parent reads (Dietterich's C and C~ agree). The episode ends as soon as s
//! is g, inside a Navigate too; then the Navigate's last completion update is made toward V(Navigate(m),
//! s'), and Root's toward c alone (Root is over). Behaviour is the policy (softmax or epsilon-greedy)
//! over Q(i, s, .); the targets are MAXQ-Q's max whatever the policy, as in the paper.
//!
//! C(Root(g), s, a) lives in a table of RGoal's shape (moves, then one column per Navigate on landmark
//! cells), C(Navigate(m), s, a) in another (its moves), both initialised as RGoal's table, V(a, s) at 0,
//! and then the completions of the Navigates less the initial value, so that every Q(i, s, a) starts
//! where RGoal's Q values start (the Navigate's V already holds the initial value once). This is the fixed-depth ancestor of RGoal's value decomposition.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::episode::{Step, begun, broke, see, stopped};
use super::rules::{RowBuf, Rules};
use crate::agent::{Action, AgentParams, EpisodeLimits, EpisodeOutcome, Observer, QInit, QTable};
use crate::policy;
use crate::world::{Cell, Env, Landmark, Move, N_MOVES};

/// A MAXQ-Q agent.
#[derive(Clone, Debug)]
pub struct Maxq<'e> {
    env: &'e Env,
    /// C(Root(g), s, a): rows (s, g), the moves, then a Navigate(m) per landmark on landmark cells.
    root: QTable,
    /// C(Navigate(m), s, a): rows (s, m), their moves.
    nav: QTable,
    /// V(a, s) of each move, at s x 8 + a.
    moves: Vec<f32>,
    params: AgentParams,
    rules: Rules,
    buf: RowBuf,
}

impl<'e> Maxq<'e> {
    /// A new agent, its two completion tables drawn from `rng` (Root's first) as RGoal's table is.
    pub fn new(env: &'e Env, params: AgentParams, init: QInit, rng: &mut Xoshiro256PlusPlus) -> Maxq<'e> {
        let mut root = QTable::new(env, init, rng);
        let nav = QTable::new(env, init, rng);
        // Every Q(i, s, a) starts at the initial value, as RGoal's do: Q(Root(g), s, Navigate(m)) =
        // V(Navigate(m), s) + C, whose first term already holds it, so C starts at its noise alone.
        let maze = env.maze();
        for s in maze.landmarks().map(|l| maze.landmark_cell(l)) {
            for g in maze.landmarks() {
                if s != maze.landmark_cell(g) {
                    for c in &mut root.row_mut(s, g)[N_MOVES..] {
                        *c -= init.value;
                    }
                }
            }
        }
        Maxq::with_tables(env, params, root, nav)
    }

    /// An agent with given completion tables and every V(a, s) at 0 (for hand-worked examples).
    pub fn with_tables(env: &'e Env, params: AgentParams, root: QTable, nav: QTable) -> Maxq<'e> {
        Maxq {
            env,
            root,
            nav,
            moves: vec![0.0; env.n_cells() * N_MOVES],
            params,
            rules: Rules::of(&params),
            buf: RowBuf::default(),
        }
    }

    pub(crate) fn set_beta(&mut self, beta: f32) {
        self.params.beta = beta;
        self.rules.set_beta(beta);
    }

    /// V(a, s) of a move.
    pub fn move_value(&self, s: Cell, a: Move) -> f32 {
        self.moves[s.index() * N_MOVES + a.index()]
    }

    /// C(Root(g), s, a).
    pub fn root_completion(&self, s: Cell, g: Landmark, a: Action) -> f32 {
        self.root.get(s, g, a)
    }

    /// C(Navigate(m), s, a).
    pub fn navigate_completion(&self, s: Cell, m: Landmark, a: Move) -> f32 {
        self.nav.get(s, m, Action::Move(a))
    }

    /// Q(Navigate(m), s, a) for each move a.
    fn navigate_row(&self, s: Cell, m: Landmark) -> [f32; N_MOVES] {
        let c = &self.nav.row(s, m)[..N_MOVES];
        std::array::from_fn(|a| self.moves[s.index() * N_MOVES + a] + c[a])
    }

    /// V(Navigate(m), s): 0 at m.
    pub fn navigate_value(&self, s: Cell, m: Landmark) -> f32 {
        if s == self.env.landmark_cell(m) {
            return 0.0;
        }
        policy::row_max(&self.navigate_row(s, m))
    }

    /// Q(Root(g), s, .) over the actions available, into `buf`.
    fn root_row(&mut self, s: Cell, g: Landmark, navigate: bool) {
        let here = self.env.landmark_at(s).filter(|_| navigate);
        let width = if here.is_some() {
            self.root.row(s, g).len()
        } else {
            N_MOVES
        };
        let own = here.map(|l| N_MOVES + l.index());
        // The buffer is taken out while the row is read, so that filling it allocates nothing.
        let mut buf = std::mem::take(&mut self.buf);
        buf.fill((0..width).map(|col| self.root_entry(s, g, col)), |col| Some(col) != own);
        self.buf = buf;
    }

    /// Q(Root(g), s, a) of the action in column `col` of the row (s, g): V(a, s) + C(Root(g), s, a), V
    /// of a Navigate its own value.
    fn root_entry(&self, s: Cell, g: Landmark, col: usize) -> f32 {
        let c = self.root.row(s, g)[col];
        if col < N_MOVES {
            self.moves[s.index() * N_MOVES + col] + c
        } else {
            self.navigate_value(s, Landmark((col - N_MOVES) as u32)) + c
        }
    }

    /// Q(Root(g), s, a) for every action a available, in the table's layout: the Root-level values that
    /// the run's observers see as the agent's table.
    pub fn root_q(&self) -> QTable {
        let mut q = self.root.clone();
        let maze = self.env.maze();
        for s in maze.cells() {
            for g in maze.landmarks() {
                if s == maze.landmark_cell(g) {
                    continue;
                }
                for col in 0..self.root.row(s, g).len() {
                    q.row_mut(s, g)[col] = self.root_entry(s, g, col);
                }
            }
        }
        q
    }

    /// V(Root(g), s): 0 at g.
    fn root_value(&mut self, s: Cell, g: Landmark, navigate: bool) -> f32 {
        if s == self.env.landmark_cell(g) {
            return 0.0;
        }
        self.root_row(s, g, navigate);
        policy::row_max(&self.buf.values)
    }

    /// One real episode from `start` to `goal`.
    pub fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        let env = self.env;
        let goal_cell = env.landmark_cell(goal);
        let navigate = limits.calls;
        let mut out = begun();
        let mut s = start;
        while s != goal_cell {
            self.root_row(s, goal, navigate);
            let a = Action::from_column(self.buf.columns[self.rules.draw(&self.buf.values, rng)]);
            let (s2, cost) = match a {
                Action::Move(mv) => {
                    let s2 = self.primitive(s, mv, &mut out);
                    see(observer, self.step(s, goal, a, s2, goal, 0));
                    (s2, 0.0)
                }
                Action::Call(m) => {
                    out.calls += 1;
                    out.virtual_transitions += 1;
                    see(observer, self.step(s, goal, a, s, m, 1));
                    let Some(s2) = self.run_navigate(s, goal, m, limits, rng, observer, &mut out) else {
                        // Stopped inside the Navigate: the episode is over, Root's completion not learned.
                        return out;
                    };
                    (s2, self.params.call_cost)
                }
                Action::Ret => unreachable!("RET is never drawn at the root"),
            };
            // Root's completion of the child it called, toward V(Root(g), s').
            let target = cost + self.root_value(s2, goal, navigate);
            let c = self.root.get(s, goal, a);
            let c2 = c + self.params.alpha * (target - c);
            self.root.set(s, goal, a, c2);
            if !c2.is_finite() {
                broke(&mut out, (s, goal, a, c2));
                return out;
            }
            s = s2;
            if s == goal_cell {
                break;
            }
            if let Some(end) = stopped(&out, limits) {
                out.end = end;
                return out;
            }
        }
        out
    }

    /// A transition at this level, as the observer sees it (the reward and next action are not tracked
    /// here: 0 and RET).
    fn step(&self, s: Cell, g: Landmark, a: Action, s2: Cell, g2: Landmark, depth: usize) -> Step {
        Step {
            s,
            g,
            a,
            r: 0.0,
            s2,
            g2,
            a2: Action::Ret,
            depth,
            updated: true,
        }
    }

    /// Takes move `mv` in s and learns its value V(mv, s); the next cell.
    fn primitive(&mut self, s: Cell, mv: Move, out: &mut EpisodeOutcome) -> Cell {
        out.steps += 1;
        let (s2, r) = self.env.step(s, mv);
        let v = &mut self.moves[s.index() * N_MOVES + mv.index()];
        *v += self.params.alpha * (r - *v);
        s2
    }

    /// Runs Navigate(m), called from Root in s0: the cell it is over in (m, or the episode's goal), or
    /// `None` when a cap or the budget stopped the episode inside it or an update broke an entry (then
    /// `out.end` says which).
    #[allow(clippy::too_many_arguments)]
    fn run_navigate<O: Observer>(
        &mut self,
        s0: Cell,
        goal: Landmark,
        m: Landmark,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
        out: &mut EpisodeOutcome,
    ) -> Option<Cell> {
        let (goal_cell, m_cell) = (self.env.landmark_cell(goal), self.env.landmark_cell(m));
        let mut x = s0;
        loop {
            let b = Move::from_index(self.rules.draw(&self.navigate_row(x, m), rng));
            let x2 = self.primitive(x, b, out);
            see(observer, self.step(x, m, Action::Move(b), x2, m, 1));
            // Navigate's completion of the move, toward V(Navigate(m), x').
            let target = self.navigate_value(x2, m);
            let c = self.nav.get(x, m, Action::Move(b));
            let c2 = c + self.params.alpha * (target - c);
            self.nav.set(x, m, Action::Move(b), c2);
            if !c2.is_finite() {
                broke(out, (x, m, Action::Move(b), c2));
                return None;
            }
            if x2 == goal_cell {
                // As in RGoal, the episode ends at its goal without a return.
                return Some(x2);
            }
            if x2 == m_cell {
                out.virtual_transitions += 1;
                return Some(x2);
            }
            if let Some(end) = stopped(out, limits) {
                out.end = end;
                return None;
            }
            x = x2;
        }
    }
}
