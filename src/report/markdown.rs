//! A [`Document`] as GitHub-flavoured Markdown, with its figures as SVG files beside it. A pure function
//! from the document to the text and the files' names and bytes; the caller writes them.

use super::document::{Block, Document, Inline};

/// A report in Markdown: the text, and each figure as (file name in the figures' directory, SVG bytes).
#[derive(Clone, Debug, PartialEq)]
pub struct Markdown {
    /// The Markdown document.
    pub text: String,
    /// Its figures: file name and bytes.
    pub figures: Vec<(String, Vec<u8>)>,
}

/// The Markdown of `doc`; its figures are linked as `figures_dir/<section>-<figure>.svg`, a path relative
/// to the Markdown file.
pub fn render(doc: &Document, figures_dir: &str) -> Markdown {
    let mut md = Markdown {
        text: format!("# {}\n\n", escape(&doc.title)),
        figures: Vec::new(),
    };
    blocks(&mut md, "intro", &doc.intro, figures_dir);
    if doc.sections.len() > 1 {
        let anchors = section_anchors(doc);
        md.text.push_str("## Contents\n\n");
        for (k, (s, a)) in doc.sections.iter().zip(&anchors).enumerate() {
            md.text.push_str(&format!("{}. [{}](#{a})\n", k + 1, escape(&s.title)));
        }
        md.text.push('\n');
    }
    for s in &doc.sections {
        md.text.push_str(&format!("## {}\n\n", escape(&s.title)));
        blocks(&mut md, &s.id, &s.blocks, figures_dir);
    }
    md
}

fn blocks(md: &mut Markdown, section: &str, list: &[Block], figures_dir: &str) {
    for b in list {
        let out = &mut md.text;
        match b {
            Block::Heading(level, t) => out.push_str(&format!("{} {}\n\n", "#".repeat(*level as usize), escape(t))),
            Block::Paragraph(runs) => out.push_str(&format!("{}\n\n", inline(runs))),
            Block::Note(runs) => out.push_str(&format!("<sub>{}</sub>\n\n", inline(runs))),
            Block::List(items) => {
                for item in items {
                    out.push_str(&format!("- {}\n", inline(item)));
                }
                out.push('\n');
            }
            Block::Table { headers, rows } => {
                out.push_str(&row(headers));
                out.push_str(&format!("|{}\n", "---|".repeat(headers.len())));
                for r in rows {
                    out.push_str(&row(r));
                }
                out.push('\n');
            }
            Block::Figure {
                name, svg, alt, data, ..
            } => {
                let stem = format!("{}-{}", file_safe(section), file_safe(name));
                let file = format!("{stem}.svg");
                // In angle brackets, a destination may hold spaces and parentheses; only `<`, `>` and a
                // line break would end it.
                out.push_str(&format!(
                    "![{}](<{}>)\n\n",
                    escape(&alt.replace(['[', ']'], "")),
                    link_destination(&format!("{figures_dir}/{file}"))
                ));
                md.figures.push((file, svg.clone().into_bytes()));
                if !data.is_empty() {
                    let csv = format!("{stem}.csv");
                    out.push_str(&format!(
                        "<sub>[The figure's numbers (CSV)](<{}>)</sub>\n\n",
                        link_destination(&format!("{figures_dir}/{csv}"))
                    ));
                    md.figures.push((csv, data.clone()));
                }
            }
            Block::Details { summary, blocks: inner } => {
                md.text
                    .push_str(&format!("<details>\n<summary>{}</summary>\n\n", escape(summary)));
                blocks(md, section, inner, figures_dir);
                md.text.push_str("</details>\n\n");
            }
            Block::Preformatted(t) => {
                let fence = "`".repeat(longest_run(t, '`').max(2) + 1);
                out.push_str(&format!("{fence}toml\n{}\n{fence}\n\n", t.trim_end()));
            }
        }
    }
}

fn row(cells: &[String]) -> String {
    let cells: Vec<String> = cells.iter().map(|c| escape(c).replace('|', "\\|")).collect();
    format!("| {} |\n", cells.join(" | "))
}

fn inline(runs: &[Inline]) -> String {
    runs.iter()
        .map(|r| match r {
            Inline::Text(t) => escape(t),
            Inline::Code(t) => {
                // A code span cannot hold a line break: a blank line would end the paragraph, and what
                // follows (`<img onerror=...>` in a directory's name) would be raw HTML.
                let t = &one_line(t);
                let fence = "`".repeat(longest_run(t, '`') + 1);
                let pad = if t.starts_with('`') || t.ends_with('`') {
                    " "
                } else {
                    ""
                };
                format!("{fence}{pad}{t}{pad}{fence}")
            }
            Inline::Warning(t) | Inline::Strong(t) => format!("**{}**", escape(t)),
        })
        .collect()
}

/// Text with Markdown's and HTML's meaningful characters escaped, on one line: a map name or a title
/// from a config is shown as written, never read as markup or a link.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '\n' | '\r' => out.push(' '),
            '\\' | '`' | '*' | '_' | '[' | ']' | '#' | '!' | '~' => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// Text on one line, for a code span: each line break and other control character a space.
fn one_line(text: &str) -> String {
    text.chars().map(|c| if c.is_control() { ' ' } else { c }).collect()
}

