//! The report never touches a file it was not given (Reliability IV), through the real binary: every
//! output is checked before any is written; the Markdown's figures go into a folder of rgoal's own,
//! whose marker lists what rgoal wrote there, never through a link and never over a file rgoal did not
//! write; a stale figure of a larger earlier report is removed; and a name from the user stays text in
//! the Markdown. Each test is named after the case a hostile user found.

use std::path::{Path, PathBuf};

use crate::common::{refused, rgoal, small_sweep};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file under `dir` (links as links) with its bytes or target.
fn snapshot(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut files = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.file_type().is_symlink() {
                files.push((p.clone(), format!("-> {}", std::fs::read_link(&p).unwrap().display())));
            } else if meta.is_dir() {
                todo.push(p);
            } else {
                files.push((
                    p.clone(),
                    String::from_utf8_lossy(&std::fs::read(&p).unwrap()).into_owned(),
                ));
            }
        }
    }
    files.sort();
    files
}

fn markdown(dirs: &[&Path], md: &Path) -> String {
    let out = rgoal()
        .arg("report")
        .args(dirs)
        .arg("--markdown")
        .arg(md)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

/// `report --markdown R.md` where `R-figures/NAME.svg` was a link to an input (`metrics.csv`) exited 0
/// and replaced the sweep's metrics with SVG. It is refused, and nothing is written.
#[test]
fn a_figure_file_linked_to_an_input_is_refused_and_the_input_left_whole() {
    let (dir, sweep) = small_sweep();
    let md = dir.path().join("R.md");
    markdown(&[&sweep], &md);
    let figure = dir.path().join("R-figures/sweep-1-main.svg");
    assert!(figure.is_file());
    std::fs::remove_file(&figure).unwrap();
    std::os::unix::fs::symlink(sweep.join("metrics.csv"), &figure).unwrap();
    let before = snapshot(dir.path());
    refused(
        &["report", s(&sweep), "--markdown", s(&md)],
        "a symbolic link in the figures folder",
    );
    assert_eq!(snapshot(dir.path()), before, "a refusal wrote nothing");
}

/// `R-figures/` a link to another directory: exit 0, and the files landed in a folder never named.
#[test]
fn a_figures_folder_that_is_a_link_is_refused() {
    let (dir, sweep) = small_sweep();
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, dir.path().join("R-figures")).unwrap();
    let md = dir.path().join("R.md");
    refused(&["report", s(&sweep), "--markdown", s(&md)], "the figures folder of");
    assert!(
        std::fs::read_dir(&elsewhere).unwrap().next().is_none(),
        "nothing was written through the link"
    );
    assert!(!md.exists());
}

/// A `R-figures/` that holds the user's own `sweep-1-main.svg` (no marker): it was overwritten. A folder
/// rgoal did not make is refused; so is a file of the user's in a folder rgoal made.
#[test]
fn a_figures_folder_holding_the_users_files_is_refused_and_the_files_kept() {
    let (dir, sweep) = small_sweep();
    let figures = dir.path().join("R-figures");
    std::fs::create_dir(&figures).unwrap();
    std::fs::write(figures.join("sweep-1-main.svg"), "mine").unwrap();
    let md = dir.path().join("R.md");
    refused(
        &["report", s(&sweep), "--markdown", s(&md)],
        "holds files rgoal did not write",
    );
    assert_eq!(
        std::fs::read_to_string(figures.join("sweep-1-main.svg")).unwrap(),
        "mine"
    );
    std::fs::remove_dir_all(&figures).unwrap();
    // rgoal's own folder, then a file of the user's put into it.
    markdown(&[&sweep], &md);
    std::fs::write(figures.join("notes.txt"), "mine").unwrap();
    refused(
        &["report", s(&sweep), "--markdown", s(&md)],
        "notes.txt: not a file rgoal wrote",
    );
    assert_eq!(std::fs::read_to_string(figures.join("notes.txt")).unwrap(), "mine");
}

/// A hand-edited marker that lists `../victim` would have removed a file outside the folder as a stale
/// figure. It is refused, and the file is kept.
#[test]
fn a_marker_listing_a_path_out_of_its_folder_is_refused() {
    let (dir, sweep) = small_sweep();
    let md = dir.path().join("R.md");
    markdown(&[&sweep], &md);
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "keep").unwrap();
    let marker = dir.path().join("R-figures").join(rgoal::base::OWNED_MARKER);
    let text = std::fs::read_to_string(&marker).unwrap();
    std::fs::write(&marker, format!("{text}../victim\n")).unwrap();
    refused(
        &["report", s(&sweep), "--markdown", s(&md)],
        "lists \"../victim\", which is not a file of this folder",
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
}

