//! The studies beyond the paper that `rgoal reproduce --all` (or `--only NAME`) runs, each a sweep of
//! `scripts/sweeps/NAME.toml` and one figure drawn from it as `rgoal plot` would draw it. The registry
//! is data, `scripts/sweeps/studies.toml` beside the configs (read when rgoal is built): a study is
//! added with its config, its notes and an entry there. `docs/studies.md` reads each (from
//! `scripts/sweeps/NAME.md`, the notes the report opens with).

use std::sync::LazyLock;

use crate::analysis::metric::Metric;
use crate::figures::figure::{Kind, PlotOptions};

/// A study: the stem of its config and outputs, what it asks, and how its figure is drawn.
#[derive(Clone, Debug)]
pub(crate) struct Study {
    pub name: String,
    /// What it asks, for the progress notes and the report's title of its section.
    pub question: String,
    plot: PlotOptions,
}

impl Study {
    /// The `rgoal plot` options of the study's figure.
    pub(crate) fn plot_options(&self) -> PlotOptions {
        self.plot.clone()
    }
}

/// The studies, in the order they run: `scripts/sweeps/studies.toml`.
pub(crate) fn studies() -> &'static [Study] {
    static STUDIES: LazyLock<Vec<Study>> = LazyLock::new(|| {
        parse(include_str!("../../scripts/sweeps/studies.toml"))
            .unwrap_or_else(|e| panic!("scripts/sweeps/studies.toml: {e} (the registry is checked by a test)"))
    });
    &STUDIES
}

/// The registry's file.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Registry {
    study: Vec<Entry>,
}

/// A study of the registry, as written.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    name: String,
    question: String,
    figure: Figure,
}

/// A study's figure: the flags of `rgoal plot` that draw it, without their dashes.
#[derive(Default, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Figure {
    kind: Option<String>,
    x: Option<String>,
    y: Option<String>,
    facet: Option<String>,
    by: Option<String>,
    col: Option<String>,
    metric: Option<String>,
    log_y: bool,
}

/// The studies of a registry's text, or what is wrong with it.
fn parse(text: &str) -> Result<Vec<Study>, String> {
    let registry: Registry = toml::from_str(text).map_err(|e| e.to_string())?;
    let mut studies: Vec<Study> = Vec::with_capacity(registry.study.len());
    for Entry { name, question, figure } in registry.study {
        if studies.iter().any(|s| s.name == name) {
            return Err(format!("the study {name:?} is listed twice"));
        }
        let kind = match figure.kind.as_deref() {
            None | Some("curves") => Kind::Curves,
            Some("final") => Kind::Final,
            Some("heatmap") => Kind::Heatmap,
            Some("effect") => Kind::Effect,
            Some(other) => {
                return Err(format!(
                    "{name}: figure.kind is {other:?}; the kinds are curves, final, heatmap and effect"
                ));
            }
        };
        let metric = match figure.metric {
            Some(m) => m.parse::<Metric>().map_err(|e| format!("{name}: figure.metric: {e}"))?,
            None => Metric::default(),
        };
        let plot = PlotOptions {
            kind,
            x: figure.x,
            y: figure.y,
            facet: figure.facet,
            by: figure.by,
            col: figure.col,
            metric,
            log_y: figure.log_y,
            ..PlotOptions::default()
        };
        studies.push(Study { name, question, plot });
    }
    Ok(studies)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_registry_parses_and_names_every_study_once_with_its_config_and_notes() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/sweeps");
        let studies = studies();
        assert_eq!(studies.len(), 6);
        for s in studies {
            assert!(root.join(format!("{}.toml", s.name)).is_file(), "{}: no config", s.name);
            assert!(
                root.join(format!("{}-quick.toml", s.name)).is_file(),
                "{}: no quick config",
                s.name
            );
            assert!(root.join(format!("{}.md", s.name)).is_file(), "{}: no notes", s.name);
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
    }

    #[test]
    fn a_bad_registry_is_refused_by_what_is_wrong() {
        let entry = |figure: &str| format!("[[study]]\nname = \"a\"\nquestion = \"q\"\nfigure = {{ {figure} }}\n");
        assert!(
            parse(&entry("kind = \"pie\""))
                .unwrap_err()
                .contains("figure.kind is \"pie\"")
        );
        assert!(
            parse(&entry("metric = \"fastest\""))
                .unwrap_err()
                .contains("a: figure.metric")
        );
        assert!(
            parse(&entry("colour = \"red\""))
                .unwrap_err()
                .contains("unknown field `colour`")
        );
        let twice = entry("") + &entry("");
        assert!(parse(&twice).unwrap_err().contains("listed twice"));
    }
}
