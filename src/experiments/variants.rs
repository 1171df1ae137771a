//! The `variants` experiment of `reproduce`: every switch of the authors' code against the paper's
//! agent. Its config (`scripts/sweeps/variants.toml`) is a base sweep and a `[switches]` table; each
//! switch is a sweep of the base with the switch's keys changed, run into `OUT/variants/NAME`, and each
//! stack depth of the base gets one figure, a panel per switch with the paper's agent in every panel.

use std::path::{Path, PathBuf};

use super::family::Family;
use crate::analysis::StudyError;
use crate::export::sweep::SummaryRow;
use crate::figures::best::best_of;
use crate::plot::{Colour, CurveFigure, PanelFigure, Series, render_panels};
use crate::sweep::SweepSpec;
use crate::sweep::dir::read::read_summary;

/// The name of the switch that is the paper's agent, drawn in every panel.
pub(crate) const PAPER: &str = "paper";

/// The sweeps of a variants config: the paper's agent first, then each switch, by name.
pub(crate) fn load(path: &Path) -> Result<Vec<(String, SweepSpec)>, StudyError> {
    super::family::load(
        path,
        &Family {
            table: "switches",
            member: "switch",
            first: PAPER,
            what: "the variants config",
        },
    )
}

/// One panel figure per stack depth of the sweeps, from their directories under `dir`: each switch's
/// curve beside the paper agent's, with the best score possible. Returns (file name, PNG bytes).
pub(crate) fn figures(dir: &Path, sweeps: &[(String, SweepSpec)]) -> Result<Vec<(PathBuf, Vec<u8>)>, StudyError> {
    let summaries: Vec<Vec<SummaryRow>> = sweeps
        .iter()
        .map(|(name, spec)| read_summary(&dir.join(name), Some(spec)))
        .collect::<Result<_, _>>()?;
    let best = best_of(&sweeps[0].1);
    let mut depths: Vec<String> = summaries[0]
        .iter()
        .filter_map(|r| r.params.get("depth").map(str::to_string))
        .collect();
    depths.dedup();
    let seeds = summaries.iter().flatten().map(|r| r.n).max().unwrap_or(0);
    let fewest = summaries.iter().flatten().map(|r| r.n).min().unwrap_or(0);
    let interval = sweeps[0].1.interval;
    let curve = |rows: &[SummaryRow], depth: &str, label: String, colour: Colour| Series {
        label,
        colour: Some(colour),
        style: None,
        points: rows
            .iter()
            .filter(|r| r.params.get("depth") == Some(depth))
            .map(|r| (r.step as f64, r.mean, r.ci_low, r.ci_high))
            .collect(),
    };
    let mut out = Vec::new();
    for depth in &depths {
        let panels = sweeps
            .iter()
            .zip(&summaries)
            .skip(1)
            .map(|((name, _), rows)| {
                let mut panel = CurveFigure::new(
                    name.clone(),
                    vec![
                        curve(&summaries[0], depth, "the paper's agent".into(), Colour(90, 90, 90)),
                        curve(rows, depth, name.clone(), crate::plot::PALETTE[0]),
                    ],
                );
                panel.y_label = format!("episodes per step ({})", interval.label());
                if let Some(b) = &best {
                    panel.references.push((b.main, format!("best possible: {:.4}", b.main)));
                }
                panel
            })
            .collect();
        let note = (fewest < interval.holds_from() as u64).then(|| {
            format!(
                "n = {fewest}: the bands are indicative only (a {} holds its level from {} seeds on)",
                interval.label(),
                interval.holds_from()
            )
        });
        let fig = PanelFigure {
            title: format!(
                "The switches of the authors' code against the paper's agent: S = {depth}, P = 0, T = 0 ({seeds} seeds)"
            ),
            note,
            panels,
            columns: 3,
            width: 1800,
            height: 1150,
        };
        out.push((PathBuf::from(format!("variants-s{depth}.png")), render_panels(&fig)?));
    }
    Ok(out)
}
