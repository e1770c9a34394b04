//! The hemicube face chosen per scene: on the two-room scene, where a single sheet separates
//! the lit room from the one the camera sees, the pilot's face keeps the shadow maps' error
//! against ray-traced visibility below a bound that the fixed 256² face of earlier versions
//! exceeds.
//!
//! `IR_GPU_FACE_SWEEP=SIZE cargo test -p radiosity --test radiosity gpu_face:: -- --ignored --nocapture`
//! prints the sweep of docs/gpu.md (fixed faces and the pilot's, both scenes, SIZE² images).

use crate::common::gpu::{renderer, settings, walk};
use radiosity::gather;
use radiosity::gpu::{GpuDevice, GpuSettings};
use radiosity::{Accumulation, GatherSettings, Image, Scene, VplSet};

/// Pixels whose camera hit lies in room A (x < 4) of the two-room scene.
fn room_a(scene: &Scene, size: usize) -> Vec<bool> {
    let frame = scene.camera().frame(size, size).unwrap();
    let mut mask = vec![false; size * size];
    for y in 0..size {
        for x in 0..size {
            let ray = frame.ray(x as f32 + 0.5, y as f32 + 0.5);
            if let Some(h) = scene.intersect(&ray, f32::INFINITY) {
                mask[y * size + x] = h.position.x < 4.0 - 1e-3;
            }
        }
    }
    mask
}

/// Relative RMSE of `g` against `c` over `mask`, and the ratio of their means there.
fn error(g: &Image, c: &Image, mask: &[bool]) -> (f64, f64) {
    let rmse = radiosity::reference::metrics::relative_rmse(g, c, Some(mask)).unwrap();
    let sum = |im: &Image| -> f64 {
        im.pixels
            .iter()
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|(p, _)| f64::from(p.x + p.y + p.z))
            .sum()
    };
    (rmse, sum(g) / sum(c))
}

/// The GPU image with `face` (`None`: the pilot's), its face and its GPU time.
fn gpu_image(
    gpu: &mut GpuDevice,
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    face: Option<u32>,
) -> (Accumulation, u32, f64) {
    let g = GpuSettings {
        shadow_size: face,
        ..GpuSettings::default()
    };
    let t = std::time::Instant::now();
    let acc = gpu.gather(scene, vpls, s, &g).unwrap();
    let dt = t.elapsed().as_secs_f64();
    (acc, gpu.last_face().unwrap().face, dt)
}

/// Room A's relative RMSE at 64² with the fixed 256² face of earlier versions, measured on
/// lavapipe (the pilot's face: see docs/gpu.md).
const FIXED_256_MEASURED: f64 = 0.0405;

#[test]
fn the_pilots_face_beats_the_fixed_face_on_the_two_rooms() {
    let Some(mut gpu) = renderer() else { return };
    let (scene, _) = radiosity::scene::builtin::scene("two-rooms")
        .unwrap()
        .unwrap();
    let size = 64;
    let vpls = walk(&scene, 1024);
    let s = settings(size, size, 16);
    let c = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap().image();
    let mask = room_a(&scene, size);
    let (fixed, _, t_fixed) = gpu_image(&mut gpu, &scene, &vpls, &s, Some(256));
    let (auto, face, t_auto) = gpu_image(&mut gpu, &scene, &vpls, &s, None);
    let pilot = gpu.last_face().unwrap().pilot_rmse.unwrap();
    let (e_fixed, m_fixed) = error(&fixed.image(), &c, &mask);
    let (e_auto, m_auto) = error(&auto.image(), &c, &mask);
    eprintln!(
        "two rooms, {size}², room A: face 256 RMSE {:.2}% mean ratio {m_fixed:.4} ({t_fixed:.2} s); \
         pilot ({:.2}% at 128²) face {face}: RMSE {:.2}% mean ratio {m_auto:.4} ({t_auto:.2} s)",
        100.0 * e_fixed,
        100.0 * pilot,
        100.0 * e_auto
    );
    // The sheet lets light through where the shadow maps are coarse: 256² faces leave over
    // 3 % (4.05 % measured), the pilot asks for a face at least twice as fine.
    const BOUND: f64 = 0.03;
    assert!(
        (e_fixed - FIXED_256_MEASURED).abs() < 0.2 * FIXED_256_MEASURED,
        "the fixed face's error {e_fixed} is not the measured one"
    );
    assert!(e_fixed > BOUND);
    assert!(face >= 512, "the pilot chose {face}");
    assert!(
        e_auto < BOUND,
        "the pilot's face {face}: room A RMSE {e_auto}"
    );
    assert!(m_auto - 1.0 < m_fixed - 1.0, "less light through the wall");
}

/// The sweep of docs/gpu.md: `IR_GPU_FACE_SWEEP=SIZE`.
#[test]
#[ignore = "a measurement: minutes on lavapipe"]
fn face_sweep() {
    let Some(size) = std::env::var("IR_GPU_FACE_SWEEP")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    else {
        eprintln!("set IR_GPU_FACE_SWEEP=SIZE");
        return;
    };
    let Some(mut gpu) = renderer() else { return };
    for (name, paths) in [("cornell", 256), ("two-rooms", 1024)] {
        let (scene, _) = radiosity::scene::builtin::scene(name).unwrap().unwrap();
        let vpls = walk(&scene, paths);
        let s = settings(size, size, 16);
        let t = std::time::Instant::now();
        let c = gather::cpu(&scene, &vpls, &s, &|_| {}).unwrap().image();
        eprintln!(
            "{name}: {} VPLs, {size}², 16 passes; CPU {:.1} s",
            vpls.vpls.len(),
            t.elapsed().as_secs_f64()
        );
        let outside = radiosity::reference::metrics::luminaire_mask(&scene, size, size, 1).unwrap();
        let a = room_a(&scene, size);
        for face in [Some(128), Some(256), Some(512), None] {
            let (g, f, dt) = gpu_image(&mut gpu, &scene, &vpls, &s, face);
            let gi = g.image();
            let (e, m) = error(&gi, &c, &outside);
            let pilot = gpu.last_face().unwrap().pilot_rmse;
            let room = if name == "two-rooms" {
                let (ea, ma) = error(&gi, &c, &a);
                format!(", room A {:.2}% / {ma:.4}", 100.0 * ea)
            } else {
                String::new()
            };
            eprintln!(
                "  face {f}{}: RMSE {:.2}% mean ratio {m:.4}{room}; GPU {dt:.2} s",
                pilot.map_or(String::new(), |p| format!(
                    " (pilot, {:.2}% at 128²)",
                    100.0 * p
                )),
                100.0 * e
            );
        }
    }
}
