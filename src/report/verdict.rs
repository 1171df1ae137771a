//! A section's verdict, the first thing on it: whether the runs learned at all, and each comparison of
//! an axis's values with its baseline as a sentence a reader can quote ("depth = 4 ends 5.2% higher than
//! depth = 0 ..."), with its span, its sample and a mark where the sample is too small for the interval's
//! level. Its numbers are those of `rgoal compare DIR --by AXIS --metric M`, which the tables below give
//! in full.
//!
//! The metrics are chosen to compare like with like ([`fair_metrics`]): where the runs' main phases
//! differ in length (pre-training of different lengths in a fixed budget of steps, as in Fig. 6), a
//! metric over a whole main phase (`final`, `auc`) averages over different spans, so the verdict compares
//! the score at the same main-phase steps instead.

use std::path::Path;

use super::document::{Block, Inline, table, text};
use crate::analysis::StudyError;
use crate::analysis::compare::{CompareOptions, Comparison, RESAMPLES, compare_within};
use crate::analysis::compare::{Compared, Estimate};
use crate::analysis::contrast::{contrasts, to_human as contrasts_text};
use crate::analysis::metric::Metric;
use crate::export::sweep::MetricsRow;
use crate::plot::human;

/// Below this share of the best possible score at its end, a run has not learned the task.
pub(crate) const LEARNED: f64 = 0.10;

/// The most values of one axis the verdict states (the rest are in the tables below): those with the
/// largest effects either way.
const MOST_FINDINGS: usize = 6;

/// Below this many independent units (seeds on fixed maps, layouts as replicates), a bootstrap's and a
/// t interval's coverage fall short of 95% on skewed scores (`docs/statistics.md`).
const FEW: usize = 10;

/// The metrics a sweep's runs are compared by, and why they were chosen where the default would not be
/// fair.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FairMetrics {
    /// The metrics, the headline first.
    pub metrics: Vec<Metric>,
    /// Why these and not `final`, where the main phases differ; `None` where they do not.
    pub why: Option<String>,
}

/// The metrics that compare like with like among `runs`: the final score and the steps after
/// pre-training to half the best score where every main phase is one length (within a window); else the
/// score over the last 10% of the shortest main phase and the steps to half on the main clock. Where any
/// run pre-trains, the first main-phase window's score (what pre-training or thought-mode buys at once)
/// leads.
pub(crate) fn fair_metrics(runs: &[MetricsRow]) -> FairMetrics {
    let param = |r: &MetricsRow, key: &str| r.params.get(key).and_then(|v| v.parse::<u64>().ok());
    let bin = runs.iter().filter_map(|r| param(r, "bin")).max().unwrap_or(1).max(1);
    let pretrains = runs.iter().any(|r| param(r, "pretrain").is_some_and(|p| p > 0));
    let mains: Vec<u64> = runs.iter().filter_map(|r| r.metrics.main_steps).collect();
    let (lo, hi) = (
        mains.iter().copied().min().unwrap_or(0),
        mains.iter().copied().max().unwrap_or(0),
    );
    let mut metrics = Vec::new();
    if pretrains {
        metrics.push(Metric::Mean { from: 0, to: bin });
    }
    // A main phase begins at the end of the episode that crosses pre-training's budget: lengths within
    // a window of each other are one design.
    if hi - lo <= bin {
        metrics.extend([Metric::Final, Metric::StepsToHalfMain]);
        return FairMetrics { metrics, why: None };
    }
    // The shortest main phase to the nearest window, and its last tenth in whole windows.
    let span = ((lo + bin / 2) / bin).max(1) * bin;
    let from = span - ((span / 10 + bin / 2) / bin).max(1) * bin;
    metrics.extend([Metric::Mean { from, to: span }, Metric::StepsToHalfMain]);
    FairMetrics {
        metrics,
        why: Some(format!(
            "The main phases differ in length ({} to {} steps: pre-training takes part of a fixed budget), so \
             a metric over a whole main phase (final, auc) would average over different spans. The runs are \
             compared at the same main-phase steps instead: the score over steps {}-{} of the main phase (the \
             last 10% of the shortest), and the steps after pre-training to half the best score.",
            human(lo as f64),
            human(hi as f64),
            human(from as f64),
            human(span as f64),
        )),
    }
}

