//! `ir`: quasi-Monte Carlo points, discrepancy measures and Instant Radiosity from the shell.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cmd_converge;
mod cmd_discrepancy;
mod cmd_points;
mod cmd_render;
mod output;
mod pointfile;

/// Quasi-Monte Carlo sampling and Keller's Instant Radiosity.
#[derive(Parser, Debug)]
#[command(name = "ir", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print or save the points of a (quasi-)random sequence.
    Points(cmd_points::Args),
    /// Measure the discrepancy of a point set (CSV or .npy, as `ir points` writes).
    Discrepancy(cmd_discrepancy::Args),
    /// Render a scene with Instant Radiosity (default: the built-in Cornell box).
    Render(cmd_render::RenderArgs),
    /// Render an unbiased path-traced reference of a scene.
    Reference(cmd_render::ReferenceArgs),
    /// Merge partial renders made with `--vpl-range` into one image.
    Merge(cmd_render::MergeArgs),
    /// Measure convergence rates (error against N and against run time) and plot them.
    Converge(cmd_converge::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Points(a) => cmd_points::run(a),
        Command::Discrepancy(a) => cmd_discrepancy::run(a),
        Command::Render(a) => cmd_render::run_render(a),
        Command::Reference(a) => cmd_render::run_reference(a),
        Command::Merge(a) => cmd_render::run_merge(a),
        Command::Converge(a) => cmd_converge::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One clear line: the error and its causes, joined.
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("ir: error: {}", chain.join(": "));
            ExitCode::FAILURE
        }
    }
}
