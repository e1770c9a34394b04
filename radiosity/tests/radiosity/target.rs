//! Rendering to an error target: the RMSE that `render_to_target` estimates from the spread of
//! its batches agrees with the error the batch mean actually has, measured against a mean of
//! many more independent batches; and it stops once the estimate meets the target.

use radiosity::pipeline::target::{TargetSettings, render_to_target};
use radiosity::pipeline::walk_and_gather as render;
use radiosity::{Accumulation, Error, Image, RenderConfig, Scene, WalkSettings, cornell_box};
use sampling::SequenceKind;

const SIZE: usize = 24;

fn batch(scene: &Scene, seed: u64) -> Result<Accumulation, Error> {
    let mut c = RenderConfig {
        walk: WalkSettings {
            paths: 256,
            ..Default::default()
        },
        sequence: SequenceKind::OwenSobol,
        seed,
        ..Default::default()
    };
    c.gather.width = SIZE;
    c.gather.height = SIZE;
    c.gather.passes = 16;
    c.gather.seed = seed;
    // Interleaving off: its filter's blur is a bias the spread of the batches cannot show.
    c.gather.interleave = 1;
    Ok(render(scene, &c)?.1)
}

/// Relative RMSE of `x` against `truth` over `mask`.
fn relative_rmse(x: &Image, truth: &[[f64; 3]], mask: &[bool]) -> f64 {
    let (mut e, mut n) = (0.0f64, 0.0f64);
    for ((p, t), &m) in x.pixels.iter().zip(truth).zip(mask) {
        if m {
            let p = p.as_dvec3();
            e += (p.x - t[0]).powi(2) + (p.y - t[1]).powi(2) + (p.z - t[2]).powi(2);
            n += t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
        }
    }
    (e / n).sqrt()
}

#[test]
fn estimated_rmse_matches_the_spread_of_independent_batches() {
    let scene = cornell_box().unwrap();
    let mask = radiosity::reference::metrics::luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
    // The truth: per-pixel mean and variance over 96 independent batches (seeds apart from the
    // ones the target runs use).
    let truth_batches = 96u64;
    let mut sum = vec![[0.0f64; 3]; SIZE * SIZE];
    let mut sq = vec![[0.0f64; 3]; SIZE * SIZE];
    for b in 0..truth_batches {
        let im = batch(&scene, 10_000 + b).unwrap().image();
        for ((s, q), p) in sum.iter_mut().zip(&mut sq).zip(&im.pixels) {
            for c in 0..3 {
                let x = f64::from(p[c]);
                s[c] += x;
                q[c] += x * x;
            }
        }
    }
    let k = truth_batches as f64;
    let mean: Vec<[f64; 3]> = sum.iter().map(|s| s.map(|x| x / k)).collect();
    let (mut var, mut norm) = (0.0f64, 0.0f64);
    for ((s, q), &m) in sum.iter().zip(&sq).zip(&mask) {
        if m {
            for c in 0..3 {
                var += (q[c] - s[c] * s[c] / k) / (k - 1.0);
                norm += (s[c] / k).powi(2);
            }
        }
    }
    // Relative RMSE of one batch, from the 96.
    let sigma1 = (var / norm).sqrt();

    // A fixed 16 batches (a target it cannot meet sooner): the estimate against the truth.
    let fixed = TargetSettings {
        target: 1e-9,
        min_batches: 16,
        max_batches: 16,
    };
    let out = render_to_target(&fixed, Some(&mask), |b| batch(&scene, b), &|_, _| {}).unwrap();
    assert!(!out.met);
    assert_eq!(out.batches, 16);
    assert_eq!(out.estimates.len(), 15);
    let expected = sigma1 / 16f64.sqrt();
    let ratio = out.estimate() / expected;
    eprintln!(
        "one batch {:.4}; 16 batches: estimated {:.4}, expected {expected:.4} (ratio {ratio:.3})",
        sigma1,
        out.estimate()
    );
    assert!(
        (0.6..1.5).contains(&ratio),
        "estimate {} vs expected {expected}",
        out.estimate()
    );
    // The mean's actual error against the truth (whose own noise is σ1/√96) agrees too.
    let actual = relative_rmse(&out.mean.image(), &mean, &mask);
    let actual_corrected = (actual.powi(2) - sigma1.powi(2) / k).max(0.0).sqrt();
    eprintln!("actual error of the 16-batch mean {actual:.4} ({actual_corrected:.4} corrected)");
    assert!(
        (0.5..2.0).contains(&(actual_corrected / out.estimate())),
        "actual {actual_corrected} vs estimated {}",
        out.estimate()
    );
    // The energies of the mean are per batch, the VPL count is the total.
    assert!(out.mean.total_vpls > 16 * 256);
    assert!(out.mean.clamped_fraction() > 0.0 && out.mean.clamped_fraction() < 0.5);

    // A reachable target: stops once met, after at least min_batches, with about
    // (σ1 / target)² batches.
    let target = 1.2 * sigma1 / 8f64.sqrt();
    let settings = TargetSettings {
        target,
        ..Default::default()
    };
    let seen = std::cell::Cell::new(0u32);
    let out = render_to_target(
        &settings,
        Some(&mask),
        |b| batch(&scene, 500 + b),
        &|b, _| seen.set(b),
    )
    .unwrap();
    eprintln!(
        "target {target:.4}: {} batches, estimates {:?}",
        out.batches, out.estimates
    );
    assert!(out.met && out.estimate() <= target);
    assert!(
        out.batches >= 4 && out.batches <= 24,
        "{} batches",
        out.batches
    );
    assert_eq!(seen.get(), out.batches);
    // estimates[i] is the estimate after i + 2 batches: none from the 4th batch on, before the
    // last, met the target.
    let before = &out.estimates[..out.estimates.len() - 1];
    assert!(before.iter().skip(2).all(|&e| e > target), "{before:?}");
}

#[test]
fn bad_targets_are_refused() {
    let scene = cornell_box().unwrap();
    for (target, min, max) in [
        (0.0, 4, 16),
        (-0.1, 4, 16),
        (f64::NAN, 4, 16),
        (f64::INFINITY, 4, 16),
        (1.5, 4, 16),
        (0.1, 1, 16),
        (0.1, 8, 4),
    ] {
        let s = TargetSettings {
            target,
            min_batches: min,
            max_batches: max,
        };
        let r = render_to_target(&s, None, |b| batch(&scene, b), &|_, _| {});
        assert!(
            matches!(r, Err(Error::InvalidSetting { .. })),
            "{target} {min} {max}: {r:?}"
        );
    }
    // A mask of the wrong size.
    let s = TargetSettings::default();
    let r = render_to_target(&s, Some(&[true; 3]), |b| batch(&scene, b), &|_, _| {});
    assert!(matches!(r, Err(Error::InvalidSetting { name: "mask", .. })));
}
