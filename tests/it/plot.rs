//! Rendering: PNGs of the stated size with real content, drawn with the embedded font only.

use std::collections::HashSet;
use std::path::Path;

use rgoal::plot::{CurveFigure, PALETTE, Series, render_curves, render_maze};
use rgoal::world::Env;
use rgoal::world::Maze;

fn decode(png: &[u8]) -> image::RgbImage {
    image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8()
}

fn colours(img: &image::RgbImage) -> HashSet<[u8; 3]> {
    img.pixels().map(|p| p.0).collect()
}

fn has(img: &image::RgbImage, c: rgoal::plot::Colour) -> bool {
    img.pixels().any(|p| p.0 == [c.0, c.1, c.2])
}

fn figure() -> CurveFigure {
    let series = (0..3)
        .map(|k| Series {
            colour: None,
            style: None,
            label: format!("S = {k}"),
            points: (1..=50)
                .map(|i| {
                    let x = i as f64 * 10_000.0;
                    let m = 0.001 * i as f64 * (k + 1) as f64 / 3.0;
                    (x, m, m * 0.9, m * 1.1)
                })
                .collect(),
        })
        .collect();
    let mut fig = CurveFigure::new("A test figure (3 seeds)", series);
    fig.references.push((0.06, "best possible".into()));
    fig
}

#[test]
fn curves_render_at_the_stated_size_with_every_series_colour() {
    let dir = tempfile::tempdir().unwrap();
    let png = render_curves(&figure()).unwrap();
    let path = dir.path().join("curves.png");
    std::fs::write(&path, &png).unwrap();
    let img = decode(&std::fs::read(&path).unwrap());
    assert_eq!(img.dimensions(), (1600, 1000));
    // Antialiased text and translucent bands give many colours; a blank or text-less image has few.
    assert!(colours(&img).len() > 200, "{} colours", colours(&img).len());
    for c in &PALETTE[..3] {
        assert!(has(&img, *c), "the curve colour {c:?} is missing");
    }
}

#[test]
fn text_is_drawn() {
    // The same figure with and without a title differs in the title band: the font renders glyphs.
    let with = decode(&render_curves(&figure()).unwrap());
    let mut untitled = figure();
    untitled.title = String::new();
    let without = decode(&render_curves(&untitled).unwrap());
    let dark = |img: &image::RgbImage| {
        (0..1600)
            .flat_map(|x| (0..60).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0[0] < 100)
            .count()
    };
    assert!(dark(&with) > 500, "title pixels: {}", dark(&with));
    assert_eq!(dark(&without), 0);
}

#[test]
fn the_maze_and_a_route_render() {
    let env = Env::new(Maze::load(Path::new("maps/paper-fig4.txt")).unwrap());
    let img = decode(&render_maze(env.maze(), "maze", None).unwrap());
    let (w, h) = img.dimensions();
    assert!(w > 1000 && h > 800, "{w} x {h}");
    // Walls, floor and landmark colours are all there.
    for c in [[60, 60, 70], [250, 250, 247], [255, 236, 179]] {
        assert!(img.pixels().any(|p| p.0 == c), "{c:?}");
    }

    let config = rgoal::run::RunConfig {
        steps: 200_000,
        depth: 4,
        ..Default::default()
    };
    let q = rgoal::probes::route::train(&env, &config, rgoal::run::RunSeed { base: 1, index: 0 }).unwrap();
    let trace = rgoal::probes::route::greedy_route(
        &env,
        q,
        4,
        true,
        rgoal::world::Landmark(0),
        rgoal::world::Landmark(19),
        2_000,
    );
    assert_eq!(
        trace.stretches[0].cells[0],
        env.landmark_cell(rgoal::world::Landmark(0))
    );
    let moved: usize = trace.stretches.iter().map(|s| s.cells.len() - 1).sum();
    assert_eq!(moved as u64, trace.steps);
    let with_route = decode(&render_maze(env.maze(), "route", Some(&trace)).unwrap());
    assert!(with_route.width() > w, "a route picture has a legend beside the maze");
    assert!(
        with_route.pixels().any(|p| p.0 == [0, 0, 0]),
        "the top-level stretch is black"
    );
}

