//! The registry of `rgoal reproduce`'s experiments: their names, which are the stems of their configs in
//! `scripts/sweeps/` and of their outputs, in the order they run, and where their configs and map are.
//! It is data, `scripts/sweeps/experiments.toml` beside the configs (read when rgoal is built), except
//! for the three experiments with code of their own, named here.

use std::path::{Path, PathBuf};
use std::sync::LazyLock;

use super::studies::{self, Study};

/// The comparison of every switch of the authors' code with the paper's agent (see [`super::variants`]).
pub(crate) const VARIANTS: &str = "variants";

/// The heat map of landmark use: its config in `scripts/sweeps/` and its outputs' stem.
pub(crate) const LANDMARK_USE: &str = "landmark-use";

/// The map of the paper's experiments.
pub(crate) const PAPER_MAP: &str = "maps/paper-fig4.txt";

/// Every learning-curve experiment `reproduce` runs, in order: the paper's and the variants' drawn
/// beside them (`curves` of the registry).
pub fn experiments() -> impl Iterator<Item = &'static str> {
    registry().curves.iter().map(String::as_str)
}

/// The studies beyond the paper, in the order they run (`study` of the registry).
pub(crate) fn studies() -> &'static [Study] {
    &registry().studies
}

/// The config file of an experiment.
pub(crate) fn config_path(configs: &Path, name: &str, quick: bool) -> PathBuf {
    configs.join(if quick {
        format!("{name}-quick.toml")
    } else {
        format!("{name}.toml")
    })
}

/// Every experiment `reproduce --only` knows, in the order it runs them: the learning-curve experiments,
/// the landmark-use heat map, the variants, the studies and the baselines.
pub fn known_experiments() -> Vec<&'static str> {
    experiments()
        .chain([LANDMARK_USE, VARIANTS])
        .chain(studies().iter().map(|s| s.name.as_str()))
        .chain([super::baselines::BASELINES])
        .collect()
}

/// The registry, read.
#[derive(Debug)]
struct Registry {
    curves: Vec<String>,
    studies: Vec<Study>,
}

/// The registry's file, `scripts/sweeps/experiments.toml`, read once.
fn registry() -> &'static Registry {
    static REGISTRY: LazyLock<Registry> = LazyLock::new(|| {
        parse(include_str!("../../scripts/sweeps/experiments.toml"))
            .unwrap_or_else(|e| panic!("scripts/sweeps/experiments.toml: {e} (the registry is checked by a test)"))
    });
    &REGISTRY
}

/// The registry's file, as written.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    curves: Vec<String>,
    study: Vec<studies::Entry>,
}

/// The registry of a file's text, or what is wrong with it: a name is a stem of files, given once.
fn parse(text: &str) -> Result<Registry, String> {
    let file: File = toml::from_str(text).map_err(|e| e.to_string())?;
    let studies = file
        .study
        .into_iter()
        .map(Study::from_entry)
        .collect::<Result<Vec<_>, _>>()?;
    let mut names: Vec<&str> = vec![LANDMARK_USE, VARIANTS, super::baselines::BASELINES];
    for name in file.curves.iter().chain(studies.iter().map(|s| &s.name)) {
        if names.contains(&name.as_str()) {
            return Err(format!(
                "the experiment {name:?} is listed twice (or is one with code of its own)"
            ));
        }
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err(format!("the experiment {name:?} is not a file stem"));
        }
        names.push(name);
    }
    Ok(Registry {
        curves: file.curves,
        studies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::metric::Metric;
    use crate::figures::figure::Kind;

    #[test]
    fn the_registry_names_every_experiment_once_with_its_config_and_notes() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/sweeps");
        let curves: Vec<&str> = experiments().collect();
        assert_eq!(
            curves,
            [
                "fig5",
                "fig6",
                "fig7",
                "stackless",
                "think-no-pretrain",
                "beta-annealing"
            ]
        );
        let studies = studies();
        assert_eq!(studies.len(), 6);
        for name in curves.iter().copied().chain(studies.iter().map(|s| s.name.as_str())) {
            assert!(root.join(format!("{name}.toml")).is_file(), "{name}: no config");
            assert!(
                root.join(format!("{name}-quick.toml")).is_file(),
                "{name}: no quick config"
            );
            assert!(root.join(format!("{name}.md")).is_file(), "{name}: no notes");
        }
        let heat = &studies[0];
        assert_eq!(heat.name, "sensitivity");
        let p = heat.plot_options();
        assert_eq!(
            (p.kind, p.x.as_deref(), p.y.as_deref(), p.facet.as_deref()),
            (Kind::Heatmap, Some("alpha"), Some("beta"), Some("depth"))
        );
        let pretrain = studies
            .iter()
            .find(|s| s.name == "pretrain-size")
            .unwrap()
            .plot_options();
        assert_eq!(
            (pretrain.metric, pretrain.log_y),
            (Metric::Mean { from: 0, to: 1_000_000 }, true)
        );
        let known = known_experiments();
        assert_eq!(known.len(), 6 + 2 + 6 + 1);
        assert_eq!((known[6], known[7], known[14]), (LANDMARK_USE, VARIANTS, "baselines"));
    }

    #[test]
    fn a_bad_registry_is_refused_by_what_is_wrong() {
        let entry = |figure: &str| format!("[[study]]\nname = \"a\"\nquestion = \"q\"\nfigure = {{ {figure} }}\n");
        let file = |curves: &str, studies: &str| format!("curves = [{curves}]\n{studies}");
        assert!(parse(&file("", &entry(""))).is_ok());
        let twice = entry("") + &entry("");
        let refused = [
            (file("", &entry("kind = \"pie\"")), "figure.kind is \"pie\""),
            (file("", &entry("metric = \"fastest\"")), "a: figure.metric"),
            (file("", &entry("colour = \"red\"")), "unknown field `colour`"),
            (entry(""), "missing field `curves`"),
            (file("", &twice), "listed twice"),
            (file("\"a\"", &entry("")), "listed twice"),
            (file("\"variants\"", &entry("")), "code of its own"),
            (file("\"../fig5\"", &entry("")), "not a file stem"),
        ];
        for (text, why) in refused {
            let e = parse(&text).unwrap_err();
            assert!(e.contains(why), "{text}\nwas refused with {e:?}, not for {why:?}");
        }
    }
}
