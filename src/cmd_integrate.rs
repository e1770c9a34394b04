//! `ir integrate`: adaptive cubature to a tolerance, with a guaranteed (cone) error bound
//! for digital nets or rank-1 lattices, or a Student-t interval over RQMC replicates.

use anyhow::{Result, bail};
use clap::ValueEnum;
use sampling::cubature::integrands::{GenzFamily, Integrand};
use sampling::cubature::{LatticeRule, NetRule, Tolerance, cub_lattice_g, cub_net_g};
use sampling::normal::{keister, keister_exact};
use sampling::{Lattice, Sobol, SobolScramble, rqmc_estimate};
use std::time::Instant;

/// The stopping rules.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Method {
    /// Walsh-coefficient rule on a linearly scrambled, digitally shifted Sobol net
    /// (Hickernell–Jiménez Rugama, as QMCPy's CubQMCNetG).
    Net,
    /// Fourier-coefficient rule on a randomly shifted Kuo–Nuyens rank-1 lattice with the
    /// baker's (tent) periodization (Jiménez Rugama–Hickernell, as QMCPy's
    /// CubQMCLatticeG); at most the 2^20 points the lattice's vector is built for.
    Lattice,
    /// 16 Owen-scrambled Sobol replicates, doubling N until the 99% Student-t half-width
    /// meets the tolerance.
    Rqmc,
}

/// Output format.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Format {
    /// One line of text.
    Text,
    /// One JSON object.
    Json,
}

/// An integrand on the unit cube.
type Integrand01 = Box<dyn Fn(&[f64]) -> f64 + Sync>;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The integrand: keister, or a Genz family (oscillatory, product-peak, corner-peak,
    /// gaussian, c0, discontinuous) with parameters drawn from --seed.
    #[arg(long)]
    pub integrand: String,
    /// Dimensions.
    #[arg(long, short = 'd')]
    pub dims: usize,
    /// Absolute error tolerance.
    #[arg(long)]
    pub abs_tol: Option<f64>,
    /// Relative error tolerance.
    #[arg(long)]
    pub rel_tol: Option<f64>,
    /// Stopping rule.
    #[arg(long, value_enum, default_value_t = Method::Net)]
    pub method: Method,
    /// Seed of the randomisation (and of the Genz parameters).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Run the cubature this many times in the process and report the median time
    /// (`time_s`) beside the first, cold run's (`time_first_s`): the first run pays the
    /// page faults of a fresh process and the thread pool's start. Every run gives the
    /// same result.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
}

pub fn run(args: Args) -> Result<()> {
    if args.dims == 0 {
        bail!("--dims must be at least 1");
    }
    let tol = Tolerance {
        abs: args.abs_tol.unwrap_or(0.0),
        rel: args.rel_tol.unwrap_or(0.0),
    };
    if args.abs_tol.is_none() && args.rel_tol.is_none() {
        bail!("give --abs-tol or --rel-tol");
    }
    for (name, t) in [("--abs-tol", args.abs_tol), ("--rel-tol", args.rel_tol)] {
        if let Some(t) = t
            && !(t.is_finite() && t > 0.0)
        {
            bail!("{name} must be a positive finite number (got {t})");
        }
    }
    let (f, exact, params): (Integrand01, f64, serde_json::Value) = if args.integrand == "keister" {
        (
            Box::new(keister),
            keister_exact(args.dims),
            serde_json::Value::Null,
        )
    } else {
        let family: GenzFamily = args.integrand.parse().map_err(|_| {
            anyhow::anyhow!(
                "unknown integrand '{}' (expected keister or one of: {})",
                args.integrand,
                GenzFamily::NAMES.join(", ")
            )
        })?;
        let g = Integrand::genz(family, args.dims, args.seed)?;
        let exact = g.exact();
        let params = match &g {
            Integrand::Genz { a, u, .. } => serde_json::json!({ "a": a, "u": u }),
            _ => serde_json::Value::Null,
        };
        (Box::new(move |x: &[f64]| g.eval(x)), exact, params)
    };
    // The point set is built before the clock, as QMCPy's is before its `integrate()`; only
    // the method's own (a net may have more dimensions than the lattice's vector holds).
    enum Points {
        Net(Sobol),
        Lattice(Lattice),
        Rqmc,
    }
    let points = match args.method {
        Method::Net => Points::Net(Sobol::scrambled(
            args.dims,
            SobolScramble::Lms { seed: args.seed },
        )?),
        Method::Lattice => Points::Lattice(Lattice::new(args.dims)?.shifted(args.seed)),
        Method::Rqmc => Points::Rqmc,
    };
    let timed = || -> Result<((f64, f64, u64, bool), f64)> {
        let start = Instant::now();
        let r = match &points {
            Points::Net(net) => {
                let r = cub_net_g(net, &f, tol, NetRule::default())?;
                (r.estimate, r.error_bound, r.n, r.met)
            }
            Points::Lattice(lattice) => {
                let r = cub_lattice_g(lattice, &f, tol, LatticeRule::default())?;
                (r.estimate, r.error_bound, r.n, r.met)
            }
            Points::Rqmc => rqmc_to_tolerance(&f, args.dims, args.seed, tol)?,
        };
        Ok((r, start.elapsed().as_secs_f64()))
    };
    let ((estimate, bound, n, met), time_first_s) = timed()?;
    let mut times = vec![time_first_s];
    for _ in 1..args.repeat {
        times.push(timed()?.1);
    }
    times.sort_by(f64::total_cmp);
    let time_s = times[times.len() / 2];
    // The result prints either way (an exhausted budget still has its estimate and
    // bound); an unmet tolerance then fails the command.
    match args.format {
        Format::Json => println!(
            "{}",
            serde_json::json!({
                "integrand": args.integrand, "dims": args.dims, "method": format!("{:?}", args.method).to_lowercase(),
                "estimate": estimate, "error_bound": bound, "n": n, "time_s": time_s, "met": met,
                "time_first_s": time_first_s, "repeat": args.repeat,
                "exact": exact, "params": params,
            })
        ),
        Format::Text => println!(
            "estimate {estimate} error_bound {bound:e} n {n} time_s {time_s:.6} (exact {exact})"
        ),
    }
    if !met {
        bail!(
            "budget exhausted: the tolerance was not met within the sample limit of {n} points (estimate {estimate}, bound {bound:e})"
        );
    }
    Ok(())
}

/// Doubles the points per replicate (16 replicates) until the 99% interval's half-width
/// meets the tolerance; at most 2^30 points in all.
fn rqmc_to_tolerance(
    f: &dyn Fn(&[f64]) -> f64,
    dims: usize,
    seed: u64,
    tol: Tolerance,
) -> Result<(f64, f64, u64, bool)> {
    let replicates = 16u64;
    let mut points = 64u64;
    loop {
        let est = rqmc_estimate(
            |r| {
                Sobol::scrambled(
                    dims,
                    SobolScramble::Owen {
                        seed: seed.wrapping_mul(1000).wrapping_add(r),
                    },
                )
            },
            points,
            replicates as usize,
            0.99,
            f,
        )?;
        let half = 0.5 * (est.ci_high - est.ci_low);
        let allowed = tol.abs.max(tol.rel * est.mean.abs());
        if half <= allowed || points * replicates >= 1 << 30 {
            return Ok((est.mean, half, points * replicates, half <= allowed));
        }
        points *= 2;
    }
}
