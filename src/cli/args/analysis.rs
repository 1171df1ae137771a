//! The arguments of the commands that read sweep directories: `plot`, `compare`, `agree`, `coverage`.

use std::path::PathBuf;

use clap::Args;

use super::super::choices::{EffectFlag, KindFlag, MapsFlag, XScaleFlag};
use super::values::*;
use rgoal::analysis::compare::{Metric, RESAMPLES};
use rgoal::stats::MeanInterval;

#[derive(Args)]
pub(crate) struct PlotArgs {
    /// The sweep directory (its manifest.toml and summary.csv are read); several directories of one
    /// study are drawn as one, their grids joined (then --out is needed).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the figure (default DIR/curves.png): a .png or an .svg file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw only the rows whose column KEY holds VALUE (as written in the CSV); repeatable.
    #[arg(long, value_name = "KEY=VALUE", value_parser = key_value)]
    pub filter: Vec<(String, String)>,
    /// A panel per value of this column, on shared axes.
    #[arg(long, value_name = "KEY")]
    pub facet: Option<String>,
    /// A row of panels per value of this column (with --col, a grid; --kind curves, final and effect).
    #[arg(long, value_name = "KEY", conflicts_with = "facet")]
    pub row: Option<String>,
    /// A column of panels per value of this column.
    #[arg(long, value_name = "KEY", conflicts_with = "facet")]
    pub col: Option<String>,
    /// The column whose value gives a line its colour, the same in every panel.
    #[arg(long, value_name = "KEY")]
    pub hue: Option<String>,
    /// The column whose value gives a line its dash pattern.
    #[arg(long, value_name = "KEY")]
    pub style: Option<String>,
    /// What to draw: learning curves, each run's final score against --x, a heat map over --x and --y,
    /// or the effect of --by against --x.
    #[arg(long, value_enum, default_value_t = KindFlag::Curves)]
    pub kind: KindFlag,
    /// The parameter along the x axis of --kind final, heatmap and effect.
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// The parameter along the y axis of --kind heatmap.
    #[arg(long, value_name = "KEY")]
    pub y: Option<String>,
    /// The per-run metric of --kind final, heatmap and effect: final, auc, steps_to_half,
    /// steps_to_half_main, normalized_final, or mean:A-B (episodes per step over main-phase steps
    /// [A, B), e.g. mean:0-500k).
    #[arg(long, default_value = "final", value_parser = metric)]
    pub metric: Metric,
    /// The figure's title, instead of the config's [plot] title (the seed count is added).
    #[arg(long)]
    pub title: Option<String>,
    /// The legend label of a series, instead of the config's [plot] legend: {key} becomes the series'
    /// value of key, e.g. "S = {depth}".
    #[arg(long, value_name = "TEMPLATE")]
    pub legend: Option<String>,
    /// The axis whose effect --kind effect draws (each value against --baseline).
    #[arg(long, value_name = "KEY")]
    pub by: Option<String>,
    /// The value of --by the others are compared with (default: the first in numeric order).
    #[arg(long)]
    pub baseline: Option<String>,
    /// The effect --kind effect draws: the ratio of the means or their difference.
    #[arg(long, value_enum, default_value_t = EffectFlag::Ratio)]
    pub effect: EffectFlag,
    /// What intervals over several maps resample: auto (generated maps are replicates, map files
    /// fixed), fixed or replicates.
    #[arg(long, value_enum, default_value_t = MapsFlag::Auto)]
    pub maps: MapsFlag,
    /// A logarithmic x axis (--kind final and effect; as --x-scale log).
    #[arg(long, conflicts_with = "x_scale")]
    pub log_x: bool,
    /// How the x axis of --kind final and effect places its values: categorical (each value that ran at
    /// its own tick, evenly apart: the default where they are not evenly spaced), linear (the default
    /// where they are) or log.
    #[arg(long, value_enum, value_name = "SCALE")]
    pub x_scale: Option<XScaleFlag>,
    /// A logarithmic y axis (--kind final and effect).
    #[arg(long)]
    pub log_y: bool,
    /// The 95% interval of the mean to draw (--kind curves and final), instead of the sweep's:
    /// student-t, percentile-bootstrap, bca-bootstrap or studentized-bootstrap (curves are recomputed
    /// from runs.csv).
    #[arg(long, value_name = "METHOD", value_parser = interval_method)]
    pub interval: Option<MeanInterval>,
    /// Under learning curves over layouts (maps as replicates), each layout's own curve as a thin line:
    /// the layout key, map_seed (or map).
    #[arg(long, value_name = "KEY")]
    pub units: Option<String>,
    /// Also write every number drawn to this .csv or .json file: panel, series, x, estimate, low, high, n.
    #[arg(long, value_name = "FILE")]
    pub data: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct AgreeArgs {
    /// The sweep directory before the change (its metrics.csv, and summary.csv if it has one).
    pub old: PathBuf,
    /// The same sweep after the change.
    pub new: PathBuf,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct CompareArgs {
    /// The sweep directory (its metrics.csv is read); several directories of one study are taken as
    /// one, their grids joined.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The axis whose values are compared.
    #[arg(long, value_name = "KEY")]
    pub by: String,
    /// The per-run metric compared: final, auc, steps_to_half, steps_to_half_main, normalized_final, or
    /// mean:A-B (episodes per step over main-phase steps [A, B), e.g. mean:0-500k).
    #[arg(long, default_value = "final", value_parser = metric)]
    pub metric: Metric,
    /// The value the others are compared with (default: the first).
    #[arg(long)]
    pub baseline: Option<String>,
    /// Compare only the runs whose column KEY holds VALUE (as written in the CSV); repeatable.
    #[arg(long, value_name = "KEY=VALUE", value_parser = key_value)]
    pub filter: Vec<(String, String)>,
    /// One comparison per value of these columns (KEY or KEY,KEY...: one per combination of their
    /// values; one table, or one JSON group, each).
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub within: Vec<String>,
    /// The interaction with this column: how the effect of each value (against the baseline) at each
    /// of its values differs from the effect at its first value (the difference of the differences, the
    /// ratio of the ratios), with intervals, in each stratum of --within.
    #[arg(long, value_name = "KEY")]
    pub contrast: Option<String>,
    /// Also write the numbers as a table a data frame takes: a row per stratum, value and statistic,
    /// each axis its own column, then baseline, metric, statistic, estimate, low, high, n_runs,
    /// n_baseline, n_maps, n_seeds, interval (a .csv file).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// What the intervals resample where runs pool several maps: auto (generated maps are replicates,
    /// map files fixed), fixed (runs within each map) or replicates (maps, then runs within them).
    #[arg(long, value_enum, default_value_t = MapsFlag::Auto)]
    pub maps: MapsFlag,
    /// Bootstrap resamples per interval (at most 100,000).
    #[arg(long, default_value_t = RESAMPLES, value_parser = resample_count)]
    pub resamples: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also draw the values' performance profiles (the fraction of runs above each score) to this
    /// .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct CoverageArgs {
    /// A sweep directory with many seeds per grid point: its seeds' mean at a window is the truth.
    #[arg(required_unless_present = "simulated", conflicts_with = "simulated")]
    pub dir: Option<PathBuf>,
    /// Measure on simulated seeds from known populations instead.
    #[arg(long)]
    pub simulated: bool,
    /// The windows of the sweep to measure at, by the real step count at their end (not with --simulated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "300000,2500000,3000000",
        conflicts_with = "simulated"
    )]
    pub steps: Vec<u64>,
    /// The seed counts to measure at (each 2 to 100,000).
    #[arg(long, value_delimiter = ',', default_value = "3,5,10,30", value_parser = seed_count)]
    pub sizes: Vec<usize>,
    /// The layout counts of the simulated study over generated maps (each 2 to 1,000; with --simulated),
    /// e.g. 2,3,4,6,10,20: every interval of a difference over layouts is measured at each.
    #[arg(long, value_delimiter = ',', default_value = "5", value_parser = layout_count, requires = "simulated")]
    pub maps: Vec<usize>,
    /// Samples (or subsets) per cell (at most 1,000,000).
    #[arg(long, default_value_t = 2000, value_parser = replication_count)]
    pub replications: usize,
    /// Bootstrap resamples per interval (at most 100,000).
    #[arg(long, default_value_t = 1000, value_parser = resample_count)]
    pub resamples: usize,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}
