//! Where a sweep directory came from: every invocation that ran its runs, grew, resumed or merged it
//! (the command, the build, the machine, the threads, wall and CPU time), from its manifest.

use std::path::Path;

use super::document::{Block, code, heading, table, text};
use crate::sweep::dir::manifest::{Invocation, Manifest};

/// The provenance blocks of the sweep in `dir`.
pub(crate) fn provenance(dir: &Path, m: &Manifest) -> Vec<Block> {
    let mut blocks = vec![
        heading("Provenance"),
        Block::Paragraph(vec![
            text("Directory "),
            code(dir.display().to_string()),
            text(format!(
                "; shard {}; first started {}, last finished {}.",
                m.shard,
                m.started,
                m.finished.as_deref().unwrap_or("not yet")
            )),
        ]),
    ];
    if m.invocations.is_empty() {
        // A manifest written before rgoal kept each invocation: its latest command is all there is.
        blocks.push(Block::Paragraph(vec![
            text(format!("Runs made by rgoal {} ({}) with ", m.rgoal_version, build(m.git_commit.as_deref(), None))),
            code(m.command.clone()),
            text(". This directory predates the history of invocations, so earlier commands, the machine and the times were not recorded."),
        ]));
        return blocks;
    }
    let rows: Vec<Vec<String>> = m.invocations.iter().enumerate().map(|(k, i)| row(k + 1, i)).collect();
    blocks.push(table(
        &[
            "#",
            "started (UTC)",
            "command",
            "shard",
            "runs",
            "threads",
            "elapsed",
            "CPU in runs",
        ],
        rows,
    ));
    // The build and machine of each run of invocations that shared them.
    let mut groups: Vec<(usize, usize, String)> = Vec::new();
    for (k, i) in m.invocations.iter().enumerate() {
        let place = format!(
            "rgoal {} ({}) on {}",
            i.rgoal_version,
            build(i.git_commit.as_deref(), i.git_dirty),
            machine(i)
        );
        match groups.last_mut() {
            Some((_, last, p)) if *p == place => *last = k + 1,
            _ => groups.push((k + 1, k + 1, place)),
        }
    }
    blocks.push(Block::List(
        groups
            .into_iter()
            .map(|(first, last, place)| {
                let which = match first == last {
                    true => format!("Invocation {first}: "),
                    false => format!("Invocations {first} to {last}: "),
                };
                vec![text(which + &place)]
            })
            .collect(),
    ));
    let (wall, cpu): (f64, f64) = m
        .invocations
        .iter()
        .fold((0.0, 0.0), |(w, c), i| (w + i.wall_seconds, c + i.cpu_seconds));
    let runs: u64 = m.invocations.iter().map(|i| i.runs).sum();
    blocks.push(Block::Note(vec![
        text(format!(
            "{} invocation(s) ran {runs} run(s) in {} elapsed and {} of CPU time in runs, all threads together. \
             Elapsed is from an invocation's start to this sweep's end: ",
            m.invocations.len(),
            duration(wall),
            duration(cpu)
        )),
        code("reproduce"),
        text(" runs its sweeps in one work queue, so their elapsed times overlap."),
    ]));
    blocks
}

fn row(number: usize, i: &Invocation) -> Vec<String> {
    vec![
        number.to_string(),
        i.started.replace('T', " ").trim_end_matches('Z').to_string(),
        i.command.clone(),
        i.shard.clone(),
        i.runs.to_string(),
        i.threads.to_string(),
        duration(i.wall_seconds),
        duration(i.cpu_seconds),
    ]
}

/// The machine of an invocation: its CPU, CPUs, memory and host name, as far as they were recorded.
fn machine(i: &Invocation) -> String {
    let mut out = match i.machine.cpu.as_str() {
        "" => "a machine that did not say its CPU".to_string(),
        cpu => cpu.to_string(),
    };
    if i.machine.cpus > 0 {
        out.push_str(&format!(", {} CPUs", i.machine.cpus));
    }
    if let Some(bytes) = i.machine.memory_bytes {
        out.push_str(&format!(", {:.0} GiB", bytes as f64 / (1u64 << 30) as f64));
    }
    if !i.machine.host.is_empty() {
        out.push_str(&format!(", host {}", i.machine.host));
    }
    out
}

/// A build: its commit's first 12 digits, and whether its sources differed.
pub(crate) fn build(commit: Option<&str>, dirty: Option<bool>) -> String {
    let commit = commit.map_or("commit unknown".to_string(), |c| {
        format!("commit {}", &c[..c.len().min(12)])
    });
    match dirty {
        Some(true) => format!("{commit}, with uncommitted changes"),
        _ => commit,
    }
}

/// Seconds for a reader: `0.42 s`, `12.3 s`, `4 min 05 s`, `2 h 03 min`.
fn duration(seconds: f64) -> String {
    match seconds {
        s if s < 10.0 => format!("{s:.2} s"),
        s if s < 60.0 => format!("{s:.1} s"),
        s if s < 3600.0 => format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64),
        s => format!("{} h {:02} min", (s / 3600.0) as u64, ((s % 3600.0) / 60.0) as u64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(duration(0.4249), "0.42 s");
        assert_eq!(duration(12.34), "12.3 s");
        assert_eq!(duration(245.0), "4 min 05 s");
        assert_eq!(duration(7385.0), "2 h 03 min");
        assert_eq!(
            build(Some("0123456789abcdef"), Some(true)),
            "commit 0123456789ab, with uncommitted changes"
        );
    }
}
