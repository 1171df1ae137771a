//! The RGoal agent: the paper's Fig. 3, line by line.
//!
//! This is the plain reference implementation. It favours reading like the pseudo code over speed, and
//! every faster kernel is tested against it. The comments `# Take action.`, `# Choose action.` and
//! `# Update.` mark the three blocks of Fig. 3.
//!
//! The augmented state is (s, g): the agent's cell and its current subgoal, a landmark. The augmented
//! actions are the 8 moves, a call C_m per landmark m (push g, subgoal := m, reward Rc), and RET, taken
//! whenever s == g (pop the stack, reward 0, no update). The episode ends as soon as s is the episode's
//! goal G, also inside a subroutine.
//!
//! The softmax over a landmark row with its calls uses the row's cached weights
//! ([`crate::policy::weights`]): the agent keeps them beside its table and records every update in them.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::episode::{EpisodeEnd, EpisodeLimits, EpisodeOutcome, Learner, Mode, Observer, Transition};
use super::qtable::{Action, QInit, QTable};
use super::variant::{Policy, Target, ValueTerm, Variant};
use crate::base::rng::uniform_f32;
use crate::policy;
use crate::policy::weights::{RowWeights, Stored};
use crate::world::{Cell, Env, Landmark, N_MOVES};

/// The learning parameters of one agent.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AgentParams {
    /// Learning rate alpha.
    pub alpha: f32,
    /// Softmax inverse temperature beta.
    pub beta: f32,
    /// Rc, the reward of every subroutine call (the paper's -1).
    pub call_cost: f32,
    /// S, the stack depth limit: calls are available only while the stack holds fewer than S subgoals.
    /// S = 0 is flat Sarsa.
    pub depth: u32,
    /// What this agent does differently from the paper's RGoal (nothing by default).
    pub variant: Variant,
}

impl Default for AgentParams {
    fn default() -> Self {
        AgentParams {
            alpha: 0.1,
            beta: 1.0,
            call_cost: -1.0,
            depth: 100,
            variant: Variant::default(),
        }
    }
}

/// One agent: its Q table, its stack and its parameters, on one environment.
#[derive(Clone, Debug)]
pub struct Agent<'e> {
    env: &'e Env,
    q: QTable,
    /// The softmax weights of the landmark rows, kept as the values change.
    weights: RowWeights,
    stack: Vec<Landmark>,
    params: AgentParams,
    /// The stackless variant keeps no stack, only the number of calls made since the subgoal was last
    /// reset to G, so that S bounds nesting as it bounds the stack.
    open_calls: u32,
    /// The episode in progress: its goal G (the stackless V term and RET need it) and whether calls are
    /// enabled (the Q-learning target looks at the actions available).
    goal: Landmark,
    calls_enabled: bool,
}