/// What a section compares: the metrics (the headline first), the axes, the keys to compare within,
/// and a key to contrast effects along. Empty fields take the config's `[report]` table, then the
/// defaults (every factor, by metrics that compare like with like).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportChoice {
    /// The metrics, the headline first.
    pub metrics: Vec<Metric>,
    /// The axes compared.
    pub by: Vec<String>,
    /// Compare within each combination of these keys' values.
    pub within: Vec<String>,
    /// Contrast each axis's effect between this key's values.
    pub contrast: Option<String>,
}

/// One comparison of a section: `rgoal compare DIR --by AXIS --metric M [--within ...]`, in one stratum
/// of the `within` keys (`within` its words, empty for all runs), or why it could not be made.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    /// The axis compared.
    pub axis: String,
    /// The stratum, as `KEY = VALUE, ...` (empty where there are no `within` keys).
    pub within: String,
    /// The metric.
    pub metric: Metric,
    /// The comparison, or what the data cannot give (a metric no run has, say).
    pub result: Result<Comparison, String>,
}

/// Every comparison of a section, and each contrast as `compare --contrast` prints it: (axis, metric,
/// the text or why it could not be made).
#[derive(Clone, Debug, Default)]
pub(crate) struct Comparisons {
    /// The comparisons, axis by axis, each by every metric.
    pub entries: Vec<Entry>,
    /// The contrasts, where one was asked for.
    pub contrasts: Vec<(String, Metric, Result<String, String>)>,
}

/// `rgoal compare DIR --by AXIS --metric M` for each axis and metric (within each stratum of
/// `within`), and `--contrast KEY` where asked.
pub(crate) fn comparisons_of(
    dir: &Path,
    axes: &[String],
    metrics: &[Metric],
    within: &[String],
    contrast: Option<&str>,
) -> Result<Comparisons, StudyError> {
    let dirs = [dir.to_path_buf()];
    let mut out = Comparisons::default();
    // What the data cannot give is said where the comparison would stand.
    let said = |e: StudyError| match e {
        StudyError::Config(e) => Ok(e.to_string()),
        e => Err(e),
    };
    for axis in axes {
        for &metric in metrics {
            let opts = CompareOptions {
                by: axis.clone(),
                metric,
                resamples: RESAMPLES,
                within: within.to_vec(),
                ..CompareOptions::default()
            };
            match compare_within(&dirs, &opts) {
                Ok(groups) => out.entries.extend(groups.into_iter().map(|g| Entry {
                    axis: axis.clone(),
                    within: g.value,
                    metric,
                    result: Ok(g.comparison),
                })),
                Err(e) => out.entries.push(Entry {
                    axis: axis.clone(),
                    within: String::new(),
                    metric,
                    result: Err(said(e)?),
                }),
            }
            if let Some(key) = contrast {
                let text = match contrasts(&dirs, &opts, key) {
                    Ok(found) => Ok(contrasts_text(&found)),
                    Err(e) => Err(said(e)?),
                };
                out.contrasts.push((axis.clone(), metric, text));
            }
        }
    }
    Ok(out)
}

/// A section's verdict: its blocks, and its headline (reading and finding) for the page's summary.
pub(crate) struct Verdict {
    /// The blocks, under their heading.
    pub blocks: Vec<Block>,
    /// The finding of the headline metric with the largest clear effect (else the largest effect), as
    /// (reading, finding); where nothing learned, that.
    pub headline: Option<(String, String)>,
}

