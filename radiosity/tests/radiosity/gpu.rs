//! The wgpu gather: shader validation, agreement with the CPU gather on the Cornell box (no
//! light leaks at the block bases), f32 drift over 10⁵ accumulated draws, and setting errors.
//!
//! The GPU tests need an adapter: in CI that is lavapipe (Mesa's software Vulkan, installed by
//! `.ci/run`), and they assert a Vulkan adapter. Under CI (`CI=true`) a missing adapter is a
//! failure, so a broken driver install cannot pass the suite by skipping it; elsewhere, where
//! no adapter exists at all, they skip, saying so on stderr.

use crate::common::gpu::{renderer, settings, walk};
use radiosity::gather;
use radiosity::gpu::{ACCUMULATE_SHADER, GpuDevice, GpuSettings, SHADE_SHADER, SHADOW_SHADER};
use radiosity::{Accumulation, Error, GatherSettings, Scene, VplSet, cornell_box};

#[test]
fn shaders_pass_naga_validation() {
    for (name, src) in [
        ("shadow.wgsl", SHADOW_SHADER),
        ("shade.wgsl", SHADE_SHADER),
        ("accumulate.wgsl", ACCUMULATE_SHADER),
    ] {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    }
}

/// Floor pixels whose camera hit lies within `dist` (mm) of a block's bottom edge.
fn block_base_mask(scene: &Scene, size: usize, dist: f32) -> Vec<bool> {
    let mut edges = Vec::new();
    for i in 0..scene.triangle_count() {
        if !scene.triangle_mesh_name(i).contains("block") {
            continue;
        }
        let t = scene.triangle(i);
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a.y.abs() < 1.0 && b.y.abs() < 1.0 {
                edges.push((a.truncate().with_y(a.z), b.truncate().with_y(b.z)));
            }
        }
    }
    assert!(!edges.is_empty(), "the blocks have bottom edges");
    let frame = scene.camera().frame(size, size).unwrap();
    let mut mask = vec![false; size * size];
    for y in 0..size {
        for x in 0..size {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            let Some(h) = scene.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            if scene.triangle_mesh_name(h.triangle as usize) != "floor" {
                continue;
            }
            let p = glam::Vec2::new(h.position.x, h.position.z);
            let near = edges.iter().any(|(a, b)| {
                let ab = *b - *a;
                let t = ((p - *a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                (p - (*a + ab * t)).length() < dist
            });
            mask[y * size + x] = near;
        }
    }
    mask
}

fn masked_mean(acc: &Accumulation, mask: &[bool]) -> f64 {
    let im = acc.image();
    let (mut s, mut n) = (0.0, 0);
    for (p, m) in im.pixels.iter().zip(mask) {
        if *m {
            s += f64::from(p.x + p.y + p.z);
            n += 1;
        }
    }
    s / f64::from(n.max(1))
}

/// Relative RMSE of the GPU against the CPU image outside the luminaire, as measured on
/// lavapipe with the pilot's face (320²; docs/gpu.md).
const RMSE_MEASURED: f64 = 0.0067;
/// `|GPU/CPU − 1|` of the floor at the block bases, as measured on lavapipe (docs/gpu.md).
const BASE_EXCESS_MEASURED: f64 = 0.0037;
/// Relative L1 difference of the directly seen emission: only the luminaire's edge pixels
/// can differ (rasterised vs ray-cast coverage), deterministically; measured 2.93 % on
/// lavapipe, bounded with a 20 % margin for another rasteriser.
const EMIT_MEASURED_BOUND: f64 = 0.035;

/// [`radiosity::reference::metrics::relative_rmse`] and its standard error over the pixels: the RMSE is
/// `sqrt(Σd²/Σr²)`, so `se ≈ sqrt(n·Var(d²)) / (2·RMSE·Σr²)`.
fn rmse_with_se(x: &radiosity::Image, r: &radiosity::Image, mask: Option<&[bool]>) -> (f64, f64) {
    let (mut d2, mut r2) = (Vec::new(), 0.0);
    for i in 0..x.pixels.len() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        d2.push((x.pixels[i] - r.pixels[i]).as_dvec3().length_squared());
        r2 += r.pixels[i].as_dvec3().length_squared();
    }
    let n = d2.len() as f64;
    let mean = d2.iter().sum::<f64>() / n;
    let var = d2.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let rmse = (mean * n / r2).sqrt();
    (rmse, (n * var).sqrt() / (2.0 * rmse * r2))
}

