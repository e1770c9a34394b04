//! Interleaved sampling (Keller & Heidrich 2001) and its geometry-aware filter (Wald et al.
//! 2002), with the unshadowed light as a control variate.
//!
//! With tile side `n > 1`, pixel `(x, y)` gathers only one VPL subset of each pass (its power
//! scaled by `n²`): its place in the tile `(y mod n)·n + (x mod n)`, rotated per pass
//! ([`pixel_subset`]). The light is then averaged over the `(2⌊n/2⌋+1)²` neighbours on the
//! same surface, whose subsets together cover every VPL ([`interleave_filter`]). The subset of
//! a VPL is its position within its pass slice (counted over the whole walk,
//! [`super::PassSlicing`]) mod `n²`, so each subset is itself a stratified sample. Only a pixel
//! whose primary hits over all passes lie on one plane gathers a single subset: the filter must
//! not mix the light of two surfaces, so a pixel crossed by an edge gathers every subset.

use super::unshadowed::UnshadowedPass;
use super::vpl_sum::GatherVpl;
use super::{GatherSettings, PassSlicing};
use crate::error::Result;
use crate::scene::{Scene, SurfaceHit};
use crate::vpl::VplSet;
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::borrow::Borrow;
use std::ops::Range;

/// The subset that pixel `(row, col)` gathers in pass `pass` with tile side `il`: its place in
/// the tile, rotated by `pass + shift` (mod `il²`). The rotation matters where the filter's
/// support does not cover the whole tile (next to an edge): the subsets are every `il²`-th VPL
/// of a pass in walk order, so they are not exchangeable (a subset may hold more of one path
/// depth than another), and a pixel that saw the same few subsets in every pass would keep
/// their excess. Rotated per pass, from a per-render `shift`, every pixel sees every subset
/// about equally often, and each subset with equal probability.
pub(crate) fn pixel_subset(row: usize, col: usize, pass: usize, il: usize, shift: u32) -> usize {
    let subsets = il * il;
    ((row % il) * il + col % il + pass % subsets + shift as usize % subsets) % subsets
}

/// The per-render rotation of the subsets ([`pixel_subset`]), from the gather's seed.
pub(crate) fn subset_shift(seed: u64) -> u32 {
    // ASCII "subsets", so the rotation is independent of every other hashed choice.
    (crate::hash::hash3(seed, 0x0073_7562_7365_7473, 0) >> 40) as u32
}

/// Every pass's slice of the VPLs of `range` split into `il²` subsets: every `il²`-th VPL of
/// the slice in walk order (counted over the whole walk, so the subsets do not depend on the
/// range), so each subset is itself a stratified sample, its power scaled by `il²`.
pub(crate) fn subset_slices(
    vpls: &VplSet,
    slicing: &PassSlicing,
    range: &Range<usize>,
    il: usize,
) -> Vec<Vec<Vec<GatherVpl>>> {
    let subsets = il * il;
    let mut slices: Vec<Vec<Vec<GatherVpl>>> = vec![vec![Vec::new(); subsets]; slicing.passes()];
    for (k, pass) in slicing.iter() {
        for (j, &i) in pass.iter().enumerate() {
            let i = i as usize;
            let v = &vpls.vpls[i];
            if !range.contains(&i) || v.power == Vec3::ZERO {
                continue;
            }
            slices[k][j % subsets].push(GatherVpl {
                position: v.position,
                normal: v.normal,
                power: v.power * subsets as f32,
            });
        }
    }
    slices
}

/// Whether every primary hit of a pixel lies on the first one's plane (normals within ~8°,
/// plane distance at most `tol`): only such a pixel may gather a single interleaving subset.
pub(crate) fn on_one_plane<H: Borrow<Option<SurfaceHit>>>(
    hits: impl IntoIterator<Item = H>,
    tol: f32,
) -> bool {
    let mut hits = hits.into_iter();
    let Some(f) = hits.next().and_then(|h| *h.borrow()) else {
        return false;
    };
    hits.all(|h| {
        h.borrow().is_some_and(|h| {
            f.normal.dot(h.normal) > 0.99 && f.normal.dot(h.position - f.position).abs() <= tol
        })
    })
}

