//! The light tree and the cut kernels against brute force: conservative cluster bounds over
//! random configurations, tree invariants, lightcut error against the exact sum, and the
//! unbiasedness of stochastic lightcuts.

use radiosity::glam::Vec3;
use radiosity::lighttree::bounds::{Cone, cluster_bound};
use radiosity::lighttree::{
    Contribution, CutScratch, CutSettings, Light, LightTree, NodeRef, PhongLobe, Receiver,
};
use radiosity::scene::brdf::{Brdf, Specular};
use radiosity::scene::geometry::Aabb;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

fn unit(rng: &mut SmallRng) -> Vec3 {
    loop {
        let v = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// A unit direction within `angle` of `axis` (uniform over the cap).
fn in_cone(rng: &mut SmallRng, axis: Vec3, angle: f32) -> Vec3 {
    let z = 1.0 - rng.random::<f32>() * (1.0 - angle.cos());
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = rng.random::<f32>() * std::f32::consts::TAU;
    let (t, b) = axis.any_orthonormal_pair();
    (t * r * phi.cos() + b * r * phi.sin() + axis * z).normalize()
}

const EXPONENTS: [f32; 6] = [0.0, 1.0, 5.0, 30.0, 100.0, 198.0];

fn random_lobe(rng: &mut SmallRng) -> Option<PhongLobe> {
    rng.random_bool(0.5).then(|| PhongLobe {
        reflectance: Vec3::new(rng.random(), rng.random(), rng.random()) * 0.6,
        exponent: EXPONENTS[rng.random_range(0..EXPONENTS.len())],
    })
}

fn random_brdf(rng: &mut SmallRng) -> Brdf {
    let diffuse = Vec3::new(rng.random(), rng.random(), rng.random()) * 0.4;
    if rng.random_bool(0.5) {
        Brdf::lambertian(diffuse)
    } else {
        Brdf {
            diffuse,
            specular: Specular::Glossy {
                reflectance: Vec3::new(rng.random(), rng.random(), rng.random()) * 0.5,
                exponent: EXPONENTS[rng.random_range(0..EXPONENTS.len())],
            },
        }
    }
}

fn random_light(rng: &mut SmallRng, position: Vec3, normal: Vec3) -> Light {
    let lobe = random_lobe(rng);
    Light {
        position,
        normal,
        power: Vec3::new(rng.random(), rng.random(), rng.random()),
        incident: if lobe.is_some() {
            Vec3::new(rng.random(), rng.random(), rng.random())
        } else {
            Vec3::ZERO
        },
        incoming: in_cone(rng, normal, 1.5),
        lobe,
    }
}

fn random_receiver(rng: &mut SmallRng, position: Vec3, normal: Vec3) -> Receiver {
    Receiver {
        position,
        normal,
        wo: in_cone(rng, normal, 1.55),
        brdf: random_brdf(rng),
    }
}

/// Lights on the five walls of the unit box (a Cornell-like layout) plus a few in the air.
fn box_lights(rng: &mut SmallRng, n: usize, glossy: bool) -> Vec<Light> {
    (0..n)
        .map(|_| {
            let (a, b) = (rng.random::<f32>(), rng.random::<f32>());
            let (p, nrm) = match rng.random_range(0..6) {
                0 => (Vec3::new(a, 0.0, b), Vec3::Y),
                1 => (Vec3::new(a, 1.0, b), -Vec3::Y),
                2 => (Vec3::new(0.0, a, b), Vec3::X),
                3 => (Vec3::new(1.0, a, b), -Vec3::X),
                4 => (Vec3::new(a, b, 1.0), -Vec3::Z),
                _ => (Vec3::new(a, b, rng.random()), unit(rng)),
            };
            let mut l = random_light(rng, p, nrm);
            if !glossy {
                l.lobe = None;
                l.incident = Vec3::ZERO;
            }
            l
        })
        .collect()
}

/// A receiver on a random wall of the unit box (or anywhere inside).
fn box_receiver(rng: &mut SmallRng) -> Receiver {
    let (a, b) = (rng.random::<f32>(), rng.random::<f32>());
    let (p, n) = match rng.random_range(0..6) {
        0 => (Vec3::new(a, 0.0, b), Vec3::Y),
        1 => (Vec3::new(a, 1.0, b), -Vec3::Y),
        2 => (Vec3::new(0.0, a, b), Vec3::X),
        3 => (Vec3::new(1.0, a, b), -Vec3::X),
        4 => (Vec3::new(a, b, 1.0), -Vec3::Z),
        _ => (Vec3::new(a, b, rng.random()), unit(rng)),
    };
    random_receiver(rng, p, n)
}

/// Visibility past a sphere of radius 0.2 in the middle of the box (spatially coherent, as
/// real occluders are; lightcuts' representatives rely on that coherence).
fn visible(light: Vec3, rx: &Receiver) -> bool {
    let (c, r) = (Vec3::splat(0.5), 0.2f32);
    let (o, d) = (rx.position, light - rx.position);
    let t = ((c - o).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (o + d * t).distance(c) > r
}

fn shaded(lights: &[Light], rx: &Receiver, clamp: f32) -> impl Fn(u32) -> Contribution {
    let rx = *rx;
    move |i| {
        if visible(lights[i as usize].position, &rx) {
            lights[i as usize].contribution(&rx, clamp)
        } else {
            Contribution::ZERO
        }
    }
}

fn brute(lights: &[Light], rx: &Receiver, clamp: f32) -> [f64; 3] {
    let f = shaded(lights, rx, clamp);
    let mut s = [0.0f64; 3];
    for i in 0..lights.len() as u32 {
        let c = f(i).value;
        s[0] += f64::from(c.x);
        s[1] += f64::from(c.y);
        s[2] += f64::from(c.z);
    }
    s
}

fn mean(v: [f64; 3]) -> f64 {
    (v[0] + v[1] + v[2]) / 3.0
}

/// The lights below a node.
fn lights_below(tree: &LightTree, r: NodeRef, out: &mut Vec<u32>) {
    match tree.children(r) {
        Some((a, b)) => {
            lights_below(tree, a, out);
            lights_below(tree, b, out);
        }
        None => {
            let NodeRef::Leaf(i) = r else { unreachable!() };
            out.push(tree.leaf_light(i));
        }
    }
}

fn internal_nodes(tree: &LightTree) -> Vec<NodeRef> {
    let mut out = Vec::new();
    let mut stack: Vec<NodeRef> = tree.root().into_iter().collect();
    while let Some(r) = stack.pop() {
        if let Some((a, b)) = tree.children(r) {
            out.push(r);
            stack.push(a);
            stack.push(b);
        }
    }
    out
}

#[test]
fn no_light_exceeds_its_random_cluster_bound() {
    // Random boxes and cones (from points to boxes the size of the scene, cones from a
    // direction to the sphere), lights inside them, receivers near, inside and far, with
    // Lambertian and glossy BRDFs on both ends, with and without the clamp.
    let mut rng = SmallRng::seed_from_u64(11);
    let (mut checks, mut violations, mut nonzero) = (0u64, 0u64, 0u64);
    for _ in 0..4000 {
        let centre = Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - 1.0;
        let half = Vec3::new(rng.random(), rng.random(), rng.random())
            * [0.0f32, 1e-3, 0.05, 0.5][rng.random_range(0..4)];
        let bx = Aabb {
            min: centre - half,
            max: centre + half,
        };
        let axis = unit(&mut rng);
        let angle = [0.0f32, 1e-4, 0.1, 0.8, 1.6, 2.5, 3.2][rng.random_range(0..7)];
        let cone = Cone { axis, angle };
        let lights: Vec<Light> = (0..20)
            .map(|_| {
                let p = bx.min
                    + (bx.max - bx.min) * Vec3::new(rng.random(), rng.random(), rng.random());
                let n = in_cone(&mut rng, axis, angle.min(std::f32::consts::PI));
                random_light(&mut rng, p.clamp(bx.min, bx.max), n)
            })
            .collect();
        let intensity: Vec3 = lights.iter().map(Light::intensity_bound).sum();
        for _ in 0..10 {
            let dist = [0.0f32, 0.01, 0.3, 3.0][rng.random_range(0..4)];
            let p = centre + unit(&mut rng) * (half.length() * rng.random::<f32>() + dist);
            let nrm = unit(&mut rng);
            let rx = random_receiver(&mut rng, p, nrm);
            let clamp = [f32::INFINITY, 10.0, 0.5][rng.random_range(0..3)];
            let bound = cluster_bound(&rx, &bx, &cone, intensity, clamp);
            let mut sum = Vec3::ZERO;
            for l in &lights {
                let c = l.contribution(&rx, clamp).value;
                sum += c;
                // A single light is bounded by its own share of the intensity.
                let own = cluster_bound(&rx, &bx, &cone, l.intensity_bound(), clamp);
                checks += 1;
                if c.cmpgt(own).any() {
                    violations += 1;
                    eprintln!(
                        "violation: light {c} > bound {own} (box {bx:?}, cone {cone:?}, rx {rx:?})"
                    );
                }
                if c != Vec3::ZERO {
                    nonzero += 1;
                }
            }
            checks += 1;
            if sum.cmpgt(bound).any() {
                violations += 1;
                eprintln!("violation: cluster {sum} > bound {bound}");
            }
        }
    }
    eprintln!("{checks} bound checks ({nonzero} non-zero contributions), {violations} violations");
    assert_eq!(violations, 0);
    assert!(
        nonzero > checks / 10,
        "too few lit configurations: {nonzero}"
    );
}

#[test]
fn no_light_exceeds_its_tree_cluster_bound() {
    let mut rng = SmallRng::seed_from_u64(5);
    let (mut checks, mut violations) = (0u64, 0u64);
    for round in 0..3 {
        let lights = box_lights(&mut rng, 1500, round != 0);
        let tree = LightTree::build(&lights, round).unwrap();
        let nodes = internal_nodes(&tree);
        for _ in 0..40 {
            let rx = box_receiver(&mut rng);
            let clamp = [f32::INFINITY, 10.0][rng.random_range(0..2)];
            for &r in &nodes {
                let bound = tree.node_bound(r, &rx, clamp);
                let mut below = Vec::new();
                lights_below(&tree, r, &mut below);
                let mut sum = Vec3::ZERO;
                for &i in &below {
                    sum += lights[i as usize].contribution(&rx, clamp).value;
                }
                checks += 1;
                if sum.cmpgt(bound).any() {
                    violations += 1;
                    eprintln!("node {r:?}: {sum} > {bound}");
                }
            }
        }
    }
    eprintln!("{checks} tree-cluster bound checks, {violations} violations");
    assert_eq!(violations, 0);
}

#[test]
fn tree_invariants_hold() {
    let mut rng = SmallRng::seed_from_u64(2);
    for (n, glossy) in [
        (1usize, false),
        (2, false),
        (3, true),
        (1000, true),
        (20_000, false),
    ] {
        let mut lights = box_lights(&mut rng, n, glossy);
        if n == 1000 {
            // Duplicated positions (equal Morton codes) must split too.
            for l in &mut lights[..300] {
                l.position = Vec3::splat(0.5);
            }
        }
        let tree = LightTree::build(&lights, 9).unwrap();
        assert_eq!(tree.len(), n);
        let root = tree.root().unwrap();
        // Every light in exactly one leaf.
        let mut all = Vec::new();
        lights_below(&tree, root, &mut all);
        all.sort_unstable();
        assert_eq!(all, (0..n as u32).collect::<Vec<_>>(), "n = {n}");
        for r in internal_nodes(&tree) {
            let c = tree.cluster(r);
            let mut below = Vec::new();
            lights_below(&tree, r, &mut below);
            // Intensity = sum of the lights' (f64 reference), boxes and cones contain them,
            // the representative is one of them.
            let mut sum = [0.0f64; 3];
            for &i in &below {
                let l = &lights[i as usize];
                let b = l.intensity_bound();
                sum[0] += f64::from(b.x);
                sum[1] += f64::from(b.y);
                sum[2] += f64::from(b.z);
                assert!(
                    c.bounds.contains(l.position),
                    "box of {r:?} misses light {i}"
                );
                assert!(
                    c.cone.contains(l.normal, 0.0),
                    "cone {:?} misses normal {}",
                    c.cone,
                    l.normal
                );
            }
            for (k, s) in sum.iter().enumerate() {
                let got = f64::from(c.intensity[k]);
                assert!(
                    (got - s).abs() <= 1e-5 * s.max(1e-30),
                    "{r:?}: intensity {got} vs {s}"
                );
            }
            assert!(below.contains(&c.representative));
            let (a, b) = tree.children(r).unwrap();
            for ch in [a, b] {
                let cb = tree.cluster(ch).bounds;
                assert!(c.bounds.contains(cb.min) && c.bounds.contains(cb.max));
            }
        }
    }
}

#[test]
fn representatives_are_drawn_in_proportion_to_intensity() {
    // Four lights of intensities 1:2:3:4; over many seeds the root's representative is light
    // i with probability i/10 (a χ²-like check within 4.5 standard errors each).
    let lights: Vec<Light> = (0..4)
        .map(|i| Light {
            position: Vec3::new(i as f32, 0.0, 0.0),
            normal: Vec3::Y,
            power: Vec3::splat((i + 1) as f32),
            incident: Vec3::ZERO,
            incoming: Vec3::ZERO,
            lobe: None,
        })
        .collect();
    let seeds = 20_000u64;
    let mut count = [0u64; 4];
    for seed in 0..seeds {
        let tree = LightTree::build(&lights, seed).unwrap();
        count[tree.cluster(tree.root().unwrap()).representative as usize] += 1;
    }
    for (i, &c) in count.iter().enumerate() {
        let p = (i + 1) as f64 / 10.0;
        let se = (p * (1.0 - p) / seeds as f64).sqrt();
        let f = c as f64 / seeds as f64;
        assert!((f - p).abs() < 4.5 * se, "light {i}: {f} vs {p} ± {se}");
    }
    // Deterministic given the seed.
    let a = LightTree::build(&lights, 3).unwrap();
    let b = LightTree::build(&lights, 3).unwrap();
    assert_eq!(
        a.cluster(a.root().unwrap()).representative,
        b.cluster(b.root().unwrap()).representative
    );
}

#[test]
fn bad_lights_are_refused_and_empty_trees_are_dark() {
    let mut rng = SmallRng::seed_from_u64(1);
    let mut lights = box_lights(&mut rng, 10, false);
    lights[3].power.y = f32::NAN;
    assert!(LightTree::build(&lights, 0).is_err());
    lights[3].power.y = -1.0;
    assert!(LightTree::build(&lights, 0).is_err());
    lights[3].power.y = 1.0;
    lights[3].normal = Vec3::new(0.0, 2.0, 0.0);
    assert!(LightTree::build(&lights, 0).is_err());
    let empty = LightTree::build(&[], 0).unwrap();
    assert!(empty.is_empty() && empty.root().is_none());
    let rx = box_receiver(&mut rng);
    let r = empty.lightcut(
        &rx,
        1.0,
        &CutSettings::default(),
        &mut CutScratch::new(),
        |_| panic!("no light to evaluate"),
    );
    assert_eq!(r.estimate, Contribution::ZERO);
}

#[test]
fn lightcut_with_a_vanishing_threshold_is_the_brute_force_sum() {
    let mut rng = SmallRng::seed_from_u64(8);
    let lights = box_lights(&mut rng, 3000, true);
    let tree = LightTree::build(&lights, 4).unwrap();
    let s = CutSettings::new(1e-9, lights.len()).unwrap();
    let mut scratch = CutScratch::new();
    for _ in 0..20 {
        let rx = box_receiver(&mut rng);
        let exact = brute(&lights, &rx, 10.0);
        let r = tree.lightcut(&rx, 10.0, &s, &mut scratch, shaded(&lights, &rx, 10.0));
        let got = r.estimate.value;
        for k in 0..3 {
            let e = exact[k];
            assert!(
                (f64::from(got[k]) - e).abs() <= 1e-4 * e + 1e-12,
                "channel {k}: {} vs {e}",
                got[k]
            );
        }
        assert!(r.stats.cut_size as usize <= lights.len());
    }
}

/// Runs lightcuts at many receivers of a random layout; returns (fraction of points whose
/// relative error exceeds 2 %, mean shadow rays, mean cut size, points outside the cut's
/// summed bound).
fn lightcut_errors(
    glossy: bool,
    n: usize,
    points: usize,
    clamp: f32,
    error: f32,
) -> (f64, f64, f64, usize) {
    let mut rng = SmallRng::seed_from_u64(21);
    let lights = box_lights(&mut rng, n, glossy);
    let tree = LightTree::build(&lights, 21).unwrap();
    let s = CutSettings::new(error, 100_000).unwrap();
    let mut scratch = CutScratch::new();
    let (mut over, mut rays, mut cut, mut counted, mut outside) = (0, 0u64, 0u64, 0, 0);
    for _ in 0..points {
        let rx = box_receiver(&mut rng);
        let exact = mean(brute(&lights, &rx, clamp));
        if exact <= 0.0 {
            continue;
        }
        let r = tree.lightcut(&rx, clamp, &s, &mut scratch, shaded(&lights, &rx, clamp));
        let v = r.estimate.value;
        let got = f64::from(v.x + v.y + v.z) / 3.0;
        if (got - exact).abs() > f64::from(r.error_bound) * 1.001 + 1e-6 * exact {
            outside += 1;
        }
        counted += 1;
        rays += u64::from(r.stats.shadow_rays);
        cut += u64::from(r.stats.cut_size);
        if (got - exact).abs() > 0.02 * exact {
            over += 1;
        }
    }
    let c = f64::from(counted);
    (
        f64::from(over) / c,
        rays as f64 / c,
        cut as f64 / c,
        outside,
    )
}

#[test]
fn lightcut_error_falls_with_the_threshold_and_stays_within_the_bounds() {
    // A hostile layout (random colours per light, lights in the air with random normals,
    // glossy lobes up to n = 198 at both ends): at ε = 2 % the cluster errors add up past 2 %
    // at many points; at ε = 0.2 % almost none is for Lambertian lights, and far fewer for
    // glossy ones (whose intensity bound is the lobe's peak in every direction).
    for (glossy, clamp) in [(false, 10.0f32), (false, f32::INFINITY), (true, 10.0)] {
        let n = 10_000;
        let mut first = 1.0;
        for error in [0.02f32, 0.002] {
            let (frac, rays, cut, outside) = lightcut_errors(glossy, n, 150, clamp, error);
            eprintln!(
                "random layout, glossy {glossy}, clamp {clamp}, ε = {error}: {:.1} % of points \
                 above 2 %; {rays:.0} shadow rays ({:.2} % of {n}), cut {cut:.0}",
                100.0 * frac,
                100.0 * rays / n as f64
            );
            assert_eq!(outside, 0, "estimates outside their summed bounds");
            if error == 0.02 {
                first = frac;
            } else if glossy {
                assert!(
                    frac <= 0.5 * first,
                    "{frac} of the points above 2 % at ε = {error}"
                );
            } else {
                assert!(
                    frac <= 0.05,
                    "{frac} of the points above 2 % at ε = {error}"
                );
            }
        }
    }
}

#[test]
fn stochastic_lightcuts_are_unbiased() {
    // The mean over independent seeds against the brute-force sum, within 4.5 of its computed
    // standard errors, at several receivers, with glossy lobes, the clamp and occlusion.
    let mut rng = SmallRng::seed_from_u64(17);
    let lights = box_lights(&mut rng, 4000, true);
    let tree = LightTree::build(&lights, 6).unwrap();
    let mut scratch = CutScratch::new();
    let runs = 2000;
    let mut tested = 0;
    for p in 0..8u64 {
        let rx = box_receiver(&mut rng);
        let clamp = if p % 2 == 0 { 10.0 } else { f32::INFINITY };
        let exact = mean(brute(&lights, &rx, clamp));
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        let mut srng = radiosity::lighttree::sample_rng(1000 + p);
        for _ in 0..runs {
            let r = tree.stochastic_cut(
                &rx,
                clamp,
                8,
                &mut scratch,
                &mut srng,
                shaded(&lights, &rx, clamp),
            );
            assert!(r.stats.cut_size <= 8 && r.stats.shadow_rays <= 8);
            let v = r.estimate.value;
            let e = f64::from(v.x + v.y + v.z) / 3.0;
            s1 += e;
            s2 += e * e;
        }
        let m = s1 / f64::from(runs);
        let se = ((s2 / f64::from(runs) - m * m).max(0.0) / f64::from(runs)).sqrt();
        eprintln!("stochastic, point {p}: mean {m:.6e} ± {se:.2e}, exact {exact:.6e}");
        assert!(
            (m - exact).abs() <= 4.5 * se + 1e-6 * exact.abs(),
            "point {p}: {m} ± {se} vs {exact}"
        );
        if se > 0.0 {
            tested += 1;
        }
    }
    assert!(tested >= 4, "too few points with a random estimate");
}

#[test]
fn stochastic_cut_of_every_leaf_is_exact() {
    // With as many samples as lights the cut holds every contributing leaf: no randomness.
    let mut rng = SmallRng::seed_from_u64(4);
    let lights = box_lights(&mut rng, 300, true);
    let tree = LightTree::build(&lights, 2).unwrap();
    let mut scratch = CutScratch::new();
    let mut srng = radiosity::lighttree::sample_rng(9);
    for _ in 0..10 {
        let rx = box_receiver(&mut rng);
        let exact = brute(&lights, &rx, 10.0);
        let r = tree.stochastic_cut(
            &rx,
            10.0,
            300,
            &mut scratch,
            &mut srng,
            shaded(&lights, &rx, 10.0),
        );
        let v = r.estimate.value;
        for (k, e) in exact.iter().enumerate() {
            assert!(
                (f64::from(v[k]) - e).abs() <= 1e-4 * e + 1e-12,
                "{} vs {e}",
                v[k]
            );
        }
    }
}
