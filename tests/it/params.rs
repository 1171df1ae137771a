//! The run parameters are declared once (`src/run/params.rs`); this checks, parameter by parameter from
//! `PARAMS`, that each one is a flag of `rgoal run`, a key of a sweep config and a CSV column, and that
//! each of these sets or shows the same field. A parameter added to the declaration is checked here
//! without a change to this file, except to give it a value other than its default in `probe()`.

use assert_cmd::Command;
use rgoal::agent::{BetaSchedule, Method, OptionPolicy, Policy, Start, Target, ValueTerm};
use rgoal::export::sweep::RunsRow;
use rgoal::export::{ParamColumns, parse_rows};
use rgoal::run::{PARAMS, RawValue, RunConfig};
use rgoal::sweep::SweepSpec;

const MAP: &str = "maps/paper-fig4.txt";

/// Valid configs between which every parameter differs from its default, so that a flag or key that
/// set nothing would be seen: RGoal with every one of its parameters changed, and a baseline with the
/// baselines' parameters changed (a baseline refuses most of RGoal's switches).
fn probes() -> [RunConfig; 3] {
    [
        probe(),
        baseline_probe(),
        RunConfig {
            depth: 1,
            method: Method::Options,
            options: OptionPolicy::Oracle,
            planning: 0,
            ..baseline_probe()
        },
    ]
}

/// RGoal with every parameter of its own changed.
fn probe() -> RunConfig {
    RunConfig {
        steps: 2_000,
        bin: 500,
        depth: 3,
        think: 1,
        pretrain: 1,
        alpha: 0.2,
        beta: 2.0,
        call_cost: -0.5,
        init_value: -40.0,
        init_noise: 0.02,
        near_distance: 9.0,
        max_episode_steps: 50_000,
        max_episode_virtual: 500_000,
        stack: false,
        policy: Policy::EpsilonGreedy,
        epsilon: 0.2,
        target: Target::QLearning,
        value: ValueTerm::Max,
        start: Start::Anywhere,
        beta_schedule: BetaSchedule::Linear,
        beta_end: 3.0,
        ..RunConfig::default()
    }
}

/// A baseline with the baselines' parameters changed (and what it accepts of RGoal's).
fn baseline_probe() -> RunConfig {
    RunConfig {
        steps: 2_000,
        bin: 500,
        depth: 0,
        alpha: 0.2,
        method: Method::Dyna,
        planning: 3,
        ..RunConfig::default()
    }
}

#[test]
fn the_probes_differ_from_the_defaults_in_every_parameter() {
    let d = RunConfig::default();
    for param in PARAMS {
        assert!(
            probes().iter().any(|p| (param.show)(p) != (param.show)(&d)),
            "give {} a value other than its default in one of probes()",
            param.name
        );
    }
    for p in probes() {
        p.validate().unwrap();
    }
}

#[test]
fn every_parameter_is_a_flag_of_rgoal_run_with_its_help() {
    let help = Command::cargo_bin("rgoal")
        .unwrap()
        .args(["run", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    for p in PARAMS {
        assert!(
            help.contains(&format!("{} <", p.flag())),
            "{} is not in rgoal run --help",
            p.flag()
        );
        let first_words: String = p.doc.split_whitespace().take(4).collect::<Vec<_>>().join(" ");
        assert!(
            help.contains(&first_words),
            "the help of {} lacks its doc {first_words:?}",
            p.flag()
        );
    }
    // And the flags set the fields: rgoal run echoes its config in its JSON.
    for probe in probes() {
        flags_set_the_fields(&probe);
    }
}

fn flags_set_the_fields(probe: &RunConfig) {
    let mut args = vec!["run".to_string(), "--map".into(), MAP.into(), "--json".into()];
    for p in PARAMS {
        args.push(p.flag());
        args.push((p.show)(probe));
    }
    let out = Command::cargo_bin("rgoal").unwrap().args(&args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let echoed: RunConfig = serde_json::from_value(json["config"].clone()).unwrap();
    assert_eq!(&echoed, probe);
}

#[test]
fn every_parameter_is_a_sweep_key_and_a_csv_column() {
    for probe in probes() {
        sweep_keys_set_the_columns(&probe);
    }
}

/// A parameter's value as a config file writes it.
fn toml_value(v: &RawValue) -> toml::Value {
    match v {
        RawValue::Int(i) => toml::Value::Integer(*i),
        RawValue::Float(f) => toml::Value::Float(*f),
        RawValue::Str(s) => toml::Value::String(s.clone()),
        RawValue::Bool(b) => toml::Value::Boolean(*b),
    }
}

fn sweep_keys_set_the_columns(probe: &RunConfig) {
    let mut table = toml::Table::new();
    table.insert("map".into(), toml::Value::String(MAP.into()));
    table.insert("seeds".into(), toml::Value::Integer(1));
    for p in PARAMS {
        table.insert(p.name.into(), toml_value(&(p.get)(probe)));
    }
    let text = toml::to_string(&table).unwrap();
    let spec = SweepSpec::parse(&text, std::path::Path::new("")).unwrap();
    let points: Vec<_> = spec.points().collect();
    assert_eq!(points.len(), 1);
    assert_eq!(&points[0].config, probe);

    // Through the binary: the CSV columns of the run show the values the keys set.
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("probe.toml");
    std::fs::write(&config, &text).unwrap();
    let out = dir.path().join("out");
    let run = Command::cargo_bin("rgoal")
        .unwrap()
        .args(["sweep", "--quiet", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let rows: Vec<RunsRow> = parse_rows(&std::fs::read(out.join("runs.csv")).unwrap(), "runs.csv").unwrap();
    assert_eq!(rows.len(), 4);
    let want = ParamColumns::of(MAP, probe);
    for p in PARAMS {
        assert_eq!(rows[0].params.get(p.name), want.get(p.name), "column {}", p.name);
        assert_eq!(want.get(p.name), Some((p.show)(probe).as_str()));
    }
}
