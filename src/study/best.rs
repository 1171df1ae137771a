//! The best scores possible on a sweep's maps (optimal routes), drawn as dashed lines on its figures.

use crate::sweep::SweepSpec;
use crate::world::routes::{best_episodes_per_step, best_pretrain_episodes_per_step};
use crate::world::{Env, Maze};

/// The best scores possible on a sweep's map: in the main phase (all pairs) and in pre-training (the near
/// pairs), each in episodes per step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Best {
    pub main: f64,
    pub pretrain: Option<f64>,
}

/// The best scores possible on a sweep's map; `None` for a sweep over several maps, or whose map is gone
/// (it is then drawn without).
pub fn best_of(spec: &SweepSpec) -> Option<Best> {
    match spec.map_paths.as_slice() {
        [one] => Maze::load(one).ok().map(|m| {
            let env = Env::new(m);
            let near = env
                .maze()
                .near_pairs(spec.points().next().map_or(8.0, |p| p.config.near_distance));
            Best {
                main: best_episodes_per_step(&env),
                pretrain: (!near.is_empty()).then(|| best_pretrain_episodes_per_step(&env, &near)),
            }
        }),
        _ => None,
    }
}

/// The best scores possible on map `i` of a sweep, if its file can be loaded.
pub(crate) fn best_of_map(spec: &SweepSpec, i: usize) -> Option<Best> {
    let maze = Maze::load(&spec.map_paths[i]).ok()?;
    Some(Best {
        main: best_episodes_per_step(&Env::new(maze)),
        pretrain: None,
    })
}
