//! Points by block and by index, and a randomised-QMC estimate with its confidence interval.
use sampling::{Halton, Randomizer, Sequence, Sobol, SobolScramble, rqmc_estimate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sobol = Sobol::new(2)?;
    let mut block = vec![0.0; 2 * 1024];
    sobol.fill(0, &mut block); // points 0..1024, row-major, one XOR per coordinate

    let halton = Halton::scrambled(3, Randomizer::Owen { seed: 7 })?;
    let mut x = [0.0; 3];
    halton.point(1 << 40, &mut x); // random access at any u64 index

    // ∫∫ xy over the unit square: 16 Owen-scrambled replicates of 1,024 points each.
    let est = rqmc_estimate(
        |r| Sobol::scrambled(2, SobolScramble::Owen { seed: r }),
        1024,
        16,
        0.95,
        |p| p[0] * p[1],
    )?;
    assert!(est.covers(0.25));
    println!(
        "{} ± {} (95 %: [{}, {}])",
        est.mean, est.std_error, est.ci_low, est.ci_high
    );
    Ok(())
}
