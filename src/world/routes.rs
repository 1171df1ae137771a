//! Shortest routes between landmarks with the paper's move costs, for the "best possible" score.
//!
//! Dijkstra over the free cells from each landmark, with the cost of a move the negated reward of
//! `super::env` (1 straight, sqrt(2) diagonal; wall hits are never on a shortest route). Costs are kept
//! exactly as (straight moves, diagonal moves) pairs compared by a + b sqrt(2), so equal-cost routes are
//! recognised as such and the step count of the optimal route is well defined.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::env::Env;
use super::grid::{Cell, Landmark};
use super::moves::Move;

/// The optimal route between two cells: its numbers of straight and diagonal moves.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Route {
    /// Straight moves.
    pub straight: u32,
    /// Diagonal moves.
    pub diagonal: u32,
}

impl Route {
    /// The route's cost with the paper's move costs: straight + sqrt(2) diagonal.
    pub fn cost(&self) -> f64 {
        f64::from(self.straight) + std::f64::consts::SQRT_2 * f64::from(self.diagonal)
    }

    /// The route's real steps.
    pub fn steps(&self) -> u32 {
        self.straight + self.diagonal
    }
}

impl Ord for Route {
    fn cmp(&self, other: &Self) -> Ordering {
        // a + b sqrt 2 vs c + d sqrt 2: exact in f64 for the sizes of any map that fits in memory, since
        // distinct values differ by far more than the rounding error; equal pairs compare equal.
        if self == other {
            Ordering::Equal
        } else {
            self.cost()
                .total_cmp(&other.cost())
                .then(self.steps().cmp(&other.steps()))
        }
    }
}

impl PartialOrd for Route {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The optimal route from `from` to every cell (`None` where unreachable).
pub(crate) fn routes_from(env: &Env, from: Cell) -> Vec<Option<Route>> {
    let mut best: Vec<Option<Route>> = vec![None; env.n_cells()];
    let mut heap = BinaryHeap::new();
    best[from.index()] = Some(Route {
        straight: 0,
        diagonal: 0,
    });
    heap.push(std::cmp::Reverse((
        Route {
            straight: 0,
            diagonal: 0,
        },
        from,
    )));
    while let Some(std::cmp::Reverse((route, cell))) = heap.pop() {
        if best[cell.index()] != Some(route) {
            continue;
        }
        for m in Move::ALL {
            let (next, _) = env.step(cell, m);
            if next == cell {
                continue;
            }
            let r = if m.is_diagonal() {
                Route {
                    diagonal: route.diagonal + 1,
                    ..route
                }
            } else {
                Route {
                    straight: route.straight + 1,
                    ..route
                }
            };
            if best[next.index()].is_none_or(|b| r < b) {
                best[next.index()] = Some(r);
                heap.push(std::cmp::Reverse((r, next)));
            }
        }
    }
    best
}

/// The optimal routes between every ordered pair of landmarks: `routes[a][b]` from a to b.
pub fn landmark_routes(env: &Env) -> Vec<Vec<Route>> {
    let maze = env.maze();
    maze.landmarks()
        .map(|a| {
            let from = routes_from(env, maze.landmark_cell(a));
            maze.landmarks()
                .map(|b| from[maze.landmark_cell(b).index()].expect("a valid maze connects its landmarks"))
                .collect()
        })
        .collect()
}

/// The best score possible in the main phase, in episodes per step: 1 / the mean over the drawn pairs
/// (every ordered pair, start == goal included, as the schedule draws them) of the optimal route's steps.
pub fn best_episodes_per_step(env: &Env) -> f64 {
    let routes = landmark_routes(env);
    let n = routes.len() as f64;
    let mean = routes.iter().flatten().map(|r| f64::from(r.steps())).sum::<f64>() / (n * n);
    1.0 / mean
}

/// The best score possible in pre-training: the same over the near pairs, both directions.
pub(crate) fn best_pretrain_episodes_per_step(env: &Env, near: &[(Landmark, Landmark)]) -> f64 {
    let routes = landmark_routes(env);
    let mean = near
        .iter()
        .map(|(a, b)| f64::from(routes[a.index()][b.index()].steps()))
        .sum::<f64>()
        / near.len() as f64;
    1.0 / mean
}
