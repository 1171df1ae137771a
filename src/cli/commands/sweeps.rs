//! The commands of sweeps: `sweep`, `merge` and `reproduce`.

use std::path::Path;
use std::time::Instant;

use super::command_line;
use crate::cli::args::*;
use crate::cli::error::Error;
use crate::cli::output::{print_json, print_note};
use crate::cli::progress::Bar;
use rgoal::base::write_file;
use rgoal::experiments::reproduce::{ReproduceOptions, reproduce};
use rgoal::sweep::{MergeOptions, Shard, SweepOptions, SweepSpec, merge, sweep_queue};

pub(super) fn cmd_sweep(args: SweepArgs) -> Result<(), Error> {
    let shard = args.shard.unwrap_or(Shard::ALL);
    let spec = SweepSpec::load(&args.config)?;
    if !args.quiet {
        print_note(&format!(
            "sweep: {} runs ({} grid points x {} seeds), shard {}",
            spec.n_runs(),
            spec.n_points(),
            spec.seeds,
            shard
        ))?;
    }
    let opts = SweepOptions {
        out: args.out.clone(),
        shard,
        fail_fast: args.fail_fast,
        limit: args.limit,
        repair: args.repair,
        command: command_line(),
    };
    let mut queue = sweep_queue(&[(&spec, &opts)], args.threads, &Bar::new(args.quiet), |_, _| {})?;
    let report = queue.reports.pop().expect("one sweep, one report");
    if args.json {
        print_sweep_json(&args.out, shard, &report)?;
    }
    if report.already_complete {
        if !args.quiet {
            print_note(&format!(
                "sweep: all {} runs of shard {} are already complete in {}; nothing to run, no file written \
                 (give another --out to run them again)",
                report.runs_in_shard,
                shard,
                args.out.display()
            ))?;
        }
        return Ok(());
    }
    if let (Some(kept), false) = (report.grown, args.quiet) {
        print_note(&format!(
            "grew the sweep in {}: kept its {kept} finished runs (renumbered for the new grid) and ran only the new ones",
            args.out.display()
        ))?;
    }
    note_repair_and_resummary(&report, args.quiet, &args.out)?;
    if report.interrupted {
        return Err(Error::Interrupted(format!(
            "{} of {} runs are complete in {} ({} failed); resume with: {}",
            report.done_before + report.ran,
            report.runs_in_shard,
            args.out.display(),
            report.failed,
            opts.command
        )));
    }
    if !args.quiet {
        let rss = report
            .peak_rss_bytes
            .map_or("unknown".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        print_note(&format!(
            "sweep: {} runs in this invocation ({} already done, {} of {} in shard {} now done, {} failed) in {:.2} s",
            report.ran,
            report.done_before,
            report.done_before + report.ran,
            report.runs_in_shard,
            shard,
            report.failed,
            report.wall_seconds
        ))?;
        print_note(&format!(
            "  {:.2} M real steps/s on {} threads, peak memory {rss}; files in {}",
            report.steps as f64 / report.wall_seconds.max(1e-9) / 1e6,
            report.threads,
            args.out.display()
        ))?;
        if !report.complete {
            print_note("  incomplete: run the same command again to resume")?;
        }
    }
    if let Some(failure) = &report.first_failure {
        print_note(&format!(
            "warning: {} run(s) failed; the first: {failure}",
            report.failed
        ))?;
        if args.fail_fast {
            return Err(Error::FailFast(failure.clone()));
        }
    }
    Ok(())
}

/// `sweep --json`: where and which shard, then the report's fields (docs/runs-and-sweeps.md).
fn print_sweep_json(out: &Path, shard: Shard, report: &rgoal::sweep::SweepReport) -> Result<(), Error> {
    #[derive(serde::Serialize)]
    struct SweepJson<'a> {
        out: &'a Path,
        shard: String,
        #[serde(flatten)]
        report: &'a rgoal::sweep::SweepReport,
    }
    print_json(&SweepJson {
        out,
        shard: shard.to_string(),
        report,
    })
}

