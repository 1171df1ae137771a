//! A [`Document`] as one self-contained HTML page: figures inline as SVG, the style inline, every text
//! escaped. A pure function from the document to text: nothing here reads a file, and the page loads
//! nothing from anywhere.

use super::document::{Block, Document, Inline};

/// The page of `doc`: its title, a table of contents when it has several sections (each section's
/// figures and tables under it), and the sections, each ending with a way back to the top.
pub fn render(doc: &Document) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str("<meta name=\"color-scheme\" content=\"light dark\">\n");
    out.push_str(&format!(
        "<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n",
        escape(&doc.title)
    ));
    out.push_str(&format!("<h1 id=\"top\">{}</h1>\n", escape(&doc.title)));
    let ids = heading_ids(doc);
    blocks(&mut out, &doc.intro, &mut Anchors::new("intro", &[]));
    if doc.sections.len() > 1 {
        out.push_str("<nav><h2>Contents</h2>\n<ol>\n");
        for (s, ids) in doc.sections.iter().zip(&ids) {
            out.push_str(&format!("<li><a href=\"#{}\">{}</a>", escape(&s.id), escape(&s.title)));
            // Under each section, its verdict, its figures and its comparisons: what a reader jumps to.
            let headings: Vec<(&String, &String)> = s
                .blocks
                .iter()
                .enumerate()
                .filter_map(|(k, b)| level_3(b).map(|h| (k, h)))
                .zip(ids)
                .filter(|((k, h), _)| {
                    matches!(h.as_str(), "Verdict" | "Comparisons")
                        || matches!(s.blocks.get(k + 1), Some(Block::Figure { .. }))
                })
                .map(|((_, h), id)| (h, id))
                .collect();
            if !headings.is_empty() {
                let links: Vec<String> = headings
                    .iter()
                    .map(|(h, id)| format!("<a href=\"#{}\">{}</a>", escape(id), escape(h)))
                    .collect();
                out.push_str(&format!("<br><span class=\"sub\">{}</span>", links.join(" &middot; ")));
            }
            out.push_str("</li>\n");
        }
        out.push_str("</ol></nav>\n");
    }
    for (s, ids) in doc.sections.iter().zip(&ids) {
        out.push_str(&format!(
            "<section id=\"{}\">\n<h2>{}</h2>\n",
            escape(&s.id),
            escape(&s.title)
        ));
        blocks(&mut out, &s.blocks, &mut Anchors::new(&s.id, ids));
        out.push_str("<p class=\"top\"><a href=\"#top\">Back to the top</a></p>\n</section>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// A level-3 heading's text: the headings the contents list and anchor (a figure's, a table's).
fn level_3(b: &Block) -> Option<&String> {
    match b {
        Block::Heading(3, t) => Some(t),
        _ => None,
    }
}

/// The anchor of every level-3 heading of each section: the section's id and the heading's words
/// (`fig6-learning-curves`), numbered where two would be the same, unique in the page.
fn heading_ids(doc: &Document) -> Vec<Vec<String>> {
    let mut taken: std::collections::HashSet<String> = doc.sections.iter().map(|s| s.id.clone()).collect();
    taken.insert("top".into());
    doc.sections
        .iter()
        .map(|s| {
            s.blocks
                .iter()
                .filter_map(level_3)
                .map(|h| {
                    let slug: String = h
                        .chars()
                        .map(|c| {
                            if c.is_ascii_alphanumeric() {
                                c.to_ascii_lowercase()
                            } else {
                                '-'
                            }
                        })
                        .collect();
                    let slug = slug.split('-').filter(|w| !w.is_empty()).collect::<Vec<_>>().join("-");
                    let base = format!("{}-{slug}", s.id);
                    let mut id = base.clone();
                    let mut k = 2;
                    while !taken.insert(id.clone()) {
                        id = format!("{base}-{k}");
                        k += 1;
                    }
                    id
                })
                .collect()
        })
        .collect()
}

/// The anchors of a section's level-3 headings, taken in order as the blocks are written, and the
/// section's id (a figure's anchor is the section's id and the figure's name).
struct Anchors<'a> {
    section: &'a str,
    headings: std::slice::Iter<'a, String>,
}

impl<'a> Anchors<'a> {
    fn new(section: &'a str, ids: &'a [String]) -> Anchors<'a> {
        Anchors {
            section,
            headings: ids.iter(),
        }
    }
}

