//! The `boxfish` command line; see `boxfish --help` and [`cli`].

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
