//! `ir lattice`: constructions of rank-1 lattice rules.

use anyhow::{Result, bail};
use sampling::lattice::{CBC_MAX_POINTS, Weights, cbc, cbc_bytes};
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
    match &a.output {
        Some(path) => crate::output::check_writable(path)?,
        None => crate::output::check_stdout()?,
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
    // The size before the primality test (trial division near 2^64 takes minutes) and the
    // memory before the tables.
    if a.count > CBC_MAX_POINTS {
        bail!(
            "--count {} is more than the {CBC_MAX_POINTS} points the fast CBC construction takes",
            a.count
        );
    }
    crate::limits::check_memory(
        cbc_bytes(a.count),
        &format!("a CBC construction for {} points", a.count),
    )?;
    let rule = cbc(a.dims, a.count, &weights, a.smoothness)?;
    let p = rule.errors.last().copied().unwrap_or(0.0);
    let log10_p = rule
        .log10_errors
        .last()
        .copied()
        .unwrap_or(f64::NEG_INFINITY);
    if let Some((i, j)) = rule.repeated_components() {
        eprintln!(
            "ir: warning: components {} and {} of the vector are both {}: those two coordinates are equal for every point (the projection is the diagonal); use fewer dimensions or more points",
            i + 1,
            j + 1,
            rule.z[j]
        );
    }
    let mut text = format!(
        "# rank-1 lattice by fast CBC: d = {}, N = {}, alpha = {}, P_alpha = {}\n# max_points = {}\n",
        a.dims,
        a.count,
        a.smoothness,
        error_text(p, log10_p),
        a.count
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

/// `P_α` as text: the `f64` in exponent form, or from its logarithm where it is past the
/// range of `f64` (huge weights: `3.2e450`).
fn error_text(p: f64, log10_p: f64) -> String {
    if p.is_finite() || !log10_p.is_finite() {
        return format!("{p:e}");
    }
    let exponent = log10_p.floor();
    let mantissa = 10f64.powf(log10_p - exponent);
    format!("{mantissa:.6}e{exponent}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_past_f64_print_from_their_logarithm() {
        assert_eq!(error_text(1.5e-3, (1.5e-3f64).log10()), "1.5e-3");
        assert_eq!(error_text(f64::INFINITY, 450.5), "3.162278e450");
        assert_eq!(error_text(0.0, f64::NEG_INFINITY), "0e0");
    }
}
