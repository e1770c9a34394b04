//! Glass (ideal dielectric) end to end: the Fresnel and Snell kernels against their closed
//! forms, energy conservation in a furnace, the Instant Radiosity render against the path
//! tracer, and the loader's MTL and scene-file glass.

use crate::common::{masked_mean, mean_se, reference_mean_se};
use radiosity::gather::{self, LambertianGather};
use radiosity::glam::Vec3;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::scene::brdf::Specular;
use radiosity::scene::dielectric::{Transport, fresnel, refract, sample};
use radiosity::{
    AntiAliasing, Camera, Error, GatherSettings, Material, RenderConfig, Scene, SceneBuilder,
    WalkSettings,
};
use sampling::SequenceKind;
use std::path::Path;

fn config(paths: u32, size: usize, passes: u32, seed: u64) -> RenderConfig {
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
            compensate: true,
            interleave: 1,
        },
    }
}

/// The Fresnel transmittance from the transmission amplitude coefficients (Hecht, *Optics*,
/// §4.6): `T = (η cosθt / cosθi)·(t⊥² + t∥²)/2`, an independent route to `1 − R`.
fn transmittance(ci: f64, eta: f64) -> f64 {
    let st2 = (1.0 - ci * ci) / (eta * eta);
    if st2 >= 1.0 {
        return 0.0;
    }
    let ct = (1.0 - st2).sqrt();
    let t_perp = 2.0 * ci / (ci + eta * ct);
    let t_par = 2.0 * ci / (eta * ci + ct);
    eta * ct / ci * 0.5 * (t_perp * t_perp + t_par * t_par)
}

#[test]
fn fresnel_matches_the_closed_forms() {
    for eta in [1.2f32, 1.33, 1.5, 2.0, 2.5] {
        // Normal incidence, either way through the interface: ((η − 1)/(η + 1))².
        let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
        assert!((fresnel(1.0, eta) - r0).abs() < 1e-6, "η {eta}");
        assert!((fresnel(1.0, 1.0 / eta) - r0).abs() < 1e-6, "1/η {eta}");
        // Brewster's angle tan θB = η: the parallel part vanishes, R = r⊥²/2.
        let tb = eta.atan();
        let (ci, ct) = (tb.cos(), (tb.sin() / eta).asin().cos());
        let r_perp = (ci - eta * ct) / (ci + eta * ct);
        assert!((fresnel(ci, eta) - 0.5 * r_perp * r_perp).abs() < 1e-5);
        // Total internal reflection beyond the critical angle asin(1/η) leaving the glass,
        // and grazing incidence reflects everything either way.
        let critical = (1.0 / eta).asin();
        for extra in [1e-3f32, 0.1, 0.5] {
            let theta = (critical + extra).min(std::f32::consts::FRAC_PI_2);
            assert_eq!(fresnel(theta.cos(), 1.0 / eta), 1.0, "η {eta}, θ {theta}");
        }
        assert!(fresnel((critical - 1e-3).cos(), 1.0 / eta) < 1.0);
        assert!((fresnel(0.0, eta) - 1.0).abs() < 1e-6);
        for k in 0..88 {
            let theta = (k as f32).to_radians();
            let ci = theta.cos();
            for e in [eta, 1.0 / eta] {
                // R + T = 1 with T from the amplitude coefficients.
                let (r, t) = (
                    f64::from(fresnel(ci, e)),
                    transmittance(f64::from(ci), f64::from(e)),
                );
                assert!((r + t - 1.0).abs() < 2e-5, "η {e}, θ {k}°: R {r} + T {t}");
                // The same reflectance seen from the refracted side (Stokes relations).
                if let Some(w) = refract(Vec3::new(theta.sin(), 0.0, ci), Vec3::Z, e) {
                    let back = fresnel(-w.z, 1.0 / e);
                    assert!((back as f64 - r).abs() < 1e-4, "η {e}, θ {k}°");
                }
            }
        }
    }
}

