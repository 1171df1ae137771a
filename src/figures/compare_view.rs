//! How a [`Comparison`] is shown: its values' performance profiles as a figure, and its table for a
//! person at a terminal. The numbers are [`crate::analysis::compare`]'s; this file only draws and prints them.

use crate::analysis::compare::{Comparison, Estimate, number};
use crate::base::rng::seeded_stream;
use crate::plot::{CurveFigure, Series, human};
use crate::stats::layouts::{MIN_LAYOUTS, layout_mean_interval};
use crate::stats::stratified_bootstrap;

/// The number of thresholds at which a performance profile is evaluated.
const PROFILE_POINTS: usize = 101;

impl Comparison {
    /// The performance profile of each value (rliable's run-score distribution): the fraction of its
    /// runs whose score exceeds a threshold tau, for tau from the smallest score to the largest, with a 95%
    /// stratified-bootstrap band. Each threshold is evaluated on the same resamples (one seed per
    /// value), so a band is as monotone as its curve.
    pub fn profile_figure(&self, resamples: usize) -> CurveFigure {
        // Thresholds over the scores' range (from 0 the curves would sit at 1 over most of the axis
        // when every score is far from 0).
        let scores = || {
            self.values
                .iter()
                .flat_map(|v| v.strata.iter().flat_map(|(_, s)| s.iter().copied()))
        };
        let top = scores().fold(0.0f64, f64::max);
        let bottom = scores().fold(top, f64::min).min(top);
        let taus: Vec<f64> = (0..PROFILE_POINTS)
            .map(|k| bottom + (top - bottom) * k as f64 / (PROFILE_POINTS - 1) as f64)
            .collect();
        let above = |scores: &[f64], tau: f64| scores.iter().filter(|&&x| x > tau).count() as f64 / scores.len() as f64;
        let series = self
            .values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let slices: Vec<&[f64]> = v.strata.iter().map(|(_, s)| s.as_slice()).collect();
                let pooled: Vec<f64> = slices.iter().flat_map(|s| s.iter().copied()).collect();
                // Maps as replicates: the band is over layouts, as the comparison's difference is: each
                // layout's fraction above tau (each stratum's first key is its map), Student's t on them.
                let mut layouts: Vec<(&str, Vec<f64>)> = Vec::new();
                for (key, scores) in &v.strata {
                    let map = key.first().map_or("", String::as_str);
                    match layouts.iter_mut().find(|(m, _)| *m == map) {
                        Some(c) => c.1.extend(scores.iter().copied()),
                        None => layouts.push((map, scores.clone())),
                    }
                }
                let points = taus
                    .iter()
                    .map(|&tau| {
                        let mut rng = seeded_stream(0x9E4F_0F11E, i as u64, 0);
                        let (lo, hi) = match self.maps_resampled && layouts.len() >= MIN_LAYOUTS {
                            true => {
                                let fractions: Vec<f64> = layouts.iter().map(|(_, s)| above(s, tau)).collect();
                                let (lo, hi) = layout_mean_interval(&[fractions]).1;
                                (lo.max(0.0), hi.min(1.0))
                            }
                            false => stratified_bootstrap(
                                &slices,
                                |s| above(&s.iter().flatten().copied().collect::<Vec<_>>(), tau),
                                resamples,
                                &mut rng,
                            ),
                        };
                        (tau, above(&pooled, tau), lo, hi)
                    })
                    .collect();
                Series {
                    label: format!("{} = {} ({} runs)", self.by, v.value, v.n),
                    points,
                    colour: None,
                    style: None,
                }
            })
            .collect();
        let mut fig = CurveFigure::new(
            format!("Performance profiles of {} by {}", self.metric.column(), self.by),
            series,
        );
        fig.x_is_steps = false;
        fig.markers = false;
        fig.x_label = format!("threshold tau on {}", self.metric.column());
        fig.y_label = match self.maps_resampled {
            true => format!(
                "fraction of runs with a score > tau (95% t interval over {} layouts)",
                self.maps
            ),
            false => "fraction of runs with a score > tau (95% stratified bootstrap)".into(),
        };
        fig.legend_lower_right = false;
        fig
    }

    /// The first line of [`Self::to_human`]: the metric and axis, the direction, the strata and filters,
    /// the interval method and the main phase the metric was taken over.
    fn heading(&self) -> String {
        let list = |v: &[String]| if v.is_empty() { "none".to_string() } else { v.join(", ") };
        let direction = if self.lower_is_better {
            "lower is better"
        } else {
            "higher is better"
        };
        let method = &self.method;
        let phase = match self.main_steps {
            // A main phase begins at the first episode's end after pre-training's budget: lengths that
            // differ by less than a window are the same design.
            Some((lo, hi)) if hi - lo < self.bin.max(1) => {
                format!("; over a main phase of {} steps", human(hi as f64))
            }
            Some((lo, hi)) => format!(
                "; the main phases differ in length ({} to {} steps): final, auc and mean average over different \
                 spans (give the sweep main_steps to make them equal)",
                human(lo as f64),
                human(hi as f64)
            ),
            None => String::new(),
        };
        // Where layouts pair values, every cell is a layout's: say so beside the strata.
        let within = match self.method.starts_with("maps as replicates") && self.maps_resampled {
            true => format!(" (within each of the {} maps)", self.maps),
            false => String::new(),
        };
        format!(
            "{} by {} ({direction}; strata: {}{within}; filters: {}; {method}{phase})\n",
            self.metric,
            self.by,
            list(&self.strata_axes),
            list(&self.filters)
        )
    }

    /// A table for a person at a terminal.
    pub fn to_human(&self) -> String {
        let mut s = self.heading();
        let censored = self.values.iter().any(|v| v.censored > 0);
        let w = if self.maps_resampled { 19 } else { 5 };
        let mean = if censored { "restr. mean" } else { "mean" };
        s.push_str(&format!(
            "{:>12} {:>w$}{} {:>11} {:>34} {:>24} {:>36} {:>30}\n",
            self.by,
            if self.maps_resampled {
                "runs (seeds x maps)"
            } else {
                "n"
            },
            if censored {
                format!(" {:>8}", "censored")
            } else {
                String::new()
            },
            mean,
            "IQM [interval]",
            format!("P(better than {}) [interval]", self.baseline),
            "difference [interval]",
            "ratio [interval]"
        ));
        let interval = |e: Option<f64>, lo: Option<f64>, hi: Option<f64>| match (e, lo, hi) {
            (Some(e), Some(l), Some(h)) => format!("{} [{}, {}]", number(e), number(l), number(h)),
            (None, _, _) => "above the budget".to_string(),
            (Some(e), _, _) => format!("{} [above the budget]", number(e)),
        };
        for v in &self.values {
            let (p, d, r) = if v.is_baseline {
                ("baseline".to_string(), "-".to_string(), "-".to_string())
            } else {
                let est = |e: &Option<Estimate>| {
                    e.map_or("-".into(), |e| {
                        format!("{} [{}, {}]", number(e.estimate), number(e.low), number(e.high))
                    })
                };
                let p = match (v.p_improvement, v.p_low, v.p_high) {
                    (Some(p), Some(l), Some(h)) => format!("{p:.3} [{l:.3}, {h:.3}]"),
                    _ => "no stratum in common".to_string(),
                };
                (p, est(&v.difference), est(&v.ratio))
            };
            s.push_str(&format!(
                "{:>12} {:>w$}{} {:>11} {:>34} {:>24} {:>36} {:>30}\n",
                v.value,
                if self.maps_resampled {
                    format!("{} ({} x {})", v.n, v.seeds, v.maps)
                } else {
                    v.n.to_string()
                },
                if censored {
                    format!(" {:>8}", v.censored)
                } else {
                    String::new()
                },
                number(v.mean),
                interval(v.iqm, v.iqm_low, v.iqm_high),
                p,
                d,
                r
            ));
        }
        for w in &self.warnings {
            s.push_str(&format!("note: {w}\n"));
        }
        // Every number of a row is computed on the strata it shares with the baseline: say which were
        // left out, so that a reader knows what the row compares.
        for v in self.values.iter().filter(|v| !v.unpaired.is_empty()) {
            let shown: Vec<&str> = v.unpaired.iter().take(4).map(String::as_str).collect();
            let more = match v.unpaired.len() {
                n if n > 4 => format!(" and {} more", n - 4),
                _ => String::new(),
            };
            s.push_str(&format!(
                "note: {} = {}: compared with the baseline within the {} strata both have; left out, with no run \
                 of the other side beside them: {}{more}\n",
                self.by,
                v.value,
                v.paired_strata.unwrap_or(0),
                shown.join("; ")
            ));
        }
        s
    }
}
