//! Reverse VPLs: VPLs at the second vertices of camera paths, lit by connecting them to the
//! light paths (Segovia, Iehl, Mitanchey and Péroche, "Bidirectional Instant Radiosity",
//! EGSR 2006, §4).
//!
//! A walk from the light leaves few VPLs on surfaces the camera sees only indirectly (room A
//! of the two rooms, lit through a door). Here camera rays through a jittered grid of image
//! points find `M` camera-visible points `x_l`; from each, `s` cosine-distributed rays find the
//! camera paths' second vertices `y` — points the camera sees indirectly — and each `y`
//! becomes a *reverse VPL*. Its reflected radiance is estimated by shadow rays to `C` vertices
//! `z` of the light paths (the VPL set, chosen uniformly):
//! `L̂(y) = ρ_y/π · |V|/C · Σ_z Φ_z·cosθ_z·cosθ_y·V(z, y)/(π·r²)`, an unbiased estimate of
//! the light reflected at `y` (all orders, since the light paths' VPLs of every depth are
//! connected to).
//!
//! The `y` are samples of the multi-sample mixture of the `M` camera points' cosine densities,
//! expressed per unit area: `S(y) = s·Σ_l cosθ_l·cosθ_y·V(x_l, y)/(π·r²)` (Veach's balance
//! heuristic over the camera points, which makes the estimate unbiased on every point some
//! `x_l` sees, without the marginal density of `y`). The reverse VPLs and the walk's reflected
//! VPLs (depth ≥ 1) then share the reflected light by the weights `w(y) = S(y)/(S(y) + d)` and
//! `1 − w(y)`, where `d` is the walk's mean density of reflected VPLs (their expected count
//! over the scene's area; a selection's candidate count divided by its `K`): the reverse VPLs take the light where many camera paths end, the walk's VPLs
//! where few or none do (`w = 0` where no camera point sees `y`). Both weights are functions of
//! the position and the camera points only, and sum to one, so the image keeps the standard
//! walk's expectation; a reverse VPL's power is `ρ_y·Ê(y)·w/S = ρ_y·Ê(y)/(S + d)`, bounded
//! where `S` is small. The walk's luminaire VPLs (depth 0, the direct light) are kept as they
//! are.
//!
//! Reverse VPLs are recorded at depth 1 with path indices spread over the depth's paths in a
//! random order, so the passes share them evenly. Only Lambertian scenes: a glossy vertex's
//! reflected light would need its incoming direction, which a camera path does not provide.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::scene::geometry::{Frame, Ray, mean3, offset_origin};
use crate::vpl::{Vpl, VplSet};
use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng, rngs::SmallRng};
use rayon::prelude::*;
use std::f32::consts::PI;

/// The settings of [`reverse`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReverseSettings {
    /// Camera paths, hence reverse VPLs at most (shared evenly by the camera points).
    pub count: u32,
    /// Light-path vertices each reverse VPL is connected to (`C`).
    pub connections: u32,
    /// Side of the jittered grid of image points the camera paths start from.
    pub grid: u32,
    /// Candidates per VPL of the selection that made the light VPLs (1 for the walk's own):
    /// their depth counts are the candidate walk's, `K` times the VPLs kept.
    pub candidates: u32,
    /// Seed of the grid's jitter, the directions and the connections.
    pub seed: u64,
}

impl Default for ReverseSettings {
    fn default() -> Self {
        Self {
            count: 1024,
            connections: 64,
            grid: 16,
            candidates: 1,
            seed: 0,
        }
    }
}