fn blocks(out: &mut String, list: &[Block], anchors: &mut Anchors) {
    for b in list {
        match b {
            Block::Heading(3, t) => match anchors.headings.next() {
                Some(id) => out.push_str(&format!("<h3 id=\"{}\">{}</h3>\n", escape(id), escape(t))),
                None => out.push_str(&format!("<h3>{}</h3>\n", escape(t))),
            },
            Block::Heading(level, t) => out.push_str(&format!("<h{level}>{}</h{level}>\n", escape(t))),
            Block::Paragraph(runs) => out.push_str(&format!("<p>{}</p>\n", inline(runs))),
            Block::Note(runs) => out.push_str(&format!("<p class=\"meta\">{}</p>\n", inline(runs))),
            Block::List(items) => {
                out.push_str("<ul>\n");
                for item in items {
                    out.push_str(&format!("<li>{}</li>\n", inline(item)));
                }
                out.push_str("</ul>\n");
            }
            Block::Table { headers, rows } => {
                out.push_str(&table(&headers.iter().map(String::as_str).collect::<Vec<_>>(), rows));
            }
            Block::Figure {
                name,
                svg,
                alt,
                desc,
                data,
            } => out.push_str(&figure(
                &format!("{}-fig-{name}", anchors.section),
                svg,
                alt,
                desc,
                data,
            )),
            Block::Details { summary, blocks: inner } => {
                out.push_str(&format!("<details>\n<summary>{}</summary>\n", escape(summary)));
                blocks(out, inner, &mut Anchors::new(anchors.section, &[]));
                out.push_str("</details>\n");
            }
            Block::Preformatted(t) => out.push_str(&format!("<pre>{}</pre>\n", escape(t))),
        }
    }
}

/// A figure anchored at `id`: the SVG inline, an image to assistive technology with its title and its
/// description in words, then a link that downloads its numbers (a `data:` URL: the page stays one file
/// that loads nothing).
fn figure(id: &str, svg: &str, alt: &str, desc: &str, data: &[u8]) -> String {
    // Inline SVG in HTML needs no namespace declaration; without it the page names no URL.
    let svg = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
    let id = escape(id);
    let svg = match svg.find("<svg").and_then(|at| svg[at..].find('>').map(|end| at + end)) {
        Some(end) => format!(
            "{} role=\"img\" aria-labelledby=\"{id}-title {id}-desc\"><title id=\"{id}-title\">{}</title><desc \
             id=\"{id}-desc\">{}</desc>{}",
            &svg[..end],
            escape(alt),
            escape(desc),
            &svg[end + 1..]
        ),
        None => svg,
    };
    let mut out = format!("<figure id=\"{id}\">\n{svg}\n");
    if !data.is_empty() {
        out.push_str(&format!(
            "<figcaption class=\"meta\"><a download=\"{id}.csv\" href=\"data:text/csv;charset=utf-8,{}\">The \
             figure's numbers (CSV)</a></figcaption>\n",
            percent_encoded(data)
        ));
    }
    out.push_str("</figure>\n");
    out
}

