//! The numbers a figure draws, for `plot --data FILE.csv|FILE.json`: one row per point (a window of a
//! curve, a value of a parameter, a heat-map cell), so that a reader can check a point without
//! decoding the picture. Pure functions from the rows to the file's bytes.

use serde::Serialize;

/// One point of a figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Drawn {
    /// The panel's title (empty in a figure of one panel).
    pub panel: String,
    /// The series' legend label (a heat map's row: `y = value`).
    pub series: String,
    /// The point's x: a real step count, or a parameter's value as written in the CSV.
    pub x: String,
    /// The value drawn.
    pub estimate: f64,
    /// The interval drawn around the estimate (none for a heat-map cell).
    pub low: Option<f64>,
    /// The high end of the interval drawn.
    pub high: Option<f64>,
    /// The runs behind the point.
    pub n: usize,
}

/// The columns of the CSV file, in order.
pub(crate) const COLUMNS: [&str; 7] = ["panel", "series", "x", "estimate", "low", "high", "n"];

/// The points as CSV, a header first; an interval a point lacks is an empty field.
pub fn to_csv(points: &[Drawn]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let field = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut write = || -> csv::Result<()> {
        w.write_record(COLUMNS)?;
        for p in points {
            w.write_record([
                p.panel.clone(),
                p.series.clone(),
                p.x.clone(),
                p.estimate.to_string(),
                field(p.low),
                field(p.high),
                p.n.to_string(),
            ])?;
        }
        w.flush()?;
        Ok(())
    };
    write().expect("writing CSV to memory cannot fail");
    w.into_inner().expect("a flushed writer to memory")
}

/// The points as a JSON array of objects with the CSV's columns (`null` for an interval a point lacks).
pub fn to_json(points: &[Drawn]) -> Vec<u8> {
    let mut out = serde_json::to_vec_pretty(points).expect("points serialise");
    out.push(b'\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> Vec<Drawn> {
        vec![
            Drawn {
                panel: "think = 0".into(),
                series: "depth=4, \"quoted\"".into(),
                x: "8".into(),
                estimate: 0.5,
                low: Some(0.25),
                high: Some(0.75),
                n: 30,
            },
            Drawn {
                panel: String::new(),
                series: "y = 2".into(),
                x: "0.1".into(),
                estimate: 1743333.3333,
                low: None,
                high: None,
                n: 5,
            },
        ]
    }

    #[test]
    fn csv_has_the_columns_and_quotes_what_needs_it() {
        let text = String::from_utf8(to_csv(&points())).unwrap();
        assert_eq!(
            text,
            "panel,series,x,estimate,low,high,n\n\
             think = 0,\"depth=4, \"\"quoted\"\"\",8,0.5,0.25,0.75,30\n\
             ,y = 2,0.1,1743333.3333,,,5\n"
        );
    }

    #[test]
    fn json_is_an_array_of_the_same_rows() {
        let v: serde_json::Value = serde_json::from_slice(&to_json(&points())).unwrap();
        assert_eq!(v[0]["series"], "depth=4, \"quoted\"");
        assert_eq!(v[1]["low"], serde_json::Value::Null);
        assert_eq!(v[1]["n"], 5);
    }
}
