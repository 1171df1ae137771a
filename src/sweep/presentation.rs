//! The tables of a sweep config that say how its results are drawn (`[plot]`) and reported
//! (`[report]`): output keys, which change no run, so a resume or a merge does not compare them.

use crate::base::ConfigError;

/// The `[plot]` table of a sweep config: how `rgoal plot` and `rgoal reproduce` draw its curves. It does
/// not change any run, so a resume ignores it.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotSpec {
    /// The figure's title; the number of seeds is added to it.
    pub title: Option<String>,
    /// The legend label of a grid point, with `{key}` replaced by the point's value of `key`, e.g.
    /// "S = {depth}". By default the axes with their values.
    pub legend: Option<String>,
    /// Draw only the windows of the main phase (the paper's Fig. 7).
    pub after_pretrain: bool,
    /// Draw no dashed line for the best score possible.
    pub no_best: bool,
}

impl PlotSpec {
    /// Refuses a title or legend with a control character, and a legend whose placeholders are not
    /// columns; the error names the key (`plot.title`, `plot.legend`).
    pub fn check(&self) -> Result<(), ConfigError> {
        super::bounds::check_plot_text(self)
    }
}

/// The `[report]` table of a sweep config: what `rgoal report` compares in the sweep's section (its
/// flags `--metric`, `--by`, `--within` and `--contrast` override it). Like `[plot]`, it changes no run.
/// Every key is optional: the defaults compare every axis by metrics chosen to compare like with like.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportSpec {
    /// The metrics of the verdict and the comparison tables, the headline first, as `--metric` takes
    /// them (`final`, `steps_to_half_main`, `mean:0-1M`): checked when the report is made.
    pub metrics: Vec<String>,
    /// The axes compared with their first value, in this order.
    pub by: Vec<String>,
    /// Compare within each combination of these keys' values (`compare --within`).
    pub within: Vec<String>,
    /// Also contrast each axis's effect between the values of this key (`compare --contrast`).
    pub contrast: Option<String>,
}

impl ReportSpec {
    /// Refuses a key that is no column of a sweep, naming it and the keys there are.
    pub fn check(&self) -> Result<(), ConfigError> {
        let keys = crate::export::ParamColumns::all_keys();
        let named = self
            .by
            .iter()
            .map(|k| ("report.by", k))
            .chain(self.within.iter().map(|k| ("report.within", k)))
            .chain(self.contrast.iter().map(|k| ("report.contrast", k)));
        for (at, key) in named {
            if !keys.contains(&key.as_str()) {
                return Err(ConfigError::new(
                    at,
                    format!(
                        "{key:?} is not a key of a sweep's runs; the keys are {}",
                        keys.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}
