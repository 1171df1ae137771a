//! A seeded generator of large mazes for scaling experiments.
//!
//! The layout resembles the authors' room maps at a larger scale: a grid of square rooms whose walls are
//! opened by doors along a random spanning tree of the rooms (so every room reaches every other) plus a
//! share of extra doors (so there are loops and several routes), then short random wall stubs inside
//! the rooms. Any floor cell outside the largest connected region is walled in, so every landmark
//! reaches every other, and the landmarks are spread by dart throwing with a minimum spacing that
//! shrinks until they all fit. The same parameters always give the same map.

use rand_xoshiro::Xoshiro256PlusPlus;

use super::maze::MAX_GRID_CELLS;
use super::moves::Move;
use crate::base::ConfigError;
use crate::base::rng::{seeded_stream, uniform_below, uniform_f32};

/// What to generate.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MapSpec {
    /// The map's width in cells, walls included.
    pub width: u32,
    /// The map's height in cells, walls included.
    pub height: u32,
    /// How many landmarks to place.
    pub landmarks: u32,
    /// The side of a room in cells, walls included (at least 4).
    pub room: u32,
    /// The fraction of the room interiors turned into short wall stubs.
    pub wall_density: f64,
    /// The seed of the generator's stream.
    pub seed: u64,
}

/// The share of the room-to-room walls that get a door beyond the spanning tree's.
const EXTRA_DOORS: f32 = 0.3;

/// Generates a map in the text format of `super::maze`: the room walls with a door per wall of a random
/// spanning tree of the rooms and some extra doors, short wall stubs inside the rooms, the largest
/// connected floor region kept, and the landmarks thrown as darts. The phases draw from one stream in
/// that order, so the same spec gives the same map.
pub fn generate(spec: &MapSpec) -> Result<String, ConfigError> {
    check(spec)?;
    let mut rng = seeded_stream(spec.seed, 0x6d61_7067_656e, 0);
    let mut grid = Grid::rooms(spec);
    grid.open_doors(&mut rng);
    grid.add_stubs(spec.wall_density, &mut rng);
    let free = grid.keep_largest_region(spec.landmarks)?;
    let landmarks = grid.place_landmarks(free, spec.landmarks, &mut rng);
    Ok(grid.text(&landmarks))
}

/// Refuses a spec no map can be generated from, by the key at fault.
fn check(spec: &MapSpec) -> Result<(), ConfigError> {
    if spec.width < 5 || spec.height < 5 {
        return Err(ConfigError::new("width", "a generated map must be at least 5 x 5"));
    }
    if (spec.width as u64) * (spec.height as u64) > MAX_GRID_CELLS {
        return Err(ConfigError::new(
            "width",
            format!("width x height must be at most {} cells", MAX_GRID_CELLS),
        ));
    }
    if spec.room < 4 {
        return Err(ConfigError::new("room", "a room must be at least 4 cells wide"));
    }
    if !(0.0..0.5).contains(&spec.wall_density) {
        return Err(ConfigError::new("wall_density", "must be in [0, 0.5)"));
    }
    if spec.landmarks < 2 {
        return Err(ConfigError::new("landmarks", "a map needs at least 2 landmarks"));
    }
    Ok(())
}

/// A map being generated: `w` x `h` tiles, rooms `k` tiles apart, `wall[r * w + c]` true for a wall.
struct Grid {
    w: usize,
    h: usize,
    k: usize,
    wall: Vec<bool>,
}

impl Grid {
    /// The border and the room walls on every k-th row and column, with no door yet.
    fn rooms(spec: &MapSpec) -> Grid {
        let (w, h, k) = (spec.width as usize, spec.height as usize, spec.room as usize);
        let mut wall = vec![false; w * h];
        for r in 0..h {
            for c in 0..w {
                if r == 0 || c == 0 || r == h - 1 || c == w - 1 || r % k == 0 || c % k == 0 {
                    wall[r * w + c] = true;
                }
            }
        }
        Grid { w, h, k, wall }
    }

