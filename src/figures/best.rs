//! The best scores possible on a sweep's maps (optimal routes), drawn as dashed lines on its figures.

use crate::sweep::SweepSpec;
use crate::world::Env;
use crate::world::routes::{best_episodes_per_step, best_pretrain_episodes_per_step};

/// The best scores possible on a sweep's map: in the main phase (all pairs) and in pre-training (the near
/// pairs), each in episodes per step. Pre-training's depends on the near distance, which may be an axis:
/// one per near distance of the runs drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Best {
    pub main: f64,
    /// (near distance, best pre-training score), for each near distance with near pairs.
    pub pretrain: Vec<(f64, f64)>,
}

/// The best scores possible on a sweep's map, for every near distance of its grid; `None` for a sweep
/// over several maps, or whose map is gone (it is then drawn without).
pub(crate) fn best_of(spec: &SweepSpec) -> Option<Best> {
    let mut nears: Vec<f64> = spec.points().map(|p| p.config.near_distance).collect();
    nears.sort_by(f64::total_cmp);
    nears.dedup();
    match spec.map_sources.len() {
        1 => best_of_map(spec, 0, &nears),
        _ => None,
    }
}

/// The best scores possible on map `i` of a sweep, if it can be loaded; the pre-training one for the
/// near pairs of each of `nears`.
pub(crate) fn best_of_map(spec: &SweepSpec, i: usize, nears: &[f64]) -> Option<Best> {
    let env = Env::new(spec.map_sources[i].load().ok()?);
    let pretrain = nears
        .iter()
        .filter_map(|&d| {
            let near = env.maze().near_pairs(d);
            (!near.is_empty()).then(|| (d, best_pretrain_episodes_per_step(&env, &near)))
        })
        .collect();
    Some(Best {
        main: best_episodes_per_step(&env),
        pretrain,
    })
}