/// A stale figure that a larger earlier report left is removed, and only it.
#[test]
fn a_stale_figure_of_a_larger_earlier_report_is_removed() {
    let (dir, sweep) = small_sweep();
    let second = dir.path().join("second");
    let copy = |from: &Path, to: &Path| {
        std::fs::create_dir(to).unwrap();
        for f in std::fs::read_dir(from).unwrap() {
            let f = f.unwrap();
            std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
        }
    };
    copy(&sweep, &second);
    let md = dir.path().join("R.md");
    markdown(&[&sweep, &second], &md);
    let figures = dir.path().join("R-figures");
    let names = |d: &Path| -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    };
    assert!(names(&figures).iter().any(|n| n.starts_with("sweep-2-")));
    markdown(&[&sweep], &md);
    let left = names(&figures);
    assert!(!left.iter().any(|n| n.starts_with("sweep-2-")), "{left:?}");
    assert!(left.iter().any(|n| n.starts_with("sweep-1-")), "{left:?}");
    let marker = std::fs::read_to_string(figures.join(rgoal::base::OWNED_MARKER)).unwrap();
    let listed: Vec<&str> = marker.lines().skip(1).collect();
    let files: Vec<String> = left.into_iter().filter(|n| n != rgoal::base::OWNED_MARKER).collect();
    assert_eq!(listed, files);
}

/// `report --out r3.html --markdown r3.md` where `r3-figures` was a regular file: exit 1 ("File exists")
/// after r3.html was written. Every output is checked before any is written: exit 2, nothing written.
#[test]
fn a_file_in_the_figures_folders_place_is_refused_before_any_output_is_written() {
    let (dir, sweep) = small_sweep();
    std::fs::write(dir.path().join("r3-figures"), "a file").unwrap();
    let html = dir.path().join("r3.html");
    let md = dir.path().join("r3.md");
    refused(
        &["report", s(&sweep), "--out", s(&html), "--markdown", s(&md)],
        "must be a folder, and this is a file",
    );
    assert!(!html.exists() && !md.exists());
    // The page may not go into the figures folder either.
    std::fs::remove_file(dir.path().join("r3-figures")).unwrap();
    let inside = dir.path().join("r3-figures").join("page.html");
    std::fs::create_dir(dir.path().join("r3-figures")).unwrap();
    refused(
        &["report", s(&sweep), "--out", s(&inside), "--markdown", s(&md)],
        "which holds the figures alone",
    );
}

/// A directory named with a blank line and HTML, in `report --markdown`: the name left its code span and
/// `<img src=x onerror=...>` was a raw HTML block in the `.md`.
#[test]
fn a_directory_name_with_a_blank_line_and_html_stays_text_in_markdown() {
    let (dir, sweep) = small_sweep();
    let named = dir.path().join("x\n\n<img src=x onerror=alert(1)>");
    std::fs::rename(&sweep, &named).unwrap();
    let md = dir.path().join("n.md");
    markdown(&[&named], &md);
    let text = std::fs::read_to_string(&md).unwrap();
    for line in text.lines() {
        assert!(!line.trim_start().starts_with("<img"), "a raw HTML line: {line:?}");
    }
    assert!(!text.contains("\n\n<img"), "{text}");
}

/// A report of a 3,000-point sweep took 23.5 s and made a 29 MB page nobody reads. Its time grows
/// linearly, its tables show their extremes past 100 rows (and say what was left out and where it is),
/// and a figure is never spread over more than a dozen panels.
#[test]
fn a_report_of_many_grid_points_shows_the_extremes_of_its_tables_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let alphas: Vec<String> = (1..=105).map(|k| format!("{:.4}", k as f64 / 110.0)).collect();
    let config = dir.path().join("many.toml");
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 4_000\nbin = 1_000\nseeds = 2\ndepth = [0, 4]\nalpha = [{}]\n",
            crate::common::map("four-rooms.txt"),
            alphas.join(", ")
        ),
    )
    .unwrap();
    let sweep = dir.path().join("many");
    crate::common::sweep(&config, &sweep, &["--quiet"]);
    let out = dir.path().join("r.html");
    let run = rgoal().args(["report", s(&sweep), "--out", s(&out)]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(
        html.contains("Of its 210 grid points, the 25 with the highest mean final score and the 25 with the lowest")
    );
    assert!(html.contains("... 160 left out ..."), "the cut is marked in the table");
    assert!(html.contains("Of its 105 values, the baseline and the 25 with the highest mean"));
    // The learning curves (210 series) are not spread over 105 panels of alpha.
    assert!(html.matches("<svg").count() < 12, "{}", html.matches("<svg").count());
    assert!(html.len() < 2_000_000, "a page of {} bytes", html.len());
}
