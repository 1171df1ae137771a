//! The HTML of a report: escaping, tables and the page around the sections, with its CSS inline. Pure
//! functions from text to text; nothing here reads a file or loads anything from the network.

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
pub fn table(headers: &[&str], rows: &[Vec<String>]) -> String {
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

/// The whole page: a title, a table of contents when there are several sections, and the sections
/// (each an `(id, title, html)`), with the style inline.
pub fn page(title: &str, provenance: &str, sections: &[(String, String, String)]) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!(
        "<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n",
        escape(title)
    ));
    out.push_str(&format!("<h1>{}</h1>\n{provenance}\n", escape(title)));
    if sections.len() > 1 {
        out.push_str("<nav><h2>Contents</h2>\n<ol>\n");
        for (id, t, _) in sections {
            out.push_str(&format!("<li><a href=\"#{}\">{}</a></li>\n", escape(id), escape(t)));
        }
        out.push_str("</ol></nav>\n");
    }
    for (id, t, html) in sections {
        out.push_str(&format!(
            "<section id=\"{}\">\n<h2>{}</h2>\n{html}</section>\n",
            escape(id),
            escape(t)
        ));
    }
    out.push_str("</body>\n</html>\n");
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
th { background: #f2f2f2; } td.n, th.n { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f7f7f7; padding: 0.6rem; overflow-x: auto; font-size: 0.85rem; }
figure { margin: 1rem 0; } figure svg { max-width: 100%; height: auto; }
.meta { color: #555; font-size: 0.9rem; } .bad { color: #a00; }
@media print { body { max-width: none; } pre, th { background: none; } section { break-inside: avoid-page; } }
";

#[cfg(test)]
mod tests {
    use super::*;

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
        let p = page("A <title>", "", &[("a\"b".into(), "S<1>".into(), "<p>x</p>".into())]);
        assert!(
            p.contains("<title>A &lt;title&gt;</title>") && p.contains("id=\"a&quot;b\"") && p.contains("S&lt;1&gt;")
        );
    }

    #[test]
    fn the_page_loads_nothing() {
        let p = page(
            "t",
            "",
            &[
                ("a".into(), "A".into(), String::new()),
                ("b".into(), "B".into(), String::new()),
            ],
        );
        for outside in ["http:", "https:", "src=", "<link", "<script", "@import", "url("] {
            assert!(!p.contains(outside), "{outside}");
        }
        assert!(p.contains("<nav>") && p.contains("href=\"#b\""));
    }
}
