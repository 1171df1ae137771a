//! `rgoal report`: the report of sweep directories as an HTML page, Markdown with its figures beside, or
//! both. The whole report is made before anything is written, so a refusal leaves no file behind.

use std::path::{Path, PathBuf};

use super::args::ReportArgs;
use super::error::Error;
use super::output::print_note;
use super::sweep_dirs::sweep_inputs;
use rgoal::base::ConfigError;
use rgoal::base::{check_output, write_file};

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
    let figures_dir = match &args.markdown {
        Some(path) => {
            check_extension("--markdown", path, &["md", "markdown"])?;
            check_output(path, &inputs)?;
            Some(markdown_figures_dir(path))
        }
        None => None,
    };
    // The whole report is made before anything is written: a refusal leaves no file behind.
    let dirs: Vec<(PathBuf, rgoal::report::SectionOptions)> =
        args.dirs.iter().map(|d| (d.clone(), Default::default())).collect();
    let doc = rgoal::report::report(&dirs, None, Vec::new())?;
    if let Some(path) = &html_path {
        write_file(path, rgoal::report::html(&doc).as_bytes())?;
        print_note(&format!("wrote {}", path.display()))?;
    }
    if let (Some(path), Some(figures)) = (&args.markdown, figures_dir) {
        let name = figures
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let md = rgoal::report::markdown(&doc, &name);
        std::fs::create_dir_all(&figures).map_err(rgoal::base::FileError::write(&figures))?;
        for (file, svg) in &md.figures {
            write_file(&figures.join(file), svg)?;
        }
        write_file(path, md.text.as_bytes())?;
        print_note(&format!(
            "wrote {} and its {} figure(s) in {}",
            path.display(),
            md.figures.len(),
            figures.display()
        ))?;
    }
    Ok(())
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
