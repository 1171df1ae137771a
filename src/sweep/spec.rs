//! A sweep config: TOML where every run parameter is a key; a scalar fixes it, a list makes it an axis of
//! the grid. The grid is the Cartesian product of the axes, in the order of [`PARAMS`]
//! after `map` (the last key varies fastest), each point run with `seeds` seeds.
//!
//! Map paths are taken as written, relative to the directory rgoal runs in (like the paths given as
//! flags), and the CSV columns show them as written; a generated map (see `maps.rs`) is named by
//! its label. The manifest records each map's fingerprint, so a resume that finds another map under the
//! same name is refused.

use std::path::Path;

use serde::Deserialize;

use crate::base::ConfigError;
use crate::base::fs::read_input;
use crate::export::{ParamColumns, ParamLayout};
use crate::run::{DEFAULT_BASE_SEED, PARAMS, Presence, RawValue, RunConfig, RunId};
use crate::stats::MeanInterval;
use crate::world::MapSource;

pub use super::format::RunsFormat;
use super::keys::{
    DEFAULT_BOOTSTRAP, MAX_CONFIG_BYTES, check_keys, check_values, greedy_of, index_key, interval_of, main_steps_of,
    values_of,
};
pub use super::presentation::{PlotSpec, ReportSpec};
use crate::run::record::GreedyPairs;

/// A parsed sweep config.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// The maps' names: a file as written in the config, a generated map by its label.
    pub maps: Vec<String>,
    /// Where each map comes from: its path to open, or its generator's parameters.
    pub map_sources: Vec<MapSource>,
    /// Whether `map` was written as a list (or a generated map with a list of values).
    pub map_is_axis: bool,
    /// Per parameter of [`PARAMS`], in that order: its values (one for a scalar or an absent key) and
    /// whether it was written as a list.
    pub values: Vec<(Vec<RawValue>, bool)>,
    /// Seeds per grid point.
    pub seeds: u64,
    /// The base seed of every run.
    pub base_seed: u64,
    /// Bootstrap resamples per confidence interval (for the bootstrap intervals).
    pub bootstrap: u64,
    /// The interval of the mean over seeds in `summary.csv` and on the figures.
    pub interval: MeanInterval,
    /// How to draw the curves (`None` if the config has no `[plot]` table).
    pub plot: Option<PlotSpec>,
    /// What its report compares (`None` if the config has no `[report]` table).
    pub report: Option<ReportSpec>,
    /// The main phase's length in real steps, the same at every grid point: a point's `steps` is then
    /// its pre-training budget (`pretrain` x 1000) plus this, so that runs of different P get equal main
    /// phases (`steps` is not given then).
    pub main_steps: Option<u64>,
    /// The format of the per-window rows.
    pub format: RunsFormat,
    /// The pairs of each run's greedy score (`greedy`: 0, the default, none; N pairs; or "all").
    pub greedy: GreedyPairs,
}

/// One point of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    /// The point's number, in the grid's order.
    pub index: usize,
    /// Which of [`SweepSpec::maps`].
    pub map: usize,
    /// The run parameters at the point.
    pub config: RunConfig,
}

impl SweepSpec {
    /// Reads a config file. Errors name the file and the key.
    pub fn load(path: &Path) -> Result<SweepSpec, ConfigError> {
        let bad = |m: String| ConfigError::new(path.display().to_string(), m);
        let bytes = read_input(path, MAX_CONFIG_BYTES, "the sweep config").map_err(|e| bad(e.reason()))?;
        let text = String::from_utf8(bytes).map_err(|_| bad("the sweep config is not UTF-8 text (TOML)".into()))?;
        SweepSpec::parse(&text, Path::new(""))
            .map_err(|e| ConfigError::new(format!("{}: {}", path.display(), e.key), e.message))
    }

