//! Studies built on runs and sweeps: the paper's experiments end to end ([`reproduce`]), the
//! learning-curve figure of any sweep directory ([`figure`]), a trained agent's greedy route
//! ([`route`]), which landmarks an agent calls (`landmark_use`), the speed of many agents
//! ([`throughput`]), and whether two runs of one sweep agree ([`agree`]).

pub mod agree;
pub(crate) mod baselines;
mod best;
pub mod compare;
mod compare_stats;
mod compare_view;
pub mod contrast;
pub mod coverage;
pub mod drawn;
pub mod effect;
mod error;
pub(crate) mod experiments;
mod family;
pub mod figure;
mod final_score;
pub mod inputs;
pub(crate) mod landmark_use;
mod layout_curves;
pub(crate) mod metric;
pub(crate) mod plotted;
pub mod reproduce;
pub mod route;
pub(crate) mod select;
pub(crate) mod studies;
mod sweep_curves;
pub mod throughput;
pub mod tidy;
pub(crate) mod variants;

pub use error::StudyError;
