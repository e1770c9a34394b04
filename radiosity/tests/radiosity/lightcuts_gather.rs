//! The tree gatherers against the brute-force gather on the same VPLs: lightcuts within 1 %
//! relative RMSE outside the luminaire with a fraction of the shadow rays, and stochastic
//! lightcuts unbiased (the mean over independent seeds equals the brute-force image within
//! its standard error).

use crate::common::tree_setup;

use radiosity::gather::{self, GatherSettings, Gatherer, GeneralGather, TreeGather, TreeMethod};
use radiosity::lighttree::CutSettings;
use radiosity::reference::metrics::{luminaire_mask, relative_rmse};
use radiosity::{AntiAliasing, Image, Scene, VplSet};

fn render(g: &mut dyn Gatherer, scene: &Scene, vpls: &VplSet, s: &GatherSettings) -> (Image, u64) {
    let fitted = gather::fit(g, scene, s).unwrap();
    assert!(fitted.notes.is_empty(), "{:?}", fitted.notes);
    let acc = gather::run(g, scene, vpls, &fitted.settings, &|_| {}).unwrap();
    (acc.image(), acc.shadow_rays)
}

#[test]
fn lightcuts_match_brute_force_with_far_fewer_shadow_rays() {
    // The brute-force reference is the general gatherer: its compensation samples the same
    // directions (same keys, BRDF sampling) as the tree gatherer's, so only the VPL sums
    // differ. Both the Lambertian and the glossy box.
    for name in ["cornell", "cornell-glossy"] {
        let (scene, vpls, s) = tree_setup(name, 12_000, 24, 2);
        let (brute, brute_rays) = render(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &s);
        // At the default ε = 2 % the cluster errors add up to 1.5 % RMSE here (measured:
        // 1.53 % Cornell, 1.48 % glossy, 32× and 21× fewer rays); ε = 0.5 % gives 0.48 % and
        // 0.62 % with 13× and 10× fewer rays.
        let e = 0.005;
        let mut lc = TreeGather::new(TreeMethod::Lightcut(CutSettings::new(e, 1000).unwrap()));
        let (cut, cut_rays) = render(&mut lc, &scene, &vpls, &s);
        let mask = luminaire_mask(&scene, s.width, s.height, 1).unwrap();
        let rmse = relative_rmse(&cut, &brute, Some(&mask)).unwrap();
        let ratio = brute_rays as f64 / cut_rays as f64;
        let st = lc.stats();
        eprintln!(
            "{name}: {} VPLs, relative RMSE {:.3} %, shadow rays {brute_rays} brute vs \
             {cut_rays} lightcuts ({ratio:.1}× fewer), mean cut {:.1}, largest {}",
            vpls.vpls.len(),
            100.0 * rmse,
            st.mean_cut,
            st.max_cut
        );
        assert!(rmse < 0.01, "{name}: relative RMSE {rmse}");
        assert!(ratio > 8.0, "{name}: only {ratio}× fewer shadow rays");
        assert!(st.mean_cut >= 1.0 && st.max_cut as usize <= CutSettings::default().max_cut);
    }
}

#[test]
fn stochastic_lightcuts_average_to_the_brute_force_image() {
    // Pixel centres and no compensation: the brute-force image then does not depend on the
    // seed, and the stochastic image's only randomness is its light sampling.
    let (scene, vpls, mut s) = tree_setup("cornell", 600, 12, 2);
    s.aa = AntiAliasing::None;
    s.compensate = false;
    let (brute, _) = render(&mut GeneralGather::for_scene(&scene), &scene, &vpls, &s);
    crate::common::assert_unbiased(&brute, |seed| {
        s.seed = 1000 + seed;
        render(
            &mut TreeGather::new(TreeMethod::Stochastic { samples: 6 }),
            &scene,
            &vpls,
            &s,
        )
        .0
    });
}

#[test]
fn tree_gatherers_refuse_interleave_and_mirrors_and_merge_parts() {
    let (scene, vpls, s) = tree_setup("cornell", 200, 8, 2);
    let g = TreeGather::new(TreeMethod::Stochastic { samples: 4 });
    let il = GatherSettings {
        interleave: 3,
        ..s.clone()
    };
    let f = gather::fit(&g, &scene, &il).unwrap();
    assert_eq!((f.settings.interleave, f.notes.len()), (1, 1));
    let mirror = radiosity::scene::cornell::cornell_variant("cornell-mirror").unwrap();
    let mut g = TreeGather::new(TreeMethod::Lightcut(CutSettings::default()));
    let e = gather::run(&mut g, &mirror, &vpls, &s, &|_| {}).unwrap_err();
    assert!(e.to_string().contains("mirror"), "{e}");
    // Stochastic parts: each part's trees hold its VPLs; the merge covers the whole set.
    let half = vpls.vpls.len() / 2;
    let parts: Vec<_> = [0..half, half..vpls.vpls.len()]
        .into_iter()
        .map(|r| {
            let ps = GatherSettings {
                vpl_range: Some(r),
                ..s.clone()
            };
            let mut g = TreeGather::new(TreeMethod::Stochastic { samples: 4 });
            gather::run(&mut g, &scene, &vpls, &ps, &|_| {}).unwrap()
        })
        .collect();
    let merged = radiosity::Accumulation::merge(&parts).unwrap();
    assert!(merged.is_complete() && merged.image().is_finite());
}

#[test]
fn per_pixel_cut_sizes_add_up_to_the_recorded_mean() {
    // The same cuts counted two ways: per pixel (sum over its passes / passes) and over the
    // whole gather (sum / cuts). A pass whose ray hits the black-BRDF luminaire takes no cut,
    // so the per-pixel mean is the recorded one times the share of passes that took a cut.
    let (scene, vpls, s) = tree_setup("cornell", 6_000, 24, 2);
    let mut lc = TreeGather::new(TreeMethod::Lightcut(CutSettings::default()));
    assert!(lc.pixel_cut_sizes().is_none());
    render(&mut lc, &scene, &vpls, &s);
    let st = lc.stats();
    let sizes = lc
        .pixel_cut_sizes()
        .expect("a gather records its cut sizes");
    let n = sizes.len();
    assert_eq!(n, s.width * s.height);
    let mean = sizes.iter().map(|&c| f64::from(c)).sum::<f64>() / n as f64;
    let taken = st.cuts as f64 / (n as f64 * f64::from(s.passes));
    eprintln!(
        "per-pixel mean {mean:.3}, recorded {:.3} over {} cuts ({:.1} % of pixel passes), \
         largest {}",
        st.mean_cut,
        st.cuts,
        100.0 * taken,
        st.max_cut
    );
    assert!(taken > 0.9 && taken <= 1.0, "{taken}");
    assert!(
        (mean - st.mean_cut * taken).abs() < 1e-5 * st.mean_cut,
        "{mean} vs {} · {taken}",
        st.mean_cut
    );
    // Outside the luminaire and its border every pass shades a diffuse surface, a cut of at
    // least one cluster each, except at the image corners, whose rays pass the box's front
    // edges into the void.
    let mask = luminaire_mask(&scene, s.width, s.height, 1).unwrap();
    let (w, h) = (s.width, s.height);
    let corner = |i: usize| [0, w - 1].contains(&(i % w)) && [0, h - 1].contains(&(i / w));
    for (i, (&c, &m)) in sizes.iter().zip(&mask).enumerate() {
        assert!(!m || c >= 1.0 || corner(i), "pixel {i}: mean cut {c}");
    }
    assert!(
        sizes
            .iter()
            .all(|&c| (0.0..=st.max_cut as f32).contains(&c))
    );
}
