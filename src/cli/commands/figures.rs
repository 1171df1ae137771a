//! The commands that draw: `plot`, `maze` and `route`, and the checks of a figure's file name.

use std::path::{Path, PathBuf};

use crate::cli::args::*;
use crate::cli::error::Error;
use crate::cli::output::print_note;
use crate::cli::sweep_dirs::sweep_inputs;
use rgoal::base::ConfigError;
use rgoal::base::{check_output, same_output, write_file};
use rgoal::figures::drawn;
use rgoal::figures::figure::{PlotOptions, plot_sweep_dirs};
use rgoal::plot::Format;
use rgoal::plot::render_maze;
use rgoal::probes::route::{greedy_route, train};
use rgoal::world::{Env, Landmark, Maze};

/// The format of a figure to write to `path`, given as `flag`: its extension's, or an error. Anything
/// else is refused before any work, rather than written as a PNG under another name.
pub(super) fn figure_format(path: &Path, flag: &str) -> Result<Format, ConfigError> {
    Format::of(path).ok_or_else(|| {
        ConfigError::new(
            flag,
            format!(
                "{}: rgoal writes .png and .svg figures; give a file name ending in one of them",
                path.display()
            ),
        )
    })
}

/// Refuses a picture's path that does not end in `.png` before any work (the maze and route pictures
/// are PNG only), rather than writing a PNG under another name.
fn png_path(path: &Path, flag: &str) -> Result<(), ConfigError> {
    match Format::of(path) {
        Some(Format::Png) => Ok(()),
        _ => Err(ConfigError::new(
            flag,
            format!(
                "{}: this picture is written as PNG; give a file name ending in .png",
                path.display()
            ),
        )),
    }
}

pub(super) fn cmd_plot(args: PlotArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let png_path = match (&args.out, args.dirs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [dir]) => dir.join("curves.png"),
        (None, _) => {
            return Err(ConfigError::new(
                "--out",
                "a figure of several directories needs --out FILE (it belongs to none of them)",
            )
            .into());
        }
    };
    let format = figure_format(&png_path, "--out")?;
    // The sweep directories' own files are this command's inputs and the record of the sweeps.
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    check_output(&png_path, &inputs)?;
    let data_format = match &args.data {
        Some(path) => {
            let json = data_format(path)?;
            if same_output(path, &png_path) {
                return Err(ConfigError::new(
                    "--data",
                    format!(
                        "{} is also the figure's file (--out): give the figure's numbers a file of their own",
                        path.display()
                    ),
                )
                .into());
            }
            check_output(path, &inputs)?;
            Some(json)
        }
        None => None,
    };
    let opts = PlotOptions {
        filters: args.filter.clone(),
        facet: args.facet.clone(),
        kind: args.kind.into(),
        x: args.x.clone(),
        y: args.y.clone(),
        metric: args.metric,
        title: args.title.clone(),
        legend: args.legend.clone(),
        by: args.by.clone(),
        baseline: args.baseline.clone(),
        effect: args.effect.into(),
        maps: args.maps.into(),
        log_x: args.log_x,
        log_y: args.log_y,
        interval: args.interval,
        units: args.units.clone(),
        x_scale: args.x_scale.map(Into::into),
        hue: args.hue.clone(),
        style: args.style.clone(),
        row: args.row.clone(),
        col: args.col.clone(),
    };
    let plotted = plot_sweep_dirs(&args.dirs, &opts)?;
    let bytes = plotted.figure.render(format)?;
    write_file(&png_path, &bytes)?;
    print_note(&format!("wrote {}", png_path.display()))?;
    if let (Some(path), Some(json)) = (&args.data, data_format) {
        let bytes = if json {
            drawn::to_json(&plotted.data)
        } else {
            drawn::to_csv(&plotted.data)
        };
        write_file(path, &bytes)?;
        print_note(&format!("wrote {} ({} points)", path.display(), plotted.data.len()))?;
    }
    Ok(())
}

/// Whether `--data FILE` is JSON (else CSV), by its extension.
fn data_format(path: &Path) -> Result<bool, ConfigError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("json") => Ok(true),
        Some("csv") => Ok(false),
        _ => Err(ConfigError::new(
            "--data",
            format!(
                "{} must end in .csv or .json (the format is chosen by the extension)",
                path.display()
            ),
        )),
    }
}

pub(super) fn cmd_maze(args: MazeArgs) -> Result<(), Error> {
    let maze = Maze::load(&args.map)?;
    check_output(&args.out, &[&args.map])?;
    png_path(&args.out, "--out")?;
    let title = format!(
        "{}: {} x {}, {} landmarks",
        args.map.display(),
        maze.width(),
        maze.height(),
        maze.n_landmarks()
    );
    write_file(&args.out, &render_maze(&maze, &title, None)?)?;
    print_note(&format!("wrote {}", args.out.display()))?;
    Ok(())
}

pub(super) fn cmd_route(args: RouteArgs) -> Result<(), Error> {
    let (config, maze) = args.params.load(1)?;
    for (flag, l) in [("--from", args.from), ("--to", args.to)] {
        if l as usize >= maze.n_landmarks() {
            return Err(Error::Config(ConfigError::new(
                flag,
                format!("the map has landmarks 0 to {}, got {l}", maze.n_landmarks() - 1),
            )));
        }
    }
    check_output(&args.out, &[&args.params.map])?;
    png_path(&args.out, "--out")?;
    let env = Env::new(maze);
    let q = train(&env, &config, args.params.seed())?;
    let trace = greedy_route(
        &env,
        q,
        config.depth,
        config.stack,
        Landmark(args.from),
        Landmark(args.to),
        args.max_route_steps,
    );
    let variant = config.describe_variant().map_or(String::new(), |v| format!(", {v}"));
    let title = format!(
        "Greedy route after {:.1}M steps (S = {}, T = {}, P = {}{variant}): landmark {} to {}",
        config.steps as f64 / 1e6,
        config.depth,
        config.think,
        config.pretrain,
        args.from,
        args.to
    );
    write_file(&args.out, &render_maze(env.maze(), &title, Some(&trace))?)?;
    print_note(&format!(
        "route: {} in {} real steps with {} calls; wrote {}",
        if trace.reached {
            "reached the goal"
        } else {
            "did not reach the goal"
        },
        trace.steps,
        trace.calls.len(),
        args.out.display()
    ))?;
    Ok(())
}