/// `rgoal plot` writes SVG for `.svg` (a document that parses, with the figure's text as text), refuses
/// any extension it does not write (it once wrote a PNG under any name), and labels a short run's steps
/// in thousands (its ticks once read 0.0, 0.0, 0.0, 0.1).
#[test]
fn plot_writes_svg_refuses_other_extensions_and_labels_short_runs_readably() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("short.toml");
    let map = format!("{}/maps/four-rooms.txt", env!("CARGO_MANIFEST_DIR"));
    std::fs::write(
        &config,
        format!("map = {map:?}\nsteps = 100_000\nbin = 5_000\nseeds = 2\ndepth = [0, 4]\n"),
    )
    .unwrap();
    let out = dir.path().join("sweep");
    crate::common::sweep(&config, &out, &["--quiet"]);
    let svg_path = dir.path().join("fig.svg");
    let run = crate::common::rgoal()
        .args(["plot", out.to_str().unwrap(), "--out", svg_path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("the SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    assert!(texts.iter().any(|t| t.contains("RGoal learning curves")), "{texts:?}");
    assert!(texts.contains(&"real steps (thousands)"), "{texts:?}");
    assert!(
        texts.contains(&"50") && texts.contains(&"100"),
        "ticks in thousands: {texts:?}"
    );
    for bad in ["fig.pdf", "fig.jpeg", "fig"] {
        let path = dir.path().join(bad);
        crate::common::refused(
            &["plot", out.to_str().unwrap(), "--out", path.to_str().unwrap()],
            "--out",
        );
        assert!(!path.exists(), "{bad} was written");
    }
}

/// The width and height a PNG's header states.
fn png_size(png: &[u8]) -> (u32, u32) {
    assert!(png.starts_with(b"\x89PNG"));
    let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn plot_facets_and_filters_a_sweep() {
    let (dir, out) = crate::common::small_sweep();
    let o = out.to_str().unwrap();
    let png = |args: &[&str]| plot_to(&out, args, &dir.path().join("fig.png"));
    // small_config: depth in {0, 2, 100} x think in {0, 2}. A panel per depth: three in a row, and one
    // legend for the grid under them (the two values of think).
    let faceted = png(&["--facet", "depth"]);
    assert_eq!(png_size(&faceted), (1800, 700 + 34 + 50));
    let filtered = png(&["--filter", "think=2"]);
    assert_eq!(png_size(&filtered), (1600, 1000));
    assert_ne!(filtered, png(&[]), "the filter drew every row");
    assert_ne!(png(&["--filter", "think=2", "--filter", "depth=100"]), filtered);
    let refused = crate::common::refused;
    refused(
        &["plot", o, "--filter", "think=3"],
        "--filter: no row has think = 3; its values are 0, 2",
    );
    refused(
        &["plot", o, "--filter", "thinking=3"],
        "--filter: unknown key \"thinking\"",
    );
    refused(&["plot", o, "--facet", "dpeth"], "--facet: unknown key \"dpeth\"");
    refused(&["plot", o, "--filter", "think"], "--filter");
}

#[test]
fn plot_draws_the_final_score_against_a_parameter_and_refuses_what_it_cannot_draw() {
    let (dir, out) = crate::common::small_sweep();
    let o = out.to_str().unwrap();
    let (texts, circles) = plot_svg(
        &out,
        &["--kind", "final", "--x", "depth"],
        &dir.path().join("final.svg"),
    );
    let texts: Vec<&str> = texts.iter().map(String::as_str).collect();
    // A line per value of the other axis (think), depth along x, one marker per (line, depth).
    assert!(
        texts.contains(&"The final score against depth") && texts.iter().any(|t| t.starts_with("3 runs per point")),
        "{texts:?}"
    );
    assert!(texts.contains(&"think=0") && texts.contains(&"think=2"), "{texts:?}");
    assert!(texts.contains(&"depth"), "{texts:?}");
    assert_eq!(circles, 2 * 3);
    let refused = crate::common::refused;
    refused(
        &["plot", o, "--kind", "final"],
        "--x: kind final, heatmap and effect need the parameter",
    );
    refused(&["plot", o, "--kind", "final", "--x", "map"], "--x: column map holds");
    refused(
        &["plot", o, "--kind", "final", "--x", "depth", "--facet", "depth"],
        "--facet: is the key of x",
    );
    refused(&["plot", o, "--kind", "histogram"], "--kind");
    // Faceted by think: a panel per value, each with its one line of 3 depths, titled by its value.
    let (texts, circles) = plot_svg(
        &out,
        &["--kind", "final", "--x", "depth", "--facet", "think"],
        &dir.path().join("final-facets.svg"),
    );
    assert_eq!(circles, 2 * 3);
    assert!(
        texts.iter().any(|t| t == "think = 0") && texts.iter().any(|t| t == "think = 2"),
        "{texts:?}"
    );
}

#[test]
fn plot_draws_a_heatmap_of_the_final_score_over_two_parameters() {
    let (dir, out) = crate::common::small_sweep();
    let o = out.to_str().unwrap();
    let config = dir.path().join("sweep.toml");
    let heatmap = ["--kind", "heatmap", "--x", "depth", "--y", "think"];
    let (texts, _) = plot_svg(&out, &heatmap, &dir.path().join("heat.svg"));
    let texts: Vec<&str> = texts.iter().map(String::as_str).collect();
    // 3 depths x 2 thinks: six annotated cells (the values with four decimals), the colour bar's three
    // labels (its ends and middle) and the metric with its direction, and the axes' values.
    let cells = texts.iter().filter(|t| t.starts_with("0.") && t.len() == 6).count();
    assert_eq!(cells, 6 + 3, "{texts:?}");
    assert!(texts.contains(&"final (higher is better)"), "{texts:?}");
    for label in ["0", "2", "100", "depth", "think"] {
        assert!(texts.contains(&label), "{label}: {texts:?}");
    }
    let refused = crate::common::refused;
    refused(&["plot", o, "--kind", "heatmap", "--x", "depth"], "--y");
    // With a third axis left free, a cell would average its values: refused, naming it.
    let big = dir.path().join("big.toml");
    std::fs::write(&big, std::fs::read_to_string(&config).unwrap() + "alpha = [0.1, 0.2]\n").unwrap();
    let big_out = dir.path().join("big");
    crate::common::sweep(&big, &big_out, &["--quiet"]);
    let b = big_out.to_str().unwrap();
    refused(
        &["plot", b, "--kind", "heatmap", "--x", "depth", "--y", "think"],
        "the axis alpha has 2 values",
    );
    let png = dir.path().join("ok.png");
    crate::common::rgoal()
        .args([
            "plot",
            b,
            "--kind",
            "heatmap",
            "--x",
            "depth",
            "--y",
            "think",
            "--filter",
            "alpha=0.2",
            "--out",
        ])
        .arg(&png)
        .assert()
        .success();
}

/// `rgoal plot SWEEP ARGS --out FILE`, which must succeed: the file's bytes.
fn plot_to(sweep: &std::path::Path, args: &[&str], file: &std::path::Path) -> Vec<u8> {
    let run = crate::common::rgoal()
        .arg("plot")
        .arg(sweep)
        .args(args)
        .arg("--out")
        .arg(file)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read(file).unwrap()
}

/// `rgoal plot SWEEP ARGS --out FILE.svg`: the SVG's text elements (trimmed) and its number of circles.
fn plot_svg(sweep: &std::path::Path, args: &[&str], file: &std::path::Path) -> (Vec<String>, usize) {
    let text = String::from_utf8(plot_to(sweep, args, file)).expect("an SVG is UTF-8 text");
    let doc = roxmltree::Document::parse(&text).expect("the SVG parses as XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_string())
        .collect();
    (texts, doc.descendants().filter(|n| n.has_tag_name("circle")).count())
}

#[test]
fn a_heatmap_facets_into_panels_and_any_metric_can_be_drawn() {
    let (dir, out) = crate::common::small_sweep();
    // A panel per value of think, each a grid over depth and think (one row: its own think value).
    let args = ["--kind", "heatmap", "--x", "depth", "--y", "think", "--facet", "think"];
    let (texts, _) = plot_svg(&out, &args, &dir.path().join("facet.svg"));
    assert!(
        texts.iter().any(|t| t == "think = 0") && texts.iter().any(|t| t == "think = 2"),
        "{texts:?}"
    );
    // The metric of --kind final: its name in the title and the axis.
    let args = ["--kind", "final", "--x", "depth", "--metric", "auc"];
    let (texts, _) = plot_svg(&out, &args, &dir.path().join("auc.svg"));
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("The area under the curve against depth")),
        "{texts:?}"
    );
    assert!(texts.iter().any(|t| t.starts_with("area under the curve")), "{texts:?}");
    // steps_to_half: runs this short never reach half the best score; the figure says how many were
    // counted at their length.
    let args = ["--kind", "final", "--x", "depth", "--metric", "steps_to_half"];
    let (texts, _) = plot_svg(&out, &args, &dir.path().join("half.svg"));
    assert!(
        texts.iter().any(|t| t.contains("never reached half the best score")),
        "{texts:?}"
    );
}

/// With `near_distance` as an axis, the pre-training best-possible line was the first grid point's,
/// drawn for every series: each near distance drawn now has its own line, and a filtered one its own.
#[test]
fn each_near_distance_drawn_has_its_own_pretraining_best_line() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("near.toml");
    let text = format!(
        "map = {:?}\nsteps = 4000\nbin = 1000\npretrain = 2\nseeds = 2\nnear_distance = [4, 8]\n",
        crate::common::map("paper-fig4.txt")
    );
    std::fs::write(&config, text).unwrap();
    let out = dir.path().join("near");
    crate::common::sweep(&config, &out, &["--quiet"]);
    let best_lines = |texts: &[String]| -> Vec<String> {
        texts
            .iter()
            .filter(|t| t.starts_with("best possible in pre-training"))
            .cloned()
            .collect()
    };
    let (texts, _) = plot_svg(&out, &[], &dir.path().join("both.svg"));
    let lines = best_lines(&texts);
    assert_eq!(lines.len(), 2, "{texts:?}");
    assert!(
        lines[0].contains("near_distance = 4: ") && lines[1].contains("near_distance = 8: "),
        "{lines:?}"
    );
    let value = |line: &str| line.rsplit(' ').next().unwrap().to_string();
    assert_ne!(
        value(&lines[0]),
        value(&lines[1]),
        "two near distances, two best scores"
    );
    for (near, line) in [("4", &lines[0]), ("8", &lines[1])] {
        let (texts, _) = plot_svg(
            &out,
            &["--filter", &format!("near_distance={near}")],
            &dir.path().join("one.svg"),
        );
        let one = best_lines(&texts);
        assert_eq!(one.len(), 1, "{texts:?}");
        assert!(
            one[0].contains(&value(line)),
            "near_distance = {near}: {one:?} against {line}"
        );
    }
}

/// `plot` had no `--title` or `--legend`: a new title or labels meant editing the sweep's config and
/// summarising it again. The flags replace the `[plot]` table's, checked as a config's.
#[test]
fn plot_title_and_legend_flags_replace_the_plot_table() {
    let (dir, out) = crate::common::small_sweep();
    let args = ["--title", "Does depth pay", "--legend", "S = {depth}, T = {think}"];
    let (texts, _) = plot_svg(&out, &args, &dir.path().join("t.svg"));
    assert!(texts.iter().any(|t| t == "Does depth pay (3 seeds)"), "{texts:?}");
    assert!(texts.iter().any(|t| t == "S = 100, T = 2"), "{texts:?}");
    let d = out.to_str().unwrap();
    crate::common::refused(
        &["plot", d, "--legend", "S = {dpeth}"],
        "--legend: unknown placeholder {dpeth}",
    );
    crate::common::refused(&["plot", d, "--title", "a\u{7}b"], "--title: ");
}