/// The notes of a sweep whose journal `--repair` mended, or whose files were made again for a changed
/// summary.
fn note_repair_and_resummary(report: &rgoal::sweep::SweepReport, quiet: bool, out_dir: &Path) -> Result<(), Error> {
    if let Some((line, why)) = report.repaired.first() {
        let more = match report.repaired.len() {
            1 => String::new(),
            n => format!(" and {} more", n - 1),
        };
        print_note(&format!(
            "repaired the journal: dropped {} bad line(s) (line {line}: {why}{more}); a run they held is run \
             again like any run not done, and this invocation ran {} run(s)",
            report.repaired.len(),
            report.ran
        ))?;
    }
    if let (Some(why), false) = (&report.remade, quiet) {
        print_note(&format!(
            "sweep: all {} runs were already complete in {}; {why}, so its files were made again from the \
             journal (no run ran)",
            report.runs_in_shard,
            out_dir.display()
        ))?;
    }
    Ok(())
}

pub(super) fn cmd_merge(args: MergeArgs) -> Result<(), Error> {
    let opts = MergeOptions {
        out: args.out.clone(),
        allow_partial: args.allow_partial,
        command: command_line(),
    };
    let report = merge(&args.dirs, &opts)?;
    if args.json {
        /// `merge --json`: where, then the report's fields.
        #[derive(serde::Serialize)]
        struct MergeJson<'a> {
            out: &'a Path,
            #[serde(flatten)]
            report: &'a rgoal::sweep::MergeReport,
        }
        print_json(&MergeJson {
            out: &args.out,
            report: &report,
        })?;
    }
    if !report.written {
        return Err(Error::Incomplete(format!(
            "{} of {} runs are in no directory (among them {:?}); nothing was written: merge again when the \
             missing shards are there, or give --allow-partial to write what there is",
            report.missing, report.runs_total, report.missing_ids
        )));
    }
    print_note(&format!(
        "merge: {} of {} runs ({} failed) into {}",
        report.runs_done,
        report.runs_total,
        report.runs_failed,
        args.out.display()
    ))?;
    if report.missing > 0 {
        print_note(&format!(
            "warning: a partial merge: {} runs are in no directory, among them {:?}; merge this directory \
             again with the missing shards to complete it",
            report.missing, report.missing_ids
        ))?;
    }
    Ok(())
}

pub(super) fn cmd_reproduce(args: ReproduceArgs) -> Result<(), Error> {
    let opts = ReproduceOptions {
        out: args.out.clone(),
        quick: args.quick,
        threads: args.threads,
        configs: args.configs,
        command: command_line(),
        only: args.only,
        all: args.all,
    };
    let t0 = Instant::now();
    let report = reproduce(&opts, &Bar::new(args.quiet))?;
    // The page of everything the directory holds, beside its figures.
    let page = opts.out.join("report.html");
    write_file(
        &page,
        rgoal::report::html(&rgoal::report::reproduction(&opts.out, &opts.configs, opts.quick)?).as_bytes(),
    )?;
    if args.json {
        /// `reproduce --json`: where, the page, the whole command's time, then the report's fields.
        #[derive(serde::Serialize)]
        struct ReproduceJson<'a> {
            out: &'a Path,
            report_page: &'a Path,
            seconds: f64,
            #[serde(flatten)]
            report: &'a rgoal::experiments::reproduce::ReproduceReport,
        }
        print_json(&ReproduceJson {
            out: &opts.out,
            report_page: &page,
            seconds: t0.elapsed().as_secs_f64(),
            report: &report,
        })?;
    }
    if !args.quiet {
        for line in report.summary(&opts, t0.elapsed().as_secs_f64()) {
            print_note(&line)?;
        }
        print_note(&format!("report: {}", page.display()))?;
    }
    Ok(())
}