/// How to read the verdict's table, under it.
const HOW_TO_READ: &str = "Each finding is a ratio of the two values' means (over layouts, the geometric mean \
    of the layouts' ratios) with its 95% interval; P(A > B) is the chance that a run of A beats a run of B (a \
    higher score, or fewer steps). A reading is \"better\" or \"worse\" only where the interval excludes no \
    difference. The comparisons below give every number.";

/// The verdict: whether the runs learned, why the metrics are these, and a finding per value of each
/// axis (at most [`MOST_FINDINGS`] per axis and metric), with the warnings `compare` gives.
///
/// The headline prefers the axis `prefer` (a study's question), then any axis that is not a map's
/// setting (a larger maze scores lower, which is no finding about the method).
pub(crate) fn verdict(
    runs: &[MetricsRow],
    fair: &FairMetrics,
    compared: &Comparisons,
    prefer: Option<&str>,
) -> Verdict {
    let mut blocks = vec![Block::Heading(3, "Verdict".into())];
    let not_learned = learned(runs);
    let mut headline = not_learned.first().map(|_| {
        let what = format!(
            "every run ends below {}% of the best possible score",
            human(100.0 * LEARNED)
        );
        ("nothing learned".to_string(), what)
    });
    // The headline's candidates: (preference, clear, size, reading, finding).
    let mut best: Option<((u8, bool), f64, String, String)> = None;
    blocks.extend(not_learned);
    blocks.extend(
        fair.why
            .iter()
            .map(|why| Block::Paragraph(vec![Inline::Warning("Fair comparison: ".into()), text(why.clone())])),
    );
    // The rows of each axis, the study's own axis first, a map's settings last.
    let mut rows: Vec<(u8, Vec<String>)> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    for Entry {
        axis, within, result, ..
    } in &compared.entries
    {
        let Ok(c) = result else { continue };
        // A stratum's findings say which stratum: "map_width = 16: policy = epsilon-greedy ends ...".
        let stratum = |f: String| match within.is_empty() {
            true => f,
            false => format!("{within}: {f}"),
        };
        let preference = match (Some(axis.as_str()) == prefer, axis.starts_with("map")) {
            (true, _) => 2,
            (false, false) => 1,
            (false, true) => 0,
        };
        let findings = largest(c);
        let baseline = c.values.iter().find(|v| v.is_baseline);
        for v in findings {
            // Two values none of whose runs reached half the best score have the same restricted mean,
            // their budget: that is no finding.
            if c.metric.censored() && v.censored == v.n && baseline.is_some_and(|b| b.censored == b.n) {
                let none = format!(
                    "{by} = {} and {by} = {}: no run of either reached half the best possible score within its steps",
                    v.value,
                    c.baseline,
                    by = c.by
                );
                rows.push((preference, vec!["not compared".into(), stratum(none), String::new()]));
                continue;
            }
            let (r, f, warn) = (reading(c, v), stratum(sentence(c, v)), caution(c, v));
            if Some(&c.metric) == fair.metrics.first() {
                let size = v.ratio.map_or(0.0, |e| e.estimate.ln().abs());
                let rank = (preference, matches!(r, "better" | "worse"));
                if best.as_ref().is_none_or(|b| (rank, size) > (b.0, b.1)) {
                    let quoted = match warn.is_empty() {
                        true => f.clone(),
                        false => format!("{f}. Caution: {warn}"),
                    };
                    best = Some((rank, size, r.to_string(), quoted));
                }
            }
            rows.push((preference, vec![r.to_string(), f, warn]));
        }
        for w in &c.warnings {
            if !warnings.contains(w) {
                warnings.push(w.clone());
            }
        }
    }
    if headline.is_none() {
        headline = best.map(|(_, _, r, f)| (r, f));
    }
    if rows.is_empty() {
        blocks.push(Block::Paragraph(vec![text(
            "No axis has two values to compare: the figures and tables below describe the runs.",
        )]));
        return Verdict { blocks, headline };
    }
    rows.sort_by_key(|(preference, _)| std::cmp::Reverse(*preference));
    let mut rows: Vec<Vec<String>> = rows.into_iter().map(|(_, r)| r).collect();
    // A caution column with nothing in it only narrows the findings (on a phone most of all).
    if rows.iter().all(|r| r[2].is_empty()) {
        rows.iter_mut().for_each(|r| r.truncate(2));
        blocks.push(table(&["reading", "finding (95% intervals)"], rows));
    } else {
        blocks.push(table(&["reading", "finding (95% intervals)", "caution"], rows));
    }
    blocks.push(Block::Note(vec![text(HOW_TO_READ)]));
    for w in warnings {
        blocks.push(Block::Paragraph(vec![Inline::Warning("Note: ".into()), text(w)]));
    }
    Verdict { blocks, headline }
}

