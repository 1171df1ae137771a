//! Numbers as a data frame takes them (`compare --csv`, the `rows` of `compare --json`, `plot --data`):
//! one row per (stratum, value, statistic), every axis and generator setting its own column, then the
//! same columns everywhere: `baseline, metric, statistic, estimate, low, high, n_runs, n_baseline, n_maps,
//! n_seeds, interval`. pandas, polars or seaborn read it as it is: `pd.read_csv(F)`, then
//! `sns.pointplot(data=df[df.statistic == "ratio"], x="map_width", y="estimate", hue="depth")`.

use serde::Serialize;

use super::compare::{Compared, Comparison, Group};
use super::contrast::Contrast;

/// The columns after the key columns, in order.
pub const COLUMNS: [&str; 11] = [
    "baseline",
    "metric",
    "statistic",
    "estimate",
    "low",
    "high",
    "n_runs",
    "n_baseline",
    "n_maps",
    "n_seeds",
    "interval",
];

/// A table of numbers: its key columns, and its rows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tidy {
    /// The key columns (axes and generator settings), in order.
    pub keys: Vec<String>,
    /// The rows.
    pub rows: Vec<TidyRow>,
}

/// One number with what it is of.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TidyRow {
    /// Each key column's value here (empty where the row has none), as [`Tidy::keys`].
    pub keys: Vec<String>,
    /// What the number compares against: the baseline value of the axis compared (or, for a contrast,
    /// the baseline and the contrast key's first level); empty for a number of one setting.
    pub baseline: String,
    /// The per-run metric (or, for a learning curve, `episodes_per_step`).
    pub metric: String,
    /// `mean`, `iqm`, `p_improvement`, `difference`, `ratio`, `difference_of_differences` or
    /// `ratio_of_ratios`.
    pub statistic: String,
    /// The number.
    pub estimate: f64,
    /// Its 95% interval's low end (none for a number without one).
    pub low: Option<f64>,
    /// Its 95% interval's high end.
    pub high: Option<f64>,
    /// The runs the number rests on (of the value, for a comparison).
    pub n_runs: usize,
    /// The baseline's runs, for a comparison.
    pub n_baseline: Option<usize>,
    /// The maps (layouts) the runs are on.
    pub n_maps: usize,
    /// The distinct seeds among the runs.
    pub n_seeds: usize,
    /// How the interval was computed (the column `interval`: `method` is a run parameter's).
    #[serde(rename = "interval")]
    pub method: String,
}

impl Tidy {
    /// A table of key columns `keys`, its rows added with [`Tidy::push`].
    pub fn new(keys: Vec<String>) -> Tidy {
        Tidy { keys, rows: Vec::new() }
    }

    /// Adds a row whose keys are `keys` (by name; a column it lacks is empty).
    pub fn push(&mut self, keys: &[(String, String)], row: TidyRow) {
        let mut row = row;
        row.keys = self
            .keys
            .iter()
            .map(|k| {
                keys.iter()
                    .find(|(n, _)| n == k)
                    .map_or(String::new(), |(_, v)| v.clone())
            })
            .collect();
        self.rows.push(row);
    }

    /// The header: the key columns, then [`COLUMNS`].
    pub fn header(&self) -> Vec<String> {
        self.keys
            .iter()
            .cloned()
            .chain(COLUMNS.iter().map(|c| c.to_string()))
            .collect()
    }

    /// The table as CSV, a header first; a number a row lacks is an empty field.
    pub fn to_csv(&self) -> Vec<u8> {
        self.to_csv_with(None)
    }

    /// [`Tidy::to_csv`] with a last column `(name, a value per row)`.
    pub fn to_csv_with(&self, last: Option<(&str, &[String])>) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let field = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let mut write = || -> csv::Result<()> {
            let mut header = self.header();
            header.extend(last.map(|(n, _)| n.to_string()));
            w.write_record(header)?;
            for (i, r) in self.rows.iter().enumerate() {
                let mut record = r.keys.clone();
                record.extend([
                    r.baseline.clone(),
                    r.metric.clone(),
                    r.statistic.clone(),
                    r.estimate.to_string(),
                    field(r.low),
                    field(r.high),
                    r.n_runs.to_string(),
                    r.n_baseline.map_or(String::new(), |n| n.to_string()),
                    r.n_maps.to_string(),
                    r.n_seeds.to_string(),
                    r.method.clone(),
                ]);
                record.extend(last.map(|(_, values)| values[i].clone()));
                w.write_record(record)?;
            }
            w.flush()?;
            Ok(())
        };
        write().expect("writing CSV to memory cannot fail");
        w.into_inner().expect("a flushed writer to memory")
    }

    /// The table as a JSON array of flat objects with the CSV's columns (`null` for a number a row lacks).
    pub fn to_json(&self) -> serde_json::Value {
        let rows = self
            .rows
            .iter()
            .map(|r| {
                let mut o = serde_json::Map::new();
                for (k, v) in self.keys.iter().zip(&r.keys) {
                    o.insert(k.clone(), serde_json::Value::String(v.clone()));
                }
                let full = serde_json::to_value(r).expect("a row serialises");
                for c in COLUMNS {
                    o.insert(c.to_string(), full[c].clone());
                }
                serde_json::Value::Object(o)
            })
            .collect();
        serde_json::Value::Array(rows)
    }
}

