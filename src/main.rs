//! The `rgoal` binary: everything is in the library's command layer, [`rgoal::cli`].

fn main() -> std::process::ExitCode {
    rgoal::cli::main()
}
