//! `rgoal report`: one self-contained HTML page of sweep directories. Its structure is checked without a
//! browser (every part there, every number equal to the files', nothing loaded from outside, text from a
//! config escaped, the same page twice), and a real headless Chromium opens it where one is installed
//! (`.ci/run` installs Debian's `chromium`; elsewhere the test says SKIPPED).

use std::path::Path;

use rgoal::sweep::read_metrics;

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
    // The verdict, the grid, the metrics by grid point, a comparison per axis (depth, think) and metric
    // (final, steps_to_half_main), the intervals' coverage, the best scores, the history.
    assert_eq!(html.matches("<table>").count(), 10, "{html}");
    // The curves, the final score by each axis, the effect of each axis: inline.
    assert_eq!(html.matches("<svg").count(), 5);
    for part in [
        "<h3 id=\"sweep-1-verdict\">Verdict</h3>",
        ">Provenance</h3>",
        ">Grid</h3>",
        ">Runs</h3>",
        "18 done, 0 failed, 0 not run.",
        ">Learning curves</h3>",
        ">Final score by depth</h3>",
        ">The effect of think on the final score, by depth</h3>",
        "<code>rgoal plot DIR --kind effect --x depth --by think</code>",
        "final by depth",
        "final by think",
        "steps_to_half_main by depth",
        ">Intervals</h3>",
        "coverage at n = 3",
        ">The config as it ran</h3>",
        "<details>\n<summary>The config, ",
        "95% t-interval",
        "At this sweep&#39;s 3 seeds it covers",
        "but only 85.1% on skewed (log-normal) scores",
        "3 seeds (&lt; 10): the intervals may be too narrow",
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
            let mean = rgoal::plot::human(finals.iter().sum::<f64>() / finals.len() as f64);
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
                "<tr><td class=\"n\">{value}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>",
                v["n"],
                rgoal::plot::human(mean)
            );
            assert!(html.contains(&row), "{axis} = {value}: {row}");
        }
        verdict_quotes_compare(&html, &json);
    }
    every_figures_numbers_are_plot_data(&html, &sweep, dir.path());
    // Two reports of the same files are the same page, byte for byte.
    let again = dir.path().join("again.html");
    assert_eq!(report(&[&sweep], &again), html);
}

/// Each figure's `data:` link holds the CSV that `rgoal plot --data` writes with the figure's own
/// "Drawn by" command.
fn every_figures_numbers_are_plot_data(html: &str, sweep: &Path, tmp: &Path) {
    let mut checked = 0;
    for (k, figure) in html.split("<figure id=").skip(1).enumerate() {
        let encoded = figure
            .split("href=\"data:text/csv;charset=utf-8,")
            .nth(1)
            .map(|s| &s[..s.find('"').unwrap()])
            .expect("a data link");
        let mut csv = Vec::new();
        let bytes = encoded.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            if bytes[i] == b'%' {
                csv.push(u8::from_str_radix(&encoded[i + 1..i + 3], 16).unwrap());
                i += 3;
            } else {
                csv.push(bytes[i]);
                i += 1;
            }
        }
        let command = figure
            .split("Drawn by <code>rgoal plot DIR")
            .nth(1)
            .map(|s| &s[..s.find("</code>").unwrap()])
            .expect("the command that draws it");
        let data = tmp.join(format!("figure-{k}.csv"));
        let mut args: Vec<String> = vec!["plot".into(), sweep.to_str().unwrap().into()];
        // The page escapes the command's quotes; a legend template is one argument (`--legend ""`).
        let command = command.replace("&quot;", "\"");
        let mut rest = command.as_str();
        while let Some(word) = rest.trim_start().split(' ').next().filter(|w| !w.is_empty()) {
            rest = rest.trim_start()[word.len()..].trim_start();
            if let Some(quoted) = word.strip_prefix('"') {
                args.push(quoted.trim_end_matches('"').to_string());
            } else {
                args.push(word.to_string());
            }
        }
        args.extend([
            "--out".into(),
            tmp.join(format!("figure-{k}.svg")).to_str().unwrap().into(),
        ]);
        args.extend(["--data".into(), data.to_str().unwrap().into()]);
        let run = crate::common::rgoal().args(&args).output().unwrap();
        assert!(
            run.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&csv),
            std::fs::read_to_string(&data).unwrap(),
            "figure {k}: {args:?}"
        );
        checked += 1;
    }
    assert_eq!(checked, 5);
}

