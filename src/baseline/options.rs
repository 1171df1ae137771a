//! Landmark options with SMDP Q-learning (Sutton, Precup & Singh 1999, "Between MDPs and semi-MDPs").
//!
//! On a landmark cell s the actions are the 8 moves and an option o_m, "go to landmark m", for each
//! landmark m whose cell is not s; elsewhere the 8 moves. The table is RGoal's: o_m is the column of
//! the call C_m, and Q(s, g, o_m) its value. Options are available where RGoal's calls are (not in
//! pre-training), and an option cannot start an option.
//!
//! Inside o_m the agent follows the policy over the moves of the row (s, m) and updates it from each move
//! as RGoal at S = 0 would with goal m (intra-option learning):
//!
//! ```text
//! Q(x, m, b) <- Q(x, m, b) + alpha (r + Q(x', m, b') - Q(x, m, b)),   Q(m, m, .) = 0
//! ```
//!
//! When o_m, started in s0, ends at m after moves of summed reward R (the call cost Rc included, as
//! RGoal pays it for a call), the option's value takes the SMDP update
//!
//! ```text
//! Q(s0, g, o_m) <- Q(s0, g, o_m) + alpha (R + V_g(m) - Q(s0, g, o_m))
//! ```
//!
//! V_g(m) the value of the row (m, g) over its moves and options (the expectation under the policy, the
//! max under the Q-learning target). If the episode's goal is reached inside o_m, the episode ends there,
//! as in RGoal, and the target is R alone. A move taken outside an option gets the Sarsa update toward
//! the next action drawn at the top (which may be an option).
//!
//! This is RGoal at depth 1 with the monolithic SMDP update in place of the value decomposition: RGoal's
//! Q(s, g, C_m) learns Rc + Q(s, m, a') + V_g(m), the cost to m read from the subroutine's own row,
//! where the option's value learns the whole return R + V_g(m) from the returns it sees. With
//! [`OptionPolicy::Oracle`] the option follows a shortest path to m instead, and its row is not learned.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::episode::{Step, begun, broke, see, stopped};
use super::rules::{RowBuf, Rules};
use crate::agent::{Action, AgentParams, EpisodeLimits, EpisodeOutcome, Observer, OptionPolicy, QInit, QTable};
use crate::world::routes::{Route, routes_from};
use crate::world::{Cell, Env, Landmark, Move, N_MOVES};

/// An agent of landmark options.
#[derive(Clone, Debug)]
pub struct Options<'e> {
    env: &'e Env,
    q: QTable,
    params: AgentParams,
    rules: Rules,
    policy: OptionPolicy,
    /// Per landmark m, once used by the oracle: the first move of a shortest path to m from each cell.
    oracle: Vec<Option<Vec<Move>>>,
    buf: RowBuf,
}

/// Where an option stopped.
enum OptionEnd {
    /// At its landmark: the top level goes on from there.
    Landmark,
    /// The episode is over (its goal was reached inside the option, or a cap or the budget hit).
    Episode,
}

impl<'e> Options<'e> {
    /// A new agent, its table drawn from `rng` as RGoal's is.
    pub fn new(
        env: &'e Env,
        params: AgentParams,
        init: QInit,
        policy: OptionPolicy,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Options<'e> {
        Options::with_table(env, params, policy, QTable::new(env, init, rng))
    }

