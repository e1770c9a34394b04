//! The default render's bias per pixel at 256², over independent seeds, against the project's
//! path tracer (16,384 samples per pixel, stored in `tests/data/` with its per-pixel variance;
//! `scripts/make-bias-references` makes them).
//!
//! The statistic is [`SeedSums::bias`]: the mean of `K` renders against the reference, the
//! renders' variance of the mean and the reference's variance subtracted, per surface and over
//! the image, with jackknife standard errors over the renders (a render's errors are
//! correlated across a whole surface, so a per-pixel error count would overstate what `K`
//! seeds show).

use crate::common::{default_settings, stored_reference};
use radiosity::Image;
use radiosity::pipeline::render;
use radiosity::reference::bias::{SeedSums, SetBias, surface_labels};
use radiosity::reference::metrics::luminaire_mask;
use statrs::distribution::{ContinuousCDF, StudentsT};

const SIZE: usize = 256;
const SEEDS: std::ops::Range<u64> = 20..28;

/// The per-pixel RMS bias that the data may not show to be exceeded (at [`t_quantile`]
/// standard errors), per surface and over the image. The interleaving filter averages only the
/// shadowed part of the light, and that to second order, which leaves 0.3 % over the Cornell
/// box's image and 0.9 % on its floor's contact shadows at 256², measured against
/// `--interleave 1` on the same VPLs; 8 seeds against the path tracer see neither (their
/// ranges reach 1–3 %, so a misplaced, mis-weighted or mis-normalised filter, which leaves
/// far more, fails, as the checkerboard below does).
const RMS_BOUND: f64 = 0.005;

/// How many jackknife standard errors a set may be from the reference: Student's t with
/// `K − 1` degrees of freedom at a two-sided 0.1 % (about a dozen sets are tested per scene, so
/// a right renderer fails one of them by chance about 1 % of the time). A render's errors are
/// heavy-tailed (a VPL near a surface), so `K = 8` seeds leave wide margins; normal
/// quantiles would make the test fail on the two rooms with a right renderer.
fn t_quantile() -> f64 {
    let dof = (SEEDS.end - SEEDS.start - 1) as f64;
    StudentsT::new(0.0, 1.0, dof)
        .unwrap()
        .inverse_cdf(1.0 - 0.0005)
}

struct Measured {
    sums: SeedSums,
    labels: Vec<Option<u32>>,
    reference: Image,
    variance: Image,
}

impl Measured {
    /// The default renders of seeds 20–27 of a built-in scene at 256², with the pixels
    /// outside the luminaire and its one-pixel border labelled by surface.
    fn of(scene_name: &str) -> Self {
        let (scene, _) = radiosity::scene::builtin::scene(scene_name)
            .unwrap()
            .unwrap();
        let (reference, variance) = stored_reference(&format!("{scene_name}256"));
        assert_eq!((reference.width, reference.height), (SIZE, SIZE));
        let mut sums = SeedSums::new(SIZE, SIZE);
        for seed in SEEDS {
            let out = render(&scene, &default_settings(SIZE, seed), &()).unwrap();
            sums.add(&out.accumulation.image()).unwrap();
        }
        let keep = luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
        let labels = surface_labels(&scene, SIZE, SIZE, &keep).unwrap();
        Measured {
            sums,
            labels,
            reference,
            variance,
        }
    }

    /// Every surface of at least 400 pixels, and the image last.
    fn biases(&self, sums: &SeedSums) -> Vec<(u32, SetBias)> {
        let all = sums.bias(&self.reference, &self.variance, &self.labels);
        all.unwrap()
            .into_iter()
            .filter(|(l, b)| *l == u32::MAX || b.pixels >= 400)
            .collect()
    }
}

fn name_of(label: u32) -> String {
    if label == u32::MAX {
        "the image".to_string()
    } else {
        format!("surface {label}")
    }
}

/// A set's statistics as the tests print them: pixels, the RMS bias and its range at `t`
/// standard errors, the mean bias and its standard error.
fn stated(b: &SetBias, t: f64) -> String {
    format!(
        "{} px, RMS bias {:.3} % ({t:.2}-SE range {:.3}–{:.3} %), mean {:+.3} % ± {:.3} %",
        b.pixels,
        100.0 * b.rms,
        100.0 * b.rms_lower(t),
        100.0 * b.rms_upper(t),
        100.0 * b.mean,
        100.0 * b.mean_error
    )
}

/// Every surface's and the image's mean within [`t_quantile`] of its standard errors of the
/// reference's, and no RMS bias shown above [`RMS_BOUND`] at that many standard errors.
fn check(scene: &str, biases: &[(u32, SetBias)]) {
    let t = t_quantile();
    for (label, b) in biases {
        let what = name_of(*label);
        eprintln!("{scene} {what}: {}", stated(b, t));
        assert!(
            b.mean.abs() <= t * b.mean_error,
            "{scene} {what}: mean bias {:+.3} % is more than {t:.2} SE ({:.3} %) from the reference",
            100.0 * b.mean,
            100.0 * b.mean_error
        );
        assert!(
            b.rms_lower(t) <= RMS_BOUND,
            "{scene} {what}: an RMS bias of at least {:.3} % (bound {:.1} %)",
            100.0 * b.rms_lower(t),
            100.0 * RMS_BOUND
        );
    }
}

