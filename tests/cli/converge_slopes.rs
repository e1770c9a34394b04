//! The fitted convergence rates of the `ir converge --quick` studies 1 and 2 are the ones
//! `docs/convergence.md` states (its tables and text are read and must hold the figures below),
//! and lie where theory puts them: random points at N^{-1/2}, (rotated) Sobol on
//! smooth 2-D integrands near N^{-1}, Owen-scrambled Sobol near N^{-3/2}, indicators and
//! pixels crossed by an edge near N^{-3/4}; interlaced Sobol nets of order α = 2 and 3 on smooth,
//! non-periodic integrands far beyond N^{-3/2}, order 3 beyond order 2.

use radiosity::convergence::integrals::{IntegralStudy, PixelStudy, expected_slope};
use radiosity::convergence::{Series, summarise};
use std::path::Path;

/// The file that states the figures below.
const DOC: &str = "docs/convergence.md";

/// The quick preset of study 1 (same N range, repetitions, seed and sequence list, hence the
/// same randomisations as `ir converge --quick`), restricted to the 2-D cases.
fn quick_2d() -> Vec<Series> {
    let mut study = IntegralStudy::quick();
    study.dims = vec![2];
    summarise(&study.run().expect("the quick study runs"), expected_slope)
}

/// The table of study 1 in `docs/convergence.md` (2-D integrands): case, sequence, slope as
/// stated.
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

/// The slopes of study 2 (pixels crossed by an edge) in `docs/convergence.md`.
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

