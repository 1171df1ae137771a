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
    // The history, the grid, the metrics by grid point, a comparison per axis (depth, think), the
    // intervals' coverage, the best scores.
    assert_eq!(html.matches("<table>").count(), 7, "{html}");
    // The curves, the final score by each axis, the effect of each axis: inline.
    assert_eq!(html.matches("<svg").count(), 5);
    for part in [
        "<h3>Provenance</h3>",
        "<h3>Grid</h3>",
        "<h3>Runs</h3>",
        "18 done, 0 failed, 0 not run.",
        "<h3>Learning curves</h3>",
        "<h3>Final score by depth</h3>",
        "<h3>The effect of think on the final score, by depth</h3>",
        "<code>rgoal plot DIR --kind effect --x depth --by think</code>",
        "final by depth",
        "final by think",
        "<h3>Intervals</h3>",
        "coverage at n = 3",
        "<h3>The config as it ran</h3>",
        "95% t-interval",
        "this sweep has 3, so its bands are indicative only",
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
    // Every comparison's mean is compare's.
    for axis in ["depth", "think"] {
        let out = crate::common::rgoal()
            .args(["compare", sweep.to_str().unwrap(), "--by", axis, "--json"])
            .output()
            .unwrap();
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for v in json["values"].as_array().unwrap() {
            let (value, mean) = (v["value"].as_str().unwrap(), v["mean"].as_f64().unwrap());
            let row = format!(
                "<tr><td class=\"n\">{value}</td><td class=\"n\">{}</td><td class=\"n\">{mean:.5}</td>",
                v["n"]
            );
            assert!(html.contains(&row), "{axis} = {value}: {row}");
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
    // A map whose file name is markup, as a map name can be.
    let map = dir.path().join("<b>rooms&co\".txt");
    std::fs::copy(crate::common::map("four-rooms.txt"), &map).unwrap();
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 4000\nbin = 1000\nseeds = 2\ndepth = [0, 4]\n[plot]\ntitle = \"<script>alert('x')</script> & co\"\n",
            map.display().to_string()
        ),
    )
    .unwrap();
    let sweep = dir.path().join("s");
    crate::common::sweep(&config, &sweep, &["--quiet"]);
    let html = report(&[&sweep], &dir.path().join("r.html"));
    assert!(!html.contains("<script"), "a config's text is never markup");
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co"));
    assert!(!html.contains("<b>rooms"), "a map's name is never markup");
    assert!(
        html.contains("&lt;b&gt;rooms&amp;co&quot;.txt"),
        "the map's name shown as written"
    );
    let s = sweep.to_str().unwrap();
    let refused = crate::common::refused;
    let txt = dir.path().join("r.txt");
    refused(&["report", s, "--out", txt.to_str().unwrap()], "--out");
    assert!(!txt.exists());
    refused(&["report", s, s], "--out: a report of several directories");
    refused(
        &["report", s, "--out", "/nonexistent-rgoal-dir/r.html"],
        "cannot create the output file",
    );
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
        return crate::common::skip("no chromium on this machine (.ci/run installs it)");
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
        html.contains("2 done, <span class=\"bad\">2 failed</span>, 0 not run."),
        "{html}"
    );
    assert_eq!(html.matches("became -inf").count(), 2, "each failure with its error");
}

/// `--markdown`: the same content as GitHub-flavoured Markdown, each figure an SVG file beside it; a
/// refused request writes nothing.
#[test]
fn the_markdown_report_has_its_figures_beside_it() {
    let (dir, sweep) = crate::common::small_sweep();
    let md = dir.path().join("notes.md");
    let html = dir.path().join("page.html");
    let s = sweep.to_str().unwrap();
    crate::common::refused(
        &[
            "report",
            s,
            "--out",
            html.to_str().unwrap(),
            "--markdown",
            dir.path().join("n.txt").to_str().unwrap(),
        ],
        "--markdown",
    );
    assert!(!html.exists(), "nothing written on refusal");
    let run = crate::common::rgoal()
        .args(["report", s, "--markdown", md.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!sweep.join("report.html").exists(), "only the Markdown was asked for");
    let text = std::fs::read_to_string(&md).unwrap();
    let figures = dir.path().join("notes-figures");
    let mut files: Vec<String> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            rgoal::base::OWNED_MARKER,
            "sweep-1-effect-depth.svg",
            "sweep-1-effect-think.svg",
            "sweep-1-final-depth.svg",
            "sweep-1-final-think.svg",
            "sweep-1-main.svg"
        ]
    );
    for f in files.iter().filter(|f| *f != rgoal::base::OWNED_MARKER) {
        assert!(text.contains(&format!("](<notes-figures/{f}>)")), "{f} linked");
        // Each is an SVG document of its own (with its namespace), as a viewer needs.
        let svg = std::fs::read_to_string(figures.join(f)).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
        assert!(svg.contains("xmlns=\"http://www.w3.org/2000/svg\""));
    }
    // The same tables as the page: the history, grid, metrics, two comparisons, coverage, best scores.
    assert_eq!(text.matches("\n|---|").count(), 7, "{text}");
    assert!(text.contains("18 done, 0 failed, 0 not run."));
}

/// Every invocation is in the report: a sweep stopped by --limit and resumed has two rows, and a merge of
/// two shards keeps both shards' and adds its own.
#[test]
fn the_report_lists_every_invocation_that_made_the_directory() {
    let dir = tempfile::tempdir().unwrap();
    let config = crate::common::small_config(dir.path());
    let whole = dir.path().join("whole");
    crate::common::sweep(&config, &whole, &["--quiet", "--limit", "5"]);
    crate::common::sweep(&config, &whole, &["--quiet"]);
    let html = report(&[&whole], &dir.path().join("w.html"));
    assert!(html.contains("<td class=\"n\">1</td>") && html.contains("<td class=\"n\">2</td>"));
    assert!(html.contains("--limit 5</td>"), "the first command, not only the last");
    assert!(html.contains("2 invocation(s) ran 18 run(s)"), "{html}");
    assert!(html.contains("Invocations 1 to 2: rgoal"), "{html}");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    crate::common::sweep(&config, &a, &["--quiet", "--shard", "0/2"]);
    crate::common::sweep(&config, &b, &["--quiet", "--shard", "1/2"]);
    // A shard's page says it is one, and how to get the whole sweep.
    let shard = report(&[&a], &dir.path().join("a.html"));
    assert!(
        shard.contains(
            "9 done, 0 failed, 0 not run (of the 9 runs of shard 0/2; the sweep has 18: <code>rgoal merge</code>"
        ),
        "{shard}"
    );
    let merged = dir.path().join("m");
    let run = crate::common::rgoal()
        .arg("merge")
        .args([&a, &b])
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let html = report(&[&merged], &dir.path().join("m.html"));
    assert!(html.contains("3 invocation(s) ran 18 run(s)"), "{html}");
    for shard in ["0/2", "1/2", "merged"] {
        assert!(html.contains(&format!("<td>{shard}</td>")), "{shard}");
    }
}
