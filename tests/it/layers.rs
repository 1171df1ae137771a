//! The crate's folders are its layers, and each may use only the layers below it (the table in
//! `src/lib.rs`). This reads every source file's `crate::LAYER` paths and `use crate::{..}` lists, so
//! that an import reaching up a layer fails here rather than growing into a cycle.

use std::collections::BTreeSet;
use std::path::Path;

/// The layers, lowest first, as `src/lib.rs` lists them.
const LAYERS: [&str; 17] = [
    "base",
    "stats",
    "world",
    "plot",
    "policy",
    "agent",
    "kernel",
    "baseline",
    "run",
    "export",
    "sweep",
    "analysis",
    "figures",
    "probes",
    "experiments",
    "report",
    "cli",
];

/// The layers a source text names through `crate::`, comments aside (a doc comment may point up).
fn layers_used(text: &str) -> BTreeSet<&'static str> {
    layers_named(text, "crate::")
}

/// The layers a source text names through `prefix` (`crate::` in the library, `rgoal::` in the binary).
fn layers_named(text: &str, prefix: &str) -> BTreeSet<&'static str> {
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let text = code.as_str();
    let mut used = BTreeSet::new();
    for (i, _) in text.match_indices(prefix) {
        let rest = &text[i + prefix.len()..];
        let names: Vec<&str> = if let Some(list) = rest.strip_prefix('{') {
            // `use crate::{a::X, b};`: the first segment of each item.
            let list = &list[..list.find('}').unwrap_or(list.len())];
            list.split(',').map(|item| item.trim()).collect()
        } else {
            vec![rest]
        };
        for name in names {
            let head: String = name.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if let Some(layer) = LAYERS.iter().find(|l| **l == head) {
                used.insert(*layer);
            }
        }
    }
    used
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_layer_imports_only_from_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut checked = 0;
    for (rank, layer) in LAYERS.iter().enumerate() {
        let mut paths = Vec::new();
        files(&src.join(layer), &mut paths);
        assert!(
            !paths.is_empty(),
            "src/{layer}/ is missing: update LAYERS and src/lib.rs together"
        );
        for path in paths {
            let text = std::fs::read_to_string(&path).unwrap();
            for used in layers_used(&text) {
                let used_rank = LAYERS.iter().position(|l| *l == used).unwrap();
                assert!(
                    used_rank <= rank,
                    "{} (layer {layer}) uses crate::{used}, a layer above it",
                    path.display()
                );
            }
            checked += 1;
        }
    }
    // Every source file is in a layer folder, but for lib.rs and main.rs.
    let mut all = Vec::new();
    files(&src, &mut all);
    assert_eq!(checked + 2, all.len(), "a source file outside the layer folders");
}

#[test]
fn the_layer_reader_sees_paths_and_use_lists() {
    let used = layers_used("use crate::{base::rng, world::Maze};\nlet x = crate::run::run(1);\n/// [`crate::cli`]");
    assert_eq!(used.into_iter().collect::<Vec<_>>(), ["base", "run", "world"]);
}

/// proptest replays the saved failing cases of `tests/it/NAME.rs` from
/// `tests/proptest-regressions/NAME.txt` (the test crate's root is `tests/it/`). Cases saved beside the
/// files of an older layout (`tests/NAME.proptest-regressions`) were no longer replayed; none may be left
/// there, and every saved file must name a test module that exists.
#[test]
fn proptest_saved_cases_live_where_proptest_reads_them() {
    let tests = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    for entry in std::fs::read_dir(&tests).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            !name.ends_with(".proptest-regressions"),
            "tests/{name}: move it to tests/proptest-regressions/"
        );
    }
    for entry in std::fs::read_dir(tests.join("proptest-regressions")).unwrap() {
        let path = entry.unwrap().path();
        let module = path.file_stem().unwrap().to_str().unwrap().to_string();
        assert!(
            tests.join("it").join(format!("{module}.rs")).exists(),
            "{}: no tests/it/{module}.rs",
            path.display()
        );
    }
}

/// The layer tables of `docs/architecture.md` and `src/lib.rs` are the layers of [`LAYERS`], in its
/// order (lowest first), each once; and every file the guide's table names is a file of its folder, so
/// that renaming or moving a file without its description fails here.
#[test]
fn the_layer_tables_list_the_layers_in_order_and_name_only_files_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let guide = std::fs::read_to_string(root.join("docs/architecture.md")).unwrap();
    let rows: Vec<(&str, &str)> = guide
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once("/` | "))
        .collect();
    let folders: Vec<&str> = rows.iter().map(|(f, _)| *f).collect();
    assert_eq!(folders, LAYERS, "docs/architecture.md's layer table");
    // The last column is the layers each one uses, lowest first, as its files' imports say.
    let src = root.join("src");
    for (folder, text) in &rows {
        let column = text.trim_end_matches(" |").rsplit(" | ").next().unwrap();
        let mut paths = Vec::new();
        files(&src.join(folder), &mut paths);
        let prefix = if *folder == "cli" { "rgoal::" } else { "crate::" };
        let mut used = BTreeSet::new();
        for path in paths {
            used.extend(layers_named(&std::fs::read_to_string(path).unwrap(), prefix));
        }
        used.remove(folder);
        let mut used: Vec<&str> = used.into_iter().collect();
        used.sort_by_key(|l| LAYERS.iter().position(|x| x == l));
        let mut expected = if used.is_empty() {
            "nothing".to_string()
        } else {
            used.join(", ")
        };
        if *folder == "cli" {
            expected.push_str(" (as `rgoal::`)");
        }
        assert_eq!(
            column, expected,
            "docs/architecture.md's {folder}/ row: the layers it uses"
        );
    }
    for (folder, text) in &rows {
        for (i, _) in text.match_indices(".rs`") {
            let name = &text[text[..i].rfind('`').unwrap() + 1..i + 3];
            // A name with a folder in it is of the layer's own sub-folder (`dir/journal.rs`), or else of
            // another layer's folder (`cli/progress.rs`).
            let own = root.join("src").join(folder).join(name);
            let other = root.join("src").join(name);
            assert!(
                own.is_file() || (name.contains('/') && other.is_file()),
                "docs/architecture.md's {folder}/ row names {name}, which does not exist"
            );
        }
    }
    // src/lib.rs lists the library's layers: every layer but the command line, which is the binary's.
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let listed: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//! | "))
        .filter(|l| l.starts_with('[') || l.starts_with('`'))
        .map(|l| l.trim_start_matches(['[', '`']))
        .map(|l| &l[..l.find('`').unwrap()])
        .collect();
    assert_eq!(listed, LAYERS[..LAYERS.len() - 1], "src/lib.rs's layer table");
}

