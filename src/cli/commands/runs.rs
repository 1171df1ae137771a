//! The commands of one agent or one map: `run`, `genmap` and `throughput`.

use std::time::Instant;

use crate::cli::args::*;
use crate::cli::error::Error;
use crate::cli::output::{print_result, print_stdout};
use rgoal::base::ConfigError;
use rgoal::base::{check_output, write_file};
use rgoal::export::run::{RunSummary, windows_csv};
use rgoal::probes::throughput::{Engine, throughput};
use rgoal::run::agent_bytes;
use rgoal::run::record::run_record_with;
use rgoal::world::Env;
use rgoal::world::mapgen::{MapSpec, generate};

pub(super) fn cmd_run(args: RunArgs) -> Result<(), Error> {
    let (config, maze) = args.params.load(1)?;
    if args.greedy.is_some_and(|g| g != rgoal::run::record::GreedyPairs::Off) {
        config.check_greedy()?;
    }
    if let Some(out) = &args.out {
        check_output(out, &[&args.params.map])?;
    }

    let q_bytes = agent_bytes(&maze, config.method) as usize;
    let env = Env::new(maze);
    let seed = args.params.seed();
    let t0 = Instant::now();
    let record = run_record_with(&env, &config, seed, args.greedy.unwrap_or_default())?;
    let wall = t0.elapsed().as_secs_f64();
    let result = record.result;

    if let Some(out) = &args.out {
        write_file(out, &windows_csv(&result))?;
    }
    let summary = RunSummary::new(
        args.params.map.display().to_string(),
        config,
        seed,
        &result,
        q_bytes,
        wall,
    );
    if args.json {
        print_stdout(&format!("{}\n", summary.to_json()))
    } else {
        print_stdout(&summary.to_human())
    }
}

pub(super) fn cmd_genmap(args: GenmapArgs) -> Result<(), Error> {
    let spec = MapSpec {
        width: args.width,
        height: args.height,
        landmarks: args.landmarks,
        room: args.room,
        wall_density: args.wall_density,
        seed: args.seed,
    };
    let text = generate(&spec).map_err(ConfigError::as_flag)?;
    match args.out {
        Some(path) => {
            check_output(&path, &[])?;
            write_file(&path, text.as_bytes())?;
            Ok(())
        }
        None => print_stdout(&text),
    }
}

pub(super) fn cmd_throughput(args: ThroughputArgs) -> Result<(), Error> {
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    let agents = args.agents.unwrap_or((2 * threads * args.batch) as u64);
    let (config, maze) = args.params.load(agents.min((threads * args.batch) as u64))?;
    let env = Env::new(maze);
    let engine = if args.reference {
        Engine::Reference
    } else {
        Engine::Kernel
    };
    let report = throughput(
        &env,
        &config,
        agents,
        Some(threads),
        engine,
        args.batch,
        args.params.base_seed,
    )?;
    print_result(args.json, &report, || report.to_human())
}
