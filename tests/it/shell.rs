//! The command line described for the shell: the completion scripts complete what the parser takes, and
//! the manual pages render.

use std::process::Command as StdCommand;

use assert_cmd::Command;

fn rgoal() -> Command {
    Command::cargo_bin("rgoal").unwrap()
}

fn stdout_of(args: &[&str]) -> String {
    let out = rgoal().args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// What bash's completion of the words `line` offers, with `rgoal completions bash` sourced.
fn bash_completes(line: &[&str]) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("rgoal.bash");
    std::fs::write(&script, stdout_of(&["completions", "bash"])).unwrap();
    let words = line.iter().map(|w| format!("{w:?}")).collect::<Vec<_>>().join(" ");
    let program = format!(
        "source {script:?}; COMP_WORDS=({words}); COMP_CWORD={cword}; COMP_LINE={joined:?}; \
         COMP_POINT=${{#COMP_LINE}}; _rgoal rgoal {last:?} {prev:?}; printf '%s\\n' \"${{COMPREPLY[@]}}\"",
        cword = line.len() - 1,
        joined = line.join(" "),
        last = line[line.len() - 1],
        prev = line[line.len() - 2],
    );
    let out = StdCommand::new("bash")
        .args(["--norc", "-c", &program])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn bash_completes_commands_and_their_flags() {
    assert_eq!(bash_completes(&["rgoal", "sw"]), ["sweep"]);
    assert_eq!(bash_completes(&["rgoal", "sweep", "--thr"]), ["--threads"]);
    // A run parameter's flag, which comes from the parameters' declaration, not from clap's derive.
    assert_eq!(bash_completes(&["rgoal", "run", "--beta-sch"]), ["--beta-schedule"]);
}

#[test]
fn every_shell_has_a_script_and_an_unknown_one_is_refused() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        assert!(stdout_of(&["completions", shell]).contains("sweep"), "{shell}");
    }
    let out = rgoal().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("possible values"));
}

#[test]
fn the_manual_pages_render() {
    let page = stdout_of(&["man"]);
    assert!(page.contains(".TH rgoal 1"), "{page}");
    assert!(page.contains("rgoal\\-sweep(1)"), "the page lists the commands");
    let sweep = stdout_of(&["man", "sweep"]);
    assert!(
        sweep.contains(".TH rgoal-sweep 1") && sweep.contains("\\-\\-threads"),
        "{sweep}"
    );
    let out = rgoal().args(["man", "nosuch"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a command of rgoal"));
    // Where man exists, it reads the page.
    let Ok(probe) = StdCommand::new("man").arg("--version").output() else {
        return;
    };
    if !probe.status.success() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("rgoal-sweep.1");
    std::fs::write(&file, &sweep).unwrap();
    let shown = StdCommand::new("man")
        .arg("-l")
        .arg(&file)
        .env("MANPAGER", "cat")
        .env("PAGER", "cat")
        .env("MANWIDTH", "100")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&shown.stdout);
    assert!(shown.status.success(), "{}", String::from_utf8_lossy(&shown.stderr));
    assert!(text.contains("NAME") && text.contains("--threads"), "{text}");
}
