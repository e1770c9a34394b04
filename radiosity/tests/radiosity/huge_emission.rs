//! Finite but extreme emissions pushed through the arithmetic they feed: the light sampler's
//! flux, the walk's VPL powers, the gather and the path tracer's means and variances, for
//! luminaires from 1e-3 to the largest `f32` and scenes from 1e-4 to 1e6 units across. Every
//! case must be a typed error naming the luminaire, or a finite image.

use proptest::prelude::*;
use radiosity::glam::Vec3;
use radiosity::pipeline::{RenderSettings, render};
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::scene::material::MAX_EMISSION;
use radiosity::{Camera, Error, Material, SceneBuilder};

/// A floor of side `2·size` and a luminaire of side `0.6·size` above it facing down, emitting
/// `emission`, seen from beside the luminaire.
fn lamp(size: f32, emission: Vec3) -> SceneBuilder {
    let mut b = SceneBuilder::new();
    let floor = b.material(Material::diffuse("floor", Vec3::new(0.5, 0.3, 0.7)));
    let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, emission));
    let q = |h: f32, r: f32| {
        [(-r, -r), (-r, r), (r, r), (r, -r)].map(|(x, z)| Vec3::new(x, h, z) * size)
    };
    b.quad("floor", q(0.0, 1.0), floor);
    let mut light = q(1.0, 0.3);
    light.reverse();
    b.quad("lamp", light, lamp);
    let eye = Vec3::new(0.0, 0.3, -1.5) * size;
    b.camera(Camera::look_at(eye, Vec3::new(0.0, 0.6, 0.0) * size, Vec3::Y, 60.0).unwrap());
    b
}

/// A radiance anywhere in `[1e-3, f32::MAX]`, uniformly in its exponent, plus the edges.
fn radiance() -> impl Strategy<Value = f32> {
    prop_oneof![
        (-3.0f64..38.5).prop_map(|e| 10f64.powf(e).min(f64::from(f32::MAX)) as f32),
        prop::sample::select(vec![
            MAX_EMISSION,
            MAX_EMISSION * 1.0001,
            1e15,
            1e16,
            1e19,
            1e30,
            3e38,
            f32::MAX,
        ]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_finite_emission_is_a_typed_error_or_a_finite_image(
        le in radiance(),
        // A zero channel: infinity times zero is where NaN came from.
        channels in prop::sample::select(vec![Vec3::ONE, Vec3::new(1.0, 0.0, 0.5)]),
        size in (-4.0f32..6.0).prop_map(|e| 10f32.powf(e)),
    ) {
        let emission = channels * le;
        let area = f64::from(0.6 * size).powi(2);
        let flux = std::f64::consts::PI * f64::from(le) * area;
        let limit = f64::from(MAX_EMISSION);
        match lamp(size, emission).build() {
            Err(Error::InvalidMaterial { name, reason }) => {
                prop_assert_eq!(&name, "lamp");
                prop_assert!(reason.contains(&format!("{:e}", le)), "{}", reason);
                prop_assert!(le > MAX_EMISSION || flux > 0.999 * limit, "{} {}: {}", le, size, reason);
            }
            Err(e) => prop_assert!(false, "{} {}: {}", le, size, e),
            Ok(scene) => {
                prop_assert!(le <= MAX_EMISSION && flux <= 1.001 * limit, "{} {} accepted", le, size);
                for auto_clamp in [true, false] {
                    let mut s = RenderSettings { auto_clamp, ..Default::default() };
                    let g = &mut s.config.gather;
                    (g.width, g.height, g.passes, g.clamp) = (6, 6, 2, None);
                    s.config.walk.paths = 16;
                    let out = render(&scene, &s, &()).unwrap();
                    let image = out.accumulation.image();
                    prop_assert!(image.is_finite(), "{} {} clamp {}", le, size, auto_clamp);
                    prop_assert!(out.record.vpl_power.iter().all(|p| p.is_finite()));
                }
                let r = ReferenceSettings { width: 6, height: 6, spp: 3, ..Default::default() };
                let reference = path_trace(&scene, &r, &|_| {}).unwrap();
                prop_assert!(reference.mean.is_finite(), "{} {}", le, size);
                prop_assert!(reference.variance.is_finite(), "{} {}", le, size);
            }
        }
    }
}

/// The flux bound holds for a scene whose every luminaire is inside the radiance bound: many
/// of them together are refused, naming the one that emits the most.
#[test]
fn the_scene_flux_is_bounded_in_all() {
    let dim = MAX_EMISSION / 4.0;
    assert!(lamp(1.0, Vec3::splat(dim)).build().is_ok());
    let e = lamp(4.0, Vec3::splat(dim)).build().unwrap_err().to_string();
    assert!(
        e.starts_with("material 'lamp': emission [2.8147498e14, ")
            && e.contains("may emit at most 1.1258999e15 in all"),
        "{e}"
    );
}