/// Every finding of the verdict for the final score states `compare --json`'s ratio, its interval and
/// P(improvement), rounded as the page rounds them.
fn verdict_quotes_compare(html: &str, json: &serde_json::Value) {
    use rgoal::plot::human;
    let by = json["by"].as_str().unwrap();
    let base = json["baseline"].as_str().unwrap();
    for v in json["values"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|v| v["is_baseline"] == false)
    {
        let value = v["value"].as_str().unwrap();
        let r = &v["ratio"];
        let (e, lo, hi) = (
            r["estimate"].as_f64().unwrap(),
            r["low"].as_f64().unwrap(),
            r["high"].as_f64().unwrap(),
        );
        let effect = if e >= 2.0 {
            format!(
                "ends {} times the score of {by} = {base} (95%: {} to {} times",
                human(e),
                human(lo),
                human(hi)
            )
        } else {
            let side = |x: f64| if x >= 1.0 { "higher" } else { "lower" };
            let pct = |x: f64| human((100.0 * (x - 1.0)).abs());
            let interval = if (lo >= 1.0) == (hi >= 1.0) {
                let (a, b) = (pct(lo), pct(hi));
                let (a, b) = if (100.0 * (lo - 1.0)).abs() <= (100.0 * (hi - 1.0)).abs() {
                    (a, b)
                } else {
                    (b, a)
                };
                format!("{a}% to {b}% {}", side(e))
            } else {
                format!("{}% lower to {}% higher", pct(lo), pct(hi))
            };
            format!("ends {}% {} than {by} = {base} (95%: {interval}", pct(e), side(e))
        };
        let p = format!(
            "P({by} = {value} &gt; {by} = {base}) = {:.2} [{:.2}, {:.2}]",
            v["p_improvement"].as_f64().unwrap(),
            v["p_low"].as_f64().unwrap(),
            v["p_high"].as_f64().unwrap()
        );
        let finding = format!("{by} = {value} {effect}; final score; {p}; {} seeds each)", v["seeds"]);
        assert!(html.contains(&finding), "the verdict says {finding}");
    }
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
            "sweep-1-effect-depth.csv",
            "sweep-1-effect-depth.svg",
            "sweep-1-effect-think.csv",
            "sweep-1-effect-think.svg",
            "sweep-1-final-depth.csv",
            "sweep-1-final-depth.svg",
            "sweep-1-final-think.csv",
            "sweep-1-final-think.svg",
            "sweep-1-main.csv",
            "sweep-1-main.svg"
        ]
    );
    for f in files.iter().filter(|f| *f != rgoal::base::OWNED_MARKER) {
        assert!(text.contains(&format!("](<notes-figures/{f}>)")), "{f} linked");
        if f.ends_with(".csv") {
            continue;
        }
        // Each is an SVG document of its own (with its namespace), as a viewer needs.
        let svg = std::fs::read_to_string(figures.join(f)).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
        assert!(svg.contains("xmlns=\"http://www.w3.org/2000/svg\""));
    }
    // The same tables as the page: the verdict, grid, metrics, four comparisons, coverage, best scores,
    // history.
    assert_eq!(text.matches("\n|---|").count(), 10, "{text}");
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

/// The report's content is the user's: `--metric`, `--by`, `--within` and `--contrast`, or the config's
/// `[report]` table, choose what the verdict and the tables compare.
#[test]
fn the_report_compares_what_its_flags_or_the_configs_report_table_ask() {
    let (dir, sweep) = crate::common::small_sweep();
    let s = sweep.to_str().unwrap();
    let out = dir.path().join("chosen.html");
    let run = crate::common::rgoal()
        .args([
            "report",
            s,
            "--by",
            "depth",
            "--metric",
            "auc",
            "--within",
            "think",
            "--contrast",
            "think",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    // A key that is a stratum cannot be contrasted: said in the page, the rest made.
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let html = std::fs::read_to_string(&out).unwrap();
    for part in [
        "<h4>auc by depth, think = 0</h4>",
        "<h4>auc by depth, think = 2</h4>",
        "think = 0: depth = 2 ",
        "Not contrasted: ",
    ] {
        assert!(html.contains(part), "{part}");
    }
    assert!(
        !html.contains("<h4>final by") && !html.contains("by think</h4>"),
        "only what was asked"
    );
    let run = crate::common::rgoal()
        .args(["report", s, "--by", "depth", "--metric", "final", "--contrast", "think"])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success());
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.contains("<h4>final: the effect of depth, contrasted</h4>") && html.contains("ratio of ratios"));

    // The same choice in the config, checked when the config is read.
    let config = crate::common::small_config(dir.path());
    let text = std::fs::read_to_string(&config).unwrap();
    let with = |table: &str| {
        let c = dir.path().join("with-report.toml");
        std::fs::write(&c, format!("{text}\n[report]\n{table}\n")).unwrap();
        c
    };
    let refused = |table: &str, says: &str| {
        let out = dir.path().join("refused");
        let run = crate::common::rgoal()
            .args(["sweep", "--quiet", "--config"])
            .arg(with(table))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{table}: {err}");
        assert!(err.contains(says), "{table}: {err}");
        assert!(!out.exists(), "nothing run");
    };
    refused("by = [\"dpeth\"]", "report.by");
    refused("within = [\"thnik\"]", "report.within");
    refused("colour = \"red\"", "report");
    let chosen = dir.path().join("chosen");
    crate::common::sweep(
        &with("by = [\"think\"]\nmetrics = [\"mean:0-10k\"]"),
        &chosen,
        &["--quiet"],
    );
    let html = report(&[&chosen], &dir.path().join("config.html"));
    assert!(html.contains("<h4>mean:0-10000 by think</h4>") && !html.contains("by depth</h4>"));
    let bad = dir.path().join("bad-metric");
    crate::common::sweep(&with("metrics = [\"fnial\"]"), &bad, &["--quiet"]);
    let run = crate::common::rgoal().arg("report").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.code() == Some(2) && err.contains("report.metrics") && err.contains("fnial"),
        "{err}"
    );
}
