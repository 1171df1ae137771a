//! The numbers a figure draws, for `plot --data FILE.csv|FILE.json`: one row per point (a window of a
//! curve, a value of a parameter, a heat-map cell), as a data frame takes them (`analysis::tidy`): each axis
//! the point stands at its own column (the facet's, the line's, x's, and the compared value's), then
//! `baseline, metric, statistic, estimate, low, high, n_runs, n_baseline, n_maps, n_seeds, interval`, and
//! last the point's `series` (its legend label). Pure functions from the rows to the file's bytes.

use serde::Serialize;

use crate::analysis::tidy::{Tidy, TidyRow};

/// One point of a figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drawn {
    /// The panel's title (empty in a figure of one panel).
    pub panel: String,
    /// The series' legend label (a heat map's row: `y = value`).
    pub series: String,
    /// The point's x: a real step count, or a parameter's value as written in the CSV.
    pub x: String,
    /// The axes the point stands at, each with its value: the facet's, the line's, x's (`step` for a
    /// learning curve) and, for an effect, the compared axis's.
    pub keys: Vec<(String, String)>,
    /// What the number is: `mean`, or an effect's `ratio` or `difference`.
    pub statistic: String,
    /// The per-run metric (`episodes_per_step` for a learning curve).
    pub metric: String,
    /// The value an effect is against (empty for a mean).
    pub baseline: String,
    /// The value drawn.
    pub estimate: f64,
    /// The interval drawn around the estimate (none for a heat-map cell).
    pub low: Option<f64>,
    /// The high end of the interval drawn.
    pub high: Option<f64>,
    /// The runs behind the point (of the value, for an effect).
    pub n: usize,
    /// The baseline's runs behind an effect's point.
    pub n_baseline: Option<usize>,
    /// The maps (layouts) the runs are on.
    pub n_maps: usize,
    /// The seeds among them (per map).
    pub n_seeds: usize,
    /// How the interval was computed.
    pub method: String,
}

impl Drawn {
    /// A mean drawn at `x` of `series` (in `panel`), of `n` runs on `n_maps` maps: its keys, metric,
    /// interval, seeds and method set by the builder's fields.
    pub(crate) fn mean(
        panel: &str,
        series: &str,
        x: &str,
        estimate: f64,
        interval: Option<(f64, f64)>,
        n: usize,
    ) -> Drawn {
        Drawn {
            panel: panel.to_string(),
            series: series.to_string(),
            x: x.to_string(),
            keys: Vec::new(),
            statistic: "mean".into(),
            metric: String::new(),
            baseline: String::new(),
            estimate,
            low: interval.map(|i| i.0),
            high: interval.map(|i| i.1),
            n,
            n_baseline: None,
            n_maps: 1,
            n_seeds: n,
            method: String::new(),
        }
    }
}

/// The points as a table: each key of any point a column (in order of first appearance), a point's
/// missing key empty, and the points' series last.
pub fn table(points: &[Drawn]) -> Tidy {
    let mut keys: Vec<String> = Vec::new();
    for p in points {
        for (k, _) in &p.keys {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut t = Tidy::new(keys);
    for p in points {
        t.push(
            &p.keys,
            TidyRow {
                keys: Vec::new(),
                baseline: p.baseline.clone(),
                metric: p.metric.clone(),
                statistic: p.statistic.clone(),
                estimate: p.estimate,
                low: p.low,
                high: p.high,
                n_runs: p.n,
                n_baseline: p.n_baseline,
                n_maps: p.n_maps,
                n_seeds: p.n_seeds,
                method: p.method.clone(),
            },
        );
    }
    t
}

/// The points as CSV: [`table`]'s columns, then `series`.
pub fn to_csv(points: &[Drawn]) -> Vec<u8> {
    let series: Vec<String> = points.iter().map(|p| p.series.clone()).collect();
    table(points).to_csv_with(Some(("series", &series)))
}

/// The points as a JSON array of objects with the CSV's columns (`null` for a number a point lacks).
pub fn to_json(points: &[Drawn]) -> Vec<u8> {
    let mut rows = table(points).to_json();
    if let Some(rows) = rows.as_array_mut() {
        for (r, p) in rows.iter_mut().zip(points) {
            r["series"] = serde_json::Value::String(p.series.clone());
        }
    }
    let mut out = serde_json::to_vec_pretty(&rows).expect("points serialise");
    out.push(b'\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> Vec<Drawn> {
        let mut a = Drawn::mean("think = 0", "depth=4, \"quoted\"", "8", 0.5, Some((0.25, 0.75)), 30);
        a.keys = vec![
            ("think".into(), "0".into()),
            ("depth".into(), "4".into()),
            ("alpha".into(), "8".into()),
        ];
        a.metric = "final".into();
        a.method = "t".into();
        let mut b = Drawn::mean("", "y = 2", "0.1", 1743333.3333, None, 5);
        b.keys = vec![("alpha".into(), "0.1".into())];
        b.metric = "final".into();
        vec![a, b]
    }

    #[test]
    fn csv_has_a_column_per_key_then_the_tidy_columns_and_quotes_what_needs_it() {
        let text = String::from_utf8(to_csv(&points())).unwrap();
        assert_eq!(
            text,
            "think,depth,alpha,baseline,metric,statistic,estimate,low,high,n_runs,n_baseline,n_maps,n_seeds,interval,series\n\
             0,4,8,,final,mean,0.5,0.25,0.75,30,,1,30,t,\"depth=4, \"\"quoted\"\"\"\n\
             ,,0.1,,final,mean,1743333.3333,,,5,,1,5,,y = 2\n"
        );
    }

    #[test]
    fn json_is_an_array_of_the_same_rows() {
        let v: serde_json::Value = serde_json::from_slice(&to_json(&points())).unwrap();
        assert_eq!(v[0]["series"], "depth=4, \"quoted\"");
        assert_eq!(v[0]["think"], "0");
        assert_eq!(v[1]["low"], serde_json::Value::Null);
        assert_eq!(v[1]["n_runs"], 5);
    }
}