/// `bytes` percent-encoded for a URL: every byte but letters, digits and `-_.~,` as `%XX`.
fn percent_encoded(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len() * 2);
    for &b in bytes {
        if b.is_ascii_alphanumeric() || b"-_.~,".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

fn inline(runs: &[Inline]) -> String {
    runs.iter()
        .map(|r| match r {
            Inline::Text(t) => escape(t),
            Inline::Code(t) => format!("<code>{}</code>", escape(t)),
            Inline::Warning(t) => format!("<span class=\"bad\">{}</span>", escape(t)),
            Inline::Strong(t) => format!("<strong>{}</strong>", escape(t)),
        })
        .collect()
}

/// `text` with the characters HTML gives a meaning to replaced by their entities, so that text from a
/// config or a map name (`<script>`, `&`, quotes) is shown as written and never read as markup.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A table: a header row and the rows, every cell escaped; numeric columns (whose every cell parses as
/// a number or is empty) are right-aligned.
fn table(headers: &[&str], rows: &[Vec<String>]) -> String {
    let numeric: Vec<bool> = (0..headers.len())
        .map(|k| {
            rows.iter().all(|r| {
                r.get(k).is_none_or(|c| {
                    c.is_empty()
                        || c.replace(['[', ']', ','], "")
                            .split_whitespace()
                            .all(|w| w.parse::<f64>().is_ok())
                })
            })
        })
        .collect();
    let cell = |tag: &str, k: usize, text: &str| {
        let class = if numeric.get(k).copied().unwrap_or(false) {
            " class=\"n\""
        } else {
            ""
        };
        format!("<{tag}{class}>{}</{tag}>", escape(text))
    };
    let mut out = String::from("<div class=\"scroll\"><table>\n<thead><tr>");
    for (k, h) in headers.iter().enumerate() {
        out.push_str(&cell("th", k, h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        out.push_str("<tr>");
        for (k, c) in r.iter().enumerate() {
            out.push_str(&cell("td", k, c));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table></div>\n");
    out
}

/// The page's style: readable on a phone's width (tables scroll, figures scale), dark where the reader's
/// system is (the figures keep their white ground, on which their colours were chosen), and printed (no
/// background, a figure kept whole on its page).
const CSS: &str = "body { font-family: 'DejaVu Sans', Verdana, sans-serif; max-width: 72rem; margin: 0 auto; \
padding: 1rem; color: #222; background: #fff; line-height: 1.45; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.3rem; border-bottom: 1px solid #ccc; } h3 { font-size: 1.05rem; }
a { color: #0b5394; } .scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.n, th.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
pre { background: #f7f7f7; padding: 0.6rem; overflow-x: auto; font-size: 0.85rem; }
figure { margin: 1rem 0; } figure svg { max-width: 100%; height: auto; background: #fff; }
details { margin: 0.5rem 0; } summary { cursor: pointer; color: #444; }
.meta { color: #555; font-size: 0.9rem; } .bad { color: #a00; } .top { font-size: 0.85rem; text-align: right; }
.sub { font-size: 0.85rem; }
@media (max-width: 40rem) { body { padding: 0.5rem; } figure { overflow-x: auto; }
figure svg { max-width: none; width: 50rem; } }
@media (prefers-color-scheme: dark) { body { color: #ddd; background: #161616; } a { color: #8ab4f8; }
th { background: #2a2a2a; } th, td { border-color: #444; } pre { background: #202020; }
.meta, summary { color: #aaa; } .bad { color: #ff8a80; } h2 { border-color: #444; } }
@media print { body { max-width: none; } pre, th { background: none; } figure { break-inside: avoid; }
details > *:not(summary) { display: block; } }
";

#[cfg(test)]
mod tests {
    use super::super::document::{Section, code, paragraph, text};
    use super::*;

    fn doc(sections: Vec<Section>) -> Document {
        Document {
            title: "A <title>".into(),
            intro: vec![paragraph("x & y")],
            sections,
        }
    }

    #[test]
    fn text_from_configs_is_escaped_everywhere() {
        assert_eq!(
            escape("<script>alert('x')</script> & \"y\""),
            "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;y&quot;"
        );
        let t = table(&["map", "final"], &[vec!["<b>m</b>".into(), "0.5".into()]]);
        assert!(t.contains("&lt;b&gt;m&lt;/b&gt;") && !t.contains("<b>"), "{t}");
        assert!(
            t.contains("<td class=\"n\">0.5</td>"),
            "a numeric column is right-aligned: {t}"
        );
        let p = render(&doc(vec![Section {
            id: "a\"b".into(),
            title: "S<1>".into(),
            blocks: vec![
                Block::Paragraph(vec![text("<i>"), code("<b>")]),
                Block::Preformatted("title = \"</pre>\"".into()),
                Block::Figure {
                    name: "f".into(),
                    svg: "<svg xmlns=\"http://www.w3.org/2000/svg\"><text>t</text></svg>".into(),
                    alt: "\"quoted\"".into(),
                    desc: "a <line>".into(),
                    data: b"x,y\n1,\"a b\"\n".to_vec(),
                },
            ],
            headline: None,
        }]));
        for part in [
            "<title>A &lt;title&gt;</title>",
            "id=\"a&quot;b\"",
            "S&lt;1&gt;",
            "<p>&lt;i&gt;<code>&lt;b&gt;</code></p>",
            "<pre>title = &quot;&lt;/pre&gt;&quot;</pre>",
            "<figure id=\"a&quot;b-fig-f\">\n<svg role=\"img\" aria-labelledby=\"a&quot;b-fig-f-title a&quot;b-fig-f-desc\"><title \
             id=\"a&quot;b-fig-f-title\">&quot;quoted&quot;</title><desc id=\"a&quot;b-fig-f-desc\">a &lt;line&gt;</desc><text>t</text></svg>",
            "href=\"data:text/csv;charset=utf-8,x,y%0A1,%22a%20b%22%0A\"",
            "<p>x &amp; y</p>",
        ] {
            assert!(p.contains(part), "{part} in {p}");
        }
    }

    #[test]
    fn the_page_loads_nothing() {
        let section = |id: &str| Section {
            id: id.into(),
            title: id.to_uppercase(),
            blocks: Vec::new(),
            headline: None,
        };
        let p = render(&doc(vec![section("a"), section("b")]));
        for outside in ["http:", "https:", "src=", "<link", "<script", "@import", "url("] {
            assert!(!p.contains(outside), "{outside}");
        }
        assert!(p.contains("<nav>") && p.contains("href=\"#b\""));
    }
}