/// The modules of a layer (its files and sub-folders) that a source text names: `super::NAME` and
/// `crate::LAYER::NAME`, comments aside.
fn siblings_used(text: &str, layer: &str, names: &BTreeSet<String>, nested: bool) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    let own = format!("crate::{layer}::");
    let up = if nested { "super::super::" } else { "super::" };
    for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
        for prefix in [own.as_str(), up] {
            for (i, _) in line.match_indices(prefix) {
                // `super::super::x` read with the prefix `super::` names `super`, no module.
                let rest = &line[i + prefix.len()..];
                let lists: Vec<&str> = match rest.strip_prefix('{') {
                    Some(list) => list[..list.find('}').unwrap_or(list.len())].split(',').collect(),
                    None => vec![rest],
                };
                for item in lists {
                    let head: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if names.contains(&head) {
                        used.insert(head);
                    }
                }
            }
        }
    }
    used
}

/// Within a layer, no module imports, through any chain, a module that imports it: a cycle makes two
/// files one job (`effect`, `figure`, `final_score`, `plotted` and `sweep_curves`, in the study layer that figures/ came from, once were).
#[test]
fn no_layer_has_a_cycle_among_its_modules() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for layer in LAYERS {
        let dir = src.join(layer);
        let mut names = BTreeSet::new();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            if path.is_dir() || (path.extension().is_some_and(|e| e == "rs") && stem != "mod") {
                names.insert(stem);
            }
        }
        // Each module's imports of its siblings; a folder's are those of every file in it.
        let mut edges: std::collections::BTreeMap<String, BTreeSet<String>> = Default::default();
        for name in &names {
            let (mut paths, nested) = (Vec::new(), dir.join(name).is_dir());
            match nested {
                true => files(&dir.join(name), &mut paths),
                false => paths.push(dir.join(format!("{name}.rs"))),
            }
            let used = edges.entry(name.clone()).or_default();
            for p in paths {
                // A file's unit tests (from `#[cfg(test)]` on) are no part of its module's imports.
                let text = std::fs::read_to_string(&p).unwrap();
                let text = text.split("#[cfg(test)]").next().unwrap_or("");
                used.extend(
                    siblings_used(text, layer, &names, nested)
                        .into_iter()
                        .filter(|n| n != name),
                );
            }
        }
        // Depth-first search for a path back to where it started.
        fn reaches(
            from: &str,
            to: &str,
            edges: &std::collections::BTreeMap<String, BTreeSet<String>>,
            seen: &mut BTreeSet<String>,
        ) -> bool {
            edges
                .get(from)
                .into_iter()
                .flatten()
                .any(|next| next == to || (seen.insert(next.clone()) && reaches(next, to, edges, seen)))
        }
        for name in &names {
            assert!(
                !reaches(name, name, &edges, &mut BTreeSet::new()),
                "{layer}::{name} imports, through its siblings, a module that imports it: {:?}",
                edges
            );
        }
    }
}

/// Every text file a clone has, outside `target/` and the generated `results/`.
fn repository_texts(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            if !matches!(name.as_str(), "target" | "results" | ".git") {
                repository_texts(&path, out);
            }
        } else if ["rs", "md", "toml", "sh", "txt", "py", "yml"]
            .iter()
            .any(|e| path.extension().is_some_and(|x| x == *e))
            || matches!(name.as_str(), "run" | "LICENSE")
        {
            out.push(path);
        }
    }
}

/// The repository stands alone: no file points at a path a clone does not have (the workspace's copies
/// of the paper, its maps or its tools beside the repository, or a machine's absolute paths).
#[test]
fn nothing_points_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut texts = Vec::new();
    repository_texts(root, &mut texts);
    assert!(texts.len() > 100, "only {} files read", texts.len());
    // Written in pieces, so that this file does not name them itself.
    let outside = [
        format!("..{}shared", '/'),
        format!("shared{}spec", '/'),
        format!("shared{}paper", '/'),
        format!("shared{}tools", '/'),
        format!("{}work{}", '/', '/'),
    ];
    let mut found = Vec::new();
    for path in &texts {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            if outside.iter().any(|o| line.contains(o.as_str())) {
                found.push(format!(
                    "{}:{}: {}",
                    path.strip_prefix(root).unwrap().display(),
                    n + 1,
                    line.trim()
                ));
            }
        }
    }
    assert!(found.is_empty(), "paths outside the repository:\n{}", found.join("\n"));
}