/// Standard error of `masked_mean(g) / masked_mean(c)` over the masked pixels, from the spread
/// of the per-pixel differences.
fn base_ratio_se(g: &Accumulation, c: &Accumulation, mask: &[bool]) -> f64 {
    let (gi, ci) = (g.image(), c.image());
    let sum = |p: glam::Vec3| f64::from(p.x + p.y + p.z);
    let d: Vec<f64> = (0..mask.len())
        .filter(|i| mask[*i])
        .map(|i| sum(gi.pixels[i]) - sum(ci.pixels[i]))
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt() / masked_mean(c, mask)
}

#[test]
fn gpu_cornell_box_agrees_with_cpu() {
    let Some(mut gpu) = renderer() else { return };
    // Without and with interleaved sampling (each pixel of a 3×3 tile gathers its own ninth of
    // every pass's VPLs; the same subsets and the same geometry-aware filter as the CPU).
    for il in [1, 3] {
        agrees_with_cpu(&mut gpu, il);
    }
}

fn agrees_with_cpu(gpu: &mut GpuDevice, il: u32) {
    let scene = cornell_box().unwrap();
    let vpls = walk(&scene, 256);
    let mut s = settings(64, 64, 16);
    s.interleave = il;
    let t = std::time::Instant::now();
    let g = gpu
        .gather(&scene, &vpls, &s, &GpuSettings::default())
        .unwrap();
    let t_gpu = t.elapsed().as_secs_f64();
    let c = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap();
    let (gi, ci) = (g.image(), c.image());
    assert!(gi.is_finite(), "NaN or infinite pixels in the GPU image");
    assert_eq!(g.vpl_ranges, c.vpl_ranges);
    // The emission the camera sees is computed the same way (rasterised vs traced).
    let emit_err = g
        .emitted_sum
        .iter()
        .zip(&c.emitted_sum)
        .map(|(a, b)| (*a - *b).length())
        .sum::<f64>()
        / c.emitted_sum.iter().map(|v| v.length()).sum::<f64>();
    let debug = std::env::var_os("IR_GPU_DEBUG").is_some();
    if debug {
        for (i, (a, b)) in g.emitted_sum.iter().zip(&c.emitted_sum).enumerate() {
            if (*a - *b).length() > 1e-3 * b.length().max(1.0) {
                eprintln!("emission px ({}, {}): gpu {a:?} cpu {b:?}", i % 64, i / 64);
            }
        }
    }
    // The VPL light alone (the emission's edges are compared separately).
    let vpl_image = |a: &Accumulation| radiosity::Image {
        width: a.width,
        height: a.height,
        pixels: a.vpl_sum.iter().map(|v| v.as_vec3()).collect(),
    };
    let rmse_vpl =
        radiosity::reference::metrics::relative_rmse(&vpl_image(&g), &vpl_image(&c), None).unwrap();
    let rmse = radiosity::reference::metrics::relative_rmse(&gi, &ci, None).unwrap();
    let mask = radiosity::reference::metrics::luminaire_mask(&scene, 64, 64, 1).unwrap();
    let rmse_masked = radiosity::reference::metrics::relative_rmse(&gi, &ci, Some(&mask)).unwrap();
    let base = block_base_mask(&scene, 64, 25.0);
    let (mg, mc) = (masked_mean(&g, &base), masked_mean(&c, &base));
    let kept = g.kept_energy / c.kept_energy - 1.0;
    let clamped = g.clamped_energy / c.clamped_energy - 1.0;
    let tests = g.shadow_rays as f64 / c.shadow_rays as f64 - 1.0;
    eprintln!(
        "{} VPLs, 64², 16 passes, interleave {il}: GPU {t_gpu:.2} s; relative RMSE {:.3}% (outside the luminaire \
         {:.3}%, VPL light only {:.3}%), emission {:.3}%, block bases ({} px) GPU/CPU {:.4}, kept energy {:+.3}%, \
         clamped {:+.3}%, shadow tests {:+.3}%",
        vpls.vpls.len(),
        100.0 * rmse,
        100.0 * rmse_masked,
        100.0 * rmse_vpl,
        100.0 * emit_err,
        base.iter().filter(|m| **m).count(),
        mg / mc,
        100.0 * kept,
        100.0 * clamped,
        100.0 * tests
    );
    // The luminaire is ~18× brighter than the walls, and its front and back edges lie 0.1 mm
    // below the ceiling's opening: there the rasteriser's fixed-point vertex snapping and the
    // ray caster can disagree for one pass's whole pixel row, which alone is ~3 % of the full
    // image's RMSE. So the criterion is the image outside the luminaire and its one-pixel
    // border (as `ir render --compare` uses), plus the VPL light over the whole image.
    //
    // The bounds are the measured figures (lavapipe: 0.67 % RMSE, bases 0.996–1.000) plus three
    // standard errors of each statistic over the pixels it is taken from, and a 10 % margin
    // for another rasteriser's snapping: a systematic shadow-map error (acne, peter-panning,
    // a leak under the blocks) moves them well past that.
    let (rmse_m, se_m) = rmse_with_se(&gi, &ci, Some(&mask));
    let (rmse_v, se_v) = rmse_with_se(&vpl_image(&g), &vpl_image(&c), None);
    assert!((rmse_m - rmse_masked).abs() < 1e-9 && (rmse_v - rmse_vpl).abs() < 1e-9);
    let bound_m = 1.1 * RMSE_MEASURED + 3.0 * se_m;
    let bound_v = 1.1 * RMSE_MEASURED + 3.0 * se_v;
    let se_base = base_ratio_se(&g, &c, &base);
    let bound_base = 1.1 * BASE_EXCESS_MEASURED + 3.0 * se_base;
    eprintln!(
        "interleave {il}: bounds: RMSE outside the luminaire {:.3}% (se {:.3}%), VPL light \
         {:.3}% (se {:.3}%), |bases − 1| {:.4} (se {:.4})",
        100.0 * bound_m,
        100.0 * se_m,
        100.0 * bound_v,
        100.0 * se_v,
        bound_base,
        se_base
    );
    assert!(
        rmse_masked < bound_m,
        "relative RMSE outside the luminaire {rmse_masked} ≥ {bound_m}"
    );
    assert!(
        rmse_vpl < bound_v,
        "relative RMSE of the VPL light {rmse_vpl} ≥ {bound_v}"
    );
    assert!(
        emit_err < EMIT_MEASURED_BOUND,
        "emission differs by {emit_err}"
    );
    assert!(
        (mg / mc - 1.0).abs() < bound_base,
        "block bases: GPU/CPU = {} (a light leak makes it > 1), bound 1 ± {bound_base}",
        mg / mc
    );
    assert!(tests.abs() < 1e-3, "shadow tests differ: {tests}");
    // The compute fallback (for adapters without FLOAT32_BLENDABLE; forced here) adds the same
    // f32 values in the same order as the blending does.
    let forced = GpuSettings {
        compute_accumulation: true,
        ..GpuSettings::default()
    };
    let k = gpu.gather(&scene, &vpls, &s, &forced).unwrap();
    let compute_err = radiosity::reference::metrics::relative_rmse(&k.image(), &gi, None).unwrap();
    eprintln!("interleave {il}: compute accumulation vs blending {compute_err:.2e}");
    assert!(
        compute_err < 1e-6,
        "compute accumulation differs by {compute_err}"
    );
    assert_eq!(k.shadow_rays, g.shadow_rays);
    assert!((k.clamped_energy / g.clamped_energy - 1.0).abs() < 1e-6);
    // Parts of the VPL range merge into the full GPU render (to the f32 folds' precision).
    let n = vpls.vpls.len();
    let parts: Vec<_> = [0..n / 3, n / 3..n]
        .into_iter()
        .map(|r| {
            let mut p = s.clone();
            p.vpl_range = Some(r);
            gpu.gather(&scene, &vpls, &p, &GpuSettings::default())
                .unwrap()
        })
        .collect();
    let merged = Accumulation::merge(&parts).unwrap();
    let merge_err =
        radiosity::reference::metrics::relative_rmse(&merged.image(), &gi, None).unwrap();
    assert!(
        merge_err < 1e-5,
        "interleave {il}: merged parts differ by {merge_err}"
    );
    if debug {
        for fs in [128u32, 256, 512] {
            for (no, sb) in [(0.5f32, 0.5f32), (1.0, 0.0), (1.5, 0.0)] {
                let gs = GpuSettings {
                    shadow_size: Some(fs),
                    normal_offset: no,
                    slope_bias: sb,
                    ..GpuSettings::default()
                };
                let g = gpu.gather(&scene, &vpls, &s, &gs).unwrap();
                let r = radiosity::reference::metrics::relative_rmse(&g.image(), &ci, Some(&mask))
                    .unwrap();
                eprintln!(
                    "face {fs} normal offset {no}, slope bias {sb}: RMSE {:.3}%, bases {:.4}, kept {:+.3}%",
                    100.0 * r,
                    masked_mean(&g, &base) / mc,
                    100.0 * (g.kept_energy / c.kept_energy - 1.0)
                );
            }
        }
    }
}

