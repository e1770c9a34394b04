//! The tree gatherers shading surfaces ([`TreeShading::Surfaces`]): a pixel's camera rays on
//! one plane share one cut over a tree of all the VPLs, weighted by their share.
//!
//! Through pixel centres every pass's ray is the same, so the brute-force gather's sum over
//! the pass slices is the sum over all VPLs at one point: there the surfaces image is that
//! sum, within the lightcut error, or unbiased for it with stochastic cuts, at one cut per
//! pixel. With jittered rays the two estimate the same pixel integrals and differ by the
//! shading point inside a surface only.

use crate::common::tree_setup;

use radiosity::gather::{
    self, GatherSettings, Gatherer, GeneralGather, TreeGather, TreeMethod, TreeShading,
};
use radiosity::lighttree::CutSettings;
use radiosity::reference::metrics::{luminaire_mask, relative_rmse};
use radiosity::{AntiAliasing, Image, Scene, VplSet};

fn render(g: &mut dyn Gatherer, scene: &Scene, vpls: &VplSet, s: &GatherSettings) -> Image {
    let fitted = gather::fit(g, scene, s).unwrap();
    gather::run(g, scene, vpls, &fitted.settings, &|_| {})
        .unwrap()
        .image()
}

fn surfaces(method: TreeMethod) -> TreeGather {
    TreeGather::with_shading(method, TreeShading::Surfaces)
}

/// Pixels whose camera ray shades a surface: outside the luminaire and its border, and not
/// the four image corners, whose rays pass the box's front edges into the void.
fn shaded_pixels(scene: &Scene, s: &GatherSettings) -> usize {
    let mask = luminaire_mask(scene, s.width, s.height, 1).unwrap();
    mask.iter().filter(|&&m| m).count() - 4
}

#[test]
fn through_pixel_centres_a_surface_cut_is_the_brute_force_sum() {
    for name in ["cornell", "cornell-glossy"] {
        let (scene, vpls, mut s) = tree_setup(name, 12_000, 24, 4);
        s.aa = AntiAliasing::None;
        s.compensate = false;
        let brute = render(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &s);
        let mut lc = surfaces(TreeMethod::Lightcut(CutSettings::new(0.005, 1000).unwrap()));
        let cut = render(&mut lc, &scene, &vpls, &s);
        let mask = luminaire_mask(&scene, s.width, s.height, 1).unwrap();
        let rmse = relative_rmse(&cut, &brute, Some(&mask)).unwrap();
        let st = lc.stats();
        let pixels = (s.width * s.height) as u64;
        eprintln!(
            "{name}: {} VPLs, relative RMSE {:.3} %, {} cuts over {pixels} pixels",
            vpls.vpls.len(),
            100.0 * rmse,
            st.cuts
        );
        // Measured: 0.80 % Cornell, 1.08 % glossy. One cut per pass averages the errors of
        // the passes' cuts and gives 0.5–0.6 % at this ε; here one cut carries it alone.
        assert!(rmse < 0.015, "{name}: relative RMSE {rmse}");
        // One cut per shading pixel, not one per pass.
        let shaded = shaded_pixels(&scene, &s) as u64;
        assert!(st.cuts >= shaded && st.cuts <= pixels, "{} cuts", st.cuts);
    }
}

#[test]
fn stochastic_surface_cuts_average_to_the_brute_force_sum() {
    let (scene, vpls, mut s) = tree_setup("cornell", 600, 12, 3);
    s.aa = AntiAliasing::None;
    s.compensate = false;
    let brute = render(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &s);
    crate::common::assert_unbiased(&brute, |seed| {
        s.seed = 2000 + seed;
        render(
            &mut surfaces(TreeMethod::Stochastic { samples: 6 }),
            &scene,
            &vpls,
            &s,
        )
    });
}

#[test]
fn jittered_surface_cuts_weight_each_surface_by_its_coverage() {
    // Jittered rays, the clamp and its compensation on: against the brute-force gather over
    // the pass slices, the surfaces image differs by the shading point inside a surface, the
    // cut's error and the slices' VPL noise, which no longer cancels as it does against one
    // cut per pass (measured: 2.3 % here, 0.18 % per pass), and its edges are resolved by
    // the same rays. A wrong share at an edge, a missing compensation weight or emission
    // counted per group instead of per ray would each show as a bias of the image's sum far
    // above the +0.09 % measured.
    let (scene, vpls, s) = tree_setup("cornell", 20_000, 32, 16);
    let brute = render(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &s);
    let mut lc = surfaces(TreeMethod::Lightcut(CutSettings::new(0.005, 1000).unwrap()));
    let cut = render(&mut lc, &scene, &vpls, &s);
    let mut passes = TreeGather::new(TreeMethod::Lightcut(CutSettings::new(0.005, 1000).unwrap()));
    let per_pass = render(&mut passes, &scene, &vpls, &s);
    let mask = luminaire_mask(&scene, s.width, s.height, 1).unwrap();
    let rmse = relative_rmse(&cut, &brute, Some(&mask)).unwrap();
    let rmse_passes = relative_rmse(&per_pass, &brute, Some(&mask)).unwrap();
    // Unmasked: the luminaire's emission, summed over every ray in both.
    let whole = relative_rmse(&cut, &brute, None).unwrap();
    let mean = |im: &Image| {
        im.pixels
            .iter()
            .map(|p| f64::from(p.x + p.y + p.z))
            .sum::<f64>()
    };
    let bias = mean(&cut) / mean(&brute) - 1.0;
    let (st, sp) = (lc.stats(), passes.stats());
    eprintln!(
        "surfaces {:.3} % (whole image {:.3} %, image-sum bias {:+.3} %, {} cuts), passes {:.3} % \
         ({} cuts)",
        100.0 * rmse,
        100.0 * whole,
        100.0 * bias,
        st.cuts,
        100.0 * rmse_passes,
        sp.cuts
    );
    assert!(rmse < 0.03, "relative RMSE {rmse}");
    assert!(whole < 0.03, "whole-image relative RMSE {whole}");
    assert!(bias.abs() < 0.005, "image-sum bias {bias}");
    // Edges take a cut per surface they cross: still far fewer than one per pass.
    assert!(st.cuts * 8 < sp.cuts, "{} vs {} cuts", st.cuts, sp.cuts);
}

#[test]
fn surface_cut_parts_merge_into_the_whole_render() {
    // Each `--vpl-range` part's tree holds its own VPLs and the part holding the first shaded
    // VPL adds the emission terms, so the merged parts estimate the whole set's render: within
    // the lightcut error of it, not off by a part's share of the light or its emission.
    let (scene, vpls, s) = tree_setup("cornell", 3_000, 12, 8);
    let method = TreeMethod::Lightcut(CutSettings::new(0.005, 1000).unwrap());
    let whole = render(&mut surfaces(method), &scene, &vpls, &s);
    let n = vpls.vpls.len();
    let parts: Vec<_> = [0..n / 3, n / 3..n]
        .into_iter()
        .map(|r| {
            let ps = GatherSettings {
                vpl_range: Some(r),
                ..s.clone()
            };
            gather::run(&mut surfaces(method), &scene, &vpls, &ps, &|_| {}).unwrap()
        })
        .collect();
    let merged = radiosity::Accumulation::merge(&parts).unwrap();
    assert!(merged.is_complete());
    let rmse = relative_rmse(&merged.image(), &whole, None).unwrap();
    eprintln!(
        "merged parts against the whole render: relative RMSE {:.3} %",
        100.0 * rmse
    );
    assert!(rmse < 0.01, "relative RMSE {rmse}");
}
