//! Metropolis Instant Radiosity is consistent: renders from the chain's VPLs have the
//! standard walk's expectation (Segovia et al. 2007 with Veach and Guibas 1997's estimator).

use radiosity::vpl::metropolis::{MetropolisSettings, metropolis};
use radiosity::{RenderConfig, Scene, VplSet, WalkPlan, gather, walk};

use crate::common::{builtin_scene, mean_over_seeds, random_config};

fn chain(scene: &Scene, cfg: &RenderConfig) -> VplSet {
    let plan = WalkPlan::new(scene, &cfg.walk).unwrap();
    let s = MetropolisSettings {
        chain_length: cfg.walk.paths,
        grid: 8,
        seed: cfg.seed,
        ..Default::default()
    };
    let (set, report) = metropolis(scene, &plan, 1.0, &s).unwrap();
    assert_eq!(report.vpls, set.vpls.len());
    assert!(report.acceptance > 0.0 && report.acceptance <= 1.0);
    set
}

fn render_mean(scene: &Scene, cfg: &RenderConfig, vpls: &VplSet) -> f64 {
    let im = gather::cpu(scene, vpls, &cfg.gather, &|_| {})
        .unwrap()
        .image();
    crate::common::image_mean(&im)
}

#[test]
fn metropolis_vpls_render_the_standard_walks_expectation() {
    for name in ["cornell", "two-rooms"] {
        let scene = builtin_scene(name);
        let seeds = 32;
        let (ms, ss) = mean_over_seeds(seeds, |s| {
            let cfg = random_config(1024, s, 12);
            render_mean(&scene, &cfg, &walk(&scene, &cfg).unwrap())
        });
        let (mm, sm) = mean_over_seeds(seeds, |s| {
            let cfg = random_config(1024, 1000 + s, 12);
            render_mean(&scene, &cfg, &chain(&scene, &cfg))
        });
        let se = (ss * ss + sm * sm).sqrt();
        assert!(
            (mm - ms).abs() < 3.5 * se,
            "{name}: {mm} ± {sm} vs {ms} ± {ss}"
        );
        // The comparison has power: the standard errors are a few per cent of the mean (on the
        // Cornell box under 1 %, so a 10 % error in the weights fails the test).
        assert!(se < 0.05 * ms, "{name}: {se} vs {ms}");
    }
}

#[test]
fn every_chain_path_falls_in_one_pass_and_the_passes_partition_them() {
    let scene = builtin_scene("two-rooms");
    let cfg = random_config(64, 3, 8);
    let set = chain(&scene, &cfg);
    let slicing = gather::PassSlicing::new(&set, 4).unwrap();
    assert_eq!(slicing.counts().sum::<usize>(), set.vpls.len());
    for k in 0..4 {
        for &i in slicing.pass(k) {
            let v = set.vpls[i as usize];
            assert_eq!(gather::pass_of(v.path, set.depth_counts[0], 4), k as u32);
        }
    }
}
