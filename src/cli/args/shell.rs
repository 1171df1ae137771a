//! The arguments of `rgoal completions` and `rgoal man`.

use clap::Args;

#[derive(Args)]
pub(crate) struct ManArgs {
    /// The command whose page to print (rgoal-COMMAND(1), every flag); rgoal's own page lists them all.
    pub command: Option<String>,
}

#[derive(Args)]
pub(crate) struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}
