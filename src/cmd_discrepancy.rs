//! `ir discrepancy`: the discrepancy of a point set read from a file or standard input.

use anyhow::{Context, Result};
use sampling::discrepancy::{
    L2Accumulator, L2Method, Method, PointSet, StarOptions, Value, check_star_options, measure,
    projections,
};
use sampling::float::Shown;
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
    /// Largest work (elementary steps) of the `O(N²)` measures: the L2 discrepancies' pair
    /// terms times the dimension, the 2-D star sweep's N², summed over the projections. A
    /// larger set is refused before it starts (10^6 points take about 10^12 steps, tens of
    /// minutes); the fast paths (1-D, L2-star in 2-D) and the bracketed star of higher
    /// dimension (bounded by --exact-work and --max-cells) are not limited.
    #[arg(long, default_value_t = DEFAULT_MAX_WORK, value_name = "STEPS")]
    pub max_work: f64,
    /// Also print, on standard error, the set's size and (for star) the box attaining the value.
    #[arg(long, short)]
    pub verbose: bool,
    /// The point file; `-` or nothing reads standard input.
    pub file: Option<PathBuf>,
}

/// Default of `--max-work`: about a minute on one core (10^9 steps a second).
pub const DEFAULT_MAX_WORK: f64 = 1e11;

/// The worst-case work of `method` on `n` points in `d` dimensions, as `--max-work` counts
/// it: 0 for what is fast or bounded by its own options.
fn quadratic_work(method: Method, n: usize, d: usize) -> f64 {
    let n = n as f64;
    match method {
        // 1-D is a sort; d ≥ 3 is bounded by --exact-work and --max-cells.
        Method::Star if d == 2 => n * n,
        Method::Star => 0.0,
        // Warnock's formula has an O(N log N) path in one and two dimensions.
        Method::L2(L2Method::L2Star) if d <= 2 => 0.0,
        Method::L2(_) => n * (n + 1.0) / 2.0 * d as f64,
    }
}

/// Refuses a measurement whose work is past `--max-work`.
fn check_work(args: &Args, n: usize, d: usize) -> Result<()> {
    if args.max_work.is_nan() || args.max_work < 0.0 {
        anyhow::bail!(
            "--max-work must be a non-negative number (got {})",
            Shown(args.max_work)
        );
    }
    let work = match args.projections {
        None => quadratic_work(args.method, n, d),
        Some(k) if k >= 1 && k <= d => {
            // C(d, k) projections of k coordinates each.
            let count = (0..k).fold(1.0f64, |c, i| c * (d - i) as f64 / (i + 1) as f64);
            count * quadratic_work(args.method, n, k)
        }
        Some(_) => 0.0, // refused with its own message by `projections`
    };
    if work > args.max_work {
        anyhow::bail!(
            "the {} discrepancy of {n} points in {d} dimensions takes about {} steps (O(N²)), more than --max-work {}; pass a larger --max-work to run it anyway (about 10^9 steps a second per core)",
            args.method,
            Shown(work.round()),
            Shown(args.max_work)
        );
    }
    Ok(())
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
    check_work(&args, points.len(), points.dims())?;
    crate::output::check_stdout()?;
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
    crate::output::print_stdout(&out)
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
