//! Energy bookkeeping of the walk, and the geometry term's symmetry.

use radiosity::glam::Vec3;
use radiosity::scene::geometry::geometry_term;
use radiosity::{RenderConfig, WalkSettings, cornell_box};
use sampling::SequenceKind;

#[test]
fn furnace_vpl_energy_is_light_power_times_the_bounce_series() {
    // In a closed box with uniform reflectance every path hits, so the depth-j VPLs carry
    // exactly Φ·ρ^j (fractional absorption divides by N_j, the count of paths that got there).
    let rho = 0.6f32;
    let scene = crate::common::furnace(rho, 2.0);
    let phi = scene.lights().power();
    let cfg = RenderConfig {
        walk: WalkSettings {
            paths: 1000,
            max_bounces: None,
            absorption: Some(rho),
        },
        sequence: SequenceKind::Halton,
        ..Default::default()
    };
    let set = radiosity::walk(&scene, &cfg).unwrap();
    let by = set.power_by_depth();
    for (j, p) in by.iter().enumerate() {
        let expect = phi * rho.powi(j as i32);
        assert!(
            ((*p - expect) / expect).abs().max_element() < 1e-4,
            "depth {j}: {p} vs {expect}"
        );
    }
    let total: Vec3 = by.iter().copied().sum();
    let series = phi * (1.0 - rho.powi(by.len() as i32)) / (1.0 - rho);
    assert!(((total - series) / series).abs().max_element() < 1e-4);
    // Keller's counts: ⌊N ρ̄^j⌋ paths reach depth j.
    assert_eq!(&set.depth_counts[..4], &[1000, 600, 360, 216]);
}

#[test]
fn cornell_light_vpls_carry_exactly_the_light_power() {
    let scene = cornell_box().unwrap();
    let phi = scene.lights().power();
    let cfg = RenderConfig {
        walk: WalkSettings {
            paths: 512,
            ..Default::default()
        },
        ..Default::default()
    };
    let set = radiosity::walk(&scene, &cfg).unwrap();
    let by = set.power_by_depth();
    assert!(((by[0] - phi) / phi).abs().max_element() < 1e-4);
    // The box is open and absorbs: each further depth carries less (in expectation ρ_eff < 1),
    // and the first bounce cannot carry more than the whitest reflectance allows.
    assert!(by[1].x < 0.886 * by[0].x && by[1].x > 0.2 * by[0].x);
    assert!(
        set.vpls
            .iter()
            .all(|v| v.power.is_finite() && v.power.min_element() >= 0.0)
    );
}

#[test]
fn geometry_term_is_symmetric_and_has_the_closed_form() {
    let mut s = 1u64;
    let mut u = || {
        s = sampling::scramble::splitmix64(s);
        (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    for _ in 0..1000 {
        let x = Vec3::new(u(), u(), u()) * 10.0;
        let y = Vec3::new(u(), u(), u()) * 10.0;
        let nx = Vec3::new(u(), u(), u()).normalize();
        let ny = Vec3::new(u(), u(), u()).normalize();
        let a = geometry_term(x, nx, y, ny);
        let b = geometry_term(y, ny, x, nx);
        assert!(
            (a - b).abs() <= 1e-6 * a.abs().max(1e-12),
            "G(x,y) = {a}, G(y,x) = {b}"
        );
        let d = y - x;
        let r = d.length();
        let closed = (nx.dot(d) / r).max(0.0) * (-ny.dot(d) / r).max(0.0) / (r * r);
        let closed = if nx.dot(d) > 0.0 && -ny.dot(d) > 0.0 {
            closed
        } else {
            0.0
        };
        assert!(
            (a - closed).abs() <= 1e-4 * closed.max(1e-9),
            "{a} vs {closed}"
        );
    }
}
