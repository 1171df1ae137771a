//! The integration tests, one crate (one link of the library) with a module per subject. `cargo test`
//! runs them all; `cargo test --test it MODULE` runs one subject, e.g. `cargo test --test it kernel`.

mod agree;
mod bad_input;
mod cli_run;
mod cli_sweep;
mod common;
mod compare;
mod coverage;
mod determinism;
mod generated;
mod grow;
mod hostile;
mod hostile_args;
mod invariants;
mod journal_truth;
mod kernel;
mod layers;
mod learning;
mod main_phase;
mod maps;
mod numerics;
mod params;
mod parquet;
mod parsers;
mod paths;
mod plot;
mod plot_data;
mod queue;
mod reliability;
mod report;
mod report_outputs;
mod reproduce;
mod schedule;
mod scripts;
mod update;
mod variants;
