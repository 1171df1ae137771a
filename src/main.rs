//! The `rgoal` binary: the command line ([`cli`]) over the library, which holds the logic.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
