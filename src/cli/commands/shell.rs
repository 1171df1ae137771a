//! The command line described for the shell: completion scripts (clap_complete) and manual pages
//! (clap_mangen), both made from the same clap definition as the parser, so they cannot drift from it.

use clap::CommandFactory;

use crate::cli::args::{Cli, CompletionsArgs, ManArgs};
use crate::cli::error::Error;
use crate::cli::output::print_stdout;
use rgoal::base::ConfigError;

/// `rgoal completions SHELL`: the completion script of every command and flag.
pub(super) fn cmd_completions(args: CompletionsArgs) -> Result<(), Error> {
    let mut cmd = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "rgoal", &mut script);
    print_stdout(&String::from_utf8_lossy(&script))
}

/// `rgoal man [COMMAND]`: the manual page of rgoal (its commands listed), or of one command
/// (`rgoal-sweep(1)`, its every flag), in roff.
pub(super) fn cmd_man(args: ManArgs) -> Result<(), Error> {
    let cli = Cli::command();
    let page = match &args.command {
        None => cli,
        Some(name) => {
            let Some(sub) = cli.find_subcommand(name) else {
                let names: Vec<&str> = cli.get_subcommands().map(|c| c.get_name()).collect();
                return Err(ConfigError::new(
                    "COMMAND",
                    format!("{name:?} is not a command of rgoal; one of: {}", names.join(", ")),
                )
                .into());
            };
            // clap's names are `'static`; one page is printed per process.
            let full: &'static str = Box::leak(format!("rgoal-{}", sub.get_name()).into_boxed_str());
            sub.clone()
                .name(full)
                .display_name(full)
                .bin_name(format!("rgoal {name}"))
        }
    };
    let mut roff = Vec::new();
    clap_mangen::Man::new(page).render(&mut roff).map_err(Error::Output)?;
    print_stdout(&String::from_utf8_lossy(&roff))
}