#[test]
fn refraction_follows_snell_and_is_reciprocal() {
    let n = Vec3::Z;
    for eta in [1.5f32, 1.0 / 1.5, 2.5] {
        for k in 0..18 {
            let theta = (k as f32 * 5.0).to_radians();
            let phi = k as f32 * 0.7;
            let w = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let Some(t) = refract(w, n, eta) else {
                // Only possible leaving the denser medium past the critical angle.
                assert!(eta < 1.0 && theta.sin() >= eta - 1e-6);
                continue;
            };
            assert!((t.length() - 1.0).abs() < 1e-5);
            assert!(t.z < 0.0, "on the far side");
            // Snell: η_i sinθi = η_t sinθt, in the plane of incidence (opposite azimuth).
            let st = (t.x * t.x + t.y * t.y).sqrt();
            assert!((theta.sin() - eta * st).abs() < 1e-5, "η {eta}, θ {theta}");
            if theta > 0.0 {
                assert!(
                    (Vec3::new(t.x, t.y, 0.0).normalize() + Vec3::new(w.x, w.y, 0.0).normalize())
                        .length()
                        < 1e-4
                );
            }
            // Reciprocity: refracting back from the other side gives the incident direction.
            let back = refract(t, -n, 1.0 / eta).unwrap();
            assert!((back - w).length() < 1e-4, "{back} vs {w}");
        }
    }
}

#[test]
fn sampling_the_interface_chooses_by_fresnel_and_scales_only_radiance() {
    let (ior, tint) = (1.5f32, Vec3::new(0.9, 0.8, 0.7));
    let wo = Vec3::new(0.6, 0.0, 0.8);
    let f = fresnel(0.8, ior);
    let n = 100_000;
    let mut reflected = 0;
    for i in 0..n {
        let u = (i as f32 + 0.5) / n as f32;
        let s = sample(ior, tint, Vec3::Z, wo, true, u, Transport::Flux);
        let r = sample(ior, tint, Vec3::Z, wo, true, u, Transport::Radiance);
        assert_eq!(s.dir, r.dir);
        if s.refracted {
            assert_eq!(s.weight, tint); // flux is not concentrated by refraction
            assert!((r.weight - tint / (ior * ior)).length() < 1e-6);
        } else {
            reflected += 1;
            assert_eq!((s.weight, r.weight), (Vec3::ONE, Vec3::ONE));
        }
    }
    assert!((reflected as f32 / n as f32 - f).abs() < 1e-4);
    // Leaving the glass the radiance factor is η² (1/η relative index).
    let s = sample(
        ior,
        Vec3::ONE,
        Vec3::Z,
        Vec3::Z,
        false,
        0.9,
        Transport::Radiance,
    );
    assert!(s.refracted && (s.weight.x - ior * ior).abs() < 1e-5);
    // Past the critical angle leaving: always reflected, whatever u.
    let grazing = Vec3::new(0.8, 0.0, 0.6);
    assert!(
        !sample(
            ior,
            Vec3::ONE,
            Vec3::Z,
            grazing,
            false,
            0.999,
            Transport::Flux
        )
        .refracted
    );
}

