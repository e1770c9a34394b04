//! `ir discrepancy`: the discrepancy of a point set read from a file or standard input.

use anyhow::{Context, Result};
use sampling::discrepancy::{
    Method, PointSet, StarOptions, Value, check_star_options, measure, projections,
};
use std::io::{Read, Write};
use std::path::PathBuf;

/// Measure the discrepancy of a point set (CSV or .npy, as `ir points` writes).
///
/// Prints one value: for `star` the exact value, or `[lower, upper]` when only a
/// bracketing interval is affordable; for the L2 methods the discrepancy `D` itself, or
/// `D²` with `--squared` (scipy.stats.qmc reports CD/WD/MD squared, L2-star not).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The measure: star, l2-star, centered, wrap-around, mixture or symmetric.
    #[arg(long, short, value_parser = parse_method)]
    pub method: Method,
    /// Print the squared discrepancy (for star: both bounds squared).
    #[arg(long)]
    pub squared: bool,
    /// Measure every projection onto this many coordinates instead (one line each:
    /// the coordinates, then the value), e.g. 2 for all 2-D projections.
    #[arg(long, value_name = "K")]
    pub projections: Option<usize>,
    /// Star: largest estimated work for an exact computation in d ≥ 3; beyond it the
    /// value is bracketed.
    #[arg(long, default_value_t = StarOptions::default().exact_work_limit, value_name = "STEPS")]
    pub exact_work: f64,
    /// Star: the number of boxes the bracketing may split.
    #[arg(long, default_value_t = StarOptions::default().max_cells, value_name = "N")]
    pub max_cells: usize,
    /// Star: stop the bracketing once upper − lower is at most this.
    #[arg(long, default_value_t = 0.0, value_name = "GAP")]
    pub tolerance: f64,
    /// Also print, on standard error, the set's size and (for star) the box attaining the value.
    #[arg(long, short)]
    pub verbose: bool,
    /// The point file; `-` or nothing reads standard input.
    pub file: Option<PathBuf>,
}

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse::<Method>().map_err(|e| e.to_string())
}

/// Runs `ir discrepancy`.
pub fn run(args: Args) -> Result<()> {
    let options = StarOptions {
        exact_work_limit: args.exact_work,
        max_cells: args.max_cells,
        tolerance: args.tolerance,
    };
    check_star_options(&options)?;
    let (bytes, name) = match args.file.as_deref() {
        None => (read_stdin()?, "standard input".to_string()),
        Some(p) if p.as_os_str() == "-" => (read_stdin()?, "standard input".to_string()),
        Some(p) => (
            std::fs::read(p).with_context(|| format!("cannot read '{}'", p.display()))?,
            format!("'{}'", p.display()),
        ),
    };
    let points = crate::pointfile::parse(&bytes).with_context(|| format!("reading {name}"))?;
    if args.verbose {
        eprintln!(
            "{} points of dimension {} from {name}",
            points.len(),
            points.dims()
        );
    }
    let mut out = String::new();
    match args.projections {
        None => {
            let v = measure(&points, args.method, args.squared, &options);
            report(&points, &v, args.verbose, None);
            out.push_str(&format!("{v}\n"));
        }
        Some(k) => {
            let all = projections(&points, args.method, k, args.squared, &options)?;
            for p in &all {
                let coords: Vec<String> = p.dims.iter().map(usize::to_string).collect();
                report(&points, &p.value, args.verbose, Some(&p.dims));
                out.push_str(&format!("{}\t{}\n", coords.join(","), p.value));
            }
        }
    }
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    match lock.write_all(out.as_bytes()).and_then(|()| lock.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing to standard output"),
    }
}

fn read_stdin() -> Result<Vec<u8>> {
    let mut buf = Vec::new();
    std::io::stdin()
        .read_to_end(&mut buf)
        .context("cannot read standard input")?;
    Ok(buf)
}

/// The witnessing box of a star value, on standard error (`--verbose`).
fn report(points: &PointSet<'_>, v: &Value, verbose: bool, dims: Option<&[usize]>) {
    if !verbose {
        return;
    }
    if let Value::Star(s) = v {
        let w = &s.witness;
        let corner: Vec<String> = w.corner.iter().map(f64::to_string).collect();
        let (l, r) = if w.closed { ("[", "]") } else { ("[", ")") };
        let which = dims
            .map(|d| format!("projection {d:?}: "))
            .unwrap_or_default();
        eprintln!(
            "{which}{} box {l}0, ({}){r} holds {} of {} points, volume {}{}",
            if w.closed { "closed" } else { "open" },
            corner.join(", "),
            w.count,
            points.len(),
            w.corner.iter().product::<f64>(),
            if s.is_exact() {
                String::new()
            } else {
                format!(" (bracketing: {} ≤ D* ≤ {})", s.lower, s.upper)
            }
        );
    }
}
