//! `rgoal report`: one self-contained HTML page of sweep directories. Its structure is checked without a
//! browser (every part there, every number equal to the files', nothing loaded from outside, text from a
//! config escaped, the same page twice), and a real headless Chromium opens it where one is installed
//! (`.ci/run` installs Debian's `chromium`; elsewhere the test says SKIPPED).

use std::path::Path;

use rgoal::study::inputs::read_metrics;

fn report(dirs: &[&Path], out: &Path) -> String {
    let run = crate::common::rgoal()
        .arg("report")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    std::fs::read_to_string(out).unwrap()
}

#[test]
fn the_report_of_a_sweep_holds_every_part_and_loads_nothing() {
    let (dir, sweep) = crate::common::small_sweep();
    let out = dir.path().join("r.html");
    let html = report(&[&sweep], &out);
    assert!(html.starts_with("<!DOCTYPE html>"));
    // The grid, the metrics by grid point, a comparison per axis (depth, think), the best scores.
    assert_eq!(html.matches("<table>").count(), 5, "{html}");
    assert_eq!(html.matches("<svg").count(), 1, "the curves, inline");
    for part in [
        "<h3>Grid</h3>",
        "<h3>Runs</h3>",
        "18 done, <span class=\"\">0 failed</span>, 0 not run",
        "final by depth",
        "final by think",
        "<h3>The config as it ran</h3>",
        "95% t-interval",
    ] {
        assert!(html.contains(part), "{part}");
    }
    for outside in ["http:", "https:", "src=", "<link", "<script", "@import", "url("] {
        assert!(!html.contains(outside), "the page loads {outside}");
    }
    // Every grid point's mean final score is the mean of its runs in metrics.csv.
    let runs = read_metrics(&sweep).unwrap();
    for depth in ["0", "2", "100"] {
        for think in ["0", "2"] {
            let finals: Vec<f64> = runs
                .iter()
                .filter(|r| r.params.get("depth") == Some(depth) && r.params.get("think") == Some(think))
                .map(|r| r.metrics.final_)
                .collect();
            let mean = format!("{:.5}", finals.iter().sum::<f64>() / finals.len() as f64);
            assert!(
                html.contains(&format!("<td class=\"n\">{mean}</td>")),
                "depth {depth}, think {think}: {mean}"
            );
        }
    }
    // Two reports of the same files are the same page, byte for byte.
    let again = dir.path().join("again.html");
    assert_eq!(report(&[&sweep], &again), html);
}

#[test]
fn text_from_a_config_is_escaped_and_bad_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("c.toml");
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 4000\nbin = 1000\nseeds = 2\ndepth = [0, 4]\n[plot]\ntitle = \"<script>alert('x')</script> & co\"\n",
            crate::common::map("four-rooms.txt")
        ),
    )
    .unwrap();
    let sweep = dir.path().join("s");
    crate::common::sweep(&config, &sweep, &["--quiet"]);
    let html = report(&[&sweep], &dir.path().join("r.html"));
    assert!(!html.contains("<script"), "a config's text is never markup");
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co"));
    let s = sweep.to_str().unwrap();
    let refused = crate::common::refused;
    let txt = dir.path().join("r.txt");
    refused(&["report", s, "--out", txt.to_str().unwrap()], "--out");
    assert!(!txt.exists());
    refused(&["report", s, s], "--out: a report of several directories");
    refused(&["report", dir.path().join("nothing").to_str().unwrap()], "nothing");
    refused(
        &["report", s, "--out", sweep.join("metrics.csv").to_str().unwrap()],
        "--out",
    );
    // Two directories: one page, a section each and a table of contents.
    let (_d2, other) = crate::common::small_sweep();
    let both = report(&[&sweep, &other], &dir.path().join("both.html"));
    assert!(both.contains("<nav>") && both.contains("href=\"#sweep-2\"") && both.matches("<section").count() == 2);
}

#[test]
fn the_report_opens_in_a_real_browser_with_no_console_error() {
    let Some(chromium) = ["chromium", "chromium-browser"].into_iter().find(|c| {
        std::process::Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    }) else {
        eprintln!("SKIPPED: no chromium on this machine (.ci/run installs it)");
        return;
    };
    let (dir, sweep) = crate::common::small_sweep();
    let out = dir.path().join("r.html");
    let html = report(&[&sweep], &out);
    let run = std::process::Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            "--dump-dom",
        ])
        .arg(format!("file://{}", out.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&run.stdout);
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{log}");
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:?}");
    // The browser's DOM holds every figure and table of the file.
    assert_eq!(dom.matches("<svg").count(), html.matches("<svg").count());
    assert_eq!(dom.matches("<table").count(), html.matches("<table>").count());
    assert!(dom.contains("Metrics by grid point"));
}

/// A sweep with failed runs gets a page that says so, each failure with its error, rather than a refusal.
#[test]
fn failed_runs_are_reported_with_their_errors() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("fail.toml");
    // An initial value near -f32::MAX overflows to -inf at the first update: those runs fail.
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 5_000\nbin = 1_000\nseeds = 2\ninit_value = [-50, -3.4e38]\n",
            crate::common::map("four-rooms.txt")
        ),
    )
    .unwrap();
    let sweep = dir.path().join("s");
    crate::common::sweep(&config, &sweep, &["--quiet"]);
    let html = report(&[&sweep], &dir.path().join("r.html"));
    assert!(
        html.contains("2 done, <span class=\"bad\">2 failed</span>, 0 not run"),
        "{html}"
    );
    assert_eq!(html.matches("became -inf").count(), 2, "each failure with its error");
}
