//! The commands that analyse sweeps: `compare`, `agree` and `coverage`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::figures::figure_format;
use crate::cli::args::*;
use crate::cli::error::Error;
use crate::cli::output::{print_json, print_note, print_result, print_stdout};
use crate::cli::sweep_dirs::{sweep_dir, sweep_inputs};
use rgoal::analysis::agree::agree;
use rgoal::analysis::compare::{CompareOptions, Group, compare_dirs, compare_within};
use rgoal::analysis::contrast::{contrasts, to_human as contrasts_text};
use rgoal::analysis::coverage::{self, CoverageOptions};
use rgoal::analysis::tidy;
use rgoal::base::ConfigError;
use rgoal::base::{check_output, same_output, write_file};
use rgoal::plot::render_curves_as;

pub(super) fn cmd_compare(args: CompareArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let input_paths: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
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
        Some(_) if !args.within.is_empty() || args.contrast.is_some() => {
            return Err(ConfigError::new(
                "--plot",
                "draws the profiles of one comparison: give --filter KEY=VALUE instead of --within or --contrast",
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
            check_output(path, &input_paths)?;
            Some((path, format))
        }
        None => None,
    };
    if let Some(path) = &args.csv {
        check_csv_path(path)?;
        check_output(path, &input_paths)?;
        if args.plot.as_ref().is_some_and(|p| same_output(p, path)) {
            return Err(ConfigError::new("--csv", "is also the --plot file: give each its own file").into());
        }
    }
    if let Some(key) = &args.contrast {
        let found = contrasts(&args.dirs, &opts, key)?;
        let table = tidy::of_contrasts(&found, &args.within, key, &args.by);
        write_csv(args.csv.as_deref(), &table)?;
        let json = serde_json::json!({
            "by": args.by,
            "contrast": key,
            "within": args.within,
            "contrasts": found,
            "rows": table.to_json(),
        });
        return print_result(args.json, &json, || contrasts_text(&found));
    }
    if !args.within.is_empty() {
        let groups = compare_within(&args.dirs, &opts)?;
        let table = tidy::of_groups(&groups, &args.within);
        write_csv(args.csv.as_deref(), &table)?;
        let json = serde_json::json!({ "within": args.within, "groups": groups, "rows": table.to_json() });
        return print_result(args.json, &json, || {
            groups
                .iter()
                .map(|g| format!("{}:\n{}", g.value, g.comparison.to_human()))
                .collect::<Vec<_>>()
                .join("\n")
        });
    }
    let c = compare_dirs(&args.dirs, &opts)?;
    if let Some((path, format)) = plot {
        write_file(path, &render_curves_as(&c.profile_figure(args.resamples), format)?)?;
        print_note(&format!("wrote {}", path.display()))?;
    }
    let groups = [Group::of(c.clone())];
    let table = tidy::of_groups(&groups, &[]);
    write_csv(args.csv.as_deref(), &table)?;
    let mut json = serde_json::to_value(&c).expect("a comparison serialises");
    json["rows"] = table.to_json();
    print_result(args.json, &json, || c.to_human())
}

/// Refuses a `--csv` file that does not end in `.csv`.
fn check_csv_path(path: &Path) -> Result<(), ConfigError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("csv") => Ok(()),
        _ => Err(ConfigError::new(
            "--csv",
            format!("{} must end in .csv", path.display()),
        )),
    }
}

/// Writes the table to `path`, if asked, and says so.
fn write_csv(path: Option<&Path>, table: &tidy::Tidy) -> Result<(), Error> {
    if let Some(path) = path {
        write_file(path, &table.to_csv())?;
        print_note(&format!("wrote {} ({} rows)", path.display(), table.rows.len()))?;
    }
    Ok(())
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
    if args.json {
        /// `coverage --json`: the cells of the table, and what they were measured with.
        #[derive(serde::Serialize)]
        struct CoverageJson<'a> {
            replications: usize,
            resamples: usize,
            seconds: f64,
            cells: &'a [coverage::Cell],
        }
        print_json(&CoverageJson {
            replications: args.replications,
            resamples: args.resamples,
            seconds: t0.elapsed().as_secs_f64(),
            cells: &cells,
        })?;
    } else {
        print_stdout(&coverage::markdown(&cells, &args.sizes))?;
    }
    print_note(&format!(
        "coverage: {} cells of {} replications in {:.1} s",
        cells.len(),
        args.replications,
        t0.elapsed().as_secs_f64()
    ))
}
