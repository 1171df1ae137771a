//! What a report says, apart from how it is written: sections of headings, paragraphs, tables, figures
//! and preformatted text. The sweep's section is built once as a [`Document`]; `html.rs` and
//! `markdown.rs` are pure functions from it to bytes, so the page and the Markdown say the same thing.

/// A whole report: its title, what precedes the sections, and the sections.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Document {
    /// The page's title.
    pub title: String,
    /// What comes before the first section.
    pub intro: Vec<Block>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

/// A section of a report: an anchor (unique in the document), a title and its blocks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// The section's anchor, unique in the document.
    pub id: String,
    /// The section's heading.
    pub title: String,
    /// What the section says, in order.
    pub blocks: Vec<Block>,
    /// Its headline finding for the page's summary, as (reading, finding): "better", "depth = 4 ends ...".
    pub headline: Option<(String, String)>,
}

/// A block of a section.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A heading under the section's (level 3, or 4 beneath a level 3).
    Heading(u8, String),
    /// A paragraph of running text.
    Paragraph(Vec<Inline>),
    /// A paragraph of lesser matter: where a number comes from, how to redraw a figure.
    Note(Vec<Inline>),
    /// A bulleted list, an item a line of text.
    List(Vec<Vec<Inline>>),
    /// A table: the header row and the rows, every cell plain text.
    Table {
        /// The header row.
        headers: Vec<String>,
        /// The rows, a cell per header.
        rows: Vec<Vec<String>>,
    },
    /// A figure: its file stem (unique in the section, for Markdown's files and the page's anchors), the
    /// SVG document, its short name, what it shows in words, and every number it draws.
    Figure {
        /// The file stem.
        name: String,
        /// The SVG document.
        svg: String,
        /// The image's short name (its title and alternative text).
        alt: String,
        /// What the figure shows, in words (the SVG's description).
        desc: String,
        /// Its numbers as CSV, as `rgoal plot --data` writes them.
        data: Vec<u8>,
    },
    /// Matter a reader opens when they want it (a config, the provenance, a coverage table): a summary
    /// line, and the blocks beneath it.
    Details {
        /// The line shown closed.
        summary: String,
        /// What it holds.
        blocks: Vec<Block>,
    },
    /// Text shown as written, in a monospace block (a config).
    Preformatted(String),
}

/// A run of text in a paragraph.
#[derive(Clone, Debug, PartialEq)]
pub enum Inline {
    /// Plain text.
    Text(String),
    /// A command, a file name, a key: shown in monospace.
    Code(String),
    /// Text that needs the reader's attention (failures, indicative bands).
    Warning(String),
    /// Emphasised text (a note's lead sentence).
    Strong(String),
}

/// Plain text.
pub(super) fn text(s: impl Into<String>) -> Inline {
    Inline::Text(s.into())
}

/// Monospace text.
pub(super) fn code(s: impl Into<String>) -> Inline {
    Inline::Code(s.into())
}

/// A paragraph of one run of plain text.
pub(super) fn paragraph(s: impl Into<String>) -> Block {
    Block::Paragraph(vec![text(s)])
}

/// A level-3 heading.
pub(super) fn heading(s: impl Into<String>) -> Block {
    Block::Heading(3, s.into())
}

/// A table from borrowed headers.
pub(super) fn table(headers: &[&str], rows: Vec<Vec<String>>) -> Block {
    Block::Table {
        headers: headers.iter().map(|h| h.to_string()).collect(),
        rows,
    }
}

/// The blocks of a short Markdown text (a study's notes): paragraphs separated by blank lines, `- `
/// items, `#`-headings, fenced code blocks (commands, kept as written), and `code` spans; anything else
/// is kept as text.
pub fn from_markdown(source: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    // The lines of the paragraph or list being read (a list item's continuations joined to it).
    let mut lines: Vec<String> = Vec::new();
    let flush = |lines: &mut Vec<String>, blocks: &mut Vec<Block>| {
        if lines.is_empty() {
            return;
        }
        if lines.iter().all(|l| l.starts_with("- ")) {
            blocks.push(Block::List(lines.iter().map(|l| inlines(&l[2..])).collect()));
        } else {
            blocks.push(Block::Paragraph(inlines(&lines.join(" "))));
        }
        lines.clear();
    };
    // The lines of a fenced code block being read (commands), kept as written.
    let mut fenced: Option<Vec<String>> = None;
    for line in source.lines().map(str::trim_end) {
        if let Some(code) = fenced.as_mut() {
            if line.trim_start().starts_with("```") {
                blocks.push(Block::Preformatted(code.join("\n")));
                fenced = None;
            } else {
                code.push(line.to_string());
            }
            continue;
        }
        let in_list = lines.first().is_some_and(|l| l.starts_with("- "));
        if line.trim_start().starts_with("```") {
            flush(&mut lines, &mut blocks);
            fenced = Some(Vec::new());
        } else if line.trim().is_empty() {
            flush(&mut lines, &mut blocks);
        } else if let Some(h) = line.strip_prefix('#') {
            flush(&mut lines, &mut blocks);
            blocks.push(Block::Heading(4, h.trim_start_matches('#').trim().to_string()));
        } else if in_list && !line.starts_with("- ") {
            if let Some(last) = lines.last_mut() {
                last.push(' ');
                last.push_str(line.trim());
            }
        } else {
            lines.push(line.to_string());
        }
    }
    flush(&mut lines, &mut blocks);
    // A fence left open keeps what it holds.
    if let Some(code) = fenced {
        blocks.push(Block::Preformatted(code.join("\n")));
    }
    blocks
}

/// The inline runs of a line: text with `code` spans and `**strong**` runs.
fn inlines(line: &str) -> Vec<Inline> {
    let mut out = Vec::new();
    let mut strong = false;
    for (k, part) in line.split('`').enumerate() {
        if k % 2 == 1 {
            out.push(code(part));
            continue;
        }
        for (j, run) in part.split("**").enumerate() {
            if j > 0 {
                strong = !strong;
            }
            if !run.is_empty() {
                out.push(if strong { Inline::Strong(run.into()) } else { text(run) });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_in_markdown_become_paragraphs_lists_and_code() {
        let blocks = from_markdown("# Claim\n**The paper** says\n`depth = 0` is worst.\n\n- one\n  more\n- two `x`\n");
        assert_eq!(
            blocks,
            vec![
                Block::Heading(4, "Claim".into()),
                Block::Paragraph(vec![
                    Inline::Strong("The paper".into()),
                    text(" says "),
                    code("depth = 0"),
                    text(" is worst.")
                ]),
                Block::List(vec![vec![text("one more")], vec![text("two "), code("x")]]),
            ]
        );
        // A fenced block is kept line by line, not joined into a paragraph.
        assert_eq!(
            from_markdown("Run:\n\n```sh\nrgoal sweep\nrgoal plot\n```\nThen.\n"),
            vec![
                Block::Paragraph(vec![text("Run:")]),
                Block::Preformatted("rgoal sweep\nrgoal plot".into()),
                Block::Paragraph(vec![text("Then.")]),
            ]
        );
    }
}
