//! The three VPL samplings against the independent path tracer: on the Cornell box and the two
//! rooms, the mean over independent seeds of each method's image agrees with the path-traced
//! image's mean within the combined standard error. The gather clamps and compensates (the
//! clamp's removed light is added back in expectation, so no bias term is allowed for) but does
//! not interleave: on an image this small the interleaving filter's blur across edges moves
//! the Cornell box's mean by about +1.2 % (256 seeds: 1.27 % ± 0.30 % with it, 0.16 % ± 0.30 %
//! without), which would hide a sampling error of that size.

use crate::common::{
    builtin_scene, masked_mean, mean_over_seeds, random_config, reference_mean_se,
};
use radiosity::RenderConfig;
use radiosity::pipeline::{RenderSettings, VplSampling, render};
use radiosity::reference::metrics::luminaire_mask;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::vpl::metropolis::MetropolisSettings;

const SIZE: usize = 12;
const SEEDS: u64 = 32;
const PATHS: u32 = 512;

/// The three samplings at their default parameters (the chain as long as the walk has paths,
/// as `ir render` runs it), by the pipeline with `cfg` as given.
fn settings(cfg: RenderConfig, k: usize) -> RenderSettings {
    let sampling = match k {
        0 => VplSampling::Standard,
        1 => VplSampling::Bidirectional(Default::default()),
        _ => VplSampling::Metropolis(MetropolisSettings {
            chain_length: cfg.walk.paths,
            ..Default::default()
        }),
    };
    RenderSettings {
        sampling,
        ..RenderSettings::plain(cfg)
    }
}

#[test]
fn every_vpl_sampling_agrees_with_the_path_tracer() {
    for name in ["cornell", "two-rooms"] {
        let scene = builtin_scene(name);
        let keep = luminaire_mask(&scene, SIZE, SIZE, 1).unwrap();
        let r = path_trace(
            &scene,
            &ReferenceSettings {
                width: SIZE,
                height: SIZE,
                spp: 4096,
                seed: 777,
                ..ReferenceSettings::default()
            },
            &|_| {},
        )
        .unwrap();
        let (pt, se_pt) = reference_mean_se(&r, &keep);
        for (k, method) in ["standard", "bidirectional", "metropolis"]
            .into_iter()
            .enumerate()
        {
            let (ir, se_ir) = mean_over_seeds(SEEDS, |s| {
                let mut cfg = random_config(PATHS, 100 * k as u64 + s, SIZE);
                cfg.gather.interleave = 1;
                let out = render(&scene, &settings(cfg, k), &()).unwrap();
                masked_mean(&out.accumulation.image(), &keep)
            });
            let se = (se_ir * se_ir + se_pt * se_pt).sqrt();
            let z = (ir - pt) / se;
            eprintln!(
                "{name} {method}: IR {ir:.5} ± {se_ir:.5}, PT {pt:.5} ± {se_pt:.5}: {:+.2} % \
                 ({z:+.2}σ)",
                100.0 * (ir - pt) / pt
            );
            assert!(z.abs() < 3.5, "{name} {method}: {ir} vs {pt}, {z:+.2}σ");
            // The comparison has power: a few per cent of the mean.
            assert!(se < 0.05 * pt, "{name} {method}: σ {se} vs {pt}");
        }
    }
}
