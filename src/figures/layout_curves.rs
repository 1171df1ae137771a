//! Learning curves over layouts: where a sweep's maps are replicates (generated layouts, or map files
//! given as replicates), a curve per grid point of the other axes, its value at each window the mean of
//! its layouts' means (each layout's row of `summary.csv` is its mean over its seeds) and its band the
//! interval over layouts (`crate::stats::layouts`), so that a study grown by more layouts keeps its
//! curves. Each layout's own curve can be drawn thin beneath (`--units map_seed`, as seaborn's `units=`).

use crate::analysis::compare::MapsAs;
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::SummaryRow;
use crate::run::Phase;
use crate::stats::layouts::{MIN_LAYOUTS, layout_mean_interval, too_few_layouts};

/// The keys a curve over layouts pools: a layout's name and seed.
pub(crate) const LAYOUT_KEYS: [&str; 2] = ["map", "map_seed"];

/// Whether the curves of `rows` are drawn over layouts: more than one map, and the maps replicates (by
/// `maps`, generated maps by default).
pub(crate) fn pools_layouts(rows: &[SummaryRow], maps: MapsAs) -> bool {
    let generated = rows.first().is_some_and(|r| r.params.layout().generator);
    let mut names: Vec<&str> = rows.iter().filter_map(|r| r.params.get("map")).collect();
    names.sort_unstable();
    names.dedup();
    names.len() > 1 && maps.pools(generated)
}

/// One layout's curve under a curve over layouts: the pooled curve's params and the layout's points.
pub(crate) struct UnitCurve {
    pub(crate) pooled: ParamColumns,
    pub(crate) points: Vec<(f64, f64)>,
}

/// Curves over layouts: their rows, and each layout's own curve.
pub(crate) type Pooled = (Vec<SummaryRow>, Vec<UnitCurve>);

/// A curve over layouts as it is gathered: its pooled params, and per window its step, phase and layout means.
type Gathering = (ParamColumns, Vec<(u64, Phase, Vec<f64>)>);

/// The rows of the curves over layouts of `rows` (each grid point's params with its layout keys blanked:
/// `n` is its layouts, `mean` the mean of their means, the band the interval over layouts, cut at 0), in
/// order of first appearance, and each layout's curve; `None` where no curve would pool two layouts (a
/// filter kept one of each), so that each map's curve is drawn as it is. Refused where a curve rests on
/// more than one layout but fewer than [`MIN_LAYOUTS`].
pub(crate) fn over_layouts(rows: &[SummaryRow]) -> Result<Option<Pooled>, ConfigError> {
    let blank = |p: &ParamColumns| {
        let mut q = p.clone();
        for (i, k) in p.keys().iter().enumerate() {
            if LAYOUT_KEYS.contains(k) {
                q.0[i] = String::new();
            }
        }
        q
    };
    // pooled params -> (step -> (phase, layout means)), in order of first appearance.
    let mut curves: Vec<Gathering> = Vec::new();
    let mut at: std::collections::HashMap<ParamColumns, usize> = std::collections::HashMap::new();
    let mut units: Vec<UnitCurve> = Vec::new();
    let mut unit_at: std::collections::HashMap<ParamColumns, usize> = std::collections::HashMap::new();
    for r in rows {
        let key = blank(&r.params);
        let i = *at.entry(key.clone()).or_insert_with(|| {
            curves.push((key.clone(), Vec::new()));
            curves.len() - 1
        });
        let windows = &mut curves[i].1;
        match windows.iter_mut().find(|w| w.0 == r.step) {
            Some(w) => {
                w.2.push(r.mean);
                if r.phase == Phase::Main {
                    w.1 = Phase::Main;
                }
            }
            None => windows.push((r.step, r.phase, vec![r.mean])),
        }
        let u = *unit_at.entry(r.params.clone()).or_insert_with(|| {
            units.push(UnitCurve {
                pooled: key.clone(),
                points: Vec::new(),
            });
            units.len() - 1
        });
        units[u].points.push((r.step as f64, r.mean));
    }
    if curves.iter().all(|(_, w)| w.iter().all(|w| w.2.len() <= 1)) {
        return Ok(None);
    }
    let mut out = Vec::new();
    for (params, mut windows) in curves {
        windows.sort_by_key(|w| w.0);
        let layouts = windows.iter().map(|w| w.2.len()).min().unwrap_or(0);
        if layouts < MIN_LAYOUTS {
            return Err(ConfigError::option(
                "maps",
                too_few_layouts(&format!("a curve's {layouts} layouts")),
            ));
        }
        for (step, phase, means) in windows {
            let (s, (lo, hi)) = layout_mean_interval(std::slice::from_ref(&means));
            out.push(SummaryRow {
                params: params.clone(),
                phase,
                step,
                n: means.len() as u64,
                mean: s.estimate,
                ci_low: lo.max(0.0),
                ci_high: hi,
            });
        }
    }
    Ok(Some((out, units)))
}
