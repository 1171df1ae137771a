//! The words of a figure of sweep directories that depend on what it draws: a legend template filled in
//! per series (and made to tell apart series it would give one label), and the title, note and y label
//! of learning curves over layouts.

use super::drawn::Drawn;
use super::plotted::{Figure, Plotted};
use crate::analysis::select::distinct;
use crate::export::sweep::SummaryRow;
use crate::plot::CurveFigure;

/// Gives each series of a final or effect figure the legend `template` with each `{key}` replaced by the
/// series' value of key (from its numbers' columns: a key that is constant along the series). Where a
/// `{key}` names a key the series do not hold one value of (the x axis), the default labels stay, and
/// the figure's note says why.
pub(crate) fn relabel(plotted: &mut Plotted, template: &str) {
    let mut labels: Vec<(String, String)> = Vec::new();
    let mut unfilled: Option<String> = None;
    for d in &plotted.data {
        if labels.iter().any(|(old, _)| *old == d.series) {
            continue;
        }
        let rows: Vec<&Drawn> = plotted.data.iter().filter(|x| x.series == d.series).collect();
        let mut out = template.to_string();
        for (k, v) in &d.keys {
            if rows.iter().all(|r| r.keys.iter().any(|(k2, v2)| k2 == k && v2 == v)) {
                out = out.replace(&format!("{{{k}}}"), v);
            }
        }
        if let Some(open) = out.find('{').filter(|&i| out[i..].contains('}')) {
            let key = &out[open + 1..open + out[open..].find('}').unwrap_or(0)];
            unfilled = Some(key.to_string());
            break;
        }
        labels.push((d.series.clone(), out));
    }
    tell_apart(&mut labels, &plotted.data);
    let figures: Vec<&mut CurveFigure> = match &mut plotted.figure {
        Figure::Curves(f) => vec![f],
        Figure::Panels(p) => p.panels.iter_mut().collect(),
        Figure::Grid(_) => return,
    };
    if let Some(key) = unfilled {
        let why = format!("the legend template's {{{key}}} is not one value along a series: default labels");
        for f in figures {
            f.note = Some(f.note.take().map_or(why.clone(), |n| format!("{n}; {why}")));
        }
        return;
    }
    for f in figures {
        for s in &mut f.series {
            if let Some((_, new)) = labels.iter().find(|(old, _)| *old == s.label) {
                s.label = new.clone();
            }
        }
    }
    for d in &mut plotted.data {
        if let Some((_, new)) = labels.iter().find(|(old, _)| *old == d.series) {
            d.series = new.clone();
        }
    }
}

/// Adds to the new labels that several series share (a template that leaves out a varying key, "T =
/// {think}" with a line per depth too) the keys that tell those series apart, as `, key=value`: each a
/// key constant along each series of the group.
fn tell_apart(labels: &mut [(String, String)], data: &[Drawn]) {
    let constant = |series: &str| -> Vec<(String, String)> {
        let rows: Vec<&Drawn> = data.iter().filter(|d| d.series == series).collect();
        rows.first().map_or(Vec::new(), |first| {
            first
                .keys
                .iter()
                .filter(|(k, v)| rows.iter().all(|r| r.keys.iter().any(|(k2, v2)| k2 == k && v2 == v)))
                .cloned()
                .collect()
        })
    };
    let news: Vec<String> = labels.iter().map(|(_, n)| n.clone()).collect();
    for new in distinct(news.iter().map(String::as_str)) {
        let group: Vec<usize> = (0..labels.len()).filter(|&k| news[k] == new).collect();
        if group.len() < 2 {
            continue;
        }
        let consts: Vec<Vec<(String, String)>> = group.iter().map(|&k| constant(&labels[k].0)).collect();
        let keys: Vec<&str> = consts[0].iter().map(|(k, _)| k.as_str()).collect();
        let value = |m: usize, key: &str| {
            consts[m]
                .iter()
                .find(|(k, _)| k == key)
                .map_or(String::new(), |(_, v)| v.clone())
        };
        let telling: Vec<String> = crate::analysis::select::telling_keys(group.len(), &keys, value)
            .into_iter()
            .map(str::to_string)
            .collect();
        for (m, &k) in group.iter().enumerate() {
            for key in &telling {
                labels[k].1.push_str(&format!(", {key}={}", value(m, key)));
            }
        }
    }
}

/// Says on curves over layouts what they are: their title's count is of layouts and seeds, their band
/// an interval over layouts.
pub(crate) fn over_layouts_labels(plotted: &mut Plotted, rows: &[SummaryRow], seeds: u64) {
    let layouts = rows.iter().map(|r| r.n).max().unwrap_or(0);
    let fewest = rows.iter().map(|r| r.n).min().unwrap_or(0);
    let y_label = "episodes per step (mean over layouts, 95% t interval over layouts)";
    let count = format!("{layouts} layouts x {seeds} seeds");
    let note = format!(
        "maps as replicates: each curve the mean over {count} of its layouts' means, its band Student's t over \
         layouts (df = {})",
        fewest.saturating_sub(1)
    );
    for d in &mut plotted.data {
        (d.n_maps, d.n_seeds) = (d.n, seeds as usize);
        d.n = d.n_maps * d.n_seeds;
        d.method = "Student's t on the layout means".into();
    }
    match &mut plotted.figure {
        Figure::Curves(f) => {
            f.title = retitle(&f.title, &count);
            f.note = Some(note);
            f.y_label = y_label.into();
        }
        Figure::Panels(p) => {
            p.title = retitle(&p.title, &count);
            p.note = Some(note);
            for f in &mut p.panels {
                f.y_label = y_label.into();
            }
        }
        Figure::Grid(_) => {}
    }
}

/// A curves figure's title with its count of seeds replaced by `count`.
fn retitle(title: &str, count: &str) -> String {
    match title.rsplit_once(" (") {
        Some((t, rest)) if rest.ends_with("seeds)") => format!("{t} ({count})"),
        _ => format!("{title} ({count})"),
    }
}
