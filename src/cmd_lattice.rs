//! `ir lattice`: constructions of rank-1 lattice rules.

use anyhow::{Result, bail};
use sampling::lattice::{Weights, cbc};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The construction.
    #[command(subcommand)]
    pub command: LatticeCommand,
}

/// The subcommands of `ir lattice`.
#[derive(clap::Subcommand, Debug)]
pub enum LatticeCommand {
    /// A generating vector by fast component-by-component construction (Nuyens–Cools)
    /// for product weights and a prime N; prints the vector (one component per line, as
    /// --generating-vector reads it) and its squared worst-case error P_alpha.
    Cbc(CbcArgs),
}

#[derive(clap::Args, Debug)]
pub struct CbcArgs {
    /// Dimensions.
    #[arg(long, short = 'd')]
    pub dims: usize,
    /// Number of points N (a prime).
    #[arg(long, short = 'n')]
    pub count: u64,
    /// Product weights: one value for every dimension, or a comma-separated list of
    /// one per dimension (default 1/j^2).
    #[arg(long, value_delimiter = ',')]
    pub weights: Vec<f64>,
    /// Smoothness alpha of the Korobov space (2, 4 or 6).
    #[arg(long, default_value_t = 2)]
    pub smoothness: u32,
    /// Output file (default, or `-`: standard output; a device or FIFO is written straight
    /// through, a symbolic link's target is written).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        LatticeCommand::Cbc(a) => run_cbc(a),
    }
}

fn run_cbc(a: CbcArgs) -> Result<()> {
    if let Some(path) = &a.output {
        crate::output::check_writable(path)?;
    }
    let weights = match a.weights.len() {
        0 => Weights::inverse_square(a.dims),
        1 => Weights(vec![a.weights[0]; a.dims]),
        k if k == a.dims => Weights(a.weights.clone()),
        k => bail!(
            "--weights has {k} values for {} dimensions (give one, or one per dimension)",
            a.dims
        ),
    };
    let rule = cbc(a.dims, a.count, &weights, a.smoothness)?;
    let p = rule.errors.last().copied().unwrap_or(0.0);
    let mut text = format!(
        "# rank-1 lattice by fast CBC: d = {}, N = {}, alpha = {}, P_alpha = {p:e}\n# max_points = {}\n",
        a.dims, a.count, a.smoothness, a.count
    );
    for z in &rule.z {
        text.push_str(&format!("{z}\n"));
    }
    let write = |w: &mut dyn Write| -> Result<()> {
        w.write_all(text.as_bytes())?;
        Ok(())
    };
    match &a.output {
        Some(path) => crate::output::write_atomic(path, write),
        None => crate::output::write_stdout(write),
    }
}
