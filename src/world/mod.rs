//! The world: the maze an agent lives in. A map file is parsed into a [`Maze`] (its [`Cell`]s and
//! numbered [`Landmark`]s), the [`Env`] precomputes the 8 [`Move`]s and their rewards over it, `mapgen`
//! makes large seeded mazes, and `routes` finds the optimal routes that give the best score possible.
//! Nothing here knows of agents.

mod env;
mod grid;
mod map_error;
pub mod mapgen;
mod maze;
mod moves;
mod parse;
pub mod routes;
pub(crate) mod source;

pub use env::Env;
pub(crate) use env::NO_LANDMARK;
pub use grid::{Cell, Landmark, Pos, Tile};
pub use map_error::{MapError, MapErrorKind};
pub use maze::{MAX_GRID_CELLS, Maze};
pub use moves::{DIAGONAL_REWARD, Move, N_MOVES, STRAIGHT_REWARD};
pub use source::MapSource;