/// A link's destination for inside `<...>`: `<` and `>` escaped, a line break a space.
fn link_destination(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    for c in path.chars() {
        match c {
            '<' | '>' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// The anchor GitHub gives each section's heading. GitHub names every heading of the page in order, and
/// a name already taken gets `-1`, `-2`, ... after it; so two sections of one title (or a section named
/// as a heading before it) link to their own headings only if every heading is counted.
fn section_anchors(doc: &Document) -> Vec<String> {
    let mut taken: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut unique = |title: &str| -> String {
        let slug = anchor(title);
        let n = taken.entry(slug.clone()).or_insert(0);
        let name = if *n == 0 { slug.clone() } else { format!("{slug}-{n}") };
        *n += 1;
        name
    };
    unique(&doc.title);
    let headings = |blocks: &[Block]| -> Vec<String> {
        blocks
            .iter()
            .filter_map(|b| match b {
                Block::Heading(_, t) => Some(t.clone()),
                _ => None,
            })
            .collect()
    };
    for h in headings(&doc.intro) {
        unique(&h);
    }
    unique("Contents");
    let mut anchors = Vec::with_capacity(doc.sections.len());
    for s in &doc.sections {
        anchors.push(unique(&s.title));
        for h in headings(&s.blocks) {
            unique(&h);
        }
    }
    anchors
}

/// GitHub's anchor of a heading: lower case, spaces to hyphens, punctuation dropped.
fn anchor(title: &str) -> String {
    title
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// A name as a file name: letters, digits, `-` and `_` kept, anything else a `-`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

fn longest_run(text: &str, c: char) -> usize {
    let (mut best, mut run) = (0, 0);
    for x in text.chars() {
        run = if x == c { run + 1 } else { 0 };
        best = best.max(run);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::super::document::{Section, code, table, text};
    use super::*;

    #[test]
    fn a_document_in_markdown_with_its_figures_beside() {
        let doc = Document {
            title: "Calls <b>".into(),
            intro: Vec::new(),
            sections: vec![
                Section {
                    id: "sweep-1".into(),
                    title: "Depth & think".into(),
                    blocks: vec![
                        Block::Paragraph(vec![text("see "), code("a`b"), text(" *now*")]),
                        table(&["map", "final"], vec![vec!["a|b.txt".into(), "0.5".into()]]),
                        Block::Figure {
                            name: "curves".into(),
                            svg: "<svg/>".into(),
                            alt: "Learning [curves]".into(),
                            desc: "curves".into(),
                            data: b"x,y\n".to_vec(),
                        },
                        Block::Preformatted("x = \"```\"".into()),
                    ],
                    headline: None,
                },
                Section {
                    id: "sweep-2".into(),
                    title: "Two".into(),
                    blocks: Vec::new(),
                    headline: None,
                },
            ],
        };
        let md = render(&doc, "r-figures");
        assert_eq!(
            md.text,
            "# Calls &lt;b&gt;\n\n## Contents\n\n1. [Depth &amp; think](#depth--think)\n2. [Two](#two)\n\n\
             ## Depth &amp; think\n\nsee ``a`b`` \\*now\\*\n\n| map | final |\n|---|---|\n| a\\|b.txt | 0.5 |\n\n\
             ![Learning curves](<r-figures/sweep-1-curves.svg>)\n\n<sub>[The figure's numbers \
             (CSV)](<r-figures/sweep-1-curves.csv>)</sub>\n\n````toml\nx = \"```\"\n````\n\n## Two\n\n"
        );
        assert_eq!(
            md.figures,
            vec![
                ("sweep-1-curves.svg".to_string(), b"<svg/>".to_vec()),
                ("sweep-1-curves.csv".to_string(), b"x,y\n".to_vec())
            ]
        );
    }

    /// A directory named with a blank line and HTML left its code span: the HTML became a raw block.
    #[test]
    fn a_name_with_a_blank_line_stays_in_its_code_span() {
        let doc = Document {
            title: "t".into(),
            intro: vec![Block::Note(vec![
                text("made in "),
                code("x\n\n<img src=x onerror=alert(1)>"),
            ])],
            sections: Vec::new(),
        };
        let md = render(&doc, "r figures (2)");
        assert!(md.text.contains("`x  <img src=x onerror=alert(1)>`"), "{}", md.text);
        assert!(!md.text.contains("\n<img"), "{}", md.text);
    }

    /// Two sections of one title linked to one anchor; GitHub numbers the second's heading `-1`.
    #[test]
    fn two_sections_of_one_title_link_to_their_own_headings() {
        let section = |id: &str| Section {
            id: id.into(),
            title: "Depth".into(),
            blocks: vec![Block::Heading(3, "Learning curves".into())],
            headline: None,
        };
        let doc = Document {
            title: "Report".into(),
            intro: Vec::new(),
            sections: vec![section("sweep-1"), section("sweep-2")],
        };
        let md = render(&doc, "r");
        assert!(
            md.text.contains("1. [Depth](#depth)\n2. [Depth](#depth-1)\n"),
            "{}",
            md.text
        );
        assert_eq!(section_anchors(&doc), ["depth", "depth-1"]);
    }

    /// A figures folder with a space and parentheses broke the image link: the destination is in `<...>`.
    #[test]
    fn an_image_link_to_a_path_with_spaces_and_parentheses_is_whole() {
        let doc = Document {
            title: "t".into(),
            intro: Vec::new(),
            sections: vec![Section {
                id: "s".into(),
                title: "S".into(),
                blocks: vec![Block::Figure {
                    name: "f".into(),
                    svg: "<svg/>".into(),
                    alt: "a".into(),
                    desc: String::new(),
                    data: Vec::new(),
                }],
                headline: None,
            }],
        };
        let md = render(&doc, "my report (v2)-figures");
        assert!(
            md.text.contains("![a](<my report (v2)-figures/s-f.svg>)"),
            "{}",
            md.text
        );
        assert_eq!(link_destination("a<b>\\c\nd"), "a\\<b\\>\\\\c d");
    }
}