/// The values of a comparison the verdict states: every value but the baseline, or past
/// [`MOST_FINDINGS`] those with the largest effects either way, in the axis's order.
fn largest(c: &Comparison) -> Vec<&Compared> {
    let mut findings: Vec<&Compared> = c.values.iter().filter(|v| !v.is_baseline).collect();
    if findings.len() > MOST_FINDINGS {
        let size = |v: &Compared| v.ratio.map_or(0.0, |r| r.estimate.ln().abs());
        let mut by_size = findings.clone();
        by_size.sort_by(|a, b| size(b).total_cmp(&size(a)));
        by_size.truncate(MOST_FINDINGS);
        findings.retain(|v| by_size.iter().any(|w| w.value == v.value));
    }
    findings
}

/// Whether the runs learned: a warning where every run ended below [`LEARNED`] of the best possible
/// score.
fn learned(runs: &[MetricsRow]) -> Vec<Block> {
    let shares: Vec<f64> = runs.iter().filter_map(|r| r.metrics.normalized_final).collect();
    if shares.is_empty() || shares.len() < runs.len() {
        return Vec::new();
    }
    let (lo, hi) = shares
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if hi < LEARNED {
        return vec![Block::Paragraph(vec![
            Inline::Warning("Nothing learned: ".into()),
            text(format!(
                "every run ends below {}% of the best possible score ({}% to {}%). The comparisons below compare \
                 runs that have not learned the task; give them more steps before reading them.",
                human(100.0 * LEARNED),
                human(100.0 * lo),
                human(100.0 * hi)
            )),
        ])];
    }
    Vec::new()
}

/// "better", "worse" or "no clear difference": whether the ratio's interval (else the difference's)
/// excludes no difference, and which way.
fn reading(c: &Comparison, v: &Compared) -> &'static str {
    let (e, none) = match (v.ratio, v.difference) {
        (Some(r), _) if r.low.is_finite() && r.high.is_finite() && r.low > 0.0 => (r, 1.0),
        (_, Some(d)) => (d, 0.0),
        _ => return "not compared",
    };
    let up = e.low > none;
    let down = e.high < none;
    match (up, down, c.lower_is_better) {
        (true, _, false) | (_, true, true) => "better",
        (true, _, true) | (_, true, false) => "worse",
        _ => "no clear difference",
    }
}