/// A floor, a small light above it and a camera: nothing casts a shadow on the floor, so a
/// VPL under the light sees every floor point with visibility exactly 1.
fn open_floor() -> Scene {
    use glam::Vec3;
    let mut b = radiosity::SceneBuilder::new();
    let floor = b.material(radiosity::Material::diffuse("floor", Vec3::splat(0.5)));
    let light = b.material(radiosity::Material::emissive(
        "light",
        Vec3::ZERO,
        Vec3::splat(10.0),
    ));
    let q = |y: f32, r: f32| {
        [
            Vec3::new(-r, y, -r),
            Vec3::new(r, y, -r),
            Vec3::new(r, y, r),
            Vec3::new(-r, y, r),
        ]
    };
    b.quad("floor", q(0.0, 1.0), floor);
    b.quad("light", q(2.0, 0.1), light);
    b.camera(
        radiosity::Camera::look_at(Vec3::new(0.0, 1.0, -3.0), Vec3::ZERO, Vec3::Y, 50.0).unwrap(),
    );
    b.build().unwrap()
}

/// 10⁵ identical VPLs, one per shading draw, so every pixel receives 10⁵ blended f32
/// additions of the same value `c` (visibility is exactly 1, so every draw adds the bits of
/// the single-VPL render): with the folds into f64 the sum stays within 1e-4 of `10⁵·c`;
/// in one f32 target (no fold until the end) rounding drifts far more.
#[test]
fn folding_keeps_drift_below_1e4_over_1e5_passes() {
    let Some(mut gpu) = renderer() else { return };
    let scene = open_floor();
    let cornell = cornell_box().unwrap();
    let base = walk(&cornell, 4);
    let mut v = base.vpls[0];
    v.position = glam::Vec3::new(0.0, 1.9, 0.0);
    v.normal = -glam::Vec3::Y;
    v.power = glam::Vec3::splat(1.0);
    v.path = 0;
    v.depth = 0;
    let set = |n: usize| VplSet {
        vpls: vec![v; n],
        depth_counts: vec![n as u64],
        absorption: base.absorption,
    };
    let s = GatherSettings {
        aa: radiosity::AntiAliasing::None,
        clamp: None,
        ..settings(8, 8, 1)
    };
    let mut gs = GpuSettings {
        shadow_size: Some(8),
        vpls_per_group: 1024,
        vpls_per_draw: 1,
        // Biases that keep every floor tap lit (visibility exactly 1 in every atlas slot).
        normal_offset: 1.0,
        slope_bias: 2.0,
        ..GpuSettings::default()
    };
    let one = gpu.gather(&scene, &set(1), &s, &gs).unwrap();
    let lit = one.vpl_sum.iter().filter(|p| p.max_element() > 0.0).count();
    assert!(lit >= 8, "only {lit} of 64 pixels see the lit floor");
    let n = 100_000;
    let many = set(n);
    let drift = |acc: &Accumulation| {
        let mut worst = 0.0f64;
        for (a, b) in acc.vpl_sum.iter().zip(&one.vpl_sum) {
            let expect = *b * n as f64;
            if expect.max_element() > 0.0 {
                worst = worst.max((*a - expect).abs().max_element() / expect.max_element());
            }
        }
        worst
    };
    let t = std::time::Instant::now();
    let folded = drift(&gpu.gather(&scene, &many, &s, &gs).unwrap());
    let dt = t.elapsed().as_secs_f64();
    gs.fold_every = u32::MAX;
    let unfolded = drift(&gpu.gather(&scene, &many, &s, &gs).unwrap());
    eprintln!(
        "10^5 blended passes: relative drift {folded:.2e} with a fold every {} passes \
         ({dt:.1} s), {unfolded:.2e} in one f32 target",
        GpuSettings::default().fold_every
    );
    assert!(folded < 1e-4, "drift {folded} ≥ 1e-4");
    // The compute fallback folds the same way; fewer passes, since each of its draws is a
    // render pass and a compute pass of its own.
    let m = 20_000;
    gs.fold_every = GpuSettings::default().fold_every;
    gs.compute_accumulation = true;
    let acc = gpu.gather(&scene, &set(m), &s, &gs).unwrap();
    let mut worst = 0.0f64;
    for (a, b) in acc.vpl_sum.iter().zip(&one.vpl_sum) {
        let expect = *b * m as f64;
        if expect.max_element() > 0.0 {
            worst = worst.max((*a - expect).abs().max_element() / expect.max_element());
        }
    }
    eprintln!("2·10^4 compute-accumulated passes: relative drift {worst:.2e}");
    assert!(worst < 1e-4, "compute fallback drift {worst} ≥ 1e-4");
}