    /// Parses config text; relative map paths are resolved against `base`.
    pub fn parse(text: &str, base: &Path) -> Result<SweepSpec, ConfigError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::new("toml", e.to_string().trim_end().to_string()))?;
        check_keys(&table)?;

        let super::maps::ParsedMaps {
            maps,
            axis: map_is_axis,
            unchecked: unchecked_maps,
        } = match table.get("map") {
            None => {
                return Err(ConfigError::new(
                    "map",
                    "missing: give the map file, e.g. map = \"maps/paper-fig4.txt\", or a generated map, e.g. \
                     map = { generate = { size = 24, landmarks = 12, seed = [1, 2, 3] } }",
                ));
            }
            Some(v) => super::maps::parse_maps(v, base)?,
        };
        let (maps, map_sources) = maps.into_iter().unzip();

        let defaults = RunConfig::default();
        let mut values = Vec::with_capacity(PARAMS.len());
        for p in PARAMS {
            match table.get(p.name) {
                None => values.push((vec![(p.get)(&defaults)], false)),
                Some(v) => {
                    let (vals, axis) = values_of(p.name, v)?;
                    check_values(p, &vals, axis)?;
                    values.push((vals, axis));
                }
            }
        }

        let scalar = |key: &str, default: u64, min: u64| -> Result<u64, ConfigError> {
            match table.get(key) {
                None => Ok(default),
                Some(toml::Value::Integer(i)) if *i >= min as i64 => Ok(*i as u64),
                Some(other) => Err(ConfigError::new(
                    key,
                    format!("expected a single integer of at least {min}, got {other}"),
                )),
            }
        };
        let main_steps = main_steps_of(&table)?;
        let spec = SweepSpec {
            main_steps,
            maps,
            map_sources,
            map_is_axis,
            values,
            seeds: scalar("seeds", 10, 1)?,
            base_seed: scalar("base_seed", DEFAULT_BASE_SEED, 0)?,
            bootstrap: scalar("bootstrap", DEFAULT_BOOTSTRAP, 1)?,
            interval: interval_of(&table)?,
            format: RunsFormat::from_config(table.get("format"))?,
            greedy: greedy_of(&table)?,
            plot: match table.get("plot") {
                None => None,
                Some(v) => Some(
                    PlotSpec::deserialize(v.clone())
                        .map_err(|e| ConfigError::new("plot", e.to_string().trim_end().to_string()))?,
                ),
            },
            report: match table.get("report") {
                None => None,
                Some(v) => Some(
                    ReportSpec::deserialize(v.clone())
                        .map_err(|e| ConfigError::new("report", e.to_string().trim_end().to_string()))?,
                ),
            },
        };
        // Check every point now, so that no run starts before every bad value is known.
        super::bounds::Sizes {
            maps: spec.maps.len(),
            values: &spec.values,
            axes: spec.axes(),
            seeds: spec.seeds,
            bootstrap: spec.bootstrap,
        }
        .check()?;
        if let Some(plot) = &spec.plot {
            super::bounds::check_plot_text(plot)?;
        }
        if let Some(report) = &spec.report {
            report.check()?;
        }
        spec.check_grid(&unchecked_maps)?;
        Ok(spec)
    }

    /// The checks of the whole grid, cheapest first: every point's values, the size of the manifest
    /// that lists them, and last the generated maps, each made once (the costly part).
    fn check_grid(&self, unchecked_maps: &[super::maps::Unchecked]) -> Result<(), ConfigError> {
        for point in self.points() {
            // With main_steps a point's steps are P x 1000 + main_steps, saturated by `points`: a sum past
            // 64 bits must be refused here, not run as 2^64 - 1 steps.
            if let Some(main) = self.main_steps
                && point
                    .config
                    .pretrain
                    .checked_mul(1000)
                    .and_then(|p| p.checked_add(main))
                    .is_none()
            {
                let e = ConfigError::new(
                    "pretrain",
                    format!(
                        "with main_steps = {main}, the run's steps (P x 1000 + main_steps) pass the largest step count \
                         ({}): P is at most {}",
                        u64::MAX,
                        (u64::MAX - main) / 1000
                    ),
                );
                return Err(self.locate(e, &point));
            }
            point.config.validate().map_err(|e| self.locate(e, &point))?;
            if self.greedy != GreedyPairs::Off {
                point.config.check_greedy().map_err(|e| self.locate(e, &point))?;
            }
        }
        let resolved = toml::to_string(&self.resolved()).expect("a table serialises");
        super::bounds::check_manifest_size(resolved.len(), self.maps.iter())?;
        super::maps::check_generated(unchecked_maps)
    }

    /// Which columns the sweep's CSVs have: a generated map's parameters if any map is generated, and
    /// the parameters written only where used ([`Presence::WhenUsed`]) if any run gives one of them a
    /// value other than its default.
    pub fn layout(&self) -> ParamLayout {
        let generator = self.map_sources.iter().any(|m| matches!(m, MapSource::Generated(_)));
        let defaults = RunConfig::default();
        let methods =
            self.values.iter().zip(PARAMS).any(|((vals, _), p)| {
                p.presence == Presence::WhenUsed && vals.iter().any(|v| *v != (p.get)(&defaults))
            });
        ParamLayout { generator, methods }
    }

    /// The parameter columns of a grid point, as rows hold them in memory (every parameter).
    pub fn columns(&self, point: &GridPoint) -> ParamColumns {
        let name = &self.maps[point.map];
        if self.layout().generator {
            ParamColumns::with_generator(name, self.map_sources[point.map].columns(), &point.config)
        } else {
            ParamColumns::of(name, &point.config)
        }
    }

    /// The number of grid points.
    pub fn n_points(&self) -> usize {
        self.maps.len() * self.values.iter().map(|(v, _)| v.len()).product::<usize>()
    }

    /// The number of runs: grid points times seeds.
    pub fn n_runs(&self) -> u64 {
        self.n_points() as u64 * self.seeds
    }

    /// The sweep's maps, loaded (a generated one made again from its seed), by map index.
    pub(crate) fn mazes(&self) -> Result<Vec<crate::world::Maze>, crate::world::MapError> {
        self.map_sources.iter().map(|source| source.load()).collect()
    }

    /// The id of seed `seed` of grid point `point` ([`RunId::of`], with this sweep's seeds).
    pub fn run_id(&self, point: usize, seed: u64) -> RunId {
        RunId::of(point, seed, self.seeds)
    }

    /// Every run's id, in order.
    pub fn run_ids(&self) -> impl Iterator<Item = RunId> + Clone + use<> {
        (0..self.n_runs()).map(RunId)
    }

    /// Whether run `run_id` is one of this sweep's.
    pub fn has_run(&self, run_id: RunId) -> bool {
        run_id.0 < self.n_runs()
    }

    /// The grid point of run `run_id`.
    pub fn point_of(&self, run_id: RunId) -> usize {
        run_id.point(self.seeds)
    }

    /// The seed index of run `run_id` (its [`RunSeed::index`](crate::run::RunSeed::index)).
    pub fn seed_of(&self, run_id: RunId) -> u64 {
        run_id.seed(self.seeds)
    }

    /// The grid points in order: map slowest, then the parameters in [`PARAMS`] order, the last fastest.
    pub fn points(&self) -> impl Iterator<Item = GridPoint> + '_ {
        (0..self.n_points()).map(move |index| {
            let (map, picks) = self.picks(index);
            let mut config = RunConfig::default();
            for (((vals, _), p), &k) in self.values.iter().zip(PARAMS).zip(&picks) {
                (p.set)(&mut config, &vals[k]).expect("values were type-checked when parsed");
            }
            if let Some(main) = self.main_steps {
                config.steps = config.pretrain.saturating_mul(1000).saturating_add(main);
            }
            GridPoint { index, map, config }
        })
    }

    /// Which map and which value of each parameter grid point `index` takes.
    pub(crate) fn picks(&self, index: usize) -> (usize, Vec<usize>) {
        let mut rest = index;
        let mut picks = vec![0; self.values.len()];
        for (k, (vals, _)) in self.values.iter().enumerate().rev() {
            picks[k] = rest % vals.len();
            rest /= vals.len();
        }
        (rest, picks)
    }

    /// The names of the keys written as lists: the axes of the grid (`map` first if it is one).
    pub fn axes(&self) -> Vec<&'static str> {
        let mut axes = Vec::new();
        if self.map_is_axis {
            axes.push("map");
        }
        for ((_, axis), p) in self.values.iter().zip(PARAMS) {
            if *axis {
                axes.push(p.name);
            }
        }
        axes
    }

    /// The resolved config as a TOML table: every key, a list where the config had one, else a scalar.
    /// Two sweeps with equal tables run the same runs.
    pub(crate) fn resolved(&self) -> toml::Table {
        let mut t = toml::Table::new();
        let list_or_scalar = |vals: Vec<toml::Value>, axis: bool| {
            if axis {
                toml::Value::Array(vals)
            } else {
                vals.into_iter().next().expect("one value")
            }
        };
        t.insert(
            "map".into(),
            list_or_scalar(
                self.maps
                    .iter()
                    .zip(&self.map_sources)
                    .map(|(name, source)| super::maps::resolved(name, source))
                    .collect(),
                self.map_is_axis,
            ),
        );
        t.insert("seeds".into(), toml::Value::Integer(self.seeds as i64));
        t.insert("base_seed".into(), toml::Value::Integer(self.base_seed as i64));
        t.insert("bootstrap".into(), toml::Value::Integer(self.bootstrap as i64));
        t.insert("interval".into(), toml::Value::String(self.interval.name().into()));
        let methods = self.layout().methods;
        for ((vals, axis), p) in self.values.iter().zip(PARAMS) {
            // With main_steps, each point's steps follow from it (and steps was not given).
            if p.name == "steps" && self.main_steps.is_some() {
                continue;
            }
            // Only where used: a sweep of the paper's agent is the sweep it was before the baselines.
            if p.presence == Presence::WhenUsed && !methods {
                continue;
            }
            t.insert(
                p.name.into(),
                list_or_scalar(vals.iter().map(RawValue::to_toml).collect(), *axis),
            );
        }
        // Only where asked: a sweep of an older rgoal, without the key, is the same sweep.
        match self.greedy {
            GreedyPairs::Off => {}
            GreedyPairs::All => {
                t.insert("greedy".into(), toml::Value::String("all".into()));
            }
            GreedyPairs::Sample(n) => {
                t.insert("greedy".into(), toml::Value::Integer(n as i64));
            }
        }
        if let Some(main) = self.main_steps {
            t.insert("main_steps".into(), toml::Value::Integer(main as i64));
        }
        // Only where it is not the default, so that the manifests of CSV sweeps stay as they were.
        if self.format != RunsFormat::Csv {
            t.insert("format".into(), toml::Value::String(self.format.name().into()));
        }
        if let Some(plot) = &self.plot {
            t.insert(
                "plot".into(),
                toml::Value::try_from(plot).expect("a plot spec serialises"),
            );
        }
        if let Some(report) = &self.report {
            t.insert(
                "report".into(),
                toml::Value::try_from(report).expect("a report spec serialises"),
            );
        }
        t
    }

    /// Names the value of a point's error by its key, and its place in the list for an axis.
    fn locate(&self, e: ConfigError, point: &GridPoint) -> ConfigError {
        match PARAMS.iter().position(|p| p.name == e.key) {
            Some(k) => ConfigError::new(
                index_key(&e.key, self.values[k].1, self.picks(point.index).1[k]),
                e.message,
            ),
            None => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepSpec, ConfigError> {
        SweepSpec::parse(text, Path::new("base"))
    }

    #[test]
    fn scalars_fix_and_lists_make_axes() {
        let spec =
            parse("map = \"m.txt\"\nsteps = 1000\nbin = 100\nseeds = 3\ndepth = [0, 4]\nbeta = [0.5, 1, 2]\n").unwrap();
        assert_eq!(spec.n_points(), 6);
        assert_eq!(spec.n_runs(), 18);
        assert_eq!(spec.axes(), vec!["depth", "beta"]);
        assert_eq!(spec.map_sources, vec![MapSource::File("base/m.txt".into())]);
        let grid: Vec<(u32, f32, u64)> = spec
            .points()
            .map(|p| (p.config.depth, p.config.beta, p.config.steps))
            .collect();
        // PARAMS order: depth before beta, so beta varies fastest.
        assert_eq!(
            grid,
            vec![
                (0, 0.5, 1000),
                (0, 1.0, 1000),
                (0, 2.0, 1000),
                (4, 0.5, 1000),
                (4, 1.0, 1000),
                (4, 2.0, 1000)
            ]
        );
        assert!(spec.points().all(|p| p.config.alpha == 0.1 && p.config.bin == 100));
    }

    #[test]
    fn map_lists_are_the_slowest_axis() {
        let spec = parse("map = [\"a.txt\", \"b.txt\"]\ndepth = [1, 2]\n").unwrap();
        let grid: Vec<(usize, u32)> = spec.points().map(|p| (p.map, p.config.depth)).collect();
        assert_eq!(grid, vec![(0, 1), (0, 2), (1, 1), (1, 2)]);
        assert_eq!(spec.axes(), vec!["map", "depth"]);
        assert_eq!(spec.seeds, 10);
        assert_eq!(spec.base_seed, DEFAULT_BASE_SEED);
    }

    #[test]
    fn errors_name_the_key() {
        let err = |text: &str| parse(text).unwrap_err();
        assert_eq!(err("map = \"m\"\ndeth = 3\n").key, "deth");
        assert!(err("map = \"m\"\ndeth = 3\n").message.contains("unknown key"));
        assert_eq!(err("depth = 3\n").key, "map");
        assert_eq!(err("map = \"m\"\ndepth = \"four\"\n").key, "depth");
        assert_eq!(err("map = \"m\"\ndepth = [1, 2.5]\n").key, "depth[1]");
        assert_eq!(err("map = \"m\"\ndepth = []\n").key, "depth");
        assert_eq!(err("map = \"m\"\nalpha = [0.1, 0.5, 2.0]\n").key, "alpha[2]");
        assert_eq!(err("map = \"m\"\nalpha = nan\n").key, "alpha");
        assert_eq!(err("map = \"m\"\nbeta = -inf\n").key, "beta");
        assert_eq!(err("map = \"m\"\nseeds = 0\n").key, "seeds");
        assert_eq!(err("map = \"m\"\nseeds = [1, 2]\n").key, "seeds");
        assert_eq!(err("map = \"m\"\nsteps = 0\n").key, "steps");
        assert_eq!(err("map = \"m\"\nsteps = 100\nbin = 1000\n").key, "bin");
        assert_eq!(err("map = \"m\"\ndepth = [[1]]\n").key, "depth[0]");
        assert_eq!(err("map = 3\n").key, "map");
        assert_eq!(err("map = \"m\"\ndepth = 1\ndepth = 2\n").key, "toml");
    }

    /// `depth = [4, 4]` ran every seed twice, and `plot` then refused the sweep's own summary.
    #[test]
    fn a_value_twice_in_an_axis_is_refused_by_its_place() {
        let err = |text: &str| parse(text).unwrap_err();
        let e = err("map = \"m\"\ndepth = [4, 4]\n");
        assert_eq!(e.key, "depth[1]");
        assert!(e.message.contains("depth[0] again"), "{}", e.message);
        assert_eq!(err("map = \"m\"\nalpha = [0.5, 1, 1.0]\n").key, "alpha[2]");
        assert_eq!(err("map = \"m\"\nbeta = [0.0, -0.0]\n").key, "beta[1]");
        assert!(parse("map = \"m\"\nbeta = [0.0, 0.5]\n").is_ok());
    }

    /// `legend = "S={dpeth}"` was printed literally in every label.
    #[test]
    fn an_unknown_legend_placeholder_is_refused_by_name() {
        let e = parse("map = \"m\"\n[plot]\nlegend = \"S={dpeth}\"\n").unwrap_err();
        assert_eq!(e.key, "plot.legend");
        assert!(
            e.message.contains("unknown placeholder {dpeth}") && e.message.contains("depth"),
            "{}",
            e.message
        );
        assert!(parse("map = \"m\"\n[plot]\nlegend = \"S = {depth}, {map}\"\n").is_ok());
        assert_eq!(
            parse("map = \"m\"\n[plot]\nlegend = \"S = {depth\"\n").unwrap_err().key,
            "plot.legend"
        );
    }

    #[test]
    fn resolved_config_round_trips() {
        let spec =
            parse("map = \"m.txt\"\nseeds = 2\ndepth = [0, 4]\nalpha = 0.2\n[plot]\ntitle = \"T\"\nlegend = \"S = {depth}\"\n")
                .unwrap();
        assert_eq!(spec.plot.as_ref().unwrap().legend.as_deref(), Some("S = {depth}"));
        let text = toml::to_string(&spec.resolved()).unwrap();
        let again = SweepSpec::parse(&text, Path::new("base")).unwrap();
        assert_eq!(again, spec);
        assert_eq!(spec.resolved()["alpha"], toml::Value::Float(0.2));
        assert_eq!(spec.resolved()["init_noise"], toml::Value::Float(0.01));
    }
}
