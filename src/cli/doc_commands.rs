//! Every command written in a code block of the README, the guide (`docs/`) or a study's notes
//! (`scripts/sweeps/NAME.md`) parses with this command line, so that a renamed flag or subcommand cannot
//! leave the documentation behind; and the guide's account of each study is its notes, word for word.

use std::path::{Path, PathBuf};

use clap::Parser;

use super::args::Cli;

/// The Markdown files whose commands are checked.
fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("a readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    guide.sort();
    files.extend(guide);
    files.extend(notes());
    files
}

/// The studies' notes, `scripts/sweeps/NAME.md`: what the report opens each study with.
fn notes() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut notes: Vec<PathBuf> = std::fs::read_dir(root.join("scripts/sweeps"))
        .expect("scripts/sweeps/ exists")
        .map(|e| e.expect("a readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    notes.sort();
    notes
}

/// The rgoal command lines of a document's `sh` and `console` code blocks: each line that runs
/// `rgoal ...` or `cargo run --release -- ...` (in a `console` block only after a `$ ` prompt; before a
/// `#` comment), with its line number. A synopsis with `[optional]` parts or `...` is a pattern, not a command, and is left out.
fn commands(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    // The block's language while in one: in `console` blocks only the `$ ` lines are commands.
    let mut block: Option<&str> = None;
    let (mut paragraph, mut paragraph_line) = (String::new(), 0);
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(lang) = trimmed.strip_prefix("```") {
            out.extend(spans(&paragraph, paragraph_line));
            paragraph.clear();
            block = match block {
                Some(_) => None,
                None => Some(lang.trim()),
            };
            continue;
        }
        let line = match block {
            Some("sh" | "bash") => trimmed.strip_prefix("$ ").unwrap_or(trimmed),
            Some("console") => match trimmed.strip_prefix("$ ") {
                Some(command) => command,
                None => continue,
            },
            Some(_) => continue,
            None => {
                // Prose: a paragraph's lines are joined, so that a code span may wrap.
                if trimmed.is_empty() {
                    out.extend(spans(&paragraph, paragraph_line));
                    paragraph.clear();
                } else {
                    if paragraph.is_empty() {
                        paragraph_line = i + 1;
                    }
                    paragraph.push_str(trimmed);
                    paragraph.push(' ');
                }
                continue;
            }
        };
        if let Some(args) = command_args(line.split(" #").next().unwrap_or(line).trim()) {
            out.push((i + 1, args));
        }
    }
    out.extend(spans(&paragraph, paragraph_line));
    out
}

/// The commands of a paragraph's inline code spans that give arguments (`rgoal run` alone names the
/// command), each with the paragraph's first line.
fn spans(paragraph: &str, line: usize) -> Vec<(usize, String)> {
    let parts: Vec<&str> = paragraph.split('`').collect();
    // An unclosed last span is not a span.
    let closed = parts.len() - usize::from(parts.len().is_multiple_of(2));
    parts[..closed]
        .iter()
        .skip(1)
        .step_by(2)
        .filter_map(|span| command_args(span.trim()).filter(|a| words(a).len() > 1))
        .map(|args| (line, args))
        .collect()
}

/// The arguments of `text` if it runs rgoal (`rgoal ...` or `cargo run --release -- ...`) and is a
/// command, not a synopsis: no `[optional]` part, no `...`, and no placeholder in capitals (`DIR`, `N`,
/// `K/N`).
fn command_args(text: &str) -> Option<String> {
    let args = text
        .strip_prefix("cargo run --release -- ")
        .or_else(|| text.strip_prefix("rgoal "))?;
    let placeholder = |w: &str| w.chars().any(|c| c.is_ascii_uppercase()) && !w.chars().any(|c| c.is_ascii_lowercase());
    let synopsis = args.contains('[') || args.contains("...") || words(args).iter().any(|w| placeholder(w));
    (!synopsis).then(|| args.to_string())
}

/// Splits a command line as a shell would for these documents: on blanks, with '...' and "..." quoting.
fn words(line: &str) -> Vec<String> {
    let (mut out, mut word, mut quote, mut started) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '\'' | '"') => (quote, started) = (Some(c), true),
            (Some(q), c) if c == q => quote = None,
            (None, c) if c.is_whitespace() => {
                if started {
                    out.push(std::mem::take(&mut word));
                    started = false;
                }
            }
            (_, c) => {
                word.push(c);
                started = true;
            }
        }
    }
    if started {
        out.push(word);
    }
    out
}

