//! `ir render` is the library's pipeline: for every VPL sampling and every gather method, the
//! image `ir render` writes is bit for bit the image `radiosity::pipeline::render` returns for
//! the same settings, built here from the library's own defaults.

use crate::common::{ir, s, scratch};
use radiosity::pipeline::{GatherMethod, RenderSettings, VplSampling, render};
use radiosity::vpl::metropolis::MetropolisSettings;
use radiosity::vpl::reverse::ReverseSettings;

const SIZE: usize = 16;
const PATHS: u32 = 96;
const SEED: u64 = 3;

/// The library's settings of `ir render --width 16 --height 16 --paths 96 --seed 3 --passes 8`.
fn base() -> RenderSettings {
    let mut s = RenderSettings::default();
    s.config.walk.paths = PATHS;
    (s.config.gather.width, s.config.gather.height) = (SIZE, SIZE);
    s.config.gather.passes = 8;
    (s.config.seed, s.config.gather.seed) = (SEED, SEED);
    s
}

#[test]
fn ir_render_writes_the_image_the_library_renders() {
    let dir = scratch("library");
    let chain = MetropolisSettings {
        chain_length: PATHS,
        ..Default::default()
    };
    let samplings: [(&[&str], VplSampling); 3] = [
        (&[], VplSampling::Standard),
        (
            &["--vpl-sampling", "bidirectional"],
            VplSampling::Bidirectional(Default::default()),
        ),
        (
            &["--vpl-sampling", "metropolis"],
            VplSampling::Metropolis(chain),
        ),
    ];
    let gathers: [(&[&str], GatherMethod); 3] = [
        (&[], GatherMethod::Brute),
        (&["--gather", "lightcuts"], GatherMethod::lightcuts()),
        (&["--gather", "stochastic"], GatherMethod::stochastic()),
    ];
    let scene = radiosity::cornell_box().unwrap();
    let mut cases = 0;
    for (sf, sampling) in &samplings {
        for (gf, gather) in &gathers {
            for reverse in [false, true] {
                if reverse && matches!(sampling, VplSampling::Metropolis(_)) {
                    continue;
                }
                let out = dir.join(format!("r{cases}.exr"));
                let mut args = vec![
                    "render",
                    "--width",
                    "16",
                    "--height",
                    "16",
                    "--paths",
                    "96",
                    "--seed",
                    "3",
                    "--passes",
                    "8",
                    "--threads",
                    "2",
                    "-q",
                    "-o",
                ];
                args.push(s(&out));
                args.extend_from_slice(sf);
                args.extend_from_slice(gf);
                if reverse {
                    args.extend_from_slice(&["--reverse-vpls", "64"]);
                }
                let o = ir(&args);
                assert!(
                    o.status.success(),
                    "{args:?}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                let cli = radiosity::output::read_linear_image(&out).unwrap();
                let settings = RenderSettings {
                    sampling: *sampling,
                    gather: *gather,
                    reverse: reverse.then(|| ReverseSettings {
                        count: 64,
                        ..Default::default()
                    }),
                    ..base()
                };
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(2)
                    .build()
                    .unwrap();
                let lib = pool.install(|| render(&scene, &settings, &())).unwrap();
                let image = lib.accumulation.image();
                assert_eq!((cli.width, cli.height), (image.width, image.height));
                let differ = cli
                    .pixels
                    .iter()
                    .zip(&image.pixels)
                    .filter(|(a, b)| {
                        a.to_array().map(f32::to_bits) != b.to_array().map(f32::to_bits)
                    })
                    .count();
                assert_eq!(differ, 0, "{args:?}: {differ} pixels differ");
                assert!(
                    image.pixels.iter().any(|p| p.max_element() > 0.0),
                    "{args:?}: black"
                );
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 15);
    std::fs::remove_dir_all(&dir).ok();
}