/// Per pass and interleaving subset of tile side `il`, whether this part of a VPL-range split
/// (`range`) owns the subset's emission terms: the part holding the subset's first VPL in walk
/// order (the `j`-th of the pass for subset `j`, as [`subset_slices`] deals them), or the part
/// at 0 for a subset without any.
pub(crate) fn subset_owners(
    slicing: &PassSlicing,
    range: &Range<usize>,
    il: usize,
) -> Vec<Vec<bool>> {
    let subsets = il * il;
    let mut owners = vec![vec![range.start == 0; subsets]; slicing.passes()];
    for (k, pass) in slicing.iter() {
        for (j, &i) in pass.iter().take(subsets).enumerate() {
            owners[k][j] = range.contains(&(i as usize));
        }
    }
    owners
}

/// What interleaved sampling needs per pixel, for an accumulator that shades elsewhere (the
/// GPU): whether the pixel's primary hits over all passes lie on one plane, `Σ_k ρ_k`, that
/// plane, and, for a Lambertian scene, the filter's control variate. From the same rays,
/// subsets and unshadowed sums as the Lambertian CPU gather (the whole-image offsets of `s`),
/// so a GPU image is filtered exactly as the CPU image is.
pub(crate) struct InterleaveGeometry {
    pub one_plane: Vec<bool>,
    albedo: Vec<Vec3>,
    surface: Vec<Option<(Vec3, Vec3)>>,
    unshadowed: Option<Unshadowed>,
    tol: f32,
}

/// What one pixel contributes to [`InterleaveGeometry`].
struct PixelPart {
    albedo: Vec3,
    surface: Option<(Vec3, Vec3)>,
    all: DVec3,
    own: DVec3,
}

impl InterleaveGeometry {
    /// The geometry of every pixel; with `control` (every pass's subsets, [`subset_slices`],
    /// of a scene without glossy lobes) also the unshadowed sums, whose geometry term is
    /// clamped at `s.clamp / D²` as the gather's.
    pub(crate) fn new(
        scene: &Scene,
        s: &GatherSettings,
        control: Option<&[UnshadowedPass]>,
    ) -> Result<Self> {
        let frame = scene.camera().frame(s.width, s.height)?;
        let offsets = super::offsets::pass_offsets(s)?;
        let diag = scene.bounds().diagonal();
        let tol = 1e-3 * diag;
        let bound = s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag));
        let (w, il, shift) = (s.width, s.interleave as usize, subset_shift(s.seed));
        let parts: Vec<PixelPart> = (0..w * s.height)
            .into_par_iter()
            .map_init(Vec::new, |hits, p| {
                let (row, col) = (p / w, p % w);
                hits.clear();
                for off in &offsets {
                    let ray = frame.ray(col as f32 + off.x, row as f32 + off.y);
                    hits.push(scene.intersect(&ray, f32::INFINITY));
                }
                let mut part = PixelPart {
                    albedo: Vec3::ZERO,
                    surface: None,
                    all: DVec3::ZERO,
                    own: DVec3::ZERO,
                };
                let one = on_one_plane(hits.iter(), tol);
                for (k, hit) in hits.iter().enumerate() {
                    let Some(hit) = hit else { continue };
                    let reflectance = scene.material(hit.material).reflectance;
                    part.albedo += reflectance;
                    if let Some(passes) = control.filter(|_| one && reflectance != Vec3::ZERO) {
                        let own = pixel_subset(row, col, k, il, shift);
                        let f = reflectance / (std::f32::consts::PI * std::f32::consts::PI);
                        let (all, mine) = passes[k].sums(hit, f, own, bound);
                        part.all += all;
                        part.own += mine;
                    }
                }
                part.surface = hits
                    .first()
                    .copied()
                    .flatten()
                    .filter(|_| one)
                    .map(|f| (f.position, f.normal));
                part
            })
            .collect();
        let n = parts.len();
        let mut g = Self {
            one_plane: Vec::with_capacity(n),
            albedo: Vec::with_capacity(n),
            surface: Vec::with_capacity(n),
            unshadowed: control.map(|_| Unshadowed {
                all: Vec::with_capacity(n),
                own: Vec::with_capacity(n),
                compensation: Vec::new(),
            }),
            tol,
        };
        for part in parts {
            g.one_plane.push(part.surface.is_some());
            g.albedo.push(part.albedo);
            g.surface.push(part.surface);
            if let Some(u) = &mut g.unshadowed {
                u.all.push(part.all);
                u.own.push(part.own);
            }
        }
        Ok(g)
    }

    /// The geometry-aware filter applied to a pixel sum of VPL light.
    pub(crate) fn filter(&self, light: &[DVec3], width: usize, interleave: u32) -> Vec<DVec3> {
        interleave_filter(
            light,
            self.unshadowed.as_ref(),
            &self.albedo,
            &self.surface,
            width,
            interleave as usize / 2,
            self.tol,
        )
    }
}

