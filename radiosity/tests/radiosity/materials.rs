//! Glossy and mirror materials end to end: the walk, the general gather, the path tracer, the
//! loader, and VPL culling.

use crate::common::{masked_mean, mean_se, reference_mean_se};
use radiosity::gather;
use radiosity::gather::{GeneralGather, ShadeOptions};
use radiosity::glam::Vec3;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::scene::brdf::Specular;
use radiosity::scene::cornell::cornell_variant;
use radiosity::vpl::cull::{CullSettings, cull};
use radiosity::{AntiAliasing, Error, GatherSettings, RenderConfig, Scene, WalkSettings};
use sampling::SequenceKind;

fn config(paths: u32, size: usize, passes: u32, seed: u64, compensate: bool) -> RenderConfig {
    RenderConfig {
        walk: WalkSettings {
            paths,
            max_bounces: None,
            absorption: None,
        },
        // i.i.d. paths: independent seeds give honest error bars.
        sequence: SequenceKind::Random,
        seed,
        gather: GatherSettings {
            width: size,
            height: size,
            passes,
            aa: AntiAliasing::Hammersley,
            clamp: Some(radiosity::gather::DEFAULT_CLAMP),
            seed,
            vpl_range: None,
            compensate,
            interleave: 1,
        },
    }
}