impl ReverseSettings {
    /// Checks the settings: a count in `1..=4194304`, connections in `1..=4096`, a grid side
    /// in `1..=256`, candidates in `1..=64`.
    ///
    /// ```
    /// use radiosity::vpl::reverse::ReverseSettings;
    /// assert!(ReverseSettings::default().check().is_ok());
    /// let none = ReverseSettings { count: 0, ..Default::default() };
    /// assert!(none.check().unwrap_err().to_string().contains("reverse-vpls"));
    /// ```
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, reason: String| Err(Error::InvalidSetting { name, reason });
        if !(1..=1 << 22).contains(&self.count) {
            return bad(
                "reverse-vpls",
                format!("{} must lie in 1..=4194304", self.count),
            );
        }
        if !(1..=4096).contains(&self.connections) {
            return bad(
                "reverse-connections",
                format!("{} must lie in 1..=4096", self.connections),
            );
        }
        if !(1..=256).contains(&self.grid) {
            return bad("camera-grid", format!("{} must lie in 1..=256", self.grid));
        }
        if !(1..=64).contains(&self.candidates) {
            return bad(
                "candidates",
                format!("{} must lie in 1..=64", self.candidates),
            );
        }
        Ok(())
    }
}

/// What [`reverse`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReverseReport {
    /// Camera-visible grid points the camera paths start from (`M`).
    pub camera_points: usize,
    /// Camera paths per camera point (`s`).
    pub paths_per_point: usize,
    /// Reverse VPLs added (second vertices that were found and reflect light).
    pub reverse_vpls: usize,
    /// Connections per reverse VPL.
    pub connections: usize,
    /// The walk's reflected-VPL density `d` the weights use (per unit area).
    pub walk_density: f64,
    /// The reverse VPLs' share of the returned set's power (channel mean).
    pub reverse_power_share: f64,
    /// The reflected (depth ≥ 1) share of the returned set's power carried by reverse VPLs.
    pub reflected_power_share: f64,
}

/// The `M` camera points' positions and normals (facing the camera), each the start of `s`
/// camera paths.
struct Starts {
    points: Vec<(Vec3, Vec3)>,
    s: f32,
}

impl Starts {
    /// `S(y)`: the camera paths' second-vertex density at `y` (normal `n`, the lit side),
    /// per unit area; `own` is a point whose term is known to be visible (the one `y` was
    /// sampled from), whose shadow ray is skipped.
    fn density(&self, scene: &Scene, y: Vec3, n: Vec3, own: Option<usize>) -> f64 {
        let eps = scene.ray_epsilon();
        let mut sum = 0.0f64;
        for (l, &(x, nx)) in self.points.iter().enumerate() {
            let d = y - x;
            let (cx, cy) = (nx.dot(d), -n.dot(d));
            if cx <= 0.0 || cy <= 0.0 {
                continue;
            }
            let r2 = d.length_squared();
            let p = cx * cy / (PI * r2 * r2);
            if !p.is_finite() {
                continue;
            }
            if own != Some(l) && scene.segment_occluded(offset_origin(x, nx, nx, eps), y + n * eps)
            {
                continue;
            }
            sum += f64::from(p);
        }
        sum * f64::from(self.s)
    }
}