impl<'e> Agent<'e> {
    /// A new agent whose table is initialised from `init`, drawing its noise from `rng`.
    pub fn new(env: &'e Env, params: AgentParams, init: QInit, rng: &mut Xoshiro256PlusPlus) -> Agent<'e> {
        Agent::with_table(env, params, QTable::new(env, init, rng))
    }

    /// An agent with a given table (for hand-worked examples and tests).
    pub fn with_table(env: &'e Env, params: AgentParams, q: QTable) -> Agent<'e> {
        let mut agent = Agent {
            env,
            q,
            weights: RowWeights::new(env.maze().n_landmarks(), params.beta),
            stack: Vec::with_capacity(params.depth.min(1024) as usize),
            params,
            open_calls: 0,
            goal: Landmark(0),
            calls_enabled: true,
        };
        agent.rebuild_weights();
        agent
    }

    /// Rebuilds the weights of every landmark row from the table.
    fn rebuild_weights(&mut self) {
        let maze = self.env.maze();
        for m in maze.landmarks() {
            for g in maze.landmarks() {
                self.weights.rebuild(m, g, self.q.row(maze.landmark_cell(m), g));
            }
        }
    }

    /// Sets the episode's goal G and whether calls are enabled, as [`Agent::episode`] does at its start
    /// (for hand-worked examples of single updates).
    pub fn set_episode(&mut self, goal: Landmark, calls_enabled: bool) {
        self.goal = goal;
        self.calls_enabled = calls_enabled;
    }

    /// Sets beta (a beta schedule changes it between episodes); a new beta makes the cached weights
    /// stale, each row rebuilt when it is next used.
    pub fn set_beta(&mut self, beta: f32) {
        self.params.beta = beta;
        self.weights.set_beta(beta);
    }

    /// The agent's Q table.
    pub fn q(&self) -> &QTable {
        &self.q
    }

    /// The table, to change by hand (for hand-worked examples); the cached weights are rebuilt from it
    /// when the returned guard is dropped.
    pub fn q_mut(&mut self) -> QEdit<'_, 'e> {
        QEdit(self)
    }

    /// The environment the agent learns on.
    pub fn env(&self) -> &'e Env {
        self.env
    }

    /// The agent's learning parameters.
    pub fn params(&self) -> &AgentParams {
        &self.params
    }

    /// Pushes a subgoal as a call would (for hand-worked examples of a full stack).
    pub fn push_subgoal(&mut self, g: Landmark) {
        self.stack.push(g);
    }

    /// The subgoals on the stack, bottom first.
    pub fn stack(&self) -> &[Landmark] {
        &self.stack
    }

    /// Fig. 3's EPISODE(S, G, think-flag).
    pub fn episode<O: Observer>(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> EpisodeOutcome {
        let env = self.env;
        let goal_cell = env.landmark_cell(goal);
        let think = mode == Mode::Thought;
        let mut out = EpisodeOutcome {
            end: EpisodeEnd::Goal,
            steps: 0,
            virtual_transitions: 0,
            calls: 0,
            fault: None,
        };
        // s <- S; g <- G; stack <- empty
        let (mut s, mut g) = (start, goal);
        self.stack.clear();
        self.open_calls = 0;
        self.set_episode(goal, limits.calls);
        let stackless = !self.params.variant.stack;
        // A start on the goal is an episode of 0 steps: nothing to choose.
        if s == goal_cell {
            return out;
        }
        // Choose a from s, g using the policy derived from Q.
        let mut a = self.choose(s, g, limits.calls, rng);
        // while s != G
        loop {
            // # Take action.
            let (s2, g2, r) = match a {
                Action::Ret if stackless => {
                    // The stackless RGoal: the subgoal resets to the episode's goal.
                    out.virtual_transitions += 1;
                    self.open_calls = 0;
                    (s, goal, 0.0)
                }
                Action::Ret => {
                    out.virtual_transitions += 1;
                    let popped = self.stack.pop().expect("RET is chosen only inside a subroutine");
                    (s, popped, 0.0)
                }
                Action::Call(m) => {
                    out.virtual_transitions += 1;
                    out.calls += 1;
                    if stackless {
                        self.open_calls += 1;
                    } else {
                        self.stack.push(g);
                    }
                    (s, m, self.params.call_cost)
                }
                Action::Move(mv) => {
                    out.steps += 1;
                    if think {
                        // A primitive move in thought-mode: s jumps to the current subgoal.
                        out.virtual_transitions += 1;
                        (env.landmark_cell(g), g, 0.0)
                    } else {
                        let (s2, r) = env.step(s, mv);
                        (s2, g, r)
                    }
                }
            };
            // # Choose action.
            let a2 = if s2 == env.landmark_cell(g2) {
                Action::Ret
            } else {
                self.choose(s2, g2, limits.calls, rng)
            };
            // # Update.
            let is_call = matches!(a, Action::Call(_));
            let updated = !(s == env.landmark_cell(g) || (think && !is_call));
            if updated {
                let q = self.update(s, g, a, r, s2, g2, a2);
                if !q.is_finite() {
                    out.end = EpisodeEnd::NonFinite;
                    out.fault = Some((s, g, a, q));
                    return out;
                }
            }
            observer.transition(&Transition {
                mode,
                s,
                g,
                a,
                r,
                s2,
                g2,
                a2,
                depth: self.stack.len(),
                updated,
            });
            (s, g, a) = (s2, g2, a2);

            if s == goal_cell {
                out.end = EpisodeEnd::Goal;
                return out;
            }
            if !think && out.steps >= limits.budget {
                out.end = EpisodeEnd::Budget;
                return out;
            }
            if out.steps >= limits.max_steps {
                out.end = EpisodeEnd::StepCap;
                return out;
            }
            if out.virtual_transitions >= limits.max_virtual {
                out.end = EpisodeEnd::VirtualCap;
                return out;
            }
        }
    }

    /// Whether calls are available in state s: s is a landmark, the stack holds fewer than S subgoals
    /// (stackless: fewer than S calls are open), and calls are enabled for this episode (they are not in
    /// pre-training).
    pub fn calls_available(&self, s: Cell, calls_enabled: bool) -> bool {
        let open = if self.params.variant.stack {
            self.stack.len() as u64
        } else {
            u64::from(self.open_calls)
        };
        calls_enabled && self.env.landmark_at(s).is_some() && open < u64::from(self.params.depth)
    }

    /// The actions available in (s, g), as a prefix of its row: the 8 moves, and the calls when they are
    /// available.
    fn live_row(&self, s: Cell, g: Landmark, calls_enabled: bool) -> &[f32] {
        let row = self.q.row(s, g);
        if self.calls_available(s, calls_enabled) {
            row
        } else {
            &row[..N_MOVES]
        }
    }

    /// Chooses an action in (s, g) from the policy (softmax, or epsilon-greedy) over the available
    /// actions.
    pub fn choose(&mut self, s: Cell, g: Landmark, calls_enabled: bool, rng: &mut Xoshiro256PlusPlus) -> Action {
        let v = self.params.variant;
        let calls = self.calls_available(s, calls_enabled);
        if v.policy == Policy::Softmax && calls {
            // A landmark row with its calls: the row's cached weights.
            let m = self.env.landmark_at(s).expect("calls are available only on landmarks");
            return Action::from_column(policy::weights::sample(self.current_weights(m, g), uniform_f32(rng)));
        }
        let live = self.live_row(s, g, calls_enabled);
        Action::from_column(match v.policy {
            // The 8 moves alone: their weights afresh.
            Policy::Softmax => policy::sample(live, self.params.beta, rng),
            Policy::EpsilonGreedy => policy::epsilon_greedy_sample(live, v.epsilon, rng),
        })
    }

    /// The cached weights of the row of (the cell of landmark m, subgoal g), rebuilt first if a new beta
    /// made them stale.
    fn current_weights(&mut self, m: Landmark, g: Landmark) -> &[policy::weights::Chunk] {
        if !self.weights.is_current(m, g) {
            self.weights.rebuild(m, g, self.q.row(self.env.landmark_cell(m), g));
        }
        self.weights.row(m, g)
    }

    /// The value of the row of (the cell of landmark x, subgoal g): its expectation under the policy
    /// (Eq. 6; for the softmax, under the row's cached weights), or its max under [`ValueTerm::Max`]. Every
    /// entry of the row takes part, calls included, whatever the stack depth.
    pub fn row_value(&mut self, x: Landmark, g: Landmark) -> f32 {
        let v = self.params.variant;
        if (v.value, v.policy) == (ValueTerm::Expectation, Policy::Softmax) {
            self.current_weights(x, g);
        }
        let row = self.q.row(self.env.landmark_cell(x), g);
        match (v.value, v.policy) {
            (ValueTerm::Max, _) => policy::row_max(row),
            (ValueTerm::Expectation, Policy::Softmax) => policy::weights::expectation(self.weights.row(x, g), row),
            (ValueTerm::Expectation, Policy::EpsilonGreedy) => policy::epsilon_greedy_expectation(row, v.epsilon),
        }
    }

    /// The V term of the update for a transition from subgoal g to g': 0 when g' == g; otherwise V_g(g'),
    /// the value of the row (g', g); in the stackless variant V_G(g') - V_G(g), with V_G(G) = 0.
    pub fn v_term(&mut self, g: Landmark, g2: Landmark) -> f32 {
        if g2 == g {
            return 0.0;
        }
        if self.params.variant.stack {
            self.row_value(g2, g)
        } else {
            let goal = self.goal;
            let mut v_goal = |x: Landmark| if x == goal { 0.0 } else { self.row_value(x, goal) };
            v_goal(g2) - v_goal(g)
        }
    }

    /// Eq. (9): Q(s,g,a) <- Q(s,g,a) + alpha (r + Q(s',g',a') - Q(s,g,a) + V_g(g')), with Q(x,x,RET) = 0.
    /// The sum is evaluated left to right, ((r + Q') - Q) + V, and every faster kernel must do the same.
    /// Under the authors' Q-learning target, Q(s',g',a') is the largest finite Q of the whole stored row
    /// (s',g'), calls included whether or not they are available; under `q-learning-available`, the
    /// largest Q of the actions available in (s',g'). Both are still 0 when a' is RET. On a landmark cell
    /// the new value's weight is recorded in the row's cached weights. Returns the new value.
    #[allow(clippy::too_many_arguments)]
    pub fn update(&mut self, s: Cell, g: Landmark, a: Action, r: f32, s2: Cell, g2: Landmark, a2: Action) -> f32 {
        let q_next = match (self.params.variant.target, a2) {
            // The authors' switch: the whole stored row, available or not.
            (Target::QLearning, Action::Move(_) | Action::Call(_)) => policy::row_max(self.q.row(s2, g2)),
            (Target::QLearningAvailable, Action::Move(_) | Action::Call(_)) => {
                policy::row_max(self.live_row(s2, g2, self.calls_enabled))
            }
            _ => self.q.get(s2, g2, a2),
        };
        let v = self.v_term(g, g2);
        let q_sa = self.q.get(s, g, a);
        let td = r + q_next - q_sa + v;
        let q = q_sa + self.params.alpha * td;
        self.q.set(s, g, a, q);
        if let (Some(m), Some(col)) = (self.env.landmark_at(s), a.column())
            && self.weights.set(m, g, col, q) == Stored::RebuildRow
        {
            self.weights.rebuild(m, g, self.q.row(s, g));
        }
        q
    }

    /// Q(s, g, a) <- Q(s, g, a) + alpha (target - Q(s, g, a)): an update toward a target made outside
    /// Fig. 3's loop (the baselines' updates of other goals and of their models), recorded in the cached
    /// weights as [`Agent::update`] records its own. Returns the new value.
    pub fn update_toward(&mut self, s: Cell, g: Landmark, a: Action, target: f32) -> f32 {
        let q_sa = self.q.get(s, g, a);
        let q = q_sa + self.params.alpha * (target - q_sa);
        self.q.set(s, g, a, q);
        if let (Some(m), Some(col)) = (self.env.landmark_at(s), a.column())
            && self.weights.set(m, g, col, q) == Stored::RebuildRow
        {
            self.weights.rebuild(m, g, self.q.row(s, g));
        }
        q
    }
}

/// The agent's table open for changes by hand ([`Agent::q_mut`]): when it is dropped, the cached weights
/// are rebuilt from the changed table, so that the agent's policy is that of its values.
pub struct QEdit<'a, 'e>(&'a mut Agent<'e>);

impl std::ops::Deref for QEdit<'_, '_> {
    type Target = QTable;
    fn deref(&self) -> &QTable {
        &self.0.q
    }
}

impl std::ops::DerefMut for QEdit<'_, '_> {
    fn deref_mut(&mut self) -> &mut QTable {
        &mut self.0.q
    }
}

impl Drop for QEdit<'_, '_> {
    fn drop(&mut self) {
        self.0.rebuild_weights();
    }
}

/// The reference agent's episode, before it is run: the reference runs a whole episode at a time, the
/// loop of Fig. 3 as written.
#[derive(Copy, Clone, Debug)]
pub struct PendingEpisode {
    start: Cell,
    goal: Landmark,
    mode: Mode,
    limits: EpisodeLimits,
}

impl Learner for Agent<'_> {
    type Episode = PendingEpisode;

    fn begin(
        &mut self,
        start: Cell,
        goal: Landmark,
        mode: Mode,
        limits: EpisodeLimits,
        _rng: &mut Xoshiro256PlusPlus,
    ) -> Result<PendingEpisode, EpisodeOutcome> {
        Ok(PendingEpisode {
            start,
            goal,
            mode,
            limits,
        })
    }

    fn proceed<O: Observer>(
        &mut self,
        ep: &mut PendingEpisode,
        _fast_steps: u64,
        rng: &mut Xoshiro256PlusPlus,
        observer: &mut O,
    ) -> Option<EpisodeOutcome> {
        Some(self.episode(ep.start, ep.goal, ep.mode, ep.limits, rng, observer))
    }

    fn table(&self) -> QTable {
        self.q.clone()
    }

    fn set_beta(&mut self, beta: f32) {
        Agent::set_beta(self, beta);
    }
}