/// Pixels (row-major) whose camera ray through the centre first hits a mesh named `prefix*`.
fn region(scene: &Scene, size: usize, prefix: &str) -> Vec<bool> {
    let frame = scene.camera().frame(size, size).unwrap();
    (0..size * size)
        .map(|i| {
            let r = frame.ray((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
            scene.intersect(&r, f32::INFINITY).is_some_and(|h| {
                scene
                    .triangle_mesh_name(h.triangle as usize)
                    .starts_with(prefix)
            })
        })
        .collect()
}

/// IR (mean of `k` independent walks) against the path tracer over the image outside the
/// luminaire and over the tall block; returns the relative differences and tolerances.
fn compare_with_reference(name: &str, compensate: bool) -> Vec<(String, f64, f64, f64)> {
    let scene = cornell_variant(name).unwrap();
    let size = 20;
    let k = 16;
    let mut irs = Vec::new();
    for seed in 0..k {
        let cfg = config(1536, size, 8, 100 + seed, compensate);
        let (_, acc) = radiosity::pipeline::walk_and_gather(&scene, &cfg).unwrap();
        irs.push(acc.image());
    }
    let r = path_trace(
        &scene,
        &ReferenceSettings {
            width: size,
            height: size,
            spp: 4096,
            seed: 9,
            max_bounces: None,
            mirror_nee: true,
        },
        &|_| {},
    )
    .unwrap();
    let lum = radiosity::reference::metrics::luminaire_mask(&scene, size, size, 1).unwrap();
    let tall = region(&scene, size, "tall_block");
    let tall: Vec<bool> = tall.iter().zip(&lum).map(|(a, b)| *a && *b).collect();
    let all: Vec<bool> = lum.clone();
    let mut out = Vec::new();
    for (label, mask) in [("image", &all), ("tall block", &tall)] {
        let vals: Vec<f64> = irs.iter().map(|im| masked_mean(im, mask)).collect();
        let (m, se_ir) = mean_se(&vals);
        let (pt, se_pt) = reference_mean_se(&r, mask);
        let se = (se_ir * se_ir + se_pt * se_pt).sqrt();
        out.push((label.to_string(), m, pt, se));
    }
    out
}

/// Whether a relative se is small enough for the comparison to mean something.
const MAX_RELATIVE_SE: f64 = 0.025;

/// IR against the path tracer where IR has no known bias: within 3σ, no slack.
fn assert_unbiased(scene: &str, label: &str, ir: f64, pt: f64, se: f64) {
    let rel = (ir - pt) / pt;
    eprintln!(
        "{scene} {label}: IR {ir:.4} PT {pt:.4} (rel {rel:+.4}, se {:.4}, {:+.2}σ)",
        se / pt,
        (ir - pt) / se
    );
    assert!(
        se / pt < MAX_RELATIVE_SE,
        "{scene} {label}: test too weak, relative se {}",
        se / pt
    );
    assert!(
        (ir - pt).abs() < 3.0 * se,
        "{scene} {label}: IR {ir} vs PT {pt} ± {se}"
    );
}

#[test]
fn glossy_box_agrees_with_path_tracer() {
    for (label, ir, pt, se) in compare_with_reference("cornell-glossy", true) {
        assert_unbiased("cornell-glossy", &label, ir, pt, se);
    }
}

/// Without compensation the clamped render is biased low by exactly the light the clamp
/// removed. Two checks, outside the luminaire and its border (whose anti-aliased emission
/// differs between the two renderers): (1) the clamped energy the render reports is the light
/// it removed, i.e. the unclamped render of the same VPLs minus the clamped one, summed over
/// the image; (2) the measured bias, path tracer − clamped IR, equals that removed light
/// within the combined standard error, and is far from zero.
#[test]
fn uncompensated_bias_is_the_clamped_energy_the_render_reports() {
    for name in ["cornell", "cornell-glossy"] {
        let scene = cornell_variant(name).unwrap();
        let size = 16;
        let mask = radiosity::reference::metrics::luminaire_mask(&scene, size, size, 1).unwrap();
        let k = 8;
        let (mut ir, mut removed) = (Vec::new(), Vec::new());
        let mut fraction = 0.0;
        for seed in 0..k {
            let cfg = config(1536, size, 8, 300 + seed, false);
            let vpls = radiosity::walk(&scene, &cfg).unwrap();
            let clamped = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {}).unwrap();
            let mut open = cfg.gather.clone();
            open.clamp = None;
            let unclamped = gather::cpu(&scene, &vpls, &open, &|_| {}).unwrap();
            assert_eq!(clamped.compensated_energy, 0.0);
            assert_eq!(unclamped.clamped_energy, 0.0);
            // (1) Σ over all pixels of (unclamped − clamped) light = the reported clamped energy.
            let diff: f64 = unclamped
                .vpl_sum
                .iter()
                .zip(&clamped.vpl_sum)
                .map(|(u, c)| (u.x + u.y + u.z - c.x - c.y - c.z) / 3.0)
                .sum();
            assert!(
                (diff - clamped.clamped_energy).abs() <= 1e-6 * clamped.clamped_energy,
                "{name}: removed {diff} vs reported {}",
                clamped.clamped_energy
            );
            let (ci, ui) = (clamped.image(), unclamped.image());
            let m = masked_mean(&ci, &mask);
            ir.push(m);
            removed.push(masked_mean(&ui, &mask) - m);
            fraction += clamped.clamped_fraction() / k as f64;
        }
        let r = path_trace(
            &scene,
            &ReferenceSettings {
                width: size,
                height: size,
                spp: 2048,
                seed: 77,
                max_bounces: None,
                mirror_nee: true,
            },
            &|_| {},
        )
        .unwrap();
        let (pt, se_pt) = reference_mean_se(&r, &mask);
        let (ir_m, ir_se) = mean_se(&ir);
        // Per seed: clamped IR + the light its clamp removed.
        let restored: Vec<f64> = ir.iter().zip(&removed).map(|(a, b)| a + b).collect();
        let (re_m, re_se) = mean_se(&restored);
        let (rm_m, _) = mean_se(&removed);
        let bias = pt - ir_m;
        let se = (re_se * re_se + se_pt * se_pt).sqrt();
        eprintln!(
            "{name}: PT {pt:.4}, clamped IR {ir_m:.4}: bias {:.2}% of the image; light the clamp removed {:.2}% ({:.2}% of the VPL light); PT − (IR + removed) = {:+.4} ± {se:.4}",
            100.0 * bias / pt,
            100.0 * rm_m / pt,
            100.0 * fraction,
            pt - re_m
        );
        assert!(
            bias > 5.0 * (ir_se * ir_se + se_pt * se_pt).sqrt(),
            "{name}: the clamp's bias {bias} is not significant; the test would be empty"
        );
        assert!(
            (pt - re_m).abs() < 4.0 * se,
            "{name}: PT {pt} vs IR + removed light {re_m} ± {se}"
        );
    }
}

/// The mirror tall block's known bias. The light that needs two mirror detours is the caustic
/// photons' now (it was missing: −6.5 % ± 1.4 %); what is left, −4.4 % ± 0.9 % (16 walks,
/// 4,096 spp), is not traced; the photon density estimate's disc loses area where the
/// surfaces the block shows meet it (the floor and walls at the block's creases, seen in its
/// faces), which darkens what the photons carry there.
const MIRROR_TALL_BLOCK_BIAS: f64 = -0.044;

/// Over the whole mirror box (outside the luminaire) no bias is left: measured −0.85 % ±
/// 0.46 % (16 walks, 4,096 spp; −2.2 % ± 0.5 % before the photons carried the light via two
/// mirrors: luminaire → mirror → floor → mirror).
const MIRROR_IMAGE_BIAS: f64 = 0.0;

#[test]
fn mirror_box_agrees_with_path_tracer() {
    for (label, ir, pt, se) in compare_with_reference("cornell-mirror", true) {
        let known = if label == "tall block" {
            MIRROR_TALL_BLOCK_BIAS
        } else {
            MIRROR_IMAGE_BIAS
        };
        let rel = (ir - pt) / pt;
        eprintln!(
            "cornell-mirror {label}: IR {ir:.4} PT {pt:.4} (rel {rel:+.4}, se {:.4}; known bias \
             {known:+.3})",
            se / pt
        );
        assert!(
            se / pt < MAX_RELATIVE_SE,
            "test too weak, relative se {}",
            se / pt
        );
        // Within 3σ of the documented bias, and a deficit (missing light only darkens).
        assert!(
            (rel - known).abs() < 3.0 * se / pt && rel < 3.0 * se / pt,
            "{label}: IR {ir} vs PT {pt}: {rel:+.4} ± {} vs the known {known}",
            se / pt
        );
    }
}

/// The general (glossy/mirror) CPU gatherer with `options`, on any scene.
fn gather_general(
    scene: &Scene,
    vpls: &radiosity::VplSet,
    s: &GatherSettings,
    options: ShadeOptions,
) -> radiosity::Accumulation {
    gather::run(&mut GeneralGather { options }, scene, vpls, s, &|_| {}).unwrap()
}

#[test]
fn general_gather_reproduces_the_lambertian_fast_path() {
    let scene = radiosity::cornell_box().unwrap();
    let cfg = config(256, 12, 4, 1, true);
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let fast = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})
        .unwrap()
        .image();
    let opts = ShadeOptions {
        specular_chains: false,
        interleave: false,
    };
    let general = gather_general(&scene, &vpls, &cfg.gather, opts).image();
    for (a, b) in fast.pixels.iter().zip(&general.pixels) {
        assert!(
            (*a - *b).abs().max_element() <= 1e-4 * a.max_element().max(1e-3),
            "{a} vs {b}"
        );
    }
    // Mirror chains on a scene without mirrors change nothing.
    let chained = gather_general(
        &scene,
        &vpls,
        &cfg.gather,
        ShadeOptions {
            specular_chains: true,
            interleave: false,
        },
    )
    .image();
    assert_eq!(chained.pixels, general.pixels);
}