    /// The rooms' grid: (rows, columns). Room (i, j) spans rows i*k+1 .. min((i+1)*k, h-1).
    fn room_counts(&self) -> (usize, usize) {
        ((self.h - 2) / self.k + 1, (self.w - 2) / self.k + 1)
    }

    /// Opens a door in the wall between room (i, j) and its neighbour to the east or south.
    fn open_door(&mut self, i: usize, j: usize, east: bool, rng: &mut Xoshiro256PlusPlus) {
        let (w, h, k) = (self.w, self.h, self.k);
        let span = |i: usize, n: usize| (i * k + 1, ((i + 1) * k).min(n - 1));
        let (r0, r1) = span(i, h);
        let (c0, c1) = span(j, w);
        if east {
            let c = (j + 1) * k;
            if c >= w - 1 || r1 <= r0 {
                return;
            }
            let r = r0 + uniform_below(rng, (r1 - r0) as u32) as usize;
            self.wall[r * w + c] = false;
        } else {
            let r = (i + 1) * k;
            if r >= h - 1 || c1 <= c0 {
                return;
            }
            let c = c0 + uniform_below(rng, (c1 - c0) as u32) as usize;
            self.wall[r * w + c] = false;
        }
    }

    /// A door for each edge of a random spanning tree of the rooms (depth-first search), then extra doors.
    fn open_doors(&mut self, rng: &mut Xoshiro256PlusPlus) {
        let (rooms_r, rooms_c) = self.room_counts();
        let mut seen = vec![false; rooms_r * rooms_c];
        let mut stack = vec![(0usize, 0usize)];
        seen[0] = true;
        while let Some(&(i, j)) = stack.last() {
            let mut next = Vec::with_capacity(4);
            if i > 0 && !seen[(i - 1) * rooms_c + j] {
                next.push((i - 1, j));
            }
            if i + 1 < rooms_r && !seen[(i + 1) * rooms_c + j] {
                next.push((i + 1, j));
            }
            if j > 0 && !seen[i * rooms_c + j - 1] {
                next.push((i, j - 1));
            }
            if j + 1 < rooms_c && !seen[i * rooms_c + j + 1] {
                next.push((i, j + 1));
            }
            if next.is_empty() {
                stack.pop();
                continue;
            }
            let (ni, nj) = next[uniform_below(rng, next.len() as u32) as usize];
            seen[ni * rooms_c + nj] = true;
            let (ai, aj, east) = if ni == i {
                (i, j.min(nj), true)
            } else {
                (i.min(ni), j, false)
            };
            self.open_door(ai, aj, east, rng);
            stack.push((ni, nj));
        }
        for i in 0..rooms_r {
            for j in 0..rooms_c {
                for east in [true, false] {
                    if uniform_f32(rng) < EXTRA_DOORS {
                        self.open_door(i, j, east, rng);
                    }
                }
            }
        }
    }

    /// Short wall stubs inside the rooms, never on a room wall's inner face (so doors stay usable), until
    /// `density` of the floor is wall.
    fn add_stubs(&mut self, density: f64, rng: &mut Xoshiro256PlusPlus) {
        let (w, h, k) = (self.w, self.h, self.k);
        let interior = self.wall.iter().filter(|&&x| !x).count();
        let target = (density * interior as f64) as usize;
        let mut walls = 0;
        let mut attempts = 0;
        while walls < target && attempts < 100 * target.max(1) {
            attempts += 1;
            let horizontal = uniform_below(rng, 2) == 0;
            let len = 2 + uniform_below(rng, (k as u32 / 2).max(1)) as usize;
            let r0 = 2 + uniform_below(rng, (h - 4) as u32) as usize;
            let c0 = 2 + uniform_below(rng, (w - 4) as u32) as usize;
            for step in 0..len {
                let (r, c) = if horizontal { (r0, c0 + step) } else { (r0 + step, c0) };
                let inner = |x: usize, n: usize| x % k >= 2 && x % k <= k - 2 && x < n - 2;
                if !inner(r, h) || !inner(c, w) {
                    break;
                }
                if !self.wall[r * w + c] {
                    self.wall[r * w + c] = true;
                    walls += 1;
                }
            }
        }
    }

