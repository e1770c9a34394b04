//! Camera-driven VPL selection is unbiased: each candidate's expected kept power is its own,
//! and renders from selected VPLs have the standard walk's expectation.

use radiosity::vpl::bidirectional::{SelectionSettings, select};
use radiosity::{RenderConfig, Scene, gather, walk};

use crate::common::{builtin_scene, mean_over_seeds, random_config};

#[test]
fn each_candidates_expected_kept_power_is_its_own() {
    let scene = builtin_scene("two-rooms");
    let candidates = walk(&scene, &random_config(128, 7, 8)).unwrap();
    let m = candidates.vpls.len();
    let draws = m / 8;
    let seeds = 300u64;
    // The mean over selection seeds of the kept power at each depth (and of all of it).
    let depths = candidates.max_depth() + 1;
    let mut kept = vec![0.0f64; depths];
    for seed in 0..seeds {
        let s = SelectionSettings {
            grid: 4,
            seed,
            ..Default::default()
        };
        let (set, report) = select(&scene, &candidates, draws, 1.0, &s).unwrap();
        assert_eq!(report.draws, draws);
        assert_eq!(set.depth_counts, candidates.depth_counts);
        for v in &set.vpls {
            kept[v.depth as usize] += f64::from(v.power.x) / seeds as f64;
        }
    }
    let mut own = vec![0.0f64; depths];
    for v in &candidates.vpls {
        own[v.depth as usize] += f64::from(v.power.x);
    }
    let (k, o): (f64, f64) = (kept.iter().sum(), own.iter().sum());
    assert!((k / o - 1.0).abs() < 0.03, "all depths: {k} vs {o}");
    // Depths 0–2 hold most of the light; each keeps its own in expectation.
    for j in 0..3.min(depths) {
        assert!(
            (kept[j] / own[j] - 1.0).abs() < 0.08,
            "depth {j}: {} vs {}",
            kept[j],
            own[j]
        );
    }
}

fn render_mean(scene: &Scene, cfg: &RenderConfig, bidirectional: bool) -> f64 {
    let mut vpls = walk(scene, &{
        let mut c = cfg.clone();
        if bidirectional {
            c.walk.paths *= 8;
        }
        c
    })
    .unwrap();
    if bidirectional {
        let s = SelectionSettings {
            grid: 8,
            seed: cfg.seed,
            ..Default::default()
        };
        let draws = vpls.vpls.len() / 8;
        vpls = select(scene, &vpls, draws, 1.0, &s).unwrap().0;
    }
    let im = gather::cpu(scene, &vpls, &cfg.gather, &|_| {})
        .unwrap()
        .image();
    crate::common::image_mean(&im)
}

#[test]
fn selected_vpls_render_the_standard_walks_expectation() {
    for name in ["cornell", "two-rooms"] {
        let scene = builtin_scene(name);
        let seeds = 12;
        let (ms, ss) = mean_over_seeds(seeds, |s| {
            render_mean(&scene, &random_config(128, s, 12), false)
        });
        let (mb, sb) = mean_over_seeds(seeds, |s| {
            render_mean(&scene, &random_config(128, 1000 + s, 12), true)
        });
        let se = (ss * ss + sb * sb).sqrt();
        assert!(
            (mb - ms).abs() < 3.5 * se,
            "{name}: {mb} ± {sb} vs {ms} ± {ss}"
        );
        // The comparison has power: the standard errors are a few per cent of the mean.
        assert!(se < 0.1 * ms, "{name}: {se} vs {ms}");
    }
}
