//! The `variants` experiment of `reproduce`: every switch of the authors' code against the paper's
//! agent. Its config (`scripts/sweeps/variants.toml`) is a base sweep and a `[switches]` table; each
//! switch is a sweep of the base with the switch's keys changed, run into `OUT/variants/NAME`, and each
//! stack depth of the base gets one figure, a panel per switch with the paper's agent in every panel.

use std::path::{Path, PathBuf};

use super::StudyError;
use super::best::best_of;
use super::inputs::read_summary;
use crate::base::ConfigError;
use crate::base::fs::{check_plain_name, read_input};
use crate::export::sweep::SummaryRow;
use crate::plot::{CurveFigure, PanelFigure, RGBColor, Series, render_panels};
use crate::sweep::SweepSpec;

/// The name of the switch that is the paper's agent, drawn in every panel.
pub(crate) const PAPER: &str = "paper";

/// The sweeps of a variants config: the paper's agent first, then each switch, by name.
pub(crate) fn load(path: &Path) -> Result<Vec<(String, SweepSpec)>, StudyError> {
    let bad = |key: &str, m: String| ConfigError::new(format!("{}: {key}", path.display()), m);
    let bytes = read_input(path, 1 << 20, "the variants config")?;
    let mut table: toml::Table = String::from_utf8_lossy(&bytes)
        .parse()
        .map_err(|e: toml::de::Error| bad("toml", e.to_string().trim_end().to_string()))?;
    let Some(toml::Value::Table(switches)) = table.remove("switches") else {
        return Err(bad(
            "switches",
            "missing: a table of switches, each a table of the keys it changes".into(),
        )
        .into());
    };
    if !switches.contains_key(PAPER) {
        return Err(bad(
            "switches",
            format!("needs an entry `{PAPER} = {{}}`: the agent every switch is drawn beside"),
        )
        .into());
    }
    let mut names: Vec<&String> = switches.keys().collect();
    names.sort_by_key(|n| (n.as_str() != PAPER, switches.keys().position(|k| k == *n)));
    let mut sweeps = Vec::new();
    for name in names {
        // Each switch is run into a directory of its name under the output.
        check_plain_name(name).map_err(|m| bad(&format!("switches.{name:?}"), m))?;
        let Some(toml::Value::Table(keys)) = switches.get(name) else {
            return Err(bad(&format!("switches.{name}"), "expected a table of keys".into()).into());
        };
        let mut config = table.clone();
        for (k, v) in keys {
            config.insert(k.clone(), v.clone());
        }
        let text = toml::to_string(&config).expect("a table serialises");
        let spec = SweepSpec::parse(&text, Path::new(""))
            .map_err(|e| bad(&format!("switches.{name}.{}", e.key), e.message))?;
        sweeps.push((name.clone(), spec));
    }
    Ok(sweeps)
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
    let curve = |rows: &[SummaryRow], depth: &str, label: String, colour: RGBColor| Series {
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
                        curve(&summaries[0], depth, "the paper's agent".into(), RGBColor(90, 90, 90)),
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
