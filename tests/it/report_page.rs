//! The committed page of `reproduce --all` (`results/report.html`), read as a colleague would: a
//! verdict on top, no legend template left unfilled, no figure without data, every figure an image with
//! a title, a description and its numbers, and Fig. 6 compared over equal main-phase spans. The page is
//! the oracle's (`results/` is regenerated whenever the page changes), so these tests read what a user
//! is sent.

fn page() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/report.html");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The page's text without its style sheet and its configs (a config's `legend = "S = {depth}"` is a
/// template, shown as written).
fn text() -> String {
    let mut s = page();
    for (open, close) in [("<style>", "</style>"), ("<pre>", "</pre>")] {
        while let Some(a) = s.find(open) {
            let b = s[a..].find(close).map_or(s.len(), |b| a + b + close.len());
            s.replace_range(a..b, "");
        }
    }
    s
}

/// One section of the page, by its anchor.
fn section(id: &str) -> String {
    let page = page();
    let start = page
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("no section {id}"));
    let end = page[start..].find("</section>").map_or(page.len(), |e| start + e);
    page[start..end].to_string()
}

/// A legend's `{depth}` and `{pretrain}` were printed as written, and two figures were drawn with no
/// data ("0 seeds per value and point", a legend of series that could not exist).
#[test]
fn no_page_of_reproduce_all_has_an_unfilled_placeholder_or_a_figure_without_data() {
    let text = text();
    let bytes = text.as_bytes();
    for (k, _) in text.match_indices('{') {
        let key: String = text[k + 1..]
            .chars()
            .take_while(|c| c.is_ascii_lowercase() || *c == '_')
            .collect();
        let closes = bytes.get(k + 1 + key.len()) == Some(&b'}');
        assert!(
            key.is_empty() || !closes,
            "an unfilled placeholder {{{key}}} at: {}",
            &text[k.saturating_sub(120)..k + 20]
        );
    }
    for empty in [" 0 seeds per value", "Not drawn", "Too many series"] {
        assert!(!text.contains(empty), "the page says {empty:?}");
    }
    // A sweep of map files beside generated maps once had its generated maps compared with the files'
    // empty generator settings: "map_width = 16 scores 3.91 times the score of map_width = (95%: ...)".
    for against_nothing in [" = (95%", " = )"] {
        assert!(
            !text.contains(against_nothing),
            "a finding against an empty value: {against_nothing:?}"
        );
    }
    // Every figure rgoal plot draws has its numbers: a CSV with a header and at least one row. Only a
    // picture (the maze, a route) has none.
    let figures: Vec<&str> = text
        .split("<figure id=")
        .skip(1)
        .map(|f| &f[..f.find("</figure>").unwrap()])
        .collect();
    assert!(figures.len() >= 40, "{} figures", figures.len());
    let mut pictures = 0;
    for f in &figures {
        let Some(csv) = f
            .split("href=\"data:text/csv;charset=utf-8,")
            .nth(1)
            .map(|s| &s[..s.find('"').unwrap()])
        else {
            assert!(f.contains("<image "), "a figure without its numbers: {}", &f[..200]);
            pictures += 1;
            continue;
        };
        assert!(
            csv.matches("%0A").count() >= 2,
            "a figure's CSV has a row: {}",
            &csv[..csv.len().min(200)]
        );
    }
    assert_eq!(pictures, 4, "the maze, the route and the variants' two panels");
}

#[test]
fn every_figure_is_an_image_with_a_title_and_a_description() {
    let text = text();
    let figures = text.matches("<figure id=").count();
    assert_eq!(text.matches("<svg width").count(), figures);
    assert!(
        text.contains("<h3 id=\"pictures-the-maze-of-the-paper-s-fig-4\">"),
        "the maze is on the page"
    );
    assert_eq!(text.matches(" role=\"img\" aria-labelledby=").count(), figures);
    assert_eq!(text.matches("<title id=").count(), figures);
    // Each point a marker marks names its series, x, value, interval and runs on hover (an SVG title).
    let markers: Vec<&str> = text.split("<circle ").skip(1).collect();
    assert!(markers.len() > 100, "{} markers", markers.len());
    for m in markers {
        let title = m.split_once("><title>").map(|(_, t)| &t[..t.find("</title>").unwrap()]);
        assert!(
            title.is_some_and(|t| t.contains(" = ") && t.contains(" [") && t.ends_with(" runs")),
            "a marker without its numbers: {}",
            &m[..m.len().min(200)]
        );
    }
    for desc in text.split("<desc id=").skip(1) {
        let words = &desc[desc.find('>').unwrap() + 1..desc.find("</desc>").unwrap()];
        // No chart of more lines than a legend names legibly: 32 lines in one chart ran its legend past
        // the figure's foot; the report spreads them over panels.
        for part in words.split(" line(s)").filter(|p| !p.is_empty()) {
            if let Some(n) = part.rsplit(' ').next().and_then(|n| n.parse::<usize>().ok()) {
                assert!(n <= 12, "a chart of {n} lines: {words}");
            }
        }
        assert!(
            words.len() > 40
                && [" against ", "a heat map of", "maze", "route"]
                    .iter()
                    .any(|w| words.contains(w)),
            "a description in words: {words}"
        );
    }
}

/// Fig. 6's table ranked pre-training settings by `final` over main phases of 1M to 3M steps (P = 2000
/// "better" with P(better) = 1.000) while `compare` warned that the spans differ.
#[test]
fn fig6_compares_pre_training_over_equal_main_phase_spans() {
    let fig6 = section("fig6");
    assert!(fig6.contains("Fair comparison:"), "the verdict says why");
    assert!(fig6.contains("<h4>mean:900000-1000000 by pretrain</h4>"));
    assert!(fig6.contains("<h4>steps_to_half_main by pretrain</h4>"));
    assert!(
        !fig6.contains("<h4>final by pretrain</h4>"),
        "final is over unequal spans"
    );
    assert!(!fig6.contains("<h4>auc by pretrain</h4>"));
    // A section whose main phases are one length keeps the final score.
    let fig5 = section("fig5");
    assert!(fig5.contains("<h4>final by depth</h4>") && !fig5.contains("Fair comparison:"));
}

#[test]
fn the_page_opens_with_a_verdict_per_section() {
    let page = page();
    let glance = page.find("At a glance</h3>").expect("a summary on top");
    assert!(glance < page.find("<nav>").unwrap(), "before the contents");
    // Every sweep's section, that is every section but the pictures'.
    let sections = page.matches("<section id=").count() - 1;
    let verdicts = page.matches(">Verdict</h3>").count();
    assert_eq!(verdicts, sections, "a verdict in every sweep's section");
    // Each hand-written reading is marked as the authors'.
    assert_eq!(
        page.matches(">The authors&#39; reading</h3>").count(),
        page.matches("Written by hand about the full run").count()
    );
    assert!(page.contains("<details>\n<summary>What the numbers are: a glossary"));
}