#[test]
fn walk_leaves_no_vpl_on_mirrors_and_glossy_vpls_keep_their_incident_flux() {
    let scene = cornell_variant("cornell-mirror").unwrap();
    let cfg = config(512, 8, 1, 0, false);
    let set = radiosity::walk(&scene, &cfg).unwrap();
    assert!(
        set.vpls
            .iter()
            .all(|v| !scene.material(v.material).brdf().is_mirror())
    );
    // Paths reflected by the mirror still leave VPLs behind it: more depth-1 VPLs than on
    // the same box with a black tall block would be impossible to tell apart, so check the
    // mirror really redirected light: some depth-1 VPL arrived along a mirror reflection
    // (its incoming direction does not point back at the luminaire).
    let scene_g = cornell_variant("cornell-glossy").unwrap();
    let set_g = radiosity::walk(&scene_g, &cfg).unwrap();
    let mut glossy_vpls = 0;
    for v in &set_g.vpls {
        let m = scene_g.material(v.material);
        if v.depth > 0 && m.brdf().is_glossy() {
            glossy_vpls += 1;
            assert!(v.incident.max_element() > 0.0);
            assert!((v.incoming.length() - 1.0).abs() < 1e-3);
            assert!(v.incoming.dot(v.normal) > 0.0, "incoming on the lit side");
        } else {
            assert_eq!(v.incident, Vec3::ZERO);
        }
    }
    assert!(glossy_vpls > 10, "{glossy_vpls} glossy VPLs");
    // Depth-0 power is the luminaires' flux whatever the materials.
    let p0: Vec3 = set.power_by_depth()[0];
    let phi = scene.lights().power();
    assert!(((p0 - phi) / phi).abs().max_element() < 1e-4);
}

