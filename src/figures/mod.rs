//! The figures drawn from a sweep directory's data: what `rgoal plot` writes and the report embeds. The
//! numbers are `analysis`'s; this layer chooses what to draw and hands it to `plot`.
//!
//! - `figure`: plot's options, checked against the sweep before anything is drawn.
//! - `labels`: a figure's legend template filled in per series, and the words of curves over layouts.
//! - `plotted`: the three kinds of figure and the numbers each draws.
//! - `sweep_curves` and `layout_curves`: learning curves, over seeds and over layouts.
//! - `final_score`: a per-run metric against a parameter; `heatmap`: its heat map over two.
//! - `effect`: the effect figure (a value's mean over a baseline's, with its interval).
//! - `compare_view`: a comparison's performance profiles and its text table.
//! - `drawn`: the numbers a figure draws, written beside it (`plot --data`).
//! - `best`: the best scores possible on a map, drawn as dashed reference lines.

pub(crate) mod best;
pub(crate) mod compare_view;
pub mod drawn;
pub mod effect;
pub mod figure;
pub(crate) mod final_score;
pub(crate) mod heatmap;
pub(crate) mod labels;
pub(crate) mod layout_curves;
pub(crate) mod plotted;
pub(crate) mod sweep_curves;