/// A closed unit cube reflecting `rho` and emitting `le` inwards everywhere, with a glass
/// sphere of index `ior` (centre (0.6, 0.55, 0.8), radius 0.13) in the view of the camera at
/// the cube's centre.
fn glass_furnace(rho: f32, le: f32, ior: f32) -> Scene {
    let mut b = crate::common::furnace_builder(rho, le);
    let g = b.material(Material::glass("glass", ior));
    b.sphere("ball", Vec3::new(0.6, 0.55, 0.8), 0.13, 12, 24, g);
    b.build().unwrap()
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

#[test]
fn glass_furnace_conserves_energy() {
    let (rho, le) = (0.5f32, 1.0f32);
    let expect = f64::from(le / (1.0 - rho));
    let scene = glass_furnace(rho, le, 1.5);
    assert!(scene.has_glass() && scene.has_specular());
    let size = 16;
    let ball = region(&scene, size, "ball");
    let all = vec![true; size * size];
    assert!(ball.iter().filter(|&&b| b).count() > 20);

    // The walk: glass neither absorbs nor (for flux) amplifies, so the VPLs of depth j carry
    // exactly Φ·ρ^j, as in the plain furnace (every path ends on a wall).
    let cfg = RenderConfig {
        walk: WalkSettings {
            paths: 2000,
            max_bounces: Some(4),
            absorption: Some(0.5),
        },
        ..config(2000, size, 1, 1)
    };
    let set = radiosity::walk(&scene, &cfg).unwrap();
    let by = set.power_by_depth();
    let phi = scene.lights().power();
    for (j, p) in by.iter().enumerate() {
        let want = phi * rho.powi(j as i32);
        assert!(
            ((*p - want) / want).abs().max_element() < 1e-3,
            "depth {j}: {p} vs {want}"
        );
    }
    assert!(
        set.vpls
            .iter()
            .all(|v| !scene.material(v.material).brdf().is_glass())
    );

    // The path tracer: radiance Le/(1−ρ) everywhere, through the sphere too (the 1/η² on
    // entering and η² on leaving cancel).
    let r = path_trace(
        &scene,
        &ReferenceSettings {
            width: size,
            height: size,
            spp: 512,
            seed: 4,
            max_bounces: None,
            mirror_nee: true,
        },
        &|_| {},
    )
    .unwrap();
    for (label, mask) in [("image", &all), ("sphere", &ball)] {
        let (m, se) = reference_mean_se(&r, mask);
        eprintln!("glass furnace PT {label}: {m:.4} ± {se:.4} (expect {expect})");
        assert!(se / expect < 0.01, "too weak: se {se}");
        assert!((m - expect).abs() < 4.0 * se, "PT {label}: {m} ± {se}");
    }

    // Instant Radiosity: the same within its seed-to-seed error. The light through the glass
    // is the caustic photons' alone (glass blocks shadow rays), so counting it twice or not
    // at all would show here (measured: image −0.2 % ± 0.4 %, sphere −0.5 % ± 0.6 %).
    let mut vals = [Vec::new(), Vec::new()];
    for seed in 0..8 {
        let cfg = config(1024, size, 4, 40 + seed);
        let (_, acc) = radiosity::pipeline::walk_and_gather(&scene, &cfg).unwrap();
        let im = acc.image();
        vals[0].push(masked_mean(&im, &all));
        vals[1].push(masked_mean(&im, &ball));
    }
    for (label, v) in [("image", &vals[0]), ("sphere", &vals[1])] {
        let (m, se) = mean_se(v);
        eprintln!("glass furnace IR {label}: {m:.4} ± {se:.4} (expect {expect})");
        assert!(se / expect < 0.02, "too weak: se {se}");
        assert!(
            (m - expect).abs() < 4.0 * se,
            "IR {label}: {m} ± {se} vs {expect}"
        );
    }
}

/// Light paths and passes of each of the glass box's IR renders: many passes and few VPLs,
/// since the noise over the sphere is the one-sample-per-pass camera chains, not the VPLs.
const PATHS: u32 = 384;
const PASSES: u32 = 128;

/// Largest relative standard error at which the comparisons still mean something: over the
/// image (measured 1.1 %) and over the sphere (measured 4.4 %: every pixel there is seen
/// through the glass).
const MAX_RELATIVE_SE: [f64; 2] = [0.025, 0.055];

#[test]
fn glass_box_agrees_with_path_tracer() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
    let size = 20;
    let k = 16;
    let mut irs = Vec::new();
    for seed in 0..k {
        let cfg = config(PATHS, size, PASSES, 100 + seed);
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
    let ball = region(&scene, size, "glass_sphere");
    let ball: Vec<bool> = ball.iter().zip(&lum).map(|(a, b)| *a && *b).collect();
    assert!(ball.iter().filter(|&&b| b).count() >= 8);
    for ((label, mask), max_se) in [("image", &lum), ("glass sphere", &ball)]
        .into_iter()
        .zip(MAX_RELATIVE_SE)
    {
        let vals: Vec<f64> = irs.iter().map(|im| masked_mean(im, mask)).collect();
        let (ir, se_ir) = mean_se(&vals);
        let (pt, se_pt) = reference_mean_se(&r, mask);
        let se = (se_ir * se_ir + se_pt * se_pt).sqrt();
        let rel = (ir - pt) / pt;
        eprintln!(
            "cornell-glass {label}: IR {ir:.4} ± {se_ir:.4} PT {pt:.4} ± {se_pt:.4} (rel {rel:+.4}, se {:.4}, {:+.2}σ)",
            se / pt,
            (ir - pt) / se
        );
        assert!(
            se / pt < max_se,
            "{label}: test too weak, relative se {}",
            se / pt
        );
        assert!(
            (ir - pt).abs() < 3.0 * se,
            "{label}: IR {ir} vs PT {pt} ± {se}"
        );
    }
}

#[test]
fn glass_scenes_take_the_general_gather_and_the_lambertian_one_refuses_them() {
    let scene = radiosity::scene::cornell::cornell_variant("cornell-glass").unwrap();
    assert_eq!(gather::cpu_for(&scene).name(), "cpu-general");
    let s = config(16, 8, 1, 0).gather;
    let e = gather::fit(&LambertianGather, &scene, &s).unwrap_err();
    assert!(e.to_string().contains("glass"), "{e}");
    let e = radiosity::pipeline::walk_and_gather(
        &scene,
        &RenderConfig {
            gather: GatherSettings { interleave: 1, ..s },
            ..config(16, 8, 1, 0)
        },
    );
    assert!(e.is_ok());
    // Glass cannot emit, and its index must be finite and positive.
    for bad in [
        Material::glass("g", 0.0),
        Material::glass("g", -1.5),
        Material::glass("g", f32::NAN),
        Material::tinted_glass("g", 1.5, Vec3::splat(1.5)),
        Material {
            emission: Vec3::ONE,
            ..Material::glass("g", 1.5)
        },
    ] {
        let mut b = SceneBuilder::new();
        b.material(bad);
        let lamp = b.material(Material::emissive("lamp", Vec3::ZERO, Vec3::ONE));
        b.quad(
            "lamp",
            [
                Vec3::new(0., 1., 0.),
                Vec3::new(1., 1., 0.),
                Vec3::new(1., 1., 1.),
                Vec3::new(0., 1., 1.),
            ],
            lamp,
        );
        b.camera(Camera::new(Vec3::new(0.5, 0.5, -2.), Vec3::Z, Vec3::Y, 40.).unwrap());
        assert!(matches!(b.build(), Err(Error::InvalidMaterial { .. })));
    }
}

/// The loader's files, from memory: `m.obj` (one glass and one opaque quad and a lamp),
/// `m.mtl` as given, `s.toml` a scene file on `m.obj` with `extra` appended.
fn load(mtl: &str, extra: &str) -> radiosity::Result<Scene> {
    let obj = "mtllib m.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nusemtl glass\nf 1 4 3 2\n\
               o b\nv 0 0 0\nv 0 1 0\nv 0 1 1\nv 0 0 1\nusemtl wall\nf 5 6 7 8\n\
               o lamp\nv 0.4 1 0.4\nv 0.6 1 0.4\nv 0.6 1 0.6\nv 0.4 1 0.6\nusemtl lamp\nf 9 10 11 12\n";
    let toml = format!(
        "mesh = \"m.obj\"\n[camera]\nposition = [0.5,0.5,-2]\nlook_at = [0.5,0.3,0.5]\nfov_deg = 40\n{extra}"
    );
    let mtl = format!("{mtl}newmtl lamp\nKd 0 0 0\nKe 5 5 5\n");
    let files = move |p: &Path| -> std::io::Result<String> {
        match p.file_name().and_then(|n| n.to_str()) {
            Some("m.obj") => Ok(obj.into()),
            Some("m.mtl") => Ok(mtl.clone()),
            Some("s.toml") => Ok(toml.clone()),
            _ => Err(std::io::ErrorKind::NotFound.into()),
        }
    };
    radiosity::scene::loader::load_scene_with(Path::new("s.toml"), &files).map(|(s, _)| s)
}

fn material(s: &Scene, name: &str) -> Material {
    s.materials()
        .iter()
        .find(|m| m.name == name)
        .unwrap()
        .clone()
}

#[test]
fn loader_reads_mtl_glass_and_the_scene_file_glass_override() {
    let s = load(
        "newmtl glass\nKd 0 0 0\nillum 7\nNi 2.5\nTf 0.9 0.8 0.7\n\
         newmtl wall\nKd 0.5 0.5 0.5\nillum 4\nNi 1\nd 1\n",
        "",
    )
    .unwrap();
    let g = material(&s, "glass");
    assert_eq!(
        g.specular,
        Specular::Dielectric {
            ior: 2.5,
            tint: Vec3::new(0.9, 0.8, 0.7)
        }
    );
    assert_eq!(g.reflectance, Vec3::ZERO);
    assert_eq!(material(&s, "wall").specular, Specular::None);
    assert_eq!(material(&s, "wall").reflectance, Vec3::splat(0.5));
    assert!(s.has_glass());
    let notes = s.notes().join("\n");
    assert!(
        notes.contains("1 glass material(s) (glass) rendered as glass"),
        "{notes}"
    );
    assert!(!notes.contains("opaque with their Kd"), "{notes}");

    // A dissolve alone marks glass of index 1.5, clear without Tf.
    let s = load(
        "newmtl glass\nKd 0.3 0.3 0.3\nillum 2\nd 0.4\nnewmtl wall\nKd 0.5 0.5 0.5\n",
        "",
    )
    .unwrap();
    assert_eq!(
        material(&s, "glass").specular,
        Specular::Dielectric {
            ior: 1.5,
            tint: Vec3::ONE
        }
    );

    // The scene file makes a material glass, or keeps an MTL glass's tint with a new index.
    let s = load(
        "newmtl glass\nKd 0 0 0\nillum 7\nNi 2.5\nTf 0.5 0.5 0.5\nnewmtl wall\nKd 0.5 0.5 0.5\n",
        "[materials.wall]\nglass = 1.33\n[materials.glass]\nglass = 1.7\n",
    )
    .unwrap();
    let w = material(&s, "wall");
    assert_eq!(
        w.specular,
        Specular::Dielectric {
            ior: 1.33,
            tint: Vec3::ONE
        }
    );
    assert_eq!(w.reflectance, Vec3::ZERO);
    assert_eq!(
        material(&s, "glass").specular,
        Specular::Dielectric {
            ior: 1.7,
            tint: Vec3::splat(0.5)
        }
    );

    // Bad indices and conflicting overrides are typed errors naming the problem.
    for (mtl, extra, what) in [
        ("newmtl glass\nillum 7\nNi -1\n", "", "index of refraction"),
        ("newmtl glass\nillum 7\nNi 0\n", "", "index of refraction"),
        ("newmtl glass\nillum 7\nNi nan\n", "", "index of refraction"),
        (
            "newmtl glass\n",
            "[materials.glass]\nglass = -2.0\n",
            "index of refraction",
        ),
        (
            "newmtl glass\n",
            "[materials.glass]\nglass = 1.5\nmirror = [0.5, 0.5, 0.5]\n",
            "alone",
        ),
    ] {
        let mtl = format!("{mtl}newmtl wall\nKd 0.5 0.5 0.5\n");
        match load(&mtl, extra) {
            Err(e @ Error::InvalidMaterial { .. }) => {
                assert!(e.to_string().contains(what), "{e}");
            }
            other => panic!("{mtl} {extra}: {other:?}"),
        }
    }
}