/// The finding as a sentence: "depth = 4 ends 5.23% higher than depth = 0 (95%: 2.1% to 8% higher;
/// final: the last 10% of the main phase; P(depth = 4 > depth = 0) = 0.73 [0.61, 0.84]; 10 seeds each)".
fn sentence(c: &Comparison, v: &Compared) -> String {
    let (a, b) = (format!("{} = {}", c.by, v.value), format!("{} = {}", c.by, c.baseline));
    let (verb, up, down, what) = match c.metric {
        Metric::Final => ("ends", "higher", "lower", "final score".to_string()),
        Metric::Mean { from, to } => (
            "scores",
            "higher",
            "lower",
            format!(
                "score over main-phase steps {}-{}",
                human(from as f64),
                human(to as f64)
            ),
        ),
        Metric::StepsToHalfMain => (
            "reaches half the best possible score in",
            "more steps",
            "fewer steps",
            "steps to half, after pre-training".to_string(),
        ),
        Metric::StepsToHalf => (
            "reaches half the best possible score in",
            "more steps",
            "fewer steps",
            "steps to half, from the run's start".to_string(),
        ),
        m => ("has a", "higher", "lower", m.short()),
    };
    let effect = match v.ratio {
        Some(r) if r.low.is_finite() && r.high.is_finite() && r.low > 0.0 => {
            let pct = |x: f64| 100.0 * (x - 1.0);
            let (e, lo, hi) = (pct(r.estimate), pct(r.low), pct(r.high));
            let side = |x: f64| if x >= 0.0 { up } else { down };
            // A ratio past 2 reads as a multiple ("19.7 times"), not as a percentage ("1870% higher").
            if r.estimate >= 2.0 {
                let of = if c.lower_is_better {
                    "the steps of"
                } else {
                    "the score of"
                };
                return format!(
                    "{a} {verb} {} times {of} {b} (95%: {} to {} times; {what}{}; {})",
                    human(r.estimate),
                    human(r.low),
                    human(r.high),
                    probability(c, v, &a, &b),
                    sample(v)
                );
            }
            let interval = if lo.signum() == hi.signum() {
                format!(
                    "{}% to {}% {}",
                    human(lo.abs().min(hi.abs())),
                    human(lo.abs().max(hi.abs())),
                    side(e)
                )
            } else {
                format!("{}% {down} to {}% {up}", human(lo.abs()), human(hi.abs()))
            };
            format!("{verb} {}% {} than {b} (95%: {interval}", human(e.abs()), side(e))
        }
        _ => match v.difference {
            Some(Estimate { estimate, low, high }) => format!(
                "{verb} a difference of {} from {b} (95%: {} to {}",
                human(estimate),
                human(low),
                human(high)
            ),
            None => format!("is not compared with {b} (no stratum both ran"),
        },
    };
    format!("{a} {effect}; {what}{}; {})", probability(c, v, &a, &b), sample(v))
}

/// "; P(A > B) = 0.73 [0.61, 0.84]" (`<` where lower is better), or nothing where it was not computed.
fn probability(c: &Comparison, v: &Compared, a: &str, b: &str) -> String {
    let op = if c.lower_is_better { "<" } else { ">" };
    match (v.p_improvement, v.p_low, v.p_high) {
        (Some(p), Some(l), Some(h)) => format!("; P({a} {op} {b}) = {p:.2} [{l:.2}, {h:.2}]"),
        _ => String::new(),
    }
}

/// The sample a finding rests on: "10 seeds each", or "3 layouts x 10 seeds each".
fn sample(v: &Compared) -> String {
    // Layouts where the difference and ratio rest on them (maps as replicates, or a map setting's values
    // each on layouts of their own).
    match v.layouts {
        Some(l) => format!("{l} layouts x {} seeds each", v.seeds),
        None if v.maps > 1 => format!("{} seeds x {} maps each", v.seeds, v.maps),
        None => format!("{} seeds each", v.seeds),
    }
}

/// What a reader must weigh before quoting a finding: a sample too small for the interval's level,
/// censored runs, strata left out.
fn caution(c: &Comparison, v: &Compared) -> String {
    let mut out = Vec::new();
    match v.layouts {
        Some(l) if l < FEW && c.maps_resampled => out.push(format!(
            "{l} layouts: the ratio's t holds its level, P(A > B) (a bootstrap of layouts) may be too narrow"
        )),
        Some(_) => {}
        None if v.seeds < FEW => out.push(format!(
            "{} seeds (< {FEW}): the intervals may be too narrow, P(A > B) most",
            v.seeds
        )),
        None => {}
    }
    if v.censored > 0 {
        out.push(format!("{} of its runs never reached half", v.censored));
    }
    if !v.unpaired.is_empty() {
        out.push(format!("{} strata without a baseline left out", v.unpaired.len()));
    }
    out.join("; ")
}