/// Adds reverse VPLs to `lights` (the walk's or the selection's VPLs) for the camera of
/// `scene` and an image of aspect `aspect`, and reweights `lights`' reflected VPLs so that the
/// two share the reflected light (see the module documentation); returns the combined set.
///
/// ```
/// use radiosity::vpl::reverse::{ReverseSettings, reverse};
/// use radiosity::{RenderConfig, walk, scene::builtin};
/// let (scene, _) = builtin::scene("two-rooms")?.expect("built in");
/// let mut cfg = RenderConfig::default();
/// cfg.walk.paths = 256;
/// let lights = walk(&scene, &cfg)?;
/// let s = ReverseSettings { count: 256, grid: 8, ..Default::default() };
/// let (set, report) = reverse(&scene, &lights, 1.0, &s)?;
/// assert_eq!(set.vpls.len(), lights.vpls.len() + report.reverse_vpls);
/// assert!(report.reverse_vpls > 0 && report.reverse_power_share > 0.0);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn reverse(
    scene: &Scene,
    lights: &VplSet,
    aspect: f32,
    s: &ReverseSettings,
) -> Result<(VplSet, ReverseReport)> {
    s.check()?;
    if !(aspect.is_finite() && aspect > 0.0) {
        return Err(Error::InvalidSetting {
            name: "aspect",
            reason: format!("{aspect} must be a positive number"),
        });
    }
    if !scene.is_lambertian() {
        return Err(Error::InvalidSetting {
            name: "reverse-vpls",
            reason: "reverse VPLs need a Lambertian scene (no glossy, mirror or glass material)"
                .into(),
        });
    }
    let reflected_paths: u64 = lights.depth_counts.iter().skip(1).sum();
    if reflected_paths == 0 {
        return Err(Error::InvalidSetting {
            name: "reverse-vpls",
            reason: "reverse VPLs carry reflected light: the walk needs at least one bounce".into(),
        });
    }
    let starts = camera_starts(scene, aspect, s)?;
    // The walk's reflected VPLs per unit area (a selection keeps 1/K of its candidates).
    let d = reflected_paths as f64
        / f64::from(s.candidates)
        / scene.total_area().max(f64::MIN_POSITIVE);
    let m = starts.points.len();
    let seconds = second_vertices(scene, &starts, s.seed);
    let n = lights.vpls.len();
    let c = s.connections as usize;
    let scale = n as f32 / c as f32;
    let found: Vec<Option<Vpl>> = seconds
        .par_iter()
        .enumerate()
        .map(|(k, &(y, ny, mat, from))| {
            let rho = scene.material(mat).reflectance;
            if rho == Vec3::ZERO || n == 0 {
                return None;
            }
            let density = starts.density(scene, y, ny, Some(from));
            let mut rng =
                SmallRng::seed_from_u64(s.seed ^ 0x0c01_1ec7 ^ (k as u64).rotate_left(32));
            let mut e = Vec3::ZERO;
            for _ in 0..c {
                e += irradiance_from(scene, &lights.vpls[rng.random_range(0..n)], y, ny);
            }
            let power = rho * e * scale / (density + d) as f32;
            (power.is_finite() && power != Vec3::ZERO).then(|| Vpl {
                position: y,
                normal: ny,
                incoming: (starts.points[from].0 - y).normalize_or_zero(),
                power,
                incident: Vec3::ZERO,
                material: mat,
                path: 0,
                depth: 1,
            })
        })
        .collect();
    let mut added: Vec<Vpl> = found.into_iter().flatten().collect();
    // Spread the reverse VPLs over depth 1's paths in a random order, so every pass gets its
    // share of them, wherever they are.
    let n1 = lights.depth_counts[1];
    let mut order: Vec<usize> = (0..added.len()).collect();
    let mut rng = SmallRng::seed_from_u64(s.seed ^ 0x0bde_5eed);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let r = added.len().max(1) as u64;
    for (v, &o) in added.iter_mut().zip(&order) {
        v.path = ((o as u64 * n1) / r) as u32;
    }
    let mut vpls: Vec<Vpl> = lights
        .vpls
        .par_iter()
        .map(|v| {
            let mut v = *v;
            if v.depth > 0 {
                let sy = starts.density(scene, v.position, v.normal, None);
                let keep = (d / (sy + d)) as f32;
                v.power *= keep;
                v.incident *= keep;
            }
            v
        })
        .collect();
    let sum = |vs: &[Vpl], reflected: bool| -> f64 {
        vs.iter()
            .filter(|v| !reflected || v.depth > 0)
            .map(|v| f64::from(mean3(v.power)))
            .sum()
    };
    let rev = sum(&added, false);
    let (all, refl) = (sum(&vpls, false) + rev, sum(&vpls, true) + rev);
    let report = ReverseReport {
        camera_points: m,
        paths_per_point: starts.s as usize,
        reverse_vpls: added.len(),
        connections: c,
        walk_density: d,
        reverse_power_share: if all > 0.0 { rev / all } else { 0.0 },
        reflected_power_share: if refl > 0.0 { rev / refl } else { 0.0 },
    };
    vpls.append(&mut added);
    let set = VplSet {
        vpls,
        depth_counts: lights.depth_counts.clone(),
        absorption: lights.absorption,
    };
    Ok((set, report))
}