    /// Keeps only the largest 8-connected floor region (the first of the largest), walling the rest, and
    /// returns its size; refuses a map with no floor or too little for `landmarks`.
    fn keep_largest_region(&mut self, landmarks: u32) -> Result<usize, ConfigError> {
        let (w, h) = (self.w, self.h);
        let mut region = vec![u32::MAX; w * h];
        let mut sizes = Vec::new();
        for i in 0..w * h {
            if self.wall[i] || region[i] != u32::MAX {
                continue;
            }
            let id = sizes.len() as u32;
            let mut stack = vec![i];
            region[i] = id;
            let mut size = 0usize;
            while let Some(j) = stack.pop() {
                size += 1;
                let (r, c) = ((j / w) as i64, (j % w) as i64);
                for (dr, dc) in Move::ALL.map(|m| m.delta()) {
                    let (nr, nc) = (r + dr, c + dc);
                    if nr < 0 || nc < 0 || nr >= h as i64 || nc >= w as i64 {
                        continue;
                    }
                    let k = nr as usize * w + nc as usize;
                    if !self.wall[k] && region[k] == u32::MAX {
                        region[k] = id;
                        stack.push(k);
                    }
                }
            }
            sizes.push(size);
        }
        let Some((largest, &free)) = sizes.iter().enumerate().max_by_key(|(i, s)| (**s, usize::MAX - i)) else {
            return Err(ConfigError::new(
                "wall-density",
                "the walls left no floor; lower the density",
            ));
        };
        if free < landmarks as usize {
            return Err(ConfigError::new(
                "landmarks",
                format!("only {free} connected floor cells for {landmarks} landmarks"),
            ));
        }
        for (wall, &id) in self.wall.iter_mut().zip(&region) {
            if id != largest as u32 {
                *wall = true;
            }
        }
        Ok(free)
    }

    /// Dart throwing on the floor (`free` tiles): `n` landmarks at least a spacing apart, the spacing
    /// shrunk until all fit. The tiles of the landmarks, in the order they were placed.
    fn place_landmarks(&self, free: usize, n: u32, rng: &mut Xoshiro256PlusPlus) -> Vec<usize> {
        let w = self.w;
        let floor: Vec<usize> = (0..self.wall.len()).filter(|&i| !self.wall[i]).collect();
        let mut spacing = 0.8 * (free as f64 / f64::from(n)).sqrt();
        loop {
            let mut placed: Vec<usize> = Vec::new();
            let mut tries = 0;
            while placed.len() < n as usize && tries < 200 * n {
                tries += 1;
                let i = floor[(uniform_f32(rng) as f64 * floor.len() as f64) as usize];
                let (r, c) = ((i / w) as f64, (i % w) as f64);
                let far = placed.iter().all(|&j| {
                    let (rj, cj) = ((j / w) as f64, (j % w) as f64);
                    ((r - rj).powi(2) + (c - cj).powi(2)).sqrt() >= spacing
                });
                if far {
                    placed.push(i);
                }
            }
            if placed.len() == n as usize {
                return placed;
            }
            spacing *= 0.9;
        }
    }

    /// The map's text: `#` wall, `m` landmark, `.` floor, a line per row.
    fn text(&self, landmarks: &[usize]) -> String {
        let mut landmark = vec![false; self.wall.len()];
        for &i in landmarks {
            landmark[i] = true;
        }
        let mut text = String::with_capacity((self.w + 1) * self.h);
        for r in 0..self.h {
            for c in 0..self.w {
                let i = r * self.w + c;
                text.push(if self.wall[i] {
                    '#'
                } else if landmark[i] {
                    'm'
                } else {
                    '.'
                });
            }
            text.push('\n');
        }
        text
    }
}