/// The control variate of the interleaving filter: per pixel, the unshadowed light
/// (`Σ power · min(G, bound)` times the BRDF, no shadow rays) of every VPL of its passes, and of
/// the subset the pixel gathered, in the units of the filtered light.
pub(crate) struct Unshadowed {
    pub(crate) all: Vec<DVec3>,
    pub(crate) own: Vec<DVec3>,
    /// The part of the light that is the clamp's compensation (empty: none).
    pub(crate) compensation: Vec<DVec3>,
}

/// What the filter needs of one pixel: `Σ_k ρ_k` over its passes, its plane if it gathered
/// one subset per pass (`None`: it gathered every VPL and is left alone), its unshadowed
/// light from every VPL and from its own subsets, and its compensation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FilterPixel {
    pub(crate) albedo: Vec3,
    pub(crate) surface: Option<(Vec3, Vec3)>,
    pub(crate) all: DVec3,
    pub(crate) own: DVec3,
    pub(crate) compensation: DVec3,
}

/// [`interleave_filter`] with the control variate, of pixels described by `pixels`.
pub(crate) fn filter_pixels(
    light: &[DVec3],
    pixels: &[FilterPixel],
    w: usize,
    radius: usize,
    tol: f32,
) -> Vec<DVec3> {
    let unshadowed = Unshadowed {
        all: pixels.iter().map(|f| f.all).collect(),
        own: pixels.iter().map(|f| f.own).collect(),
        compensation: pixels.iter().map(|f| f.compensation).collect(),
    };
    let albedo: Vec<Vec3> = pixels.iter().map(|f| f.albedo).collect();
    let surface: Vec<_> = pixels.iter().map(|f| f.surface).collect();
    interleave_filter(light, Some(&unshadowed), &albedo, &surface, w, radius, tol)
}

