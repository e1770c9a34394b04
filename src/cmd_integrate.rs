//! `ir integrate`: adaptive cubature to a tolerance, with a guaranteed (cone) error bound
//! for digital nets or rank-1 lattices, or a Student-t interval over RQMC replicates.

use anyhow::{Result, bail};
use clap::ValueEnum;
use sampling::cubature::integrands::{GenzFamily, Integrand};
use sampling::cubature::{
    ConeViolation, LatticeRule, NetRule, Tolerance, cub_lattice_g, cub_net_g,
};
use sampling::float::Shown;
use sampling::normal::{keister, keister_exact};
use sampling::{Lattice, Sobol, SobolScramble};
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
    /// The sample budget: the most points a run may use (rounded down to a power of two
    /// for net and lattice; in all, over the 16 replicates, for rqmc). Past it the result
    /// prints and the command fails with "budget exhausted". Default: 2^24 (GAIL's), 2^20
    /// for lattice (what its generating vector is built for).
    #[arg(long, value_name = "N")]
    pub max_points: Option<u64>,
}

/// The default budget of the net rule and RQMC: 2^24 points (GAIL's `cubSobol_g` default
/// `mmax`), about 512 MiB for the net rule. QMCPy's 2^35 would need a terabyte.
pub const DEFAULT_MAX_POINTS: u64 = 1 << 24;

/// The smallest budget: the 2^10 points of the rules' first step (and of RQMC's, 16 × 64).
const MIN_POINTS: u64 = 1 << 10;

/// One run's outcome.
struct Outcome {
    estimate: f64,
    bound: f64,
    n: u64,
    met: bool,
    /// The guaranteed rules' cone check: the violations found, and the sample sizes
    /// compared (`None` for RQMC, whose interval is statistical).
    cone: Option<(Vec<ConeViolation>, u32)>,
}

/// log2 of the budget of the net and lattice rules: `--max-points` rounded down to a power
/// of two, checked against what `method` can take.
fn log2_budget(method: Method, max_points: Option<u64>) -> Result<u32> {
    let lattice_max = 1u64 << sampling::lattice::KUO_LOG2_POINTS;
    let n = max_points.unwrap_or(match method {
        Method::Lattice => lattice_max,
        _ => DEFAULT_MAX_POINTS,
    });
    if n < MIN_POINTS {
        bail!("--max-points {n} is less than the {MIN_POINTS} points of the first step");
    }
    if method == Method::Lattice && n > lattice_max {
        bail!(
            "--max-points {n} is more than the {lattice_max} points the lattice's generating vector is built for"
        );
    }
    if method == Method::Net && n > 1 << 40 {
        bail!("--max-points {n} is more than the net rule's 2^40 points");
    }
    Ok(n.ilog2())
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
            bail!("{name} must be a positive finite number (got {})", Shown(t));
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
    // The budget and its memory are checked before anything runs: the net rule keeps every
    // value and coefficient, so a budget past the memory would abort the process.
    let m_limit = log2_budget(args.method, args.max_points)?;
    let net_rule = NetRule {
        m_limit,
        ..NetRule::default()
    };
    let lattice_rule = LatticeRule {
        m_limit,
        ..LatticeRule::default()
    };
    let peak = match args.method {
        Method::Net => net_rule.peak_bytes(),
        Method::Lattice => lattice_rule.peak_bytes(),
        Method::Rqmc => 0,
    };
    crate::limits::check_memory(peak, &format!("a budget of 2^{m_limit} points"))?;
    crate::output::check_stdout()?;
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
    let rqmc_budget = args.max_points.unwrap_or(DEFAULT_MAX_POINTS);
    let timed = || -> Result<(Outcome, f64)> {
        let start = Instant::now();
        let guaranteed = |r: sampling::cubature::Cubature| Outcome {
            estimate: r.estimate,
            bound: r.error_bound,
            n: r.n,
            met: r.met,
            cone: Some((r.cone, r.levels)),
        };
        let r = match &points {
            Points::Net(net) => guaranteed(cub_net_g(net, &f, tol, net_rule)?),
            Points::Lattice(lattice) => guaranteed(cub_lattice_g(lattice, &f, tol, lattice_rule)?),
            Points::Rqmc => rqmc_to_tolerance(&f, args.dims, args.seed, tol, rqmc_budget)?,
        };
        Ok((r, start.elapsed().as_secs_f64()))
    };
    let (r, time_first_s) = timed()?;
    let mut times = vec![time_first_s];
    for _ in 1..args.repeat {
        times.push(timed()?.1);
    }
    times.sort_by(f64::total_cmp);
    let time_s = times[times.len() / 2];
    report(&args, &r, exact, params, (time_s, time_first_s))
}