/// The stated figure lies within 3 standard errors of the measured slope, and the standard
/// error is small enough for that to mean something.
fn check_stated(what: &str, (slope, se): (f64, f64), stated: f64, max_se: f64) {
    eprintln!("{what}: measured {slope:.3} ± {se:.3}, {DOC} {stated}");
    assert!(
        se < max_se,
        "{what}: slope {slope:.3} ± {se:.3} is not resolved"
    );
    assert!(
        (slope - stated).abs() <= 3.0 * se,
        "{what}: measured {slope:.3} ± {se:.3}, {DOC} says {stated}"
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
fn quick_study_slopes_are_the_stated_figures_and_in_disjoint_bands() {
    const _: () = assert!(RANDOM.0 > EDGES.1 && EDGES.0 > SMOOTH.1 && SMOOTH.0 > OWEN_SMOOTH.1);
    let series = quick_2d();
    // 6 Genz families + disc + triangle, seven sequences each; 2 higher-order cases, five
    // interlaced nets each.
    assert_eq!(series.len(), 56 + 10);
    for (case, sequence, stated) in README_STUDY_1 {
        let what = format!("{sequence} on {case}");
        let f = fitted(&series, case, sequence);
        check_stated(&what, f, stated, 0.05);
        let indicator = case == "disc" || case == "triangle";
        match (sequence, indicator) {
            ("random", _) => check_band(&what, f, RANDOM),
            // Shifted Sobol on the triangle is the stated exception: the triangle's edges
            // align with the net's structure, which a shift does not break, and its rate is
            // close to random's: only the stated figure is checked.
            ("sobol", true) if case == "triangle" => {}
            (_, true) => check_band(&what, f, EDGES),
            ("sobol", false) => check_band(&what, f, SMOOTH),
            _ => check_band(&what, f, OWEN_SMOOTH),
        }
    }
}

/// The higher-order series of the quick preset alone (the same randomisations as in
/// `ir converge --quick`: their seeds do not depend on the other cases).
fn quick_higher_order() -> Vec<Series> {
    let mut study = IntegralStudy::quick();
    study.families.clear();
    study.dims.clear();
    study.indicators = false;
    study.sequences.clear();
    summarise(&study.run().expect("the quick study runs"), expected_slope)
}

/// The slopes of the interlaced Sobol nets (study 1, higher-order cases) in
/// `docs/convergence.md`.
const README_HIGHER_ORDER: [(&str, &str, f64); 10] = [
    ("exp-d2", "shift-interlaced-sobol-a1", -1.012),
    ("exp-d2", "shift-interlaced-sobol-a2", -2.16),
    ("exp-d2", "shift-interlaced-sobol-a3", -2.93),
    ("exp-d2", "lms-interlaced-sobol-a2", -2.19),
    ("exp-d2", "lms-interlaced-sobol-a3", -2.32),
    ("cosine-d2", "shift-interlaced-sobol-a1", -0.963),
    ("cosine-d2", "shift-interlaced-sobol-a2", -2.34),
    ("cosine-d2", "shift-interlaced-sobol-a3", -2.56),
    ("cosine-d2", "lms-interlaced-sobol-a2", -2.11),
    ("cosine-d2", "lms-interlaced-sobol-a3", -1.94),
];

/// `a` is steeper than `b` by more than 3 standard errors of the difference.
fn steeper(what: &str, (a, se_a): (f64, f64), (b, se_b): (f64, f64)) {
    let se = se_a.hypot(se_b);
    assert!(
        a + 3.0 * se < b,
        "{what}: {a:.3} ± {se_a:.3} is not steeper than {b:.3} ± {se_b:.3}"
    );
}

#[test]
fn interlaced_nets_converge_at_higher_order_and_the_docs_say_how_fast() {
    let series = quick_higher_order();
    assert_eq!(series.len(), 10);
    // The RMSE over digital shifts is the net's own sum over its dual net, and it falls in
    // steps where the net's quality parameter jumps (order 2 in 2-D has t = 7 at m = 8 and
    // t = 5 on either side): the fit's residuals are those steps, which no number of
    // repetitions removes, so the standard errors are larger than the other series'.
    const MAX_SE: f64 = 0.2;
    for (case, sequence, stated) in README_HIGHER_ORDER {
        let what = format!("{sequence} on {case}");
        check_stated(&what, fitted(&series, case, sequence), stated, MAX_SE);
    }
    for case in ["exp-d2", "cosine-d2"] {
        let baseline = fitted(&series, case, "shift-interlaced-sobol-a1");
        check_band(&format!("shifted Sobol on {case}"), baseline, SMOOTH);
        for alpha in [2, 3] {
            for r in ["shift", "lms"] {
                let what = format!("{r} order {alpha} on {case}");
                let f = fitted(&series, case, &format!("{r}-interlaced-sobol-a{alpha}"));
                // Beyond what an order-1 net reaches, and beyond Owen scrambling's −3/2.
                steeper(&what, f, baseline);
                assert!(f.0 + 3.0 * f.1 < -1.5, "{what}: {f:?}");
                if alpha == 2 {
                    assert!(f.0 + 3.0 * f.1 < -1.7, "{what}: {f:?}");
                }
            }
        }
    }
    // Order 3 beats order 2 on the product of exponentials (on the cosine, whose mixed
    // derivatives of order 3 are about 50 times larger, the two are not resolved by N = 2^13,
    // where order 3 stops: see docs/convergence.md).
    steeper(
        "shifted order 3 against order 2 on exp-d2",
        fitted(&series, "exp-d2", "shift-interlaced-sobol-a3"),
        fitted(&series, "exp-d2", "shift-interlaced-sobol-a2"),
    );
}

#[test]
fn quick_pixel_study_slopes_are_the_stated_figures() {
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
        check_stated(&what, f, stated, 0.05);
        check_band(&what, f, if sampler == "random" { RANDOM } else { EDGES });
    }
}

/// The text of `docs/convergence.md`.
fn doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(DOC))
        .unwrap_or_else(|e| panic!("read {DOC}: {e}"))
}

