//! A seeded generator of large mazes for scaling experiments.
//!
//! The layout resembles the paper's maze at a larger scale: a walled border, straight interior wall
//! segments of random length and direction until a target fraction of the interior is wall, then every
//! floor cell outside the largest connected region is walled in (so every landmark reaches every other),
//! and the landmarks are spread by dart throwing with a minimum spacing that shrinks until they all fit.
//! The same parameters always give the same map.

use crate::error::ConfigError;
use crate::seed::{run_rng, uniform_below, uniform_f32};

/// What to generate.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MapSpec {
    pub width: u32,
    pub height: u32,
    pub landmarks: u32,
    /// The fraction of the interior to turn into wall segments before the connectivity clean-up.
    pub wall_density: f64,
    pub seed: u64,
}

/// Generates a map in the text format of [`crate::maze`].
pub fn generate(spec: &MapSpec) -> Result<String, ConfigError> {
    if spec.width < 5 || spec.height < 5 {
        return Err(ConfigError::new(
            "width/height",
            "a generated map must be at least 5 x 5",
        ));
    }
    if (spec.width as u64) * (spec.height as u64) > crate::maze::MAX_GRID_CELLS {
        return Err(ConfigError::new(
            "width/height",
            format!("at most {} cells", crate::maze::MAX_GRID_CELLS),
        ));
    }
    if !(0.0..0.6).contains(&spec.wall_density) {
        return Err(ConfigError::new("wall-density", "must be in [0, 0.6)"));
    }
    if spec.landmarks < 2 {
        return Err(ConfigError::new("landmarks", "a map needs at least 2 landmarks"));
    }
    let (w, h) = (spec.width as usize, spec.height as usize);
    let mut rng = run_rng(spec.seed, 0x6d61_7067_656e, 0);
    // true = wall.
    let mut wall = vec![false; w * h];
    for r in 0..h {
        for c in 0..w {
            if r == 0 || c == 0 || r == h - 1 || c == w - 1 {
                wall[r * w + c] = true;
            }
        }
    }
    let interior = (w - 2) * (h - 2);
    let target = (spec.wall_density * interior as f64) as usize;
    let max_len = (w.min(h) / 4).max(4) as u32;
    let mut walls = 0;
    while walls < target {
        let horizontal = uniform_below(&mut rng, 2) == 0;
        let len = 2 + uniform_below(&mut rng, max_len - 1) as usize;
        let r0 = 1 + uniform_below(&mut rng, (h - 2) as u32) as usize;
        let c0 = 1 + uniform_below(&mut rng, (w - 2) as u32) as usize;
        for k in 0..len {
            let (r, c) = if horizontal { (r0, c0 + k) } else { (r0 + k, c0) };
            if r >= h - 1 || c >= w - 1 {
                break;
            }
            if !wall[r * w + c] {
                wall[r * w + c] = true;
                walls += 1;
            }
        }
    }

    // Keep only the largest 8-connected floor region.
    let mut region = vec![u32::MAX; w * h];
    let mut sizes = Vec::new();
    for i in 0..w * h {
        if wall[i] || region[i] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let mut stack = vec![i];
        region[i] = id;
        let mut size = 0usize;
        while let Some(j) = stack.pop() {
            size += 1;
            let (r, c) = ((j / w) as i64, (j % w) as i64);
            for (dr, dc) in crate::env::Move::ALL.map(|m| m.delta()) {
                let (nr, nc) = (r + dr, c + dc);
                if nr < 0 || nc < 0 || nr >= h as i64 || nc >= w as i64 {
                    continue;
                }
                let k = nr as usize * w + nc as usize;
                if !wall[k] && region[k] == u32::MAX {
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
    if free < spec.landmarks as usize {
        return Err(ConfigError::new(
            "landmarks",
            format!("only {free} connected floor cells for {} landmarks", spec.landmarks),
        ));
    }
    for i in 0..w * h {
        if region[i] != largest as u32 {
            wall[i] = true;
        }
    }

    // Dart throwing: landmarks at least `spacing` apart, shrinking the spacing until all fit.
    let floor: Vec<usize> = (0..w * h).filter(|&i| !wall[i]).collect();
    let mut spacing = 0.8 * (free as f64 / f64::from(spec.landmarks)).sqrt();
    let placed = loop {
        let mut placed: Vec<usize> = Vec::new();
        let mut tries = 0;
        while placed.len() < spec.landmarks as usize && tries < 200 * spec.landmarks {
            tries += 1;
            let i = floor[(uniform_f32(&mut rng) as f64 * floor.len() as f64) as usize];
            let (r, c) = ((i / w) as f64, (i % w) as f64);
            let far = placed.iter().all(|&j| {
                let (rj, cj) = ((j / w) as f64, (j % w) as f64);
                ((r - rj).powi(2) + (c - cj).powi(2)).sqrt() >= spacing
            });
            if far {
                placed.push(i);
            }
        }
        if placed.len() == spec.landmarks as usize {
            break placed;
        }
        spacing *= 0.9;
    };

    let mut landmark = vec![false; w * h];
    for &i in &placed {
        landmark[i] = true;
    }
    let mut text = String::with_capacity((w + 1) * h);
    for r in 0..h {
        for c in 0..w {
            let i = r * w + c;
            text.push(if wall[i] {
                '#'
            } else if landmark[i] {
                'm'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    Ok(text)
}
