//! White furnace: a closed box where every surface reflects ρ and emits Le has radiance
//! Le/(1−ρ) everywhere (Le + ρLe + ρ²Le + …). Both integrators must reproduce it, within a
//! tolerance derived from their own sample counts.

use radiosity::gather;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::{AntiAliasing, GatherSettings, RenderConfig, WalkSettings};
use sampling::SequenceKind;

#[test]
fn path_tracer_furnace() {
    let (rho, le) = (0.5f32, 1.0f32);
    let scene = crate::common::furnace(rho, le);
    let s = ReferenceSettings {
        width: 16,
        height: 16,
        spp: 256,
        seed: 1,
        max_bounces: None,
        mirror_nee: true,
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
    let scene = crate::common::furnace(rho, le);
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
    // Tolerance: each pixel is an average over i.i.d. light paths; its standard error is
    // the per-depth estimator's sqrt(Σ_j Var_j/N_j), from the VPL contributions at the
    // pixel's own shading point. With interleaving, a pixel on one plane is the mean of its
    // neighbours' subset estimates, each scaled by n² and together covering every VPL: to
    // first order in the neighbours' distance the same estimator, with the same variance —
    // where all n² subsets are among them. Where the image border or the plane's edge cuts
    // the neighbourhood to m < n² pixels, the m subsets scaled by n²/m: variance × n²/m.
    let share = neighbourhood_shares(&scene, interleave);
    let mut worst = (0.0f64, 0usize);
    let mut se_max = 0.0f64;
    let mut se_sum = 0.0f64;
    for y in 0..8 {
        for x in 0..8 {
            let se = per_pixel_standard_error(&scene, &vpls, x, y) * share[y * 8 + x].sqrt();
            se_max = se_max.max(se);
            se_sum += se;
            let p = im.pixels[y * 8 + x];
            assert!(p.is_finite(), "pixel ({x}, {y}) = {p}");
            for c in 0..3 {
                let z = (f64::from(p[c]) - expect).abs() / se;
                if z > worst.0 {
                    worst = (z, y * 8 + x);
                }
                assert!(
                    z < 4.0,
                    "IR furnace pixel ({x}, {y}) channel {c}: {} vs {expect} (se {se}, J = {j}, \
                     interleave {interleave})",
                    p[c]
                );
            }
        }
    }
    eprintln!(
        "IR furnace, interleave {interleave}: expect {expect:.4}, image mean {:.4}; per pixel \
         se {:.4} (mean) .. {se_max:.4}, worst |pixel − expect| = {:.2} se at pixel {}",
        im.mean().x,
        se_sum / 64.0,
        worst.0,
        worst.1
    );
    // Not vacuous: every pixel is held to a few per cent of Le/(1−ρ).
    assert!(
        4.0 * se_max < 0.05 * expect,
        "tolerance too loose: se {se_max}"
    );
    // The image mean: its error is at most the pixels' (they share the VPLs), so 4 mean se.
    let mean = im.mean().x as f64;
    assert!(
        (mean - expect).abs() < 4.0 * se_sum / 64.0,
        "IR furnace mean {mean} vs {expect} (J = {j}, interleave {interleave})"
    );
}

/// Per pixel of the 8×8 view, `n²/m`: `m` the number of pixels of its `n×n` neighbourhood on
/// its plane (the filter's rule), `n` the interleaving side (1 everywhere without it).
fn neighbourhood_shares(scene: &radiosity::Scene, interleave: u32) -> Vec<f64> {
    let frame = scene.camera().frame(8, 8).unwrap();
    let hits: Vec<_> = (0..64)
        .map(|p| {
            let ray = frame.ray((p % 8) as f32 + 0.5, (p / 8) as f32 + 0.5);
            scene.intersect(&ray, f32::INFINITY).unwrap()
        })
        .collect();
    let tol = 1e-3 * scene.bounds().diagonal();
    let r = (interleave / 2) as i64;
    (0..64)
        .map(|p| {
            let (x, y) = ((p % 8) as i64, (p / 8) as i64);
            let h = hits[p];
            let mut m = 0;
            for qy in (y - r).max(0)..=(y + r).min(7) {
                for qx in (x - r).max(0)..=(x + r).min(7) {
                    let q = hits[(qy * 8 + qx) as usize];
                    if h.normal.dot(q.normal) > 0.99
                        && h.normal.dot(q.position - h.position).abs() <= tol
                    {
                        m += 1;
                    }
                }
            }
            f64::from(interleave * interleave) / f64::from(m)
        })
        .collect()
}

/// Standard error of the VPL estimate at the shading point of pixel (x, y) of the 8×8 view:
/// sqrt(Σ_j s_j²/N_j), s_j the sample standard deviation of path contributions at depth j.
fn per_pixel_standard_error(
    scene: &radiosity::Scene,
    vpls: &radiosity::VplSet,
    x: usize,
    y: usize,
) -> f64 {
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
            let g = radiosity::scene::geometry::geometry_term(
                hit.position,
                hit.normal,
                v.position,
                v.normal,
            ) as f64;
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
    }
    var.sqrt()
}
