//! A trained agent's greedy route from one landmark to another, with its subroutine calls: the data of
//! the route picture.

use crate::agent::{
    Action, Agent, AgentParams, EpisodeEnd, EpisodeLimits, Mode, Observer, QTable, Transition, Variant,
};
use crate::analysis::StudyError;
use crate::base::rng::seeded_stream;
use crate::plot::{CallMark, RouteTrace, Stretch, render_maze};
use crate::run::{DEFAULT_BASE_SEED, RunConfig, RunError, RunSeed, run_observed};
use crate::world::routes::landmark_routes;
use crate::world::{Env, Landmark};

/// Keeps the table an agent ends its run with.
struct FinalTable(Option<QTable>);

impl Observer for FinalTable {
    fn wants_tables(&self) -> bool {
        true
    }

    fn run_end(&mut self, q: &QTable) {
        self.0 = Some(q.clone());
    }
}

/// Trains an agent as `rgoal run` would and returns its final Q table.
pub fn train(env: &Env, config: &RunConfig, seed: RunSeed) -> Result<QTable, RunError> {
    let mut keep = FinalTable(None);
    run_observed(env, config, seed, &mut keep)?;
    Ok(keep.0.expect("a finished run shows its final table"))
}

/// Builds the stretches and calls of a route from its transitions.
struct Tracer {
    stretches: Vec<Stretch>,
    calls: Vec<CallMark>,
}

impl Observer for Tracer {
    fn transition(&mut self, t: &Transition) {
        match t.a {
            Action::Move(_) => self
                .stretches
                .last_mut()
                .expect("a route starts with a stretch")
                .cells
                .push(t.s2),
            Action::Call(m) => {
                self.calls.push(CallMark {
                    cell: t.s,
                    callee: m,
                    depth: t.depth,
                });
                self.stretches.push(Stretch {
                    subgoal: m,
                    depth: t.depth,
                    cells: vec![t.s],
                });
            }
            Action::Ret => self.stretches.push(Stretch {
                subgoal: t.g2,
                depth: t.depth,
                cells: vec![t.s],
            }),
        }
    }
}

/// The greedy episode of table `q` from `from` to `to`: at every state the best available action (the
/// softmax at an infinite inverse temperature), with calls available up to stack depth `depth` (with a
/// stack, or stackless when `stack` is false, as the table was trained), and no learning. Stops after
/// `max_steps` real steps or 10,000 virtual transitions if it does not arrive.
pub fn greedy_route(
    env: &Env,
    q: QTable,
    depth: u32,
    stack: bool,
    from: Landmark,
    to: Landmark,
    max_steps: u64,
) -> RouteTrace {
    let params = AgentParams {
        alpha: 0.0,
        beta: f32::MAX,
        call_cost: -1.0,
        depth,
        variant: Variant {
            stack,
            ..Variant::default()
        },
    };
    let mut agent = Agent::with_table(env, params, q);
    let start = env.landmark_cell(from);
    let mut tracer = Tracer {
        stretches: vec![Stretch {
            subgoal: to,
            depth: 0,
            cells: vec![start],
        }],
        calls: Vec::new(),
    };
    let limits = EpisodeLimits {
        calls: true,
        budget: max_steps,
        max_steps,
        max_virtual: 10_000,
    };
    let out = agent.episode(start, to, Mode::Real, limits, &mut seeded_stream(0, 0, 0), &mut tracer);
    tracer.stretches.retain(|s| s.cells.len() > 1 || s.depth == 0);
    RouteTrace {
        start: from,
        goal: to,
        stretches: tracer.stretches,
        calls: tracer.calls,
        reached: out.end == EpisodeEnd::Goal,
        steps: out.steps,
    }
}

/// The route picture of `reproduce`: an agent trained with S = 4 for `steps` real steps, seed 0, and its
/// greedy route between the two landmarks whose optimal route is longest.
pub(crate) fn route_figure(env: &Env, steps: u64) -> Result<Vec<u8>, StudyError> {
    let config = RunConfig {
        steps,
        depth: 4,
        ..RunConfig::default()
    };
    let seed = RunSeed {
        base: DEFAULT_BASE_SEED,
        index: 0,
    };
    let q = train(env, &config, seed)?;
    let routes = landmark_routes(env);
    let (mut from, mut to, mut longest) = (0, 1, 0.0);
    for (a, row) in routes.iter().enumerate() {
        for (b, r) in row.iter().enumerate() {
            if r.cost() > longest {
                (from, to, longest) = (a, b, r.cost());
            }
        }
    }
    let trace = greedy_route(
        env,
        q,
        config.depth,
        true,
        Landmark(from as u32),
        Landmark(to as u32),
        10_000,
    );
    let title = format!(
        "Greedy route after {:.0}M steps of training (S = 4): landmark {from} to {to} (optimal cost {:.1})",
        steps as f64 / 1e6,
        longest
    );
    Ok(render_maze(env.maze(), &title, Some(&trace))?)
}