/// The irradiance light vertex `z` (a Lambertian VPL or a luminaire point) gives `y` (normal
/// `n`, the side it is lit on): `Φ_z·cosθ_z·cosθ_y·V/(π·r²)`, unclamped (the estimate stays
/// unbiased).
fn irradiance_from(scene: &Scene, z: &Vpl, y: Vec3, n: Vec3) -> Vec3 {
    let d = y - z.position;
    let (cz, cy) = (z.normal.dot(d), -n.dot(d));
    if cz <= 0.0 || cy <= 0.0 || z.power == Vec3::ZERO {
        return Vec3::ZERO;
    }
    let r2 = d.length_squared();
    let g = cz * cy / (PI * r2 * r2);
    if !g.is_finite() {
        return Vec3::ZERO;
    }
    let eps = scene.ray_epsilon();
    if scene.segment_occluded(offset_origin(y, n, n, eps), z.position + z.normal * eps) {
        return Vec3::ZERO;
    }
    z.power * g
}

/// The camera points: camera rays through a `grid × grid` jittered grid over an image of
/// aspect `aspect`, every surface hit kept (a camera point only places camera paths, so its
/// material does not matter); each starts `⌈count/M⌉` paths.
fn camera_starts(scene: &Scene, aspect: f32, s: &ReverseSettings) -> Result<Starts> {
    let (w, h) = if aspect >= 1.0 {
        (1024, ((1024.0 / aspect).round() as usize).max(1))
    } else {
        (((1024.0 * aspect).round() as usize).max(1), 1024)
    };
    let frame = scene.camera().frame(w, h)?;
    let n = s.grid as usize;
    let mut rng = SmallRng::seed_from_u64(s.seed ^ 0x4e7e_45e0_ca3e_u64);
    let mut points = Vec::with_capacity(n * n);
    for k in 0..n * n {
        let (i, j) = (k % n, k / n);
        let x = (i as f32 + rng.random::<f32>()) / n as f32 * w as f32;
        let y = (j as f32 + rng.random::<f32>()) / n as f32 * h as f32;
        if let Some(hit) = scene.intersect(&frame.ray(x, y), f32::INFINITY) {
            points.push((hit.position, hit.normal));
        }
    }
    let per = (s.count as usize).div_ceil(points.len().max(1)).max(1);
    Ok(Starts {
        points,
        s: per as f32,
    })
}

/// The camera paths' second vertices: from every camera point, `s` cosine-distributed rays;
/// each hit as position, normal (facing the camera point), material and the point's index.
fn second_vertices(scene: &Scene, starts: &Starts, seed: u64) -> Vec<(Vec3, Vec3, u32, usize)> {
    let eps = scene.ray_epsilon();
    let per = starts.s as usize;
    starts
        .points
        .par_iter()
        .enumerate()
        .flat_map_iter(|(l, &(x, nx))| {
            let mut rng = SmallRng::seed_from_u64(seed ^ 0x005e_c04d ^ (l as u64).rotate_left(40));
            let frame = Frame::from_normal(nx);
            (0..per)
                .filter_map(|_| {
                    let u = Vec2::new(rng.random(), rng.random());
                    let dir = frame.to_world(sampling::warp::cosine_hemisphere_f32(u));
                    let ray = Ray::new(offset_origin(x, nx, dir, eps), dir);
                    scene
                        .intersect(&ray, f32::INFINITY)
                        .map(|h| (h.position, h.normal, h.material, l))
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_refused() {
        let d = ReverseSettings::default();
        for s in [
            ReverseSettings { count: 0, ..d },
            ReverseSettings {
                connections: 0,
                ..d
            },
            ReverseSettings { grid: 0, ..d },
            ReverseSettings { grid: 257, ..d },
        ] {
            assert!(s.check().is_err(), "{s:?}");
        }
        assert!(d.check().is_ok());
    }
}
