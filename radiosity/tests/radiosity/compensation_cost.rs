//! The clamp's compensation gives more than it costs on every built-in scene and on a long
//! tunnel lit by small lamps (where the automatic clamp acts on much of the light): the default
//! render's noise-corrected error against a path-traced reference is below the same render's
//! without compensation, and the compensation adds no isolated bright pixels (pixels brighter
//! than 5× the median of their 5 × 5 neighbourhood, outside the luminaires) beyond what the
//! render without it has. The references (64², 8,192 samples per pixel, with their per-pixel
//! variance) are stored in `tests/data/scenes64/`; `scripts/make-scene-references` makes them.

use crate::common::{default_settings, stored_reference};
use radiosity::Scene;
use radiosity::pipeline::render;
use radiosity::reference::metrics::{luminaire_mask, relative_rmse_debiased};
use radiosity::reference::outliers::isolated_bright_share;
use std::path::Path;

const SIZE: usize = 64;

fn data() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn scene(name: &str) -> Scene {
    if name == "tunnel" {
        return radiosity::scene::loader::load_scene(&data().join("tunnel/tunnel.toml"))
            .unwrap()
            .0;
    }
    radiosity::scene::builtin::scene(name).unwrap().unwrap().0
}

/// (noise-corrected error, share of isolated bright pixels) of the default render with
/// seed 1, with and without compensation, and the reference's share.
fn measure(name: &str) -> [(f64, f64); 3] {
    let scene = scene(name);
    let (reference, variance) = stored_reference(&format!("scenes64/{name}"));
    let keep = luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
    let mut settings = default_settings(SIZE, 1);
    let mut run = |compensate: bool| {
        settings.config.gather.compensate = compensate;
        let im = render(&scene, &settings, &()).unwrap().accumulation.image();
        let (err, _, _) = relative_rmse_debiased(&im, &reference, &variance, Some(&keep)).unwrap();
        (err, isolated_bright_share(&im, &keep, 2, 5.0).unwrap())
    };
    let (with, without) = (run(true), run(false));
    let reference_share = isolated_bright_share(&reference, &keep, 2, 5.0).unwrap();
    [with, without, (0.0, reference_share)]
}

#[test]
fn compensation_lowers_the_error_and_adds_no_isolated_bright_pixels() {
    // Two pixels of 4,096: the shares of one seed's renders move by that much between seeds.
    let slack = 2.0 / (SIZE * SIZE) as f64;
    let scenes = [
        "cornell",
        "cornell-glossy",
        "cornell-glossy-sharp",
        "cornell-mirror",
        "cornell-glass",
        "cornell-spheres",
        "two-rooms",
        "tunnel",
    ];
    for name in scenes {
        let [with, without, reference] = measure(name);
        eprintln!(
            "{name}: error {:.2} % with compensation, {:.2} % without; isolated bright pixels {:.3} % / {:.3} % (reference {:.3} %)",
            100.0 * with.0,
            100.0 * without.0,
            100.0 * with.1,
            100.0 * without.1,
            100.0 * reference.1
        );
        assert!(
            with.0 <= without.0,
            "{name}: compensation raised the error from {:.2} % to {:.2} %",
            100.0 * without.0,
            100.0 * with.0
        );
        assert!(
            with.1 <= without.1 + slack,
            "{name}: compensation added isolated bright pixels ({:.3} % against {:.3} %)",
            100.0 * with.1,
            100.0 * without.1
        );
    }
}
