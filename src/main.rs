//! `ir`: quasi-Monte Carlo points, discrepancy measures and Instant Radiosity from the shell.

use clap::Parser;
use instant_radiosity::{Cli, clap_error_line, error_line, install_interrupt_handler, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print as usual; usage errors become one `ir: error:` line.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            eprintln!("ir: error: {}", clap_error_line(&e));
            return ExitCode::from(2);
        }
    };
    install_interrupt_handler();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ir: error: {}", error_line(&e));
            ExitCode::FAILURE
        }
    }
}
