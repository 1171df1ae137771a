//! The arguments of the commands that run and report sweeps: `sweep`, `merge`, `reproduce`, `report`.

use std::path::PathBuf;

use clap::Args;
use clap::builder::PossibleValuesParser;

use super::values::*;
use rgoal::analysis::compare::Metric;
use rgoal::experiments::reproduce::known_experiments;
use rgoal::sweep::Shard;

#[derive(Args)]
pub(crate) struct ReportArgs {
    /// The sweep directories (a section each, with a table of contents for several).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the page (default DIR/report.html for one directory, unless only --markdown is
    /// asked for): an .html file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also (or only) write the report as GitHub-flavoured Markdown: an .md file, its figures as SVG
    /// files in FILE-figures/ beside it.
    #[arg(long)]
    pub markdown: Option<PathBuf>,
    /// The metrics of each verdict and comparison, the headline first (instead of the config's [report]
    /// metrics; by default final and steps_to_half_main, or spans every run has where main phases
    /// differ): final, auc, steps_to_half, steps_to_half_main, normalized_final, greedy, greedy_main or
    /// mean:A-B.
    #[arg(long, value_name = "METRIC[,METRIC...]", value_delimiter = ',', value_parser = metric)]
    pub metric: Vec<Metric>,
    /// The axes compared with their baselines, in order (instead of the config's [report] by; by
    /// default every axis of the design).
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub by: Vec<String>,
    /// Compare within each combination of these keys' values, as compare --within.
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub within: Vec<String>,
    /// Also contrast each axis's effect between this key's values, as compare --contrast.
    #[arg(long, value_name = "KEY")]
    pub contrast: Option<String>,
}

#[derive(Args)]
pub(crate) struct SweepArgs {
    /// The sweep config (TOML): every `rgoal run` parameter is a key; a list makes it a grid axis.
    #[arg(long)]
    pub config: PathBuf,
    /// The output directory (created if needed; an existing sweep there is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Run only shard K of N: the runs with run_id % N == K (K = a Slurm array task id).
    #[arg(long, value_name = "K/N", value_parser = shard)]
    pub shard: Option<Shard>,
    /// No progress bar and no summary on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Stop at the first failed run (exit status 1).
    #[arg(long)]
    pub fail_fast: bool,
    /// Run at most this many of the remaining runs, then stop; running the command again resumes.
    #[arg(long)]
    pub limit: Option<u64>,
    /// Resume past bad journal lines: keep every good line and rerun only the runs of the bad ones.
    #[arg(long)]
    pub repair: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged output directory: new, empty, or an earlier merge of the same sweep.
    #[arg(long)]
    pub out: PathBuf,
    /// Write the merge even if runs are missing from every directory (merging again with the missing
    /// shard completes it); without it, a merge with runs missing writes nothing and exits 1.
    #[arg(long)]
    pub allow_partial: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct ReproduceArgs {
    /// The output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// The same figures with fewer steps and seeds (the scripts/sweeps/*-quick.toml configs).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Where the experiments' sweep configs are.
    #[arg(long, default_value = "scripts/sweeps")]
    pub configs: PathBuf,
    /// No progress bars and no summaries on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Run only these experiments, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = PossibleValuesParser::new(known_experiments()))]
    pub only: Option<Vec<String>>,
    /// Also run the studies beyond the paper (about 1.5 more minutes on 2 cores).
    #[arg(long, conflicts_with = "only")]
    pub all: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}
