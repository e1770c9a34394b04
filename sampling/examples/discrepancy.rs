//! The star and the centred L2 discrepancy of 256 Sobol points against 256 random ones in
//! 3 dimensions: the low-discrepancy set is far more uniform.
use sampling::discrepancy::{PointSet, StarOptions, centered, star_discrepancy};
use sampling::{Random, Sequence, Sobol};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (n, d) = (256, 3);
    let mut sobol = vec![0.0; n * d];
    Sobol::new(d)?.fill(0, &mut sobol);
    let mut random = vec![0.0; n * d];
    Random::new(d, 1)?.fill(0, &mut random);
    for (name, values) in [("sobol", &sobol), ("random", &random)] {
        let points = PointSet::new(values, d)?;
        let star = star_discrepancy(&points, &StarOptions::default());
        println!(
            "{name:>6}: star discrepancy {star} (exact: {}), centred L2 {:.5}",
            star.is_exact(),
            centered(&points)
        );
    }
    Ok(())
}