/// The geometry-aware filter of interleaved sampling: each pixel's light becomes its albedo
/// times the mean irradiance (`light / albedo`, per channel) of the pixels within `radius`
/// whose first hit lies on the same plane (normals within ~8°, plane distance below `tol`).
/// Pixels without a hit or with zero albedo keep their value.
///
/// With `unshadowed` (the control variate) only what the unshadowed sums cannot give is
/// averaged, so that the filter is unbiased to second order for the light it averages:
/// - the pixel gets its own unshadowed light from every VPL, exact at its position;
/// - the residual `light − own − compensation` (the light the shadow rays removed) is averaged
///   over a point-symmetric support (a neighbour counts only if its mirror image about the
///   pixel does, so a residual that changes linearly towards an edge averages to the pixel's
///   value), and the box `K` is extrapolated to zero width, `2K − K∘K` (Richardson), so its
///   curvature (a contact shadow's) cancels too;
/// - the compensation, noisy (one ray per pass) and smooth, is averaged by `K` alone, whose
///   weights are half as large in squared sum as the extrapolated kernel's.
///
/// Averaging the whole irradiance instead blurs the geometry term's variation across the
/// support: about 0.9 % RMS per pixel at 256² in the Cornell box (the concave mid-wall, grazing
/// light into corners). Both forms are linear in the VPLs, so the parts of a VPL-range split
/// still add up to the whole.
pub(crate) fn interleave_filter(
    light: &[DVec3],
    unshadowed: Option<&Unshadowed>,
    albedo: &[Vec3],
    surface: &[Option<(Vec3, Vec3)>],
    w: usize,
    radius: usize,
    tol: f32,
) -> Vec<DVec3> {
    let irradiance = |l: DVec3, p: usize| {
        let a = albedo[p].as_dvec3();
        let div = |l: f64, a: f64| if a > 0.0 { l / a } else { 0.0 };
        DVec3::new(div(l.x, a.x), div(l.y, a.y), div(l.z, a.z))
    };
    let support = Support {
        albedo,
        surface,
        w,
        radius,
        tol,
        symmetric: unshadowed.is_some(),
    };
    let n = light.len();
    let mean = match unshadowed {
        None => support.mean(&(0..n).map(|p| irradiance(light[p], p)).collect::<Vec<_>>()),
        Some(u) => {
            let comp = |p: usize| u.compensation.get(p).copied().unwrap_or(DVec3::ZERO);
            let residual: Vec<DVec3> = (0..n)
                .map(|p| irradiance(light[p] - u.own[p] - comp(p), p))
                .collect();
            let once = support.mean(&residual);
            let twice = support.mean(&once);
            let mut mean: Vec<DVec3> = once
                .iter()
                .zip(&twice)
                .map(|(a, b)| 2.0 * *a - *b)
                .collect();
            if !u.compensation.is_empty() {
                let c: Vec<DVec3> = (0..n).map(|p| irradiance(comp(p), p)).collect();
                for (m, c) in mean.iter_mut().zip(support.mean(&c)) {
                    *m += c;
                }
            }
            mean
        }
    };
    (0..n)
        .map(|p| {
            if !support.filtered(p) {
                return light[p];
            }
            let filtered = albedo[p].as_dvec3() * mean[p];
            unshadowed.map_or(filtered, |u| u.all[p] + filtered)
        })
        .collect()
}

/// The filter's support: the pixels within `radius` on the same plane as the centre.
struct Support<'a> {
    albedo: &'a [Vec3],
    surface: &'a [Option<(Vec3, Vec3)>],
    w: usize,
    radius: usize,
    tol: f32,
    /// Keep only neighbours whose mirror image about the centre qualifies too.
    symmetric: bool,
}

