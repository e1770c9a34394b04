//! The fitted convergence rates of the `ir converge --quick` study 1 lie where theory puts them:
//! random points at N^{-1/2}, (rotated) Sobol on smooth 2-D integrands near N^{-1}.

use radiosity::convergence::integrals::{IntegralStudy, expected_slope};
use radiosity::convergence::summarise;
use sampling::SequenceKind;

/// The quick preset (same N range, repetitions and seed as `ir converge --quick`), restricted to
/// the 2-D cases and to the two sequences under test so that the test takes about a second.
fn quick_2d() -> Vec<radiosity::convergence::Series> {
    let mut study = IntegralStudy::quick();
    study.dims = vec![2];
    study.sequences = vec![SequenceKind::Random, SequenceKind::Sobol];
    summarise(&study.run().expect("the quick study runs"), expected_slope)
}

#[test]
fn quick_study_slopes_are_in_the_expected_ranges() {
    let series = quick_2d();
    // 6 Genz families + disc + triangle, two sequences each.
    assert_eq!(series.len(), 16);
    for s in series.iter().filter(|s| s.sequence == "random") {
        let f = s.fit.expect("random has a fit");
        assert!(
            (-0.6..=-0.4).contains(&f.slope),
            "random on {}: slope {:.3} ± {:.3}",
            s.case,
            f.slope,
            f.slope_se
        );
        // The interval is informative: ±0.1 would make the range check vacuous.
        assert!(f.slope_se < 0.05, "{}: {f:?}", s.case);
    }
    for case in ["gaussian-d2", "product-peak-d2", "oscillatory-d2"] {
        let s = series
            .iter()
            .find(|s| s.sequence == "sobol" && s.case == case)
            .expect("sobol series");
        let f = s.fit.expect("sobol has a fit");
        assert!(
            f.slope < -0.85,
            "sobol on {case}: slope {:.3} ± {:.3}",
            f.slope,
            f.slope_se
        );
    }
    // And on the disc, a discontinuity, Sobol is clearly slower than on the smooth integrands
    // but clearly faster than random: the −3/4 regime.
    let disc = series
        .iter()
        .find(|s| s.sequence == "sobol" && s.case == "disc")
        .and_then(|s| s.fit)
        .expect("disc fit");
    assert!(
        (-0.9..=-0.6).contains(&disc.slope),
        "sobol on the disc: {disc:?}"
    );
}
