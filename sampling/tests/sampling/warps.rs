//! The warps integrate to their densities' known moments (checked with Sobol points,
//! whose error at N = 2^16 is far below the tolerances used).

use glam::DVec2;
use sampling::warp::*;
use sampling::{Sequence, Sobol};

fn mean_of<F: Fn(DVec2) -> f64>(f: F) -> f64 {
    let s = Sobol::new(2).unwrap();
    let n = 1u64 << 16;
    (0..n)
        .map(|i| f(DVec2::new(s.sample(i, 0), s.sample(i, 1))))
        .sum::<f64>()
        / n as f64
}

#[test]
fn cosine_hemisphere_has_the_cosine_density() {
    // For pdf cos θ/π: E[cos θ] = 2/3, E[cos² θ] = 1/2, E[x] = E[y] = 0.
    assert!((mean_of(|u| cosine_hemisphere(u).z) - 2.0 / 3.0).abs() < 1e-4);
    assert!((mean_of(|u| cosine_hemisphere(u).z.powi(2)) - 0.5).abs() < 1e-4);
    assert!(mean_of(|u| cosine_hemisphere(u).x).abs() < 1e-4);
    assert!(mean_of(|u| cosine_hemisphere(u).y).abs() < 1e-4);
    assert!(mean_of(|u| (cosine_hemisphere(u).length() - 1.0).abs()) < 1e-12);
}

#[test]
fn uniform_hemisphere_and_sphere_are_uniform() {
    // Uniform on the hemisphere: E[z] = 1/2, E[z²] = 1/3; on the sphere E[z] = 0, E[z²] = 1/3.
    assert!((mean_of(|u| uniform_hemisphere(u).z) - 0.5).abs() < 1e-4);
    assert!((mean_of(|u| uniform_hemisphere(u).z.powi(2)) - 1.0 / 3.0).abs() < 1e-4);
    assert!(mean_of(|u| uniform_sphere(u).z).abs() < 1e-4);
    assert!((mean_of(|u| uniform_sphere(u).x.powi(2)) - 1.0 / 3.0).abs() < 1e-4);
}

#[test]
fn concentric_disk_preserves_area() {
    // Uniform on the unit disk: E[r²] = 1/2, E[r] = 2/3, and the fraction in the inner
    // half-radius disk is 1/4.
    assert!((mean_of(|u| concentric_disk(u).length_squared()) - 0.5).abs() < 1e-4);
    assert!((mean_of(|u| concentric_disk(u).length()) - 2.0 / 3.0).abs() < 1e-4);
    assert!((mean_of(|u| (concentric_disk(u).length() < 0.5) as u8 as f64) - 0.25).abs() < 1e-3);
    assert!(mean_of(|u| (concentric_disk(u).length() > 1.0 + 1e-12) as u8 as f64) == 0.0);
}

#[test]
fn uniform_triangle_is_uniform() {
    // Barycentrics of a uniform point: E[b_i] = 1/3, E[b_i²] = 1/6, and every point inside.
    for k in 0..3 {
        assert!((mean_of(|u| uniform_triangle(u)[k]) - 1.0 / 3.0).abs() < 1e-4);
        assert!((mean_of(|u| uniform_triangle(u)[k].powi(2)) - 1.0 / 6.0).abs() < 1e-4);
    }
    assert_eq!(
        mean_of(|u| (uniform_triangle(u).min_element() < 0.0) as u8 as f64),
        0.0
    );
}

#[test]
fn f32_warps_agree_with_f64() {
    let s = Sobol::new(2).unwrap();
    for i in 0..1000 {
        let u = DVec2::new(s.sample(i, 0), s.sample(i, 1));
        let v = u.as_vec2();
        assert!((cosine_hemisphere(u).as_vec3() - cosine_hemisphere_f32(v)).length() < 1e-5);
        assert!((uniform_triangle(u).as_vec3() - uniform_triangle_f32(v)).length() < 1e-5);
        assert!((concentric_disk(u).as_vec2() - concentric_disk_f32(v)).length() < 1e-5);
    }
}
