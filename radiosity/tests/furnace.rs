//! White furnace: a closed box where every surface reflects ρ and emits Le has radiance
//! Le/(1−ρ) everywhere (Le + ρLe + ρ²Le + …). Both integrators must reproduce it, within a
//! tolerance derived from their own sample counts.

mod common;

use radiosity::gather;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::{AntiAliasing, GatherSettings, RenderConfig, WalkSettings};
use sampling::SequenceKind;

#[test]
fn path_tracer_furnace() {
    let (rho, le) = (0.5f32, 1.0f32);
    let scene = common::furnace(rho, le);
    let s = ReferenceSettings {
        width: 16,
        height: 16,
        spp: 256,
        seed: 1,
        max_bounces: None,
    };
    let r = path_trace(&scene, &s, &|_| {}).unwrap();
    let expect = f64::from(le / (1.0 - rho));
    // Image mean: its standard error is sqrt(Σ var)/npix, from the per-pixel variances.
    let npix = r.mean.pixels.len() as f64;
    for c in 0..3 {
        let mean: f64 = r.mean.pixels.iter().map(|p| f64::from(p[c])).sum::<f64>() / npix;
        let se = (r
            .variance
            .pixels
            .iter()
            .map(|p| f64::from(p[c]))
            .sum::<f64>())
        .sqrt()
            / npix;
        assert!(
            (mean - expect).abs() < 5.0 * se,
            "channel {c}: mean {mean} vs {expect} (se {se})"
        );
        assert!(se < 0.01, "the test is too weak: se {se}");
    }
    // Every pixel within 6 of its own standard errors.
    for (m, v) in r.mean.pixels.iter().zip(&r.variance.pixels) {
        for c in 0..3 {
            let sd = f64::from(v[c]).sqrt();
            assert!(
                (f64::from(m[c]) - expect).abs() < 6.0 * sd + 1e-6,
                "pixel {m:?} ± {sd}"
            );
        }
    }
}

#[test]
fn instant_radiosity_furnace() {
    instant_radiosity_furnace_with(1);
}

/// Interleaved sampling with its geometry-aware filter must keep the furnace's radiance: the
/// subsets are unbiased for the full VPL sum and the filter averages irradiance, not radiance.
#[test]
fn interleaved_instant_radiosity_furnace() {
    instant_radiosity_furnace_with(3);
}

fn instant_radiosity_furnace_with(interleave: u32) {
    let (rho, le) = (0.5f32, 1.0f32);
    let scene = common::furnace(rho, le);
    let paths = 4096u32;
    let cfg = RenderConfig {
        // `random`: i.i.d. paths, so the per-depth sample variance gives an honest tolerance.
        walk: WalkSettings {
            paths,
            max_bounces: None,
            absorption: Some(rho),
        },
        sequence: SequenceKind::Random,
        seed: 3,
        gather: GatherSettings {
            width: 8,
            height: 8,
            passes: 1,
            aa: AntiAliasing::None,
            clamp: None,
            seed: 0,
            vpl_range: None,
            compensate: false,
            interleave,
        },
    };
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let acc = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {}).unwrap();
    let im = acc.image();
    // With fractional absorption the walk stops after depth J (the last N_j ≥ 1), so the
    // expectation is the truncated series Le·Σ_{k=0}^{J+1} ρ^k (emission + J+1 orders of VPL light).
    let j = vpls.max_depth() as i32;
    let expect = f64::from(le) * (1.0 - f64::from(rho).powi(j + 2)) / (1.0 - f64::from(rho));
    // Tolerance: the image mean is an average over i.i.d. light paths; bound its error by
    // bounding each pixel's per-depth estimator variance Σ_j Var_j/N_j from the VPL contributions.
    let mean = im.mean().x as f64;
    let se = per_pixel_standard_error(&scene, &vpls, 3, 3);
    assert!(se < 0.05, "tolerance too loose: {se}");
    assert!(
        (mean - expect).abs() < 5.0 * se,
        "IR furnace mean {mean} vs {expect} (se {se}, J = {j}, interleave {interleave})"
    );
    for p in &im.pixels {
        assert!(p.is_finite());
    }
}

/// Standard error of the VPL estimate at the shading point of pixel (x, y) of the 8×8 view:
/// sqrt(Σ_j s_j²/N_j), s_j the sample standard deviation of path contributions at depth j.
fn per_pixel_standard_error(
    scene: &radiosity::Scene,
    vpls: &radiosity::VplSet,
    x: usize,
    y: usize,
) -> f64 {
    use radiosity::glam::Vec3;
    let frame = scene.camera().frame(8, 8).unwrap();
    let hit = scene
        .intersect(&frame.ray(x as f32 + 0.5, y as f32 + 0.5), f32::INFINITY)
        .unwrap();
    let rho = scene.material(hit.material).reflectance.x as f64;
    let mut var = 0.0;
    for (j, &nj) in vpls.depth_counts.iter().enumerate() {
        // Per-path contribution at depth j = N_j · (VPL contribution), zero for paths that ended.
        let mut vals = vec![0.0f64; nj as usize];
        for v in vpls.vpls.iter().filter(|v| v.depth as usize == j) {
            let g =
                radiosity::geometry::geometry_term(hit.position, hit.normal, v.position, v.normal)
                    as f64;
            let vis = scene.visible(hit.position, hit.normal, v.position, v.normal);
            let c = if vis {
                rho / std::f64::consts::PI.powi(2) * v.power.x as f64 * g
            } else {
                0.0
            };
            vals[v.path as usize] = c * nj as f64;
        }
        let n = nj as f64;
        if nj > 1 {
            let m = vals.iter().sum::<f64>() / n;
            let s2 = vals.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
            var += s2 / n;
        }
        let _ = Vec3::ZERO;
    }
    var.sqrt()
}
