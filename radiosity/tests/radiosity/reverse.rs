//! Reverse VPLs keep the standard walk's expectation: the reflected light of renders with
//! reverse VPLs agrees with the standard walk's over independent seeds, and a 10 % error in
//! the reverse VPLs' power is detected by the same comparison.

use radiosity::vpl::reverse::{ReverseSettings, reverse};
use radiosity::{RenderConfig, Scene, VplSet, gather, walk};

use crate::common::{builtin_scene, mean_over_seeds, random_config};

/// The image mean of the reflected light (depth ≥ 1 VPLs, reverse VPLs included): the part
/// reverse VPLs change, so a weighting error shows at full size.
fn reflected_mean(scene: &Scene, cfg: &RenderConfig, reverse_factor: Option<f32>) -> f64 {
    let mut vpls = walk(scene, cfg).unwrap();
    if let Some(f) = reverse_factor {
        let s = ReverseSettings {
            count: 2048,
            grid: 8,
            seed: cfg.seed,
            ..Default::default()
        };
        let n = vpls.vpls.len();
        let (mut set, report) = reverse(scene, &vpls, 1.0, &s).unwrap();
        assert_eq!(set.vpls.len(), n + report.reverse_vpls);
        for v in &mut set.vpls[n..] {
            v.power *= f;
        }
        vpls = set;
    }
    let reflected = VplSet {
        vpls: vpls.vpls.into_iter().filter(|v| v.depth > 0).collect(),
        ..vpls
    };
    let im = gather::cpu(scene, &reflected, &cfg.gather, &|_| {})
        .unwrap()
        .image();
    crate::common::image_mean(&im)
}

#[test]
fn reverse_vpls_render_the_standard_walks_expectation() {
    for name in ["cornell", "two-rooms"] {
        let scene = builtin_scene(name);
        // The standard walk is cheap: more of its seeds keep its error below the reverse one's.
        let seeds = 200;
        let (ms, ss) = mean_over_seeds(4 * seeds, |s| {
            reflected_mean(&scene, &random_config(128, s, 12), None)
        });
        let (mr, sr) = mean_over_seeds(seeds, |s| {
            reflected_mean(&scene, &random_config(128, 10_000 + s, 12), Some(1.0))
        });
        let (mw, sw) = mean_over_seeds(seeds, |s| {
            reflected_mean(&scene, &random_config(128, 10_000 + s, 12), Some(1.1))
        });
        eprintln!("{name}: standard {ms} ± {ss}, reverse {mr} ± {sr}, ×1.1 {mw} ± {sw}");
        let se = (ss * ss + sr * sr).sqrt();
        assert!(
            (mr - ms).abs() < 3.5 * se,
            "{name}: {mr} ± {sr} vs {ms} ± {ss}"
        );
        // The comparison has power: the same check refuses reverse VPLs 10 % too bright.
        let sew = (ss * ss + sw * sw).sqrt();
        assert!(
            (mw - ms).abs() > 3.5 * sew,
            "{name}: ×1.1 {mw} ± {sw} passes against {ms} ± {ss}"
        );
    }
}

#[test]
fn glossy_scenes_and_walks_without_bounces_are_typed_errors() {
    let scene = builtin_scene("cornell");
    let mut cfg = random_config(16, 1, 8);
    cfg.walk.max_bounces = Some(0);
    let direct = walk(&scene, &cfg).unwrap();
    let e = reverse(&scene, &direct, 1.0, &ReverseSettings::default()).unwrap_err();
    assert!(e.to_string().contains("bounce"), "{e}");
    let e = reverse(&scene, &direct, f32::NAN, &ReverseSettings::default()).unwrap_err();
    assert!(e.to_string().contains("aspect"), "{e}");
}