#[test]
fn cornell_default_per_pixel_bias_is_bounded_and_the_statistic_sees_a_larger_one() {
    let m = Measured::of("cornell");
    check("cornell", &m.biases(&m.sums));
    // The same renders with a per-pixel bias of ±5 % in a checkerboard (none in the mean):
    // the statistic must show it above the bound over the image, so the bound above is one
    // that 8 seeds can test.
    let mut biased = SeedSums::new(SIZE, SIZE);
    for im in m.sums.images() {
        let mut im = im.clone();
        for (p, px) in im.pixels.iter_mut().enumerate() {
            *px *= if (p % SIZE + p / SIZE).is_multiple_of(2) {
                1.05
            } else {
                0.95
            };
        }
        biased.add(&im).unwrap();
    }
    let image = m.biases(&biased).pop().unwrap().1;
    eprintln!(
        "cornell with a ±5 % checkerboard: RMS bias {:.3} % (at least {:.3} %)",
        100.0 * image.rms,
        100.0 * image.rms_lower(t_quantile())
    );
    assert!(
        image.rms_lower(t_quantile()) > RMS_BOUND,
        "a ±5 % checkerboard bias shows only as ≥ {:.3} %",
        100.0 * image.rms_lower(t_quantile())
    );
}

#[test]
fn two_rooms_default_per_pixel_bias_is_bounded() {
    let m = Measured::of("two-rooms");
    check("two-rooms", &m.biases(&m.sums));
}

/// The interleaving filter's own per-pixel bias, which the 8 seeds against the path tracer
/// above cannot resolve: each default render minus the same render with `--interleave 1`
/// (the same VPLs, offsets and compensation rays, so the walk's noise cancels), at 64² over
/// seeds 30–37, with the paired differences' variance subtracted. Measured: 1.44 % RMS over the
/// image (`B²` ± 0.07·10⁻⁴) and 4.1 % on the floor, whose contact shadows span a few pixels
/// at 64²; averaging the whole irradiance left 3.09 % and 7.1 %, which these bounds fail.
#[test]
fn the_interleaving_filters_own_per_pixel_bias_is_bounded() {
    const PAIRED_SIZE: usize = 64;
    const IMAGE_BOUND: f64 = 0.02;
    const SURFACE_BOUND: f64 = 0.055;
    let (scene, _) = radiosity::scene::builtin::scene("cornell")
        .unwrap()
        .unwrap();
    // The stored 256² reference averaged down to 64²: it only scales the differences.
    let (mut reference, _) = stored_reference("cornell256");
    while reference.width > PAIRED_SIZE {
        let (w, h) = (reference.width / 2, reference.height / 2);
        let mut pixels = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let g = |dx: usize, dy: usize| reference.get(2 * x + dx, 2 * y + dy);
                pixels.push((g(0, 0) + g(1, 0) + g(0, 1) + g(1, 1)) * 0.25);
            }
        }
        reference = Image {
            width: w,
            height: h,
            pixels,
        };
    }
    let mut sums = SeedSums::new(PAIRED_SIZE, PAIRED_SIZE);
    for seed in 30..38 {
        let settings = default_settings(PAIRED_SIZE, seed);
        let mut every = settings.clone();
        every.config.gather.interleave = 1;
        let il3 = render(&scene, &settings, &()).unwrap().accumulation.image();
        let il1 = render(&scene, &every, &()).unwrap().accumulation.image();
        let mut paired = il3.clone();
        for ((p, b), r) in paired
            .pixels
            .iter_mut()
            .zip(&il1.pixels)
            .zip(&reference.pixels)
        {
            *p = *p - *b + *r;
        }
        sums.add(&paired).unwrap();
    }
    let zero = Image {
        width: PAIRED_SIZE,
        height: PAIRED_SIZE,
        pixels: vec![radiosity::glam::Vec3::ZERO; PAIRED_SIZE * PAIRED_SIZE],
    };
    let keep = luminaire_mask(&scene, PAIRED_SIZE, PAIRED_SIZE, 1).unwrap();
    let labels = surface_labels(&scene, PAIRED_SIZE, PAIRED_SIZE, &keep).unwrap();
    let t = t_quantile();
    for (label, b) in sums.bias(&reference, &zero, &labels).unwrap() {
        if label != u32::MAX && b.pixels < 200 {
            continue;
        }
        let what = name_of(label);
        let bound = if label == u32::MAX {
            IMAGE_BOUND
        } else {
            SURFACE_BOUND
        };
        eprintln!("interleave 3 vs 1, 64², {what}: {}", stated(&b, t));
        assert!(
            b.rms_lower(t) <= bound,
            "{what}: the filter leaves an RMS bias of at least {:.3} % (bound {:.1} %)",
            100.0 * b.rms_lower(t),
            100.0 * bound
        );
    }
}