    /// An agent with a given table (for hand-worked examples).
    pub fn with_table(env: &'e Env, params: AgentParams, policy: OptionPolicy, q: QTable) -> Options<'e> {
        Options {
            env,
            q,
            params,
            rules: Rules::of(&params),
            policy,
            oracle: vec![None; env.n_landmarks()],
            buf: RowBuf::default(),
        }
    }

    /// The table: moves, and on landmark cells the options' values in the calls' columns.
    pub fn q(&self) -> &QTable {
        &self.q
    }

    /// The table, to set by hand (for hand-worked examples).
    pub fn q_mut(&mut self) -> &mut QTable {
        &mut self.q
    }

    pub(crate) fn set_beta(&mut self, beta: f32) {
        self.params.beta = beta;
        self.rules.set_beta(beta);
    }

    /// The top-level actions available in (s, g): the columns of the row (s, g) kept in `buf`.
    fn top_row(&mut self, s: Cell, g: Landmark, options: bool) {
        let row = self.q.row(s, g);
        match self.env.landmark_at(s).filter(|_| options) {
            Some(here) => self.buf.fill(row.iter().copied(), |c| c != N_MOVES + here.index()),
            None => self.buf.fill(row[..N_MOVES].iter().copied(), |_| true),
        }
    }

    /// Draws a top-level action in (s, g), with its value in the target of an update toward it (its own
    /// value under Sarsa, the row's max under Q-learning), read from the same row.
    fn choose_top(&mut self, s: Cell, g: Landmark, options: bool, rng: &mut Xoshiro256PlusPlus) -> (Action, f32) {
        self.top_row(s, g, options);
        let drawn = self.rules.draw(&self.buf.values, rng);
        let next = self.rules.next(&self.buf.values, drawn);
        (Action::from_column(self.buf.columns[drawn]), next)
    }

    /// V_g(x): the value of the top-level row (x, g); 0 at g.
    fn top_value(&mut self, x: Cell, g: Landmark, options: bool) -> f32 {
        if x == self.env.landmark_cell(g) {
            return 0.0;
        }
        self.top_row(x, g, options);
        self.rules.value(&self.buf.values)
    }

    /// Q(s, g, a) <- Q(s, g, a) + alpha (target - Q(s, g, a)); the new value.
    fn update(&mut self, s: Cell, g: Landmark, a: Action, target: f32) -> f32 {
        let q_sa = self.q.get(s, g, a);
        let q = q_sa + self.params.alpha * (target - q_sa);
        self.q.set(s, g, a, q);
        q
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
        let options = limits.calls;
        let mut out = begun();
        let mut s = start;
        if s == goal_cell {
            return out;
        }
        let mut a = self.choose_top(s, goal, options, rng).0;
        loop {
            match a {
                Action::Move(mv) => {
                    out.steps += 1;
                    let (s2, r) = env.step(s, mv);
                    let (a2, next) = if s2 == goal_cell {
                        (Action::Ret, 0.0)
                    } else {
                        self.choose_top(s2, goal, options, rng)
                    };
                    let target = r + next;
                    let q = self.update(s, goal, a, target);
                    if !q.is_finite() {
                        broke(&mut out, (s, goal, a, q));
                        return out;
                    }
                    let step = Step {
                        s,
                        g: goal,
                        a,
                        r,
                        s2,
                        g2: goal,
                        a2,
                        depth: 0,
                        updated: true,
                    };
                    see(observer, step);
                    (s, a) = (s2, a2);
                    if s == goal_cell {
                        return out;
                    }
                    if let Some(end) = stopped(&out, limits) {
                        out.end = end;
                        return out;
                    }
                }
                Action::Call(m) => {
                    match self.run_option(s, goal, m, limits, rng, observer, &mut out) {
                        OptionEnd::Episode => return out,
                        OptionEnd::Landmark => {}
                    }
                    if let Some(end) = stopped(&out, limits) {
                        out.end = end;
                        return out;
                    }
                    s = env.landmark_cell(m);
                    a = self.choose_top(s, goal, options, rng).0;
                }
                Action::Ret => unreachable!("RET is never drawn at the top level"),
            }
        }
    }

    /// Runs the option o_m from the landmark cell s0 of an episode toward `goal`, and gives it its SMDP
    /// update when it ends at m or at the goal.
    #[allow(clippy::too_many_arguments)]
    fn run_option<O: Observer>(
        &mut self,
        s0: Cell,
        goal: Landmark,
        m: Landmark,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
        out: &mut EpisodeOutcome,
    ) -> OptionEnd {
        let env = self.env;
        let (goal_cell, m_cell) = (env.landmark_cell(goal), env.landmark_cell(m));
        let option = Action::Call(m);
        out.calls += 1;
        out.virtual_transitions += 1;
        let mut total = self.params.call_cost;
        let mut x = s0;
        let mut b = self.choose_inner(x, m, rng);
        let call = Step {
            s: s0,
            g: goal,
            a: option,
            r: self.params.call_cost,
            s2: s0,
            g2: m,
            a2: Action::Move(b),
            depth: 1,
            updated: false,
        };
        see(observer, call);
        loop {
            out.steps += 1;
            let (x2, r) = env.step(x, b);
            total += r;
            let b2 = if x2 == m_cell {
                None
            } else {
                Some(self.choose_inner(x2, m, rng))
            };
            let updated = self.policy == OptionPolicy::Learned;
            if updated {
                // Intra-option learning: RGoal's S = 0 update of the row (x, m).
                let next = b2.map_or(0.0, |b2| self.rules.next(&self.q.row(x2, m)[..N_MOVES], b2.index()));
                let q = self.update(x, m, Action::Move(b), r + next);
                if !q.is_finite() {
                    broke(out, (x, m, Action::Move(b), q));
                    return OptionEnd::Episode;
                }
            }
            let a2 = b2.map_or(Action::Ret, Action::Move);
            let step = Step {
                s: x,
                g: m,
                a: Action::Move(b),
                r,
                s2: x2,
                g2: m,
                a2,
                depth: 1,
                updated,
            };
            see(observer, step);
            if x2 == goal_cell || x2 == m_cell {
                // The option is over: at the episode's goal the target is R alone.
                let v = if x2 == goal_cell {
                    0.0
                } else {
                    self.top_value(m_cell, goal, limits.calls)
                };
                let q = self.update(s0, goal, option, total + v);
                if !q.is_finite() {
                    broke(out, (s0, goal, option, q));
                    return OptionEnd::Episode;
                }
                if x2 == goal_cell {
                    // As in RGoal, the episode ends at its goal without a return.
                    return OptionEnd::Episode;
                }
                out.virtual_transitions += 1;
                return OptionEnd::Landmark;
            }
            if let Some(end) = stopped(out, limits) {
                out.end = end;
                return OptionEnd::Episode;
            }
            (x, b) = (x2, b2.expect("not at m"));
        }
    }

    /// The move an option toward m takes in x: drawn from the row (x, m), or the oracle's.
    fn choose_inner(&mut self, x: Cell, m: Landmark, rng: &mut Xoshiro256PlusPlus) -> Move {
        match self.policy {
            OptionPolicy::Learned => Move::from_index(self.rules.draw(&self.q.row(x, m)[..N_MOVES], rng)),
            OptionPolicy::Oracle => {
                let env = self.env;
                self.oracle[m.index()].get_or_insert_with(|| shortest_moves(env, m))[x.index()]
            }
        }
    }
}

/// The first move of a shortest path to m from each cell (any move where m cannot be reached, or at m):
/// the move whose cost plus the cost of the rest of the way is least, the first such in move order.
/// The moves cost the same both ways, so the routes from m are the routes to it.
pub(crate) fn shortest_moves(env: &Env, m: Landmark) -> Vec<Move> {
    let to_m = routes_from(env, env.landmark_cell(m));
    env.maze()
        .cells()
        .map(|x| {
            let mut best: Option<(Route, Move)> = None;
            for mv in Move::ALL {
                let (x2, _) = env.step(x, mv);
                let Some(rest) = to_m[x2.index()].filter(|_| x2 != x) else {
                    continue;
                };
                let (straight, diagonal) = if mv.is_diagonal() { (0, 1) } else { (1, 0) };
                let way = Route {
                    straight: rest.straight + straight,
                    diagonal: rest.diagonal + diagonal,
                };
                if best.is_none_or(|(b, _)| way < b) {
                    best = Some((way, mv));
                }
            }
            best.map_or(Move::ALL[0], |(_, mv)| mv)
        })
        .collect()
}