/// The rows of one value of a comparison: its mean and IQM, and against the baseline its probability of
/// improvement, difference and ratio.
fn value_rows(c: &Comparison, v: &Compared, base: Option<&Compared>) -> Vec<TidyRow> {
    let row = |statistic: &str, estimate: f64, low: Option<f64>, high: Option<f64>| TidyRow {
        keys: Vec::new(),
        baseline: c.baseline.clone(),
        metric: c.metric.to_string(),
        statistic: statistic.to_string(),
        estimate,
        low,
        high,
        n_runs: v.n,
        n_baseline: base.map(|b| b.n),
        n_maps: v.maps,
        n_seeds: v.seeds,
        method: c.method.clone(),
    };
    let mut rows = vec![row("mean", v.mean, None, None)];
    if let Some(i) = v.iqm {
        rows.push(row("iqm", i, v.iqm_low, v.iqm_high));
    }
    if let Some(p) = v.p_improvement {
        rows.push(row("p_improvement", p, v.p_low, v.p_high));
    }
    for (name, e) in [("difference", v.difference), ("ratio", v.ratio)] {
        if let Some(e) = e {
            rows.push(row(name, e.estimate, Some(e.low), Some(e.high)));
        }
    }
    rows
}

/// The numbers of comparisons, one per stratum of `within`: a row per (stratum, value, statistic).
pub fn of_groups(groups: &[Group], within: &[String]) -> Tidy {
    let by = groups.first().map_or(String::new(), |g| g.comparison.by.clone());
    let mut keys: Vec<String> = within.to_vec();
    keys.push(by.clone());
    let mut t = Tidy::new(keys);
    for g in groups {
        let c = &g.comparison;
        let base = c.values.iter().find(|v| v.is_baseline);
        for v in &c.values {
            let mut k = g.within.clone();
            k.push((by.clone(), v.value.clone()));
            for r in value_rows(c, v, if v.is_baseline { None } else { base }) {
                t.push(&k, r);
            }
        }
    }
    t
}

/// The numbers of contrasts: the key columns are the strata's, the contrast key's (its level) and the
/// compared axis's (its value); the baseline names the compared axis's baseline and the key's first level.
pub fn of_contrasts(contrasts: &[Contrast], within: &[String], key: &str, by: &str) -> Tidy {
    let mut keys: Vec<String> = within.to_vec();
    keys.push(key.to_string());
    keys.push(by.to_string());
    let mut t = Tidy::new(keys);
    for c in contrasts {
        let mut k = c.within.clone();
        k.push((c.key.clone(), c.level.clone()));
        k.push((c.by.clone(), c.value.clone()));
        for (statistic, e) in [
            ("difference_of_differences", c.difference_of_differences),
            ("ratio_of_ratios", c.ratio_of_ratios),
        ] {
            t.push(
                &k,
                TidyRow {
                    keys: Vec::new(),
                    baseline: format!("{} = {}; {} = {}", c.by, c.baseline, c.key, c.level_baseline),
                    metric: c.metric.clone(),
                    statistic: statistic.to_string(),
                    estimate: e.estimate,
                    low: Some(e.low),
                    high: Some(e.high),
                    n_runs: c.n_runs,
                    n_baseline: Some(c.n_baseline),
                    n_maps: c.n_maps,
                    n_seeds: c.n_seeds,
                    method: c.method.clone(),
                },
            );
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CSV and the JSON hold the same columns in the same order, a missing number empty or null.
    #[test]
    fn a_table_as_csv_and_json() {
        let mut t = Tidy::new(vec!["map_width".into(), "depth".into()]);
        t.push(
            &[("depth".into(), "4".into()), ("map_width".into(), "16".into())],
            TidyRow {
                keys: Vec::new(),
                baseline: "0".into(),
                metric: "final".into(),
                statistic: "ratio".into(),
                estimate: 1.5,
                low: Some(1.25),
                high: Some(1.75),
                n_runs: 10,
                n_baseline: Some(10),
                n_maps: 5,
                n_seeds: 2,
                method: "t, \"quoted\"".into(),
            },
        );
        let csv = String::from_utf8(t.to_csv()).unwrap();
        assert_eq!(
            csv,
            "map_width,depth,baseline,metric,statistic,estimate,low,high,n_runs,n_baseline,n_maps,n_seeds,interval\n\
             16,4,0,final,ratio,1.5,1.25,1.75,10,10,5,2,\"t, \"\"quoted\"\"\"\n"
        );
        let json = t.to_json();
        assert_eq!(json[0]["map_width"], "16");
        assert_eq!(json[0]["low"], 1.25);
        let names: Vec<&String> = json[0].as_object().unwrap().keys().collect();
        assert_eq!(names.len(), 13);
    }
}