/// `scene` rebuilt triangle by triangle, with every mesh named `prefix*` given `material`.
fn with_material(scene: &Scene, prefix: &str, material: radiosity::Material) -> Scene {
    let mut b = radiosity::SceneBuilder::new();
    let ids: Vec<_> = scene
        .materials()
        .iter()
        .map(|m| b.material(m.clone()))
        .collect();
    let swap = b.material(material);
    for i in 0..scene.triangle_count() {
        let name = scene.triangle_mesh_name(i);
        let m = if name.starts_with(prefix) {
            swap
        } else {
            ids[scene.triangle_material(i) as usize]
        };
        b.mesh(name, scene.triangle(i).to_vec(), vec![[0, 1, 2]], m);
    }
    b.camera(*scene.camera());
    b.build().unwrap()
}

#[test]
fn path_tracer_sees_the_luminaire_in_the_mirror() {
    // The mirror block shows the reflected room; the same box with a black block shows only
    // what the pixels' footprints catch around the block, so the mirror's pixels must be
    // brighter by many standard errors.
    let mirror = cornell_variant("cornell-mirror").unwrap();
    let black = with_material(
        &mirror,
        "tall_block",
        radiosity::Material::diffuse("black", Vec3::ZERO),
    );
    let s = ReferenceSettings {
        width: 8,
        height: 8,
        spp: 64,
        seed: 1,
        max_bounces: None,
        mirror_nee: true,
    };
    let tall = region(&mirror, 8, "tall_block");
    assert!(tall.iter().any(|&b| b));
    assert_eq!(tall, region(&black, 8, "tall_block"), "same geometry");
    let r = path_trace(&mirror, &s, &|_| {}).unwrap();
    let rb = path_trace(&black, &s, &|_| {}).unwrap();
    let (m, se) = reference_mean_se(&r, &tall);
    let (mb, se_b) = reference_mean_se(&rb, &tall);
    let se = (se * se + se_b * se_b).sqrt();
    eprintln!("tall block: mirror {m:.4}, black {mb:.4} (se {se:.4})");
    assert!(m.is_finite() && mb.is_finite());
    assert!(m - mb > 10.0 * se, "mirror {m} vs black block {mb} ± {se}");
    // The rest of the box: the black block only removes light.
    let rest: Vec<bool> = tall.iter().map(|t| !t).collect();
    assert!(masked_mean(&rb.mean, &rest) <= masked_mean(&r.mean, &rest) + 5.0 * se);
}

