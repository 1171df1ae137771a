//! Dyna (Sutton 1990; Sutton & Barto 2018, ch. 8, "Tabular Dyna-Q"): RGoal at S = 0 plus a learned
//! model of the world and `planning` model updates per real step.
//!
//! The maps are deterministic, so the model is what was seen: for each (s, a) tried, the (r, s') it
//! gave. After each real move's own update (RGoal's at S = 0) and its record in the model, `planning`
//! times: draw a seen (s, a) uniformly, and update the episode's goal g toward the model,
//!
//! ```text
//! Q(s, g, a) <- Q(s, g, a) + alpha (r + [s' != g] V_g(s') - Q(s, g, a))
//! ```
//!
//! V_g(s') the value of the row (s', g) over the 8 moves, as in all-goals: the expectation under the
//! policy (the max under the Q-learning target; Dyna-Q's max). A drawn (s, a) with s the goal's cell
//! is drawn and not used (Q(g, g, .) never changes). It is the planning baseline for thought-mode: each
//! model update is a virtual update, counted with RGoal's virtual transitions, so that `planning = n`
//! can be matched to a thought-mode length T by their virtual updates per real step.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::flat::{self, Fault, Seen};
use super::rules::Rules;
use crate::agent::{Action, Agent, EpisodeLimits, EpisodeOutcome, Observer};
use crate::base::rng::uniform_below;
use crate::world::{Cell, Env, Landmark, Move, N_MOVES};

/// A flat agent that plans with a model of what it has seen.
#[derive(Clone, Debug)]
pub struct Dyna<'e> {
    agent: Agent<'e>,
    planning: u32,
    model: Model,
}

impl<'e> Dyna<'e> {
    /// The method on `agent`, an agent at S = 0, with `planning` model updates per real step.
    pub fn new(agent: Agent<'e>, planning: u32) -> Dyna<'e> {
        let model = Model::new(agent.env());
        Dyna { agent, planning, model }
    }

    /// The agent whose table it learns.
    pub fn agent(&self) -> &Agent<'e> {
        &self.agent
    }

    /// The model learned so far.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The agent, to set its table by hand (for hand-worked examples).
    pub fn agent_mut(&mut self) -> &mut Agent<'e> {
        &mut self.agent
    }

    /// Records in the model that `a` in `s` gave `r` and `s2` (for hand-worked examples).
    pub fn record(&mut self, s: Cell, a: Move, r: f32, s2: Cell) {
        self.model.record(s, a, r, s2);
    }

    /// The model update of the pair (s, a) toward `goal` (what each planning step does with the pair it
    /// draws): the new Q(s, goal, a), or `None` if the pair was not tried or s is the goal's cell.
    pub fn model_update(&mut self, s: Cell, a: Move, goal: Landmark) -> Option<f32> {
        model_update(&mut self.agent, &self.model, s, a, goal)
    }

    pub(crate) fn set_beta(&mut self, beta: f32) {
        self.agent.set_beta(beta);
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
        let (planning, model) = (self.planning, &mut self.model);
        flat::episode(
            &mut self.agent,
            start,
            goal,
            limits,
            rng,
            observer,
            |agent, seen, rng| {
                model.record(seen.s, seen.a, seen.r, seen.s2);
                plan(agent, model, planning, seen, rng)
            },
        )
    }
}

/// `planning` model updates toward the episode's goal, each of a pair drawn from the model. Returns how
/// many were made.
fn plan(
    agent: &mut Agent<'_>,
    model: &Model,
    planning: u32,
    seen: Seen,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<u64, Fault> {
    let mut made = 0;
    for _ in 0..planning {
        let (s, a) = model.draw(rng);
        if let Some(q) = model_update(agent, model, s, a, seen.goal) {
            if !q.is_finite() {
                return Err((s, seen.goal, Action::Move(a), q));
            }
            made += 1;
        }
    }
    Ok(made)
}

/// The model update of the tried pair (s, a) toward `goal`: Q(s, g, a) toward r + [s' != g] V_g(s'),
/// (r, s') what the model holds. The new value, or `None` where s is the goal's cell (whose row never
/// changes) or the pair was not tried.
fn model_update(agent: &mut Agent<'_>, model: &Model, s: Cell, a: Move, goal: Landmark) -> Option<f32> {
    let goal_cell = agent.env().landmark_cell(goal);
    let (r, s2) = model.get(s, a)?;
    if s == goal_cell {
        return None;
    }
    let v = if s2 == goal_cell {
        0.0
    } else {
        Rules::of(agent.params()).value(&agent.q().row(s2, goal)[..N_MOVES])
    };
    Some(agent.update_toward(s, goal, Action::Move(a), r + v))
}

/// The model of a deterministic world: for each (s, a) tried, the (r, s') it gave, and the list of the
/// pairs tried, in the order first tried, to draw from uniformly.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Per (s, a), at s x 8 + a: the outcome, if tried.
    outcome: Vec<Option<(f32, Cell)>>,
    /// The pairs tried, as s x 8 + a.
    seen: Vec<u32>,
}

impl Model {
    /// An empty model of `env`.
    pub fn new(env: &Env) -> Model {
        Model {
            outcome: vec![None; env.n_cells() * N_MOVES],
            seen: Vec::new(),
        }
    }

    /// Records that `a` in `s` gave `r` and `s2`.
    pub fn record(&mut self, s: Cell, a: Move, r: f32, s2: Cell) {
        let at = s.index() * N_MOVES + a.index();
        if self.outcome[at].is_none() {
            self.seen.push(at as u32);
        }
        self.outcome[at] = Some((r, s2));
    }

    /// What `a` in `s` gave, if it was tried.
    pub fn get(&self, s: Cell, a: Move) -> Option<(f32, Cell)> {
        self.outcome[s.index() * N_MOVES + a.index()]
    }

    /// How many (s, a) pairs were tried.
    pub fn len(&self) -> usize {
        self.seen.len()
    }

    /// Whether nothing was tried yet.
    pub fn is_empty(&self) -> bool {
        self.seen.is_empty()
    }

    /// A pair tried, drawn uniformly. The model must not be empty.
    fn draw(&self, rng: &mut Xoshiro256PlusPlus) -> (Cell, Move) {
        let at = self.seen[uniform_below(rng, self.seen.len() as u32) as usize] as usize;
        (Cell((at / N_MOVES) as u32), Move::from_index(at % N_MOVES))
    }

    /// The pairs tried, in the order first tried.
    pub fn tried(&self) -> impl Iterator<Item = (Cell, Move)> + '_ {
        self.seen
            .iter()
            .map(|&at| (Cell(at / N_MOVES as u32), Move::from_index(at as usize % N_MOVES)))
    }
}
