//! The block-evaluated forms of the stopping rules and of the RQMC estimate against their
//! pointwise forms, and how an integrand's error ends them.

use sampling::cubature::rqmc::rqmc_estimate_blocks;
use sampling::cubature::{
    LatticeRule, NetRule, Periodization, Tolerance, cub_lattice_g, cub_lattice_g_blocks, cub_net_g,
    cub_net_g_blocks,
};
use sampling::normal::keister;
use sampling::{Error, Lattice, Sobol, SobolScramble, rqmc_estimate};

fn expsum(x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(j, &t)| t / (j + 1) as f64)
        .sum::<f64>()
        .exp()
}

/// The pointwise integrand `g` as a block integrand, counting the points it was given.
fn blocks_of<'a>(
    g: fn(&[f64]) -> f64,
    d: usize,
    seen: &'a mut u64,
    largest: &'a mut usize,
) -> impl FnMut(&[f64], &mut [f64]) -> Result<(), Error> + 'a {
    move |x, v| {
        assert_eq!(x.len(), v.len() * d);
        *seen += v.len() as u64;
        *largest = (*largest).max(v.len());
        for (v, p) in v.iter_mut().zip(x.chunks_exact(d)) {
            *v = g(p);
        }
        Ok(())
    }
}

#[test]
fn block_rules_stop_where_the_pointwise_rules_stop_with_the_same_numbers() {
    for (d, tol) in [(2usize, 1e-5), (5, 1e-4), (8, 1e-3)] {
        let tol = Tolerance { abs: tol, rel: 0.0 };
        let net = Sobol::scrambled(d, SobolScramble::Lms { seed: 9 }).unwrap();
        let lattice = Lattice::new(d).unwrap().shifted(9);
        for g in [expsum as fn(&[f64]) -> f64, keister] {
            let pointwise = cub_net_g(&net, g, tol, NetRule::default()).unwrap();
            let periodic = cub_lattice_g(&lattice, g, tol, LatticeRule::default()).unwrap();
            // Blocks smaller than, not dividing, and larger than a doubling.
            for block in [1000usize, 4096, 1 << 22] {
                let (mut seen, mut largest) = (0, 0);
                let f = blocks_of(g, d, &mut seen, &mut largest);
                let r = cub_net_g_blocks(&net, f, tol, NetRule::default(), block).unwrap();
                assert_eq!(r, pointwise, "net d {d} block {block}");
                assert_eq!(seen, r.n);
                assert!(largest <= block);
                let (mut seen, mut largest) = (0, 0);
                let f = blocks_of(g, d, &mut seen, &mut largest);
                let rule = LatticeRule::default();
                let r = cub_lattice_g_blocks(&lattice, f, tol, rule, block).unwrap();
                assert_eq!(r, periodic, "lattice d {d} block {block}");
                assert_eq!(seen, r.n);
                assert!(largest <= block);
            }
        }
    }
}

#[test]
fn block_lattice_rule_periodizes_the_points_it_hands_over() {
    // With the baker's transform every coordinate handed over is the tent image of a
    // lattice point; without it, the shifted lattice point itself.
    let lattice = Lattice::new(3).unwrap().shifted(1);
    let tol = Tolerance {
        abs: 1e-3,
        rel: 0.0,
    };
    for periodization in [Periodization::Baker, Periodization::None] {
        let rule = LatticeRule {
            periodization,
            ..LatticeRule::default()
        };
        let mut next = 0u64;
        let check = |x: &[f64], v: &mut [f64]| {
            for (k, p) in x.chunks_exact(3).enumerate() {
                for (j, &c) in p.iter().enumerate() {
                    let raw = sampling::Sequence::sample(&lattice, next + k as u64, j);
                    let want = match periodization {
                        Periodization::Baker => 1.0 - 2.0 * (raw - 0.5).abs(),
                        Periodization::None => raw,
                    };
                    assert_eq!(c, want);
                }
            }
            next += v.len() as u64;
            v.fill(1.0);
            Ok::<(), Error>(())
        };
        let r = cub_lattice_g_blocks(&lattice, check, tol, rule, 700).unwrap();
        assert_eq!((r.estimate, r.error_bound, r.n), (1.0, 0.0, 1024));
    }
}