/// The cells of the one Markdown table row of `doc` whose first cell is `label`.
fn row<'a>(doc: &'a str, label: &str) -> Vec<&'a str> {
    let rows: Vec<Vec<&str>> = doc
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| {
            l.trim()
                .trim_matches('|')
                .split('|')
                .map(str::trim)
                .collect()
        })
        .filter(|cells: &Vec<&str>| cells[0] == label)
        .collect();
    assert_eq!(rows.len(), 1, "{DOC} has one table row {label:?}");
    rows.into_iter().next().unwrap()
}

/// The leading number of a cell or phrase such as "−1.405 ± 0.018" (with a Unicode minus).
fn number(text: &str) -> f64 {
    let first = text.split_whitespace().next().unwrap_or("");
    first
        .replace('\u{2212}', "-")
        .parse()
        .unwrap_or_else(|_| panic!("{DOC}: not a number: {text:?}"))
}

#[test]
fn the_docs_state_the_figures_these_tests_check() {
    let doc = doc();
    // Study 1: the table's columns are random, shifted Sobol, Owen-Sobol.
    assert!(
        doc.contains("| 2-D integrand | random | Sobol (shifted) | Owen-Sobol |"),
        "{DOC}: study 1's table header"
    );
    for (case, sequence, stated) in README_STUDY_1 {
        let label = match case {
            "gaussian-d2" => "Gaussian",
            "product-peak-d2" => "product peak",
            "oscillatory-d2" => "oscillatory",
            "disc" => "disc (indicator)",
            "triangle" => "triangle (indicator)",
            other => panic!("no row for {other}"),
        };
        let column = match sequence {
            "random" => 1,
            "sobol" => 2,
            "owen-sobol" => 3,
            other => panic!("no column for {other}"),
        };
        let cell = row(&doc, label)[column];
        assert_eq!(number(cell), stated, "{DOC}: {sequence} on {case}: {cell}");
    }
    // The higher-order table: shift α = 1, 2, 3, then LMS α = 2, 3.
    assert!(
        doc.contains(
            "| 2-D integrand | shift α = 1 | shift α = 2 | shift α = 3 | LMS α = 2 | LMS α = 3 |"
        ),
        "{DOC}: the higher-order table's header"
    );
    for (case, sequence, stated) in README_HIGHER_ORDER {
        let column = match sequence {
            "shift-interlaced-sobol-a1" => 1,
            "shift-interlaced-sobol-a2" => 2,
            "shift-interlaced-sobol-a3" => 3,
            "lms-interlaced-sobol-a2" => 4,
            "lms-interlaced-sobol-a3" => 5,
            other => panic!("no column for {other}"),
        };
        let cell = row(&doc, case)[column];
        assert_eq!(number(cell), stated, "{DOC}: {sequence} on {case}: {cell}");
    }
    // Study 2, in the text: "Pixels crossed by an edge (study 2): random −0.498, …".
    const LEAD: &str = "Pixels crossed by an edge (study 2):";
    let start = doc.find(LEAD).unwrap_or_else(|| panic!("{DOC}: {LEAD:?}")) + LEAD.len();
    let rest = &doc[start..];
    // The sentence ends at a full stop followed by white space (not at a decimal point).
    let end = rest
        .char_indices()
        .find(|&(i, c)| c == '.' && rest[i + 1..].chars().next().is_none_or(char::is_whitespace))
        .map_or(rest.len(), |(i, _)| i);
    let stated: Vec<(String, f64)> = rest[..end]
        .split(',')
        .map(|part| {
            let part = part.split_whitespace().collect::<Vec<_>>().join(" ");
            let (label, value) = part.rsplit_once(' ').expect("label and slope");
            (label.to_lowercase().replace(' ', "-"), number(value))
        })
        .collect();
    assert_eq!(stated.len(), README_STUDY_2.len(), "{DOC}: {stated:?}");
    for (sampler, slope) in README_STUDY_2 {
        assert!(
            stated.iter().any(|(s, v)| s == sampler && *v == slope),
            "{DOC}: {sampler} {slope} not stated in {stated:?}"
        );
    }
}