#[test]
fn every_command_in_the_docs_parses() {
    let mut seen = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a readable document");
        for (line, args) in commands(&text) {
            let argv = std::iter::once("rgoal".to_string()).chain(words(&args));
            if let Err(e) = Cli::try_parse_from(argv) {
                let help = matches!(
                    e.kind(),
                    clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
                );
                assert!(help, "{}:{line}: rgoal {args}\n{e}", doc.display());
            }
            seen += 1;
        }
    }
    // The README's tour and the guide's examples: far more than this, so that a broken reader fails here.
    assert!(seen >= 20, "only {seen} commands found");
}

#[test]
fn the_command_reader_takes_commands_and_leaves_out_synopses() {
    let text = "see `rgoal compare d --by depth` or `rgoal plot DIR`\n```console\n$ cargo run --release -- run --map m.txt   # one run\nrgoal run: output\n```\n```sh\nrgoal plot d --legend \"S = {depth}\"\nrgoal sweep --config C [--threads N]\necho no\n```\n```text\nrgoal not-a-command\n```\n";
    let found = commands(text);
    assert_eq!(found.len(), 3, "{found:?}");
    assert_eq!(found[0], (1, "compare d --by depth".to_string()));
    assert_eq!(found[1], (3, "run --map m.txt".to_string()));
    assert_eq!(found[2].0, 7);
    assert_eq!(words(&found[2].1), ["plot", "d", "--legend", "S = {depth}"]);
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as dashes.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings.
fn anchors(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|l| anchor(l.trim_start_matches('#')))
        .collect()
}

/// Every relative link of the README and the guide names a file that exists, and an anchor that one of
/// its headings has, so that moving a section cannot leave a link behind.
#[test]
fn every_link_in_the_docs_resolves() {
    let mut seen = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a readable document");
        for link in text.split("](").skip(1).filter_map(|rest| rest.split(')').next()) {
            if link.starts_with("http") || link.contains(' ') {
                continue;
            }
            let (path, fragment) = link.split_once('#').unwrap_or((link, ""));
            let target = if path.is_empty() {
                doc.clone()
            } else {
                doc.parent().unwrap().join(path)
            };
            assert!(target.exists(), "{}: the link {link} names no file", doc.display());
            if !fragment.is_empty() {
                let headings = anchors(&std::fs::read_to_string(&target).expect("a readable target"));
                assert!(
                    headings.iter().any(|a| a == fragment),
                    "{}: the link {link} names no heading",
                    doc.display()
                );
            }
            seen += 1;
        }
    }
    assert!(seen >= 20, "only {seen} links found");
    assert_eq!(
        anchor("Statistics: intervals that mean what they say"),
        "statistics-intervals-that-mean-what-they-say"
    );
    assert_eq!(anchor("`rgoal run`"), "rgoal-run");
}

/// Text with every run of white space one space: a paragraph as Markdown reads it, however wrapped.
fn one_spaced(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The guide's page of studies shows each study's figure and then says what the report says of it: every
/// paragraph of the study's notes, word for word (a number updated in one and not the other was how the
/// page and the report came to disagree).
#[test]
fn the_guide_quotes_every_studys_notes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let guide = std::fs::read_to_string(root.join("docs/studies.md")).unwrap();
    let flat = one_spaced(&guide);
    let mut quoted = 0;
    for note in notes() {
        let name = note.file_stem().unwrap().to_str().unwrap();
        if !guide.contains(&format!("](../results/{name}.png)")) {
            continue;
        }
        quoted += 1;
        for paragraph in std::fs::read_to_string(&note).unwrap().split("\n\n") {
            let paragraph = one_spaced(paragraph);
            assert!(
                flat.contains(&paragraph),
                "docs/studies.md shows results/{name}.png but not this paragraph of {}: {paragraph}",
                note.display()
            );
        }
    }
    assert!(quoted >= 6, "docs/studies.md shows {quoted} studies' figures");
}