/// An integrand's own error type, as a binding's would be.
#[derive(Debug, PartialEq)]
enum Caller {
    Stopped(u64),
    Rule(Error),
}

impl From<Error> for Caller {
    fn from(e: Error) -> Self {
        Caller::Rule(e)
    }
}

#[test]
fn an_integrand_error_ends_the_rule_and_comes_back_unchanged() {
    let net = Sobol::scrambled(2, SobolScramble::Lms { seed: 1 }).unwrap();
    let tol = Tolerance {
        abs: 1e-12,
        rel: 0.0,
    };
    let mut calls = 0u64;
    // 1024 points (two calls) do not meet 1e-12 for x0 · x1: the third call fails.
    let f = |x: &[f64], v: &mut [f64]| {
        calls += 1;
        if calls == 3 {
            return Err(Caller::Stopped(calls));
        }
        for (v, p) in v.iter_mut().zip(x.chunks_exact(2)) {
            *v = p[0] * p[1];
        }
        Ok(())
    };
    let r = cub_net_g_blocks(&net, f, tol, NetRule::default(), 512);
    assert_eq!(r, Err(Caller::Stopped(3)));
    assert_eq!(calls, 3, "no call after the error");
    let lattice = Lattice::new(2).unwrap().shifted(1);
    let f = |_: &[f64], _: &mut [f64]| Err(Caller::Stopped(0));
    let r = cub_lattice_g_blocks(&lattice, f, tol, LatticeRule::default(), 512);
    assert_eq!(r, Err(Caller::Stopped(0)));
    // The rule's own errors arrive through `From`.
    let ok = |_: &[f64], _: &mut [f64]| Ok::<(), Caller>(());
    let bad_tol = Tolerance {
        abs: f64::NAN,
        rel: 0.0,
    };
    assert!(matches!(
        cub_net_g_blocks(&net, ok, bad_tol, NetRule::default(), 512),
        Err(Caller::Rule(Error::InvalidParameter(_)))
    ));
    assert!(matches!(
        cub_net_g_blocks(&net, ok, tol, NetRule::default(), 0),
        Err(Caller::Rule(Error::InvalidParameter(_)))
    ));
    let past = LatticeRule {
        m_limit: 21,
        ..LatticeRule::default()
    };
    assert!(matches!(
        cub_lattice_g_blocks(&lattice, ok, tol, past, 512),
        Err(Caller::Rule(Error::TooManyPoints { .. }))
    ));
}

#[test]
fn block_rqmc_estimate_equals_the_pointwise_estimate() {
    let make = |r| Sobol::scrambled(3, SobolScramble::Owen { seed: 40 + r });
    let pointwise = rqmc_estimate(make, 1000, 8, 0.95, expsum).unwrap();
    for block in [1usize, 7, 256, 5000] {
        let (mut seen, mut largest) = (0, 0);
        let f = blocks_of(expsum, 3, &mut seen, &mut largest);
        let b = rqmc_estimate_blocks(make, 1000, 8, 0.95, block, f).unwrap();
        assert_eq!(b, pointwise, "block {block}");
        assert_eq!(seen, 8000);
        assert!(largest <= block);
    }
    let fail = |_: &[f64], _: &mut [f64]| Err(Caller::Stopped(7));
    assert_eq!(
        rqmc_estimate_blocks(make, 1000, 8, 0.95, 64, fail),
        Err(Caller::Stopped(7))
    );
    let ok = |_: &[f64], _: &mut [f64]| Ok::<(), Caller>(());
    assert_eq!(
        rqmc_estimate_blocks(make, 1000, 8, 0.95, 0, ok).map(|_| ()),
        Err(Caller::Rule(Error::InvalidParameter(
            "the block of points per integrand call must hold at least one point".into()
        )))
    );
    assert_eq!(
        rqmc_estimate_blocks(make, 0, 8, 0.95, 64, ok).map(|_| ()),
        Err(Caller::Rule(Error::ZeroPoints))
    );
}