#[test]
fn cpu_only_settings_are_errors() {
    let Some(mut gpu) = renderer() else { return };
    let scene = cornell_box().unwrap();
    let vpls = walk(&scene, 8);
    let mut s = settings(8, 8, 2);
    s.compensate = true;
    let e = gpu.gather(&scene, &vpls, &s, &GpuSettings::default());
    assert!(matches!(
        e,
        Err(Error::InvalidSetting {
            name: "compensate",
            ..
        })
    ));
    s.compensate = false;
    s.aa = radiosity::AntiAliasing::Stratified;
    let e = gpu.gather(&scene, &vpls, &s, &GpuSettings::default());
    assert!(matches!(e, Err(Error::InvalidSetting { name: "aa", .. })));
    s.aa = radiosity::AntiAliasing::Hammersley;
    let bad = GpuSettings {
        shadow_size: Some(3),
        ..GpuSettings::default()
    };
    assert!(gpu.gather(&scene, &vpls, &s, &bad).is_err());
    // Still usable after the refusals, and a partial range works.
    s.vpl_range = Some(0..vpls.vpls.len() / 2);
    let acc = gpu
        .gather(&scene, &vpls, &s, &GpuSettings::default())
        .unwrap();
    assert!(acc.image().is_finite() && !acc.is_complete());
}

