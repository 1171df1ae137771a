//! `rgoal report`: the report of sweep directories as an HTML page, Markdown with its figures beside, or
//! both. Every output is checked, and the whole report made, before anything is written, so a refusal
//! leaves no file behind; the Markdown's figures go into a folder of rgoal's own (`base::fs::OwnedDir`),
//! which never follows a link and never replaces a file rgoal did not write.

use std::path::{Path, PathBuf};

use super::args::ReportArgs;
use super::error::Error;
use super::output::print_note;
use super::sweep_dirs::sweep_inputs;
use rgoal::base::ConfigError;
use rgoal::base::{OwnedDir, check_output, same_output, write_file};

pub(super) fn cmd_report(args: ReportArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let html_path = match (&args.out, &args.markdown, args.dirs.as_slice()) {
        (Some(out), _, _) => Some(out.clone()),
        (None, Some(_), _) => None,
        (None, None, [dir]) => Some(dir.join("report.html")),
        (None, None, _) => {
            return Err(ConfigError::new("--out", "a report of several directories needs --out FILE.html").into());
        }
    };
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    if let Some(path) = &html_path {
        check_extension("--out", path, &["html", "htm"])?;
        check_output(path, &inputs)?;
    }
    // Every output is checked before the report is made (which takes a while on a large sweep), and
    // again with the figures' names once it is: a refusal leaves no file behind.
    let markdown = match &args.markdown {
        Some(path) => {
            check_extension("--markdown", path, &["md", "markdown"])?;
            check_output(path, &inputs)?;
            if let Some(html) = html_path.as_deref().filter(|h| same_output(h, path)) {
                return Err(ConfigError::new(
                    "--markdown",
                    format!(
                        "{} is also the page's file (--out {}): give each its own file",
                        path.display(),
                        html.display()
                    ),
                )
                .into());
            }
            let figures = markdown_figures_dir(path);
            let what = format!("the figures folder of {}", path.display());
            OwnedDir::check(&figures, &what, &[], &inputs)?;
            if let Some(html) = &html_path
                && html.parent().is_some_and(|p| p == figures || same_dir(p, &figures))
            {
                return Err(ConfigError::new(
                    "--out",
                    format!(
                        "{} is in {what}, which holds the figures alone: write the page elsewhere",
                        html.display()
                    ),
                )
                .into());
            }
            Some((path, figures, what))
        }
        None => None,
    };
    let choice = rgoal::report::ReportChoice {
        metrics: args.metric.clone(),
        by: args.by.clone(),
        within: args.within.clone(),
        contrast: args.contrast.clone(),
    };
    let dirs: Vec<(PathBuf, rgoal::report::SectionOptions)> = args
        .dirs
        .iter()
        .map(|d| {
            let opts = rgoal::report::SectionOptions {
                choice: choice.clone(),
                ..Default::default()
            };
            (d.clone(), opts)
        })
        .collect();
    let doc = rgoal::report::report(&dirs, None, Vec::new())?;
    let markdown = match markdown {
        Some((path, figures, what)) => {
            let name = figures
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let md = rgoal::report::markdown(&doc, &name);
            let names: Vec<&str> = md.figures.iter().map(|(n, _)| n.as_str()).collect();
            let owned = OwnedDir::check(&figures, &what, &names, &inputs)?;
            Some((path, md, owned))
        }
        None => None,
    };
    if let Some((path, md, owned)) = markdown {
        let heading = format!("rgoal report: the figures of {}", path.display());
        owned.write(&heading, &md.figures)?;
        write_file(path, md.text.as_bytes())?;
        print_note(&format!(
            "wrote {} and its {} figure(s) in {}",
            path.display(),
            md.figures.len(),
            owned.path().display()
        ))?;
    }
    if let Some(path) = &html_path {
        write_file(path, rgoal::report::html(&doc).as_bytes())?;
        print_note(&format!("wrote {}", path.display()))?;
    }
    Ok(())
}

/// Whether two paths are the same existing directory.
fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Refuses an output file whose name does not end in one of `extensions` (the format is chosen by it).
fn check_extension(flag: &str, path: &Path, extensions: &[&str]) -> Result<(), ConfigError> {
    let ok = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| extensions.iter().any(|x| e.eq_ignore_ascii_case(x)));
    match ok {
        true => Ok(()),
        false => Err(ConfigError::new(
            flag,
            format!("{} must end in .{}", path.display(), extensions[0]),
        )),
    }
}

/// Where the figures of a Markdown report go: `NAME-figures/` beside `NAME.md`.
fn markdown_figures_dir(md: &Path) -> PathBuf {
    let stem = md
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    md.with_file_name(format!("{stem}-figures"))
}
