//! `ir discrepancy`: the discrepancy of a point set read from a file or standard input.

use anyhow::{Context, Result};
use sampling::discrepancy::{
    L2Accumulator, L2Method, Method, PointSet, StarOptions, Value, check_star_options, measure,
    projections,
};
use std::io::Write;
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
    let file = args.file.as_deref().filter(|p| p.as_os_str() != "-");
    let name = file.map_or("standard input".to_string(), |p| {
        format!("'{}'", p.display())
    });
    let bytes = crate::limits::read_input(file)?;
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
            let v = match args.method {
                Method::L2(m) if shows_progress(&points, m) => {
                    let pb = pair_progress(points.len());
                    let v = l2_in_chunks(&points, m, args.squared, &|n| pb.set_position(n))?;
                    pb.finish_and_clear();
                    Value::L2(v)
                }
                Method::Star if shows_spinner(&points) => {
                    let pb = star_spinner(points.len());
                    let v = measure(&points, args.method, args.squared, &options);
                    pb.finish_and_clear();
                    v
                }
                _ => measure(&points, args.method, args.squared, &options),
            };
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

/// Pair terms (`N²/2`) from which an L2 discrepancy shows a progress bar: about a second of
/// work and more (10^5 points and up take minutes).
const PROGRESS_PAIRS: u64 = 1 << 30;

/// Whether the `O(N²·d)` evaluation of `method` on `points` is long enough for a progress
/// bar (L2-star in one or two dimensions has a fast path and needs none).
fn shows_progress(points: &PointSet<'_>, method: L2Method) -> bool {
    let fast = method == L2Method::L2Star && points.dims() <= 2;
    let n = points.len() as u64;
    !fast && n.saturating_mul(n) / 2 >= PROGRESS_PAIRS
}

/// A progress bar over the `N(N+1)/2` pair terms of `n` points, on standard error; indicatif
/// draws it only when standard error is a terminal, so scripts reading it see nothing.
fn pair_progress(n: usize) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(pairs_up_to(n));
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "discrepancy [{bar:40}] {percent}% of the point pairs, {elapsed} (eta {eta})",
    ) {
        pb.set_style(style);
    }
    pb
}

/// Whether the star discrepancy of `points` is long enough to show that it is running: its
/// sweeps are `O(N²)` and more, with no fraction done to report (the branch-and-bound of
/// higher dimension does not know its end), so a spinner with the elapsed time.
fn shows_spinner(points: &PointSet<'_>) -> bool {
    let n = points.len() as u64;
    n.saturating_mul(n) / 2 >= PROGRESS_PAIRS
}

/// A spinner on standard error (drawn only on a terminal) for a long star discrepancy.
fn star_spinner(n: usize) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new_spinner();
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg}, {elapsed}") {
        pb.set_style(style);
    }
    pb.set_message(format!("star discrepancy of {n} points"));
    pb.enable_steady_tick(std::time::Duration::from_millis(200));
    pb
}

/// Pair terms (diagonal included) among the first `k` points.
fn pairs_up_to(k: usize) -> u64 {
    let k = k as u64;
    k.saturating_mul(k + 1) / 2
}

/// Chunks an L2 evaluation is split into for its progress reports.
const PROGRESS_STEPS: usize = 200;

/// The L2 discrepancy of `points` (squared if `squared`), added to an [`L2Accumulator`] a
/// chunk at a time so that `progress` hears the pair terms done after each: the same sums as
/// one [`measure`], in a different order.
fn l2_in_chunks(
    points: &PointSet<'_>,
    method: L2Method,
    squared: bool,
    progress: &dyn Fn(u64),
) -> Result<f64> {
    let (n, d) = (points.len(), points.dims());
    let mut acc = L2Accumulator::new(method, d)?;
    // Chunks of at least a few thousand points keep the accumulator's parallel loop busy.
    let chunk = (n / PROGRESS_STEPS).max(4096);
    let data = points.as_slice();
    let mut done = 0;
    while done < n {
        let end = (done + chunk).min(n);
        acc.extend(&PointSet::new(&data[done * d..end * d], d)?)?;
        done = end;
        progress(pairs_up_to(done));
    }
    Ok(if squared {
        acc.squared()?
    } else {
        acc.value()?
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunked evaluation behind the progress bar gives the value of one [`measure`] and
    /// reports every pair term by the end.
    #[test]
    fn chunked_l2_matches_one_evaluation() {
        let (n, d) = (10_000, 3);
        let data: Vec<f64> = (0..n * d)
            .map(|i| ((i as u64 * 2_654_435_761) % 1_000_003) as f64 / 1_000_003.0)
            .collect();
        let p = PointSet::new(&data, d).unwrap();
        let last = std::cell::Cell::new(0);
        for m in [L2Method::Centered, L2Method::L2Star, L2Method::WrapAround] {
            let v = l2_in_chunks(&p, m, true, &|k| last.set(k)).unwrap();
            let one = measure(&p, Method::L2(m), true, &StarOptions::default());
            assert!((v - one.point_estimate()).abs() <= 1e-14 * v.abs(), "{m:?}");
            assert_eq!(last.get(), pairs_up_to(n));
        }
    }
}