/// Relative RMSE of the GPU against the CPU image over the pixels whose camera hit is in room A
/// of the two-room scene, as measured on lavapipe with the pilot's face (512², the bound on a
/// software rasteriser; docs/gpu.md).
const TWO_ROOMS_RMSE_MEASURED: f64 = 0.0208;
/// `|GPU/CPU − 1|` of the mean over room A's pixels within 0.25 m of the door's wall, as
/// measured on lavapipe: the shadow maps still let 3.6 % more light through the sheet than the
/// shadow rays (256² faces: 7.6 %; with a slope bias of 0.5 it was 49 %).
const TWO_ROOMS_WALL_EXCESS_MEASURED: f64 = 0.036;

/// The two-room scene puts occluders right against receivers: the shared wall x = 4 is a single
/// sheet, so room B's VPLs on the floor and walls at the door lie millimetres from room A's
/// receivers on its other side, and room A is lit only through the door. A shadow-map bias
/// that lets light through the sheet, or a door frame's shadow that the map misses, shows as
/// excess light on room A's side of the wall.
#[test]
fn gpu_two_rooms_agrees_with_cpu() {
    let Some(mut gpu) = renderer() else { return };
    let (scene, _) = radiosity::scene::builtin::scene("two-rooms")
        .unwrap()
        .unwrap();
    let size = 64;
    let vpls = walk(&scene, 1024);
    let s = settings(size, size, 16);
    let t = std::time::Instant::now();
    let g = gpu
        .gather(&scene, &vpls, &s, &GpuSettings::default())
        .unwrap();
    let t_gpu = t.elapsed().as_secs_f64();
    let c = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap();
    assert_eq!(g.vpl_ranges, c.vpl_ranges);
    let frame = scene.camera().frame(size, size).unwrap();
    let (mut room_a, mut wall) = (vec![false; size * size], vec![false; size * size]);
    for y in 0..size {
        for x in 0..size {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            if let Some(h) = scene.intersect(&ray, f32::INFINITY) {
                room_a[y * size + x] = h.position.x < 4.0 - 1e-3;
                wall[y * size + x] = h.position.x < 4.0 - 1e-3 && h.position.x > 3.75;
            }
        }
    }
    let n_wall = wall.iter().filter(|m| **m).count();
    assert!(
        n_wall > 50,
        "only {n_wall} pixels see room A next to the wall"
    );
    let (gi, ci) = (g.image(), c.image());
    assert!(gi.is_finite());
    let (rmse, se) = rmse_with_se(&gi, &ci, Some(&room_a));
    let ratio = masked_mean(&g, &wall) / masked_mean(&c, &wall);
    let se_wall = base_ratio_se(&g, &c, &wall);
    eprintln!(
        "two rooms, {} VPLs, {size}², 16 passes: GPU {t_gpu:.2} s; room A relative RMSE {:.3}% \
         (se {:.3}%), next to the wall ({n_wall} px) GPU/CPU {ratio:.4} (se {se_wall:.4}), kept \
         energy {:+.3}%",
        vpls.vpls.len(),
        100.0 * rmse,
        100.0 * se,
        100.0 * (g.kept_energy / c.kept_energy - 1.0)
    );
    if std::env::var_os("IR_GPU_DEBUG").is_some() {
        for size_f in [128u32, 256, 512] {
            for no in [0.5f32, 1.0] {
                for sb in [0.0f32, 0.5] {
                    let gs = GpuSettings {
                        shadow_size: Some(size_f),
                        normal_offset: no,
                        slope_bias: sb,
                        ..GpuSettings::default()
                    };
                    let t = std::time::Instant::now();
                    let g = gpu.gather(&scene, &vpls, &s, &gs).unwrap();
                    let dt = t.elapsed().as_secs_f64();
                    let (r, _) = rmse_with_se(&g.image(), &ci, Some(&room_a));
                    eprintln!(
                        "{dt:.2} s face {size_f}, normal offset {no}, slope bias {sb}: room A RMSE {:.3}%, wall {:.4}",
                        100.0 * r,
                        masked_mean(&g, &wall) / masked_mean(&c, &wall)
                    );
                }
            }
        }
    }
    // As for the Cornell box: the measured figures plus three standard errors over the pixels
    // and a 10 % margin for another rasteriser.
    let bound = 1.1 * TWO_ROOMS_RMSE_MEASURED + 3.0 * se;
    assert!(rmse < bound, "room A: relative RMSE {rmse} ≥ {bound}");
    let bound_wall = 1.1 * TWO_ROOMS_WALL_EXCESS_MEASURED + 3.0 * se_wall;
    assert!(
        (ratio - 1.0).abs() < bound_wall,
        "next to the wall: GPU/CPU = {ratio} (a leak through the wall makes it > 1), bound 1 ± {bound_wall}"
    );
}
