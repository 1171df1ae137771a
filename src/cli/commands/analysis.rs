//! The commands that analyse sweeps: `compare`, `agree` and `coverage`.

use std::path::PathBuf;
use std::time::Instant;

use super::figures::figure_format;
use crate::cli::args::*;
use crate::cli::error::Error;
use crate::cli::output::{print_note, print_result, print_stdout};
use crate::cli::sweep_dirs::{sweep_dir, sweep_inputs};
use rgoal::base::ConfigError;
use rgoal::base::{check_output, write_file};
use rgoal::plot::render_curves_as;
use rgoal::study::agree::agree;
use rgoal::study::compare::{CompareOptions, compare_dirs, compare_within};
use rgoal::study::coverage::{self, CoverageOptions};

pub(super) fn cmd_compare(args: CompareArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let opts = CompareOptions {
        by: args.by.clone(),
        metric: args.metric,
        baseline: args.baseline.clone(),
        resamples: args.resamples,
        filters: args.filter.clone(),
        within: args.within.clone(),
        maps: args.maps.into(),
    };
    let plot = match &args.plot {
        Some(_) if args.within.is_some() => {
            return Err(ConfigError::new(
                "--plot",
                "draws the profiles of one comparison: give --filter KEY=VALUE instead of --within",
            )
            .into());
        }
        Some(_) if args.metric.lower_is_better() => {
            return Err(ConfigError::new(
                "--plot",
                "a performance profile is the fraction of runs above each score, for a higher-is-better metric: \
                 compare final, auc or normalized_final",
            )
            .into());
        }
        Some(path) => {
            let format = figure_format(path, "--plot")?;
            check_output(path, &inputs.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
            Some((path, format))
        }
        None => None,
    };
    if let Some(within) = &args.within {
        let groups = compare_within(&args.dirs, &opts)?;
        let json = serde_json::json!({ "within": within, "groups": groups });
        return print_result(args.json, &json, || {
            groups
                .iter()
                .map(|g| format!("{within} = {}:\n{}", g.value, g.comparison.to_human()))
                .collect::<Vec<_>>()
                .join("\n")
        });
    }
    let c = compare_dirs(&args.dirs, &opts)?;
    if let Some((path, format)) = plot {
        write_file(path, &render_curves_as(&c.profile_figure(args.resamples), format)?)?;
        print_note(&format!("wrote {}", path.display()))?;
    }
    print_result(args.json, &c, || c.to_human())
}

pub(super) fn cmd_agree(args: AgreeArgs) -> Result<(), Error> {
    sweep_dir(&args.old)?;
    sweep_dir(&args.new)?;
    let agreement = agree(&args.old, &args.new)?;
    print_result(args.json, &agreement, || agreement.text(&args.old, &args.new))?;
    if agreement.agree {
        Ok(())
    } else {
        Err(Error::Disagree(format!(
            "{} and {} disagree beyond chance (see the table)",
            args.old.display(),
            args.new.display()
        )))
    }
}

pub(super) fn cmd_coverage(args: CoverageArgs) -> Result<(), Error> {
    let opts = CoverageOptions {
        sizes: args.sizes.clone(),
        maps: args.maps.clone(),
        replications: args.replications,
        resamples: args.resamples,
        ..CoverageOptions::default()
    };
    let t0 = Instant::now();
    let cells = match &args.dir {
        Some(dir) => {
            sweep_dir(dir)?;
            coverage::real(dir, &args.steps, &opts)?
        }
        None => coverage::simulated(&opts)?,
    };
    print_stdout(&coverage::markdown(&cells, &args.sizes))?;
    print_note(&format!(
        "coverage: {} cells of {} replications in {:.1} s",
        cells.len(),
        args.replications,
        t0.elapsed().as_secs_f64()
    ))
}
