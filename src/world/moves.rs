//! The 8 primitive moves and their rewards (spec, "Environment").

/// One of the 8 primitive moves. The discriminant is the move's column in a Q-table row.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Move {
    /// East.
    E = 0,
    /// South.
    S = 1,
    /// West.
    W = 2,
    /// North.
    N = 3,
    /// South-east.
    SE = 4,
    /// South-west.
    SW = 5,
    /// North-west.
    NW = 6,
    /// North-east.
    NE = 7,
}

/// The number of primitive moves, the width of a Q-table row on a cell that is not a landmark.
pub const N_MOVES: usize = 8;

/// The reward of a diagonal move that succeeds: -sqrt(2), the paper's value, in f32.
pub const DIAGONAL_REWARD: f32 = -std::f32::consts::SQRT_2;
/// The reward of a straight move, and of any move into a wall (the agent stays where it is).
pub const STRAIGHT_REWARD: f32 = -1.0;

impl Move {
    /// The 8 moves, in the order of the Q table's move columns.
    pub const ALL: [Move; N_MOVES] = [
        Move::E,
        Move::S,
        Move::W,
        Move::N,
        Move::SE,
        Move::SW,
        Move::NW,
        Move::NE,
    ];

    /// The move with column `i` of a Q-table row; `i` must be below [`N_MOVES`].
    pub fn from_index(i: usize) -> Move {
        Move::ALL[i]
    }

    /// The move's column in a Q table row.
    pub fn index(self) -> usize {
        self as usize
    }

    /// (row delta, column delta).
    pub fn delta(self) -> (i64, i64) {
        match self {
            Move::E => (0, 1),
            Move::S => (1, 0),
            Move::W => (0, -1),
            Move::N => (-1, 0),
            Move::SE => (1, 1),
            Move::SW => (1, -1),
            Move::NW => (-1, -1),
            Move::NE => (-1, 1),
        }
    }

    /// Whether the move is diagonal.
    pub fn is_diagonal(self) -> bool {
        let (dr, dc) = self.delta();
        dr != 0 && dc != 0
    }
}
