//! A [`Document`] as one self-contained HTML page: figures inline as SVG, the style inline, every text
//! escaped. A pure function from the document to text: nothing here reads a file, and the page loads
//! nothing from anywhere.

use super::document::{Block, Document, Inline};

/// The page of `doc`: its title, a table of contents when it has several sections, and the sections.
pub fn render(doc: &Document) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!(
        "<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n",
        escape(&doc.title)
    ));
    out.push_str(&format!("<h1>{}</h1>\n", escape(&doc.title)));
    blocks(&mut out, &doc.intro);
    if doc.sections.len() > 1 {
        out.push_str("<nav><h2>Contents</h2>\n<ol>\n");
        for s in &doc.sections {
            out.push_str(&format!(
                "<li><a href=\"#{}\">{}</a></li>\n",
                escape(&s.id),
                escape(&s.title)
            ));
        }
        out.push_str("</ol></nav>\n");
    }
    for s in &doc.sections {
        out.push_str(&format!(
            "<section id=\"{}\">\n<h2>{}</h2>\n",
            escape(&s.id),
            escape(&s.title)
        ));
        blocks(&mut out, &s.blocks);
        out.push_str("</section>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

fn blocks(out: &mut String, blocks: &[Block]) {
    for b in blocks {
        match b {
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
            Block::Figure { svg, alt, .. } => {
                // Inline SVG in HTML needs no namespace declaration; without it the page names no URL.
                let svg = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
                out.push_str(&format!("<figure aria-label=\"{}\">\n{svg}\n</figure>\n", escape(alt)));
            }
            Block::Preformatted(t) => out.push_str(&format!("<pre>{}</pre>\n", escape(t))),
        }
    }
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

/// The page's style: readable on a phone's width (tables scroll, figures scale) and printed (no
/// background, sections kept whole where they fit).
const CSS: &str = "body { font-family: 'DejaVu Sans', Verdana, sans-serif; max-width: 72rem; margin: 0 auto; \
padding: 1rem; color: #222; line-height: 1.45; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.3rem; border-bottom: 1px solid #ccc; } h3 { font-size: 1.05rem; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.n, th.n { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
pre { background: #f7f7f7; padding: 0.6rem; overflow-x: auto; font-size: 0.85rem; }
figure { margin: 1rem 0; } figure svg { max-width: 100%; height: auto; }
.meta { color: #555; font-size: 0.9rem; } .bad { color: #a00; }
@media print { body { max-width: none; } pre, th { background: none; } section { break-inside: avoid-page; } }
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
                },
            ],
        }]));
        for part in [
            "<title>A &lt;title&gt;</title>",
            "id=\"a&quot;b\"",
            "S&lt;1&gt;",
            "<p>&lt;i&gt;<code>&lt;b&gt;</code></p>",
            "<pre>title = &quot;&lt;/pre&gt;&quot;</pre>",
            "<figure aria-label=\"&quot;quoted&quot;\">\n<svg><text>t</text></svg>",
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
        };
        let p = render(&doc(vec![section("a"), section("b")]));
        for outside in ["http:", "https:", "src=", "<link", "<script", "@import", "url("] {
            assert!(!p.contains(outside), "{outside}");
        }
        assert!(p.contains("<nav>") && p.contains("href=\"#b\""));
    }
}