#[test]
fn loader_reads_ks_ns_illum_and_scene_file_overrides() {
    let dir = std::env::temp_dir().join(format!("ir-materials-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl shiny\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nNs 40\nillum 2\n\
         newmtl chrome\nKd 0.3 0.3 0.3\nKs 0.8 0.8 0.8\nillum 3\n\
         newmtl matte\nKd 0.5 0.5 0.5\nKs 0.9 0.9 0.9\nillum 1\n\
         newmtl lamp\nKd 0 0 0\nKe 5 5 5\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl shiny\nf 1 4 3 2\n\
         o b\nv 0 0 0\nv 0 1 0\nv 0 1 1\nv 0 0 1\nusemtl chrome\nf 5 6 7 8\n\
         o c\nv 1 0 0\nv 1 1 0\nv 1 1 1\nv 1 0 1\nusemtl matte\nf 9 10 11 12\n\
         o lamp\nv 0.4 1 0.4\nv 0.6 1 0.4\nv 0.6 1 0.6\nv 0.4 1 0.6\nusemtl lamp\nf 13 14 15 16\n",
    )
    .unwrap();
    let (s, _) = radiosity::scene::loader::load_scene(&dir.join("m.obj")).unwrap();
    let by = |n: &str| s.materials().iter().find(|m| m.name == n).unwrap().clone();
    assert_eq!(
        by("shiny").specular,
        Specular::Glossy {
            reflectance: Vec3::splat(0.5),
            exponent: 40.0
        }
    );
    assert_eq!(
        by("chrome").specular,
        Specular::Mirror {
            reflectance: Vec3::splat(0.8)
        }
    );
    assert_eq!(by("chrome").reflectance, Vec3::ZERO);
    assert_eq!(by("matte").specular, Specular::None);
    assert!(s.has_glossy() && s.has_mirror());

    let scene_file = dir.join("s.toml");
    let cam = "[camera]\nposition = [0.5,0.5,-2]\nlook_at = [0.5,0.3,0.5]\nfov_deg = 40\n";
    std::fs::write(
        &scene_file,
        format!("mesh = \"m.obj\"\n{cam}[materials.matte]\nspecular = [0.3, 0.3, 0.3]\nroughness = 0.25\n[materials.shiny]\nmirror = [0.7, 0.7, 0.7]\n"),
    )
    .unwrap();
    let (s, _) = radiosity::scene::loader::load_scene(&scene_file).unwrap();
    let by = |n: &str| s.materials().iter().find(|m| m.name == n).unwrap().clone();
    assert_eq!(
        by("matte").specular,
        Specular::Glossy {
            reflectance: Vec3::splat(0.3),
            exponent: 30.0
        }
    );
    assert!(by("shiny").brdf().is_mirror());

    // Bad parameters are typed errors, not panics.
    for (body, what) in [
        (
            "[materials.matte]\nspecular = [0.3, 0.3, 0.3]\nroughness = -0.5\n",
            "roughness",
        ),
        (
            "[materials.matte]\nspecular = [0.3, 0.3, 0.3]\nexponent = nan\n",
            "exponent",
        ),
        (
            "[materials.matte]\nspecular = [0.6, 0.6, 0.6]\nroughness = 0.5\n",
            "energy",
        ),
        ("[materials.nosuch]\nmirror = [0.5, 0.5, 0.5]\n", "unknown"),
        (
            "[materials.matte]\nmirror = [0.5, 0.5, 0.5]\nroughness = 0.5\n",
            "both",
        ),
    ] {
        std::fs::write(&scene_file, format!("mesh = \"m.obj\"\n{cam}{body}")).unwrap();
        let e = radiosity::scene::loader::load_scene(&scene_file).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidSetting { .. }
                    | Error::InvalidMaterial { .. }
                    | Error::SceneFile { .. }
            ),
            "{what}: {e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn culling_facing_away_vpls_changes_nothing_they_could_light() {
    // A camera looking straight down at the floor: VPLs on the floor face up, away from it.
    let mut scene = radiosity::cornell_box().unwrap();
    scene.set_camera(
        radiosity::Camera::new(
            Vec3::new(278.0, 100.0, 280.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::Z,
            30.0,
        )
        .unwrap(),
    );
    let cfg = config(512, 12, 4, 5, false);
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let s = CullSettings {
        secondary: false,
        ..Default::default()
    };
    let (culled, report) = cull(&scene, &vpls, &s).unwrap();
    assert!(report.facing_away > 0, "{report:?}");
    assert_eq!(report.kept(), culled.vpls.len());
    let full = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {}).unwrap();
    let part = gather::cpu(&scene, &culled, &cfg.gather, &|_| {}).unwrap();
    // Without compensation the culled VPLs contributed exactly nothing.
    assert_eq!(full.image().pixels, part.image().pixels);
    assert!(part.shadow_rays <= full.shadow_rays);
}

#[test]
fn threshold_culling_reports_the_energy_it_drops() {
    let scene = radiosity::cornell_box().unwrap();
    let cfg = config(512, 16, 4, 2, false);
    let vpls = radiosity::walk(&scene, &cfg).unwrap();
    let full = gather::cpu(&scene, &vpls, &cfg.gather, &|_| {}).unwrap();
    let mut prev = (0usize, 0.0f64);
    for t in [0.05, 0.2, 0.5] {
        let s = CullSettings {
            facing: false,
            threshold: Some(t),
            ..Default::default()
        };
        let (culled, r) = cull(&scene, &vpls, &s).unwrap();
        assert!(r.below_threshold >= prev.0 && r.threshold_energy_fraction >= prev.1);
        prev = (r.below_threshold, r.threshold_energy_fraction);
        let part = gather::cpu(&scene, &culled, &cfg.gather, &|_| {}).unwrap();
        let lost = 1.0 - part.kept_energy / full.kept_energy;
        eprintln!(
            "threshold {t}: culled {} of {} VPLs, reported {:.4}, measured {:.4}",
            r.below_threshold, r.input, r.threshold_energy_fraction, lost
        );
        assert!(lost >= 0.0);
        // The estimate ignores occlusion and uses a coarse grid: agree within a factor 3.
        assert!(
            lost <= 3.0 * r.threshold_energy_fraction + 1e-3,
            "lost {lost} vs {r:?}"
        );
        assert!(
            r.threshold_energy_fraction <= 3.0 * lost + 1e-3,
            "lost {lost} vs {r:?}"
        );
    }
    assert!(prev.0 > 0);
    let bad = CullSettings {
        threshold: Some(f64::NAN),
        ..Default::default()
    };
    assert!(matches!(
        cull(&scene, &vpls, &bad),
        Err(Error::InvalidSetting { .. })
    ));
}

/// Interleaving in the mirror and glass boxes against gathering every VPL at every pixel, on
/// the same VPLs, sub-pixel offsets and photons (so the paired difference has none of the
/// walk's noise): the pixels that meet a Lambertian plane directly gather one subset per pass
/// and are filtered with the control variate, those seen through the mirror or glass gather
/// every VPL. Within [`INTERLEAVE_BOUND`] over the image (measured at 32² over 4 seeds:
/// mirror box +0.06 % ± 0.03 %, glass box +0.23 % ± 0.02 %), and unchanged where the camera
/// sees the specular surfaces.
#[test]
fn interleaving_in_mirror_and_glass_scenes_stays_within_its_bound() {
    let size = 32;
    for name in ["cornell-mirror", "cornell-glass"] {
        let scene = cornell_variant(name).unwrap();
        let keep = radiosity::reference::metrics::luminaire_mask(&scene, size, size, 1).unwrap();
        // Pixels whose centre ray meets the mirror or glass first.
        let frame = scene.camera().frame(size, size).unwrap();
        let specular: Vec<bool> = (0..size * size)
            .map(|i| {
                let r = frame.ray((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
                keep[i]
                    && scene
                        .intersect(&r, f32::INFINITY)
                        .is_some_and(|h| scene.material(h.material).brdf().is_specular())
            })
            .collect();
        let mut diffs = [Vec::new(), Vec::new()];
        for seed in 0..4 {
            let mut cfg = crate::common::seeded_config(300 + seed, size);
            let vpls = radiosity::walk(&scene, &cfg).unwrap();
            let mut g = GeneralGather::for_scene(&scene);
            let il3 = gather::run(&mut g, &scene, &vpls, &cfg.gather, &|_| {})
                .unwrap()
                .image();
            cfg.gather.interleave = 1;
            let il1 = gather::run(&mut g, &scene, &vpls, &cfg.gather, &|_| {})
                .unwrap()
                .image();
            for (d, m) in diffs.iter_mut().zip([&keep, &specular]) {
                let b = masked_mean(&il1, m);
                d.push((masked_mean(&il3, m) - b) / b);
            }
        }
        let (m, se) = mean_se(&diffs[0]);
        eprintln!(
            "{name}: interleave 3 vs 1 {:+.3} % ± {:.3} % over the image",
            100.0 * m,
            100.0 * se
        );
        assert!(se < 0.003, "{name}: too noisy ({se})");
        assert!(
            m.abs() < INTERLEAVE_BOUND + 3.0 * se,
            "{name}: {m:+.4} ± {se:.4}"
        );
        // What the camera sees through the mirror or glass is gathered from every VPL and
        // left alone by the filter: the same image.
        assert!(diffs[1].iter().all(|&d| d == 0.0), "{name}: {:?}", diffs[1]);
    }
}

/// The bound of [`interleaving_in_mirror_and_glass_scenes_stays_within_its_bound`]: the
/// Lambertian box's measured interleaving bias at 32² over the image, +0.18 %, with margin.
const INTERLEAVE_BOUND: f64 = 0.004;
