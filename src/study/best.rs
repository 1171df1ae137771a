//! The best scores possible on a sweep's maps (optimal routes), drawn as dashed lines on its figures.

use crate::sweep::SweepSpec;
use crate::world::Env;
use crate::world::routes::{best_episodes_per_step, best_pretrain_episodes_per_step};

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
    match spec.map_sources.len() {
        1 => best_of_map(spec, 0),
        _ => None,
    }
}

/// The best scores possible on map `i` of a sweep, if it can be loaded; the pre-training one for the
/// near pairs of the sweep's `near_distance`.
pub(crate) fn best_of_map(spec: &SweepSpec, i: usize) -> Option<Best> {
    let env = Env::new(spec.map_sources[i].load().ok()?);
    let near = env
        .maze()
        .near_pairs(spec.points().next().map_or(8.0, |p| p.config.near_distance));
    Some(Best {
        main: best_episodes_per_step(&env),
        pretrain: (!near.is_empty()).then(|| best_pretrain_episodes_per_step(&env, &near)),
    })
}
