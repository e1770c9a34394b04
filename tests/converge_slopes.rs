//! The fitted convergence rates of the `ir converge --quick` studies 1 and 2 are the ones the
//! README quotes, and lie where theory puts them: random points at N^{-1/2}, (rotated) Sobol on
//! smooth 2-D integrands near N^{-1}, Owen-scrambled Sobol near N^{-3/2}, indicators and
//! pixels crossed by an edge near N^{-3/4}.

use radiosity::convergence::integrals::{IntegralStudy, PixelStudy, expected_slope};
use radiosity::convergence::{Series, summarise};

/// The quick preset of study 1 (same N range, repetitions, seed and sequence list, hence the
/// same randomisations as `ir converge --quick`), restricted to the 2-D cases.
fn quick_2d() -> Vec<Series> {
    let mut study = IntegralStudy::quick();
    study.dims = vec![2];
    summarise(&study.run().expect("the quick study runs"), expected_slope)
}

/// The README's table of study 1 (2-D integrands): case, sequence, slope as quoted.
const README_STUDY_1: [(&str, &str, f64); 15] = [
    ("gaussian-d2", "random", -0.507),
    ("gaussian-d2", "sobol", -1.044),
    ("gaussian-d2", "owen-sobol", -1.405),
    ("product-peak-d2", "random", -0.527),
    ("product-peak-d2", "sobol", -1.015),
    ("product-peak-d2", "owen-sobol", -1.397),
    ("oscillatory-d2", "random", -0.500),
    ("oscillatory-d2", "sobol", -1.054),
    ("oscillatory-d2", "owen-sobol", -1.410),
    ("disc", "random", -0.505),
    ("disc", "sobol", -0.78),
    ("disc", "owen-sobol", -0.757),
    ("triangle", "random", -0.510),
    ("triangle", "sobol", -0.575),
    ("triangle", "owen-sobol", -0.738),
];

/// The README's slopes of study 2 (pixels crossed by an edge).
const README_STUDY_2: [(&str, f64); 4] = [
    ("random", -0.498),
    ("stratified", -0.757),
    ("jittered-hammersley", -0.792),
    ("halton", -0.787),
];

/// Slope and its standard error of the series of `case` and `sequence`.
fn fitted(series: &[Series], case: &str, sequence: &str) -> (f64, f64) {
    let f = series
        .iter()
        .find(|s| s.case == case && s.sequence == sequence)
        .and_then(|s| s.fit)
        .unwrap_or_else(|| panic!("no fit for {sequence} on {case}"));
    (f.slope, f.slope_se)
}

/// The README's figure lies within 3 standard errors of the measured slope, and the standard
/// error is small enough for that to mean something.
fn check_stated(what: &str, (slope, se): (f64, f64), stated: f64) {
    eprintln!("{what}: measured {slope:.3} ± {se:.3}, README {stated}");
    assert!(
        se < 0.05,
        "{what}: slope {slope:.3} ± {se:.3} is not resolved"
    );
    assert!(
        (slope - stated).abs() <= 3.0 * se,
        "{what}: measured {slope:.3} ± {se:.3}, the README says {stated}"
    );
}

/// `slope ± 3 se` lies inside `band`.
fn check_band(what: &str, (slope, se): (f64, f64), band: (f64, f64)) {
    assert!(
        band.0 <= slope - 3.0 * se && slope + 3.0 * se <= band.1,
        "{what}: {slope:.3} ± 3·{se:.3} is not inside {band:?}"
    );
}

/// Theory's bands, disjoint: random N^{-1/2}; QMC on indicators N^{-3/4}; QMC on smooth
/// integrands N^{-1} (log factors lower it a little); Owen-scrambled nets N^{-3/2} (with the log
/// factor, about −1.4 at these N).
const RANDOM: (f64, f64) = (-0.6, -0.4);
const EDGES: (f64, f64) = (-0.88, -0.62);
const SMOOTH: (f64, f64) = (-1.2, -0.89);
const OWEN_SMOOTH: (f64, f64) = (-1.55, -1.25);

#[test]
fn quick_study_slopes_are_the_readme_figures_and_in_disjoint_bands() {
    const _: () = assert!(RANDOM.0 > EDGES.1 && EDGES.0 > SMOOTH.1 && SMOOTH.0 > OWEN_SMOOTH.1);
    let series = quick_2d();
    // 6 Genz families + disc + triangle, seven sequences each.
    assert_eq!(series.len(), 56);
    for (case, sequence, stated) in README_STUDY_1 {
        let what = format!("{sequence} on {case}");
        let f = fitted(&series, case, sequence);
        check_stated(&what, f, stated);
        let indicator = case == "disc" || case == "triangle";
        match (sequence, indicator) {
            ("random", _) => check_band(&what, f, RANDOM),
            // Shifted Sobol on the triangle is the README's exception: the triangle's edges
            // align with the net's structure, which a shift does not break, and its rate is
            // close to random's: only the README's figure is checked.
            ("sobol", true) if case == "triangle" => {}
            (_, true) => check_band(&what, f, EDGES),
            ("sobol", false) => check_band(&what, f, SMOOTH),
            _ => check_band(&what, f, OWEN_SMOOTH),
        }
    }
}

#[test]
fn quick_pixel_study_slopes_are_the_readme_figures() {
    let series = summarise(
        &PixelStudy::quick()
            .run()
            .expect("the quick pixel study runs"),
        expected_slope,
    );
    assert_eq!(series.len(), 4);
    for (sampler, stated) in README_STUDY_2 {
        let f = fitted(&series, "edge", sampler);
        let what = format!("{sampler} on pixels crossed by an edge");
        check_stated(&what, f, stated);
        check_band(&what, f, if sampler == "random" { RANDOM } else { EDGES });
    }
}