/// Prints the result (text or JSON) and fails on an exhausted budget or a bound the
/// samples show wrong.
fn report(
    args: &Args,
    r: &Outcome,
    exact: f64,
    params: serde_json::Value,
    (time_s, time_first_s): (f64, f64),
) -> Result<()> {
    let Outcome {
        estimate,
        bound,
        n,
        met,
        ref cone,
    } = *r;
    let violations = cone.as_ref().map(|c| c.0.clone()).unwrap_or_default();
    // Disjoint intervals show the bound itself failed at some sample size: the result is
    // not to be trusted, the text says so and the command fails. Inconsistent level sums
    // (GAIL's necessary condition) show the cone's decay assumption failing, which smooth
    // integrands such as Keister's also do at fine tolerances with their bounds holding
    // (docs/cubature.md): recorded in the JSON, not raised.
    let jumped = violations
        .iter()
        .find(|v| matches!(v, ConeViolation::DisjointIntervals { .. }));
    // The result prints either way (an exhausted budget still has its estimate and
    // bound); an unmet tolerance, or a bound the samples show wrong, then fails.
    let line = match args.format {
        Format::Json => serde_json::json!({
            "integrand": args.integrand, "dims": args.dims, "method": format!("{:?}", args.method).to_lowercase(),
            "estimate": estimate, "error_bound": bound, "n": n, "time_s": time_s, "met": met,
            "time_first_s": time_first_s, "repeat": args.repeat,
            "exact": exact, "params": params,
            "cone_condition": cone.as_ref().map(|(v, levels)| serde_json::json!({
                "violated": !v.is_empty(),
                "bound_jumped": jumped.is_some(),
                "evidence": v.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
                "sample_sizes_compared": levels,
            })),
            "guaranteed": cone.is_some() && met && violations.is_empty(),
        })
        .to_string(),
        Format::Text => {
            let mut t = format!(
                "estimate {estimate} error_bound {bound:e} n {n} time_s {time_s:.6} (exact {exact})"
            );
            if jumped.is_some() {
                t.push_str(" [cone condition violated: the bound is not guaranteed]");
            }
            t
        }
    };
    crate::output::print_stdout(&format!("{line}\n"))?;
    if !met {
        bail!(
            "budget exhausted: the tolerance was not met within the sample limit of {n} points (estimate {}, bound {bound:e})",
            Shown(estimate)
        );
    }
    if let Some(v) = jumped {
        bail!(
            "the error bound is not guaranteed: the integrand is outside the cone the rule assumes ({v}); the true error may be many times {bound:e}"
        );
    }
    Ok(())
}

/// [`sampling::cubature::rqmc::rqmc_to_tolerance`] as an outcome of `ir integrate`, its
/// budget named by the flag that sets it.
fn rqmc_to_tolerance(
    f: &dyn Fn(&[f64]) -> f64,
    dims: usize,
    seed: u64,
    tol: Tolerance,
    budget: u64,
) -> Result<Outcome> {
    let out = sampling::cubature::rqmc::rqmc_to_tolerance(f, dims, seed, tol, budget)
        .map_err(|e| anyhow::anyhow!("--max-points: {e}"))?;
    Ok(Outcome {
        estimate: out.estimate.mean,
        bound: out.half_width(),
        n: out.points,
        met: out.met,
        cone: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Any budget, up to 2^64 − 1: a power of two the method can take, or a refusal.
        #[test]
        fn any_budget_is_a_valid_size_or_refused(n in prop_oneof![any::<u64>(), (u64::MAX - 10)..=u64::MAX, 0u64..5000]) {
            for method in [Method::Net, Method::Lattice, Method::Rqmc] {
                match log2_budget(method, Some(n)) {
                    Ok(m) => {
                        prop_assert!((10..=63).contains(&m) && 1u64 << m <= n && n >> m == 1);
                        prop_assert!(method != Method::Lattice || m <= 20);
                        prop_assert!(method != Method::Net || m <= 40);
                    }
                    Err(e) => prop_assert!(e.to_string().contains("--max-points")),
                }
            }
        }
    }
}