impl Support<'_> {
    /// Whether pixel `p` is filtered at all: it lies on one plane (so it gathered one
    /// subset) and has some albedo.
    fn filtered(&self, p: usize) -> bool {
        self.surface[p].is_some() && self.albedo[p] != Vec3::ZERO
    }

    /// Whether pixel `q` may stand in the support of a pixel at `x` with normal `n`.
    fn neighbour(&self, q: usize, x: Vec3, n: Vec3) -> bool {
        self.albedo[q] != Vec3::ZERO
            && self.surface[q]
                .is_some_and(|(y, m)| n.dot(m) >= 0.99 && n.dot(y - x).abs() <= self.tol)
    }

    /// The mean of `field` over each filtered pixel's support; other pixels keep their value.
    fn mean(&self, field: &[DVec3]) -> Vec<DVec3> {
        let (w, radius) = (self.w, self.radius);
        let h = field.len() / w.max(1);
        (0..field.len())
            .into_par_iter()
            .map(|p| {
                let Some((x, n)) = self.surface[p].filter(|_| self.filtered(p)) else {
                    return field[p];
                };
                let (row, col) = (p / w, p % w);
                let same_plane = |r: usize, c: usize| {
                    if r >= h || c >= w {
                        return false;
                    }
                    self.neighbour(r * w + c, x, n)
                };
                let mut sum = DVec3::ZERO;
                let mut count = 0u32;
                for r in row.saturating_sub(radius)..(row + radius + 1).min(h) {
                    for c in col.saturating_sub(radius)..(col + radius + 1).min(w) {
                        let mirrored = !self.symmetric
                            || ((2 * row).checked_sub(r))
                                .zip((2 * col).checked_sub(c))
                                .is_some_and(|(mr, mc)| same_plane(mr, mc));
                        if same_plane(r, c) && mirrored {
                            sum += field[r * w + c];
                            count += 1;
                        }
                    }
                }
                // count ≥ 1: the pixel itself always qualifies.
                sum / f64::from(count.max(1))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: usize = 9;
    const H: usize = 6;
    const N: usize = 3;

    /// A 9×6 image of two planes meeting at a crease: columns 0..5 on the floor `y = 0`
    /// (normal +y), columns 5..9 on the wall `x = 0` (normal +x); column 4 holds pixels whose
    /// passes hit both (no single plane).
    fn two_planes() -> (Vec<Option<(Vec3, Vec3)>>, Vec<Vec3>) {
        let mut surface = Vec::new();
        let mut albedo = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let (s, a) = match x {
                    0..4 => (
                        Some((Vec3::new(x as f32, 0.0, y as f32), Vec3::Y)),
                        Vec3::new(0.5, 0.4, 0.3),
                    ),
                    4 => (None, Vec3::splat(0.6)),
                    _ => (
                        Some((Vec3::new(0.0, x as f32, y as f32), Vec3::X)),
                        Vec3::new(0.2, 0.7, 0.1),
                    ),
                };
                surface.push(s);
                albedo.push(a);
            }
        }
        (surface, albedo)
    }

    /// The interleaving subset of pixel `(x, y)`.
    fn subset(x: usize, y: usize) -> usize {
        (y % N) * N + x % N
    }

    #[test]
    fn the_filter_does_not_mix_planes_and_interior_pixels_see_every_subset() {
        let (surface, albedo) = two_planes();
        // Each plane has its own irradiance, split into N² unequal subset sums; a pixel
        // gathers the n²-scaled sum of its subset. The crease pixels gather every subset.
        let floor: [f64; 9] = [0.3, 1.1, 0.2, 0.9, 0.5, 0.05, 0.7, 0.15, 1.4];
        let wall: [f64; 9] = [40.0, 10.0, 70.0, 25.0, 5.0, 90.0, 15.0, 60.0, 30.0];
        let (e_floor, e_wall) = (floor.iter().sum::<f64>(), wall.iter().sum::<f64>());
        let mut light = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let a = albedo[y * W + x].as_dvec3();
                light.push(match x {
                    0..4 => a * 9.0 * floor[subset(x, y)],
                    4 => a * (e_floor + e_wall) / 2.0,
                    _ => a * 9.0 * wall[subset(x, y)],
                });
            }
        }
        let out = interleave_filter(&light, None, &albedo, &surface, W, N / 2, 1e-3);
        for y in 0..H {
            for x in 0..W {
                let p = y * W + x;
                let a = albedo[p].as_dvec3();
                if surface[p].is_none() {
                    assert_eq!(out[p], light[p], "a crease pixel keeps its light");
                    continue;
                }
                let (lo, hi, plane) = if x < 4 { (0, 4, &floor) } else { (5, W, &wall) };
                // Expected: the mean n²-scaled subset sum over the neighbours on the plane.
                let mut sum = 0.0;
                let mut m = 0;
                for qy in y.saturating_sub(1)..(y + 2).min(H) {
                    for qx in x.saturating_sub(1).max(lo)..(x + 2).min(hi) {
                        sum += 9.0 * plane[subset(qx, qy)];
                        m += 1;
                    }
                }
                let want = a * sum / f64::from(m);
                assert!(
                    (out[p] - want).abs().max_element() <= 1e-12 * want.max_element(),
                    "pixel ({x}, {y}): {} vs {want} (light from the other plane?)",
                    out[p]
                );
                // A pixel whose whole 3×3 neighbourhood lies on its plane sees each subset
                // once: exactly the full sum, whatever the split.
                let interior = y > 0 && y + 1 < H && x > lo && x + 1 < hi;
                if interior {
                    let e = if x < 4 { e_floor } else { e_wall };
                    assert!(
                        (out[p] - a * e).abs().max_element() <= 1e-12 * e,
                        "interior pixel ({x}, {y}): {} vs {}",
                        out[p],
                        a * e
                    );
                }
            }
        }
    }

    #[test]
    fn every_tile_holds_every_subset_and_every_pixel_sees_each_in_turn() {
        for il in [2usize, 3, 5] {
            let n2 = il * il;
            for shift in [0u32, 7, u32::MAX] {
                for pass in 0..2 * n2 {
                    // Any il × il window of the image is one permutation of the subsets.
                    for (r0, c0) in [(0, 0), (1, 2), (il + 1, 3)] {
                        let mut seen = vec![false; n2];
                        for r in r0..r0 + il {
                            for c in c0..c0 + il {
                                seen[pixel_subset(r, c, pass, il, shift)] = true;
                            }
                        }
                        assert!(seen.iter().all(|&b| b), "il {il}, pass {pass}");
                    }
                }
                // n² consecutive passes give one pixel every subset once.
                let mut seen = vec![0; n2];
                for pass in 5..5 + n2 {
                    seen[pixel_subset(4, 7, pass, il, shift)] += 1;
                }
                assert!(seen.iter().all(|&c| c == 1), "il {il}: {seen:?}");
            }
        }
        // The per-render rotation takes every value over a few dozen seeds.
        let mut shifts = [false; 9];
        for seed in 0..64 {
            shifts[subset_shift(seed) as usize % 9] = true;
        }
        assert!(shifts.iter().all(|&b| b), "{shifts:?}");
    }

    /// Relative agreement of two pixel values.
    fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).abs().max_element() <= tol * b.abs().max_element().max(1e-300)
    }

    #[test]
    fn the_control_variate_passes_the_unshadowed_light_through_and_averages_linear_residuals_exactly()
     {
        // On both planes, up to their edges and the crease: the unshadowed light varies fast
        // (a 1/r²-like bump the plain filter would blur), the residual (the shadowed part) is
        // linear in the pixel position, and the compensation constant per plane. The
        // point-symmetric support reproduces a linear residual exactly, `2K − K∘K` then too,
        // and the box keeps a constant: every pixel on a plane gets exactly
        // `all + light − own` (its own unshadowed light, residual and compensation).
        let (surface, albedo) = two_planes();
        let mut u = Unshadowed {
            all: Vec::new(),
            own: Vec::new(),
            compensation: Vec::new(),
        };
        let mut light = Vec::new();
        let mut want = Vec::new();
        for y in 0..H {
            for x in 0..W {
                let a = albedo[y * W + x].as_dvec3();
                let (xf, yf) = (x as f64, y as f64);
                let all = a * (5.0 / (0.3 + (xf - 2.0).powi(2) + (yf - 3.0).powi(2)));
                let own = all * (0.5 + 0.1 * ((x + 2 * y) % 9) as f64);
                let (residual, comp) = if x < 4 {
                    (-a * (0.2 + 0.05 * xf + 0.03 * yf), a * 0.07)
                } else {
                    (-a * (0.5 - 0.02 * xf + 0.04 * yf), a * 0.11)
                };
                u.all.push(all);
                u.own.push(own);
                u.compensation.push(comp);
                light.push(own + residual + comp);
                want.push(all + residual + comp);
            }
        }
        let out = interleave_filter(&light, Some(&u), &albedo, &surface, W, N / 2, 1e-3);
        for p in 0..W * H {
            if surface[p].is_none() {
                assert_eq!(out[p], light[p], "a crease pixel keeps its light");
            } else {
                assert!(
                    close(out[p], want[p], 1e-12),
                    "pixel {p}: {} vs {}",
                    out[p],
                    want[p]
                );
            }
        }
        // Averaging the whole irradiance instead blurs the unshadowed bump.
        let plain = interleave_filter(&light, None, &albedo, &surface, W, N / 2, 1e-3);
        let worst = (0..W * H)
            .filter(|&p| surface[p].is_some())
            .map(|p| ((plain[p] - want[p]) / want[p]).abs().max_element())
            .fold(0.0, f64::max);
        assert!(
            worst > 0.1,
            "the plain filter's largest error is only {worst}"
        );
    }

    #[test]
    fn the_extrapolated_box_averages_a_quadratic_residual_exactly_in_the_interior() {
        // One 10 × 10 plane, the residual a full quadratic: the box alone is off by its
        // second moment times the Laplacian; `2K − K∘K` is exact wherever both boxes' supports
        // are whole (two pixels from the border), and off next to the border, where a
        // one-sided average would be.
        const S: usize = 10;
        let surface: Vec<_> = (0..S * S)
            .map(|p| Some((Vec3::new((p % S) as f32, 0.0, (p / S) as f32), Vec3::Y)))
            .collect();
        let albedo = vec![Vec3::splat(0.5); S * S];
        let q = |p: usize| {
            let (x, y) = ((p % S) as f64, (p / S) as f64);
            DVec3::splat(3.0 + 0.4 * x - 0.2 * y + 0.3 * x * x + 0.1 * x * y + 0.2 * y * y)
        };
        let u = Unshadowed {
            all: vec![DVec3::ZERO; S * S],
            own: vec![DVec3::ZERO; S * S],
            compensation: Vec::new(),
        };
        let light: Vec<DVec3> = (0..S * S).map(q).collect();
        let out = interleave_filter(&light, Some(&u), &albedo, &surface, S, 1, 1e-3);
        let plain = interleave_filter(&light, None, &albedo, &surface, S, 1, 1e-3);
        for p in 0..S * S {
            let (x, y) = (p % S, p / S);
            if (2..S - 2).contains(&x) && (2..S - 2).contains(&y) {
                assert!(
                    close(out[p], q(p), 1e-12),
                    "({x}, {y}): {} vs {}",
                    out[p],
                    q(p)
                );
                // The box: + (0.3 + 0.2)·(2/3) from the second moments 2/3 per axis.
                let blur = plain[p] - q(p);
                assert!(
                    (blur.x - 1.0 / 3.0).abs() < 1e-12,
                    "({x}, {y}): blur {blur}"
                );
            }
        }
    }

    #[test]
    fn only_pixels_whose_hits_share_one_plane_gather_a_single_subset() {
        let hit = |p: Vec3, n: Vec3| {
            Some(SurfaceHit {
                position: p,
                normal: n,
                front_face: true,
                t: 1.0,
                triangle: 0,
                material: 0,
            })
        };
        let on_floor = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.3, 0.0005, 0.2), Vec3::Y),
        ];
        assert!(on_one_plane(on_floor, 1e-3));
        // Across the crease, above the floor's plane, off into the void: every subset.
        let crease = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.0, 0.3, 0.2), Vec3::X),
        ];
        assert!(!on_one_plane(crease, 1e-3));
        let step = [
            hit(Vec3::ZERO, Vec3::Y),
            hit(Vec3::new(0.3, 0.01, 0.2), Vec3::Y),
        ];
        assert!(!on_one_plane(step, 1e-3));
        let void = [hit(Vec3::ZERO, Vec3::Y), None];
        assert!(!on_one_plane(void, 1e-3));
        assert!(!on_one_plane([None], 1e-3));
    }
}
