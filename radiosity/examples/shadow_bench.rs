//! Shadow-ray throughput on the Cornell box (a quick check outside criterion).
use radiosity::cornell_box;
use radiosity::geometry::Ray;
use std::time::Instant;

fn main() {
    let scene = cornell_box().expect("scene");
    println!("triangles: {}", scene.triangle_count());
    let cam = scene.camera().frame(256, 256).expect("frame");
    let mut state = 1u64;
    let mut uniform = move || {
        state += 1;
        (sampling::scramble::splitmix64(state) >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut pts = Vec::new();
    while pts.len() < 2 * 4096 {
        let r = cam.ray(uniform() * 256.0, uniform() * 256.0);
        if let Some(h) = scene.intersect(&r, f32::INFINITY) {
            pts.push(h.position + h.normal * scene.ray_epsilon());
        }
    }
    let rays: Vec<Ray> = pts.chunks_exact(2).map(|p| Ray::new(p[0], p[1] - p[0])).collect();
    for _ in 0..2 {
        let t = Instant::now();
        let mut n = 0;
        for _ in 0..200 {
            n += rays.iter().filter(|r| scene.bvh().occluded_tree(std::hint::black_box(r), 1.0)).count();
        }
        let dt = t.elapsed().as_secs_f64();
        println!("tree {:.1} ns/ray ({} occluded of {})", dt * 1e9 / (200.0 * rays.len() as f64), n / 200, rays.len());
    }
    for _ in 0..3 {
        let t = Instant::now();
        let mut n = 0;
        for _ in 0..200 {
            n += rays.iter().filter(|r| scene.occluded(std::hint::black_box(r), 1.0)).count();
        }
        let dt = t.elapsed().as_secs_f64();
        println!("{:?}", radiosity::bvh::Bvh::dbg());
        println!("{:.1} ns/ray ({} occluded of {})", dt * 1e9 / (200.0 * rays.len() as f64), n / 200, rays.len());
    }
}
