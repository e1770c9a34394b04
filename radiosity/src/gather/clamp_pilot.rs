//! A geometry-term clamp that follows the scene's local scale.
//!
//! The clamp `min(G, c/D²)` is stated in units of `1/D²` with `D` the diagonal of the scene's
//! bounding box, so it is independent of the units but not of the *shape*: in a room it acts
//! only where two surfaces are closer than `D/√c`, but in a long tunnel (`D` hundreds of times
//! the cross-section) nearly every VPL–point pair is closer than that, and the clamp removes
//! almost all of the VPL light, leaving the compensation's paths to do all the work (and all
//! the noise). What the clamp should bound is the share of the light it removes, which depends
//! on the geometry terms the gather actually meets.
//!
//! [`limit_clamp_share`] measures them with a pilot: camera rays through a fixed grid of image
//! points, and at each primary hit the clamped and unclamped light of a fixed, evenly strided
//! subset of the VPLs (with shadow rays). From the pairs `(G, w)` (geometry term, and the
//! channel-mean of VPL power times the receiver's reflectance) the removed share at a bound
//! `B` is `Σ w·max(G − B, 0) / Σ w·G`, decreasing in `B`. That ratio is heavy-tailed (a VPL
//! next to a pilot point has an unbounded `G`), so the estimate is the median of the ratios
//! of nine interleaved sub-grids of points (median of means), which one such pair cannot
//! move. The requested bound is kept if its estimated share is within the limit, else raised
//! to the smallest bound whose estimated share is [`RAISE_MARGIN`] times the limit.
//! The pilot reads only the scene, the camera and the whole VPL set, so every part of a
//! render split by VPL range resolves the same bound and the parts still merge exactly.
//!
//! The weight ignores the glossy lobes (the diffuse power and reflectance stand for the
//! light) and mirror chains (only directly seen surfaces are sampled): the pilot estimates the
//! share, the gather reports the exact one.

use crate::error::{Error, Result};
use crate::scene::geometry::{mean3, offset_origin};
use crate::vpl::VplSet;
use crate::{Scene, Vpl};
use rayon::prelude::*;

/// The default limit on the share of the VPL light the clamp may remove.
pub const DEFAULT_CLAMP_SHARE: f64 = 0.10;

/// Where the bound is raised, the share it aims at, as a fraction of the limit: the pilot's
/// estimate and the gather's share differ by up to a third seed to seed (the tunnel of the
/// `ir` package's `tests/cli/clamp_cli.rs`: 8.8–13.6 % removed for an estimate of 10 %), so
/// aiming below the limit keeps the share that is removed within it.
pub const RAISE_MARGIN: f64 = 0.7;

/// Side of the pilot's grid of image points (a multiple of 3: see [`GROUPS`]).
const PILOT_GRID: usize = 33;
/// Groups of pilot points whose median share is the estimate ([`median_share`]).
const GROUPS: usize = 9;
/// Largest number of VPLs the pilot connects to each point.
const PILOT_VPLS: usize = 1024;

/// What [`limit_clamp_share`] chose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClampChoice {
    /// The bound, in units of `1/D²` (at least the requested one).
    pub clamp: f32,
    /// The requested bound, in units of `1/D²`.
    pub requested: f32,
    /// The pilot's estimate of the share of the VPL light the requested bound removes.
    pub requested_share: f64,
    /// The pilot's estimate of the share the chosen bound removes (≤ the limit; where the
    /// bound was raised, [`RAISE_MARGIN`] times it).
    pub share: f64,
    /// Visible, facing VPL–point pairs the estimate rests on.
    pub pairs: usize,
}

impl ClampChoice {
    /// Whether the bound was raised above the requested one.
    pub fn raised(&self) -> bool {
        self.clamp > self.requested
    }
}

/// The clamp bound (in units of `1/D²`) at least `clamp`, raised where the pilot estimates
/// that it removes more than `limit` of the VPL light — to the bound estimated to remove
/// [`RAISE_MARGIN`]` · limit` — for an image of `width × height` seen through the scene's
/// camera.
///
/// ```
/// use radiosity::{gather::clamp_pilot::limit_clamp_share, cornell_box, walk, RenderConfig};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig::default();
/// cfg.walk.paths = 256;
/// let vpls = walk(&scene, &cfg)?;
/// let c = limit_clamp_share(&scene, &vpls, 64, 64, 10.0, 0.01)?;
/// assert!(c.clamp >= 10.0 && c.share <= 0.01);
/// // A looser limit never asks for a larger bound.
/// let loose = limit_clamp_share(&scene, &vpls, 64, 64, 10.0, 0.5)?;
/// assert!(loose.clamp <= c.clamp);
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn limit_clamp_share(
    scene: &Scene,
    vpls: &VplSet,
    width: usize,
    height: usize,
    clamp: f32,
    limit: f64,
) -> Result<ClampChoice> {
    if !(clamp.is_finite() && clamp > 0.0) {
        return Err(Error::InvalidSetting {
            name: "clamp",
            reason: format!("{clamp} must be a positive number"),
        });
    }
    if !(limit > 0.0 && limit < 1.0) {
        return Err(Error::InvalidSetting {
            name: "clamp-share",
            reason: format!("{limit} must lie strictly between 0 and 1"),
        });
    }
    let diag = scene.bounds().diagonal();
    let unit = 1.0 / (f64::from(diag) * f64::from(diag));
    let groups = pilot_pairs(scene, vpls, width, height)?;
    let requested = f64::from(clamp) * unit;
    let requested_share = median_share(&groups, requested);
    let mut choice = ClampChoice {
        clamp,
        requested: clamp,
        requested_share,
        share: requested_share,
        pairs: groups.iter().map(|g| g.pairs.len()).sum(),
    };
    if requested_share <= limit {
        return Ok(choice);
    }
    let b = bound_for_share(&groups, requested, RAISE_MARGIN * limit);
    // Round up in f32 so that the bound the gather uses is no tighter than the one found.
    let units = (b / unit) as f32;
    choice.clamp = if f64::from(units) * unit < b {
        f32::from_bits(units.to_bits() + 1)
    } else {
        units
    }
    .max(clamp);
    choice.share = median_share(&groups, f64::from(choice.clamp) * unit);
    Ok(choice)
}

/// The pilot pairs `(G, w)` of one of the [`GROUPS`] interleaved sub-grids of image points.
struct Group {
    pairs: Vec<(f64, f64)>,
    /// `Σ w·G`.
    total: f64,
}

impl Group {
    fn new(pairs: Vec<(f64, f64)>) -> Self {
        let total = pairs.iter().map(|&(g, w)| g * w).sum();
        Self { pairs, total }
    }

    /// The share `Σ w·max(G − B, 0) / Σ w·G` the bound `b` removes.
    fn share(&self, b: f64) -> f64 {
        let removed: f64 = self.pairs.iter().map(|&(g, w)| w * (g - b).max(0.0)).sum();
        removed / self.total
    }
}

/// The median over the groups that see any light of the share the bound `b` removes (0 if
/// none does). The light the clamp removes is heavy-tailed — a VPL next to a pilot point has
/// an unbounded `G` — so one such pair would make the plain ratio of sums close to 1; the
/// median of the groups' ratios (median of means) is not moved by it.
fn median_share(groups: &[Group], b: f64) -> f64 {
    let mut shares: Vec<f64> = groups
        .iter()
        .filter(|g| g.total > 0.0)
        .map(|g| g.share(b))
        .collect();
    if shares.is_empty() {
        return 0.0;
    }
    shares.sort_unstable_by(f64::total_cmp);
    let n = shares.len();
    if n % 2 == 1 {
        shares[n / 2]
    } else {
        0.5 * (shares[n / 2 - 1] + shares[n / 2])
    }
}

/// The smallest bound `B ≥ lo` (to a relative 1e-6) whose [`median_share`] is at most `limit`,
/// by bisection in `log B`: each group's share decreases in `B`, and so does their median;
/// above the largest `G` nothing is clamped.
fn bound_for_share(groups: &[Group], lo: f64, limit: f64) -> f64 {
    let top = groups
        .iter()
        .flat_map(|g| g.pairs.iter().map(|p| p.0))
        .fold(lo, f64::max);
    let (mut lo, mut hi) = (lo.ln(), top.ln());
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if median_share(groups, mid.exp()) <= limit {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi.exp()
}

/// The pilot's `(G, w)` pairs in [`GROUPS`] groups: visible, facing connections between a
/// fixed grid of camera-ray hits (group: the point's place in a 3×3 tile of the grid) and an
/// evenly strided subset of the VPLs.
fn pilot_pairs(scene: &Scene, vpls: &VplSet, width: usize, height: usize) -> Result<Vec<Group>> {
    let frame = scene.camera().frame(width, height)?;
    let stride = vpls.vpls.len().div_ceil(PILOT_VPLS).max(1);
    let subset: Vec<&Vpl> = vpls.vpls.iter().step_by(stride).collect();
    let eps = scene.ray_epsilon();
    let per_point: Vec<(usize, Vec<(f64, f64)>)> = (0..PILOT_GRID * PILOT_GRID)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % PILOT_GRID, k / PILOT_GRID);
            let group = (j % 3) * 3 + i % 3;
            let x = (i as f32 + 0.5) / PILOT_GRID as f32 * width as f32;
            let y = (j as f32 + 0.5) / PILOT_GRID as f32 * height as f32;
            let mut out = Vec::new();
            let Some(hit) = scene.intersect(&frame.ray(x, y), f32::INFINITY) else {
                return (group, out);
            };
            let rho = scene.material(hit.material).reflectance;
            if rho == glam::Vec3::ZERO {
                return (group, out);
            }
            let (p, n) = (hit.position, hit.normal);
            let origin = offset_origin(p, n, n, eps);
            for v in &subset {
                let d = v.position - p;
                let (cx, cy) = (n.dot(d), -v.normal.dot(d));
                if cx <= 0.0 || cy <= 0.0 {
                    continue;
                }
                let r2 = d.length_squared();
                let g = f64::from(cx / r2) * f64::from(cy / r2);
                let w = f64::from(mean3(v.power * rho));
                if g.is_finite()
                    && w > 0.0
                    && !scene.segment_occluded(origin, v.position + v.normal * eps)
                {
                    out.push((g, w));
                }
            }
            (group, out)
        })
        .collect();
    let mut groups: Vec<Vec<(f64, f64)>> = vec![Vec::new(); GROUPS];
    for (g, pairs) in per_point {
        groups[g].extend(pairs);
    }
    Ok(groups.into_iter().map(Group::new).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn group(pairs: &[(f64, f64)]) -> Group {
        Group::new(pairs.to_vec())
    }

    #[test]
    fn a_groups_share_is_the_removed_light_over_the_total() {
        let g = group(&[(4.0, 2.0), (1.0, 1.0)]);
        // Total 9; at B = 2 the first pair loses (4 − 2)·2 = 4.
        assert!((g.share(2.0) - 4.0 / 9.0).abs() < 1e-15);
        assert_eq!(g.share(4.0), 0.0);
        assert!((g.share(0.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn one_singular_pair_does_not_move_the_median() {
        let plain: Vec<(f64, f64)> = (1..50).map(|i| (f64::from(i) * 0.1, 1.0)).collect();
        let mut groups: Vec<Group> = (0..GROUPS).map(|_| group(&plain)).collect();
        let before = median_share(&groups, 4.0);
        // A VPL almost on top of one pilot point: G 10⁹ in one group.
        let mut hot = plain.clone();
        hot.push((1e9, 1.0));
        groups[4] = group(&hot);
        assert!(groups[4].share(4.0) > 0.99);
        assert!((median_share(&groups, 4.0) - before).abs() < 1e-15);
    }

    #[test]
    fn the_bound_found_meets_the_limit_closely() {
        let groups: Vec<Group> = (0..GROUPS)
            .map(|k| {
                let pairs: Vec<(f64, f64)> = (1..300)
                    .map(|i| {
                        let x = f64::from(i) + 7.0 * k as f64;
                        (
                            1.0 / (0.01 + (x * 0.37).sin().abs()),
                            1.0 + (x * 1.3).cos().abs(),
                        )
                    })
                    .collect();
                group(&pairs)
            })
            .collect();
        for limit in [0.01, 0.1, 0.5] {
            let b = bound_for_share(&groups, 1e-3, limit);
            assert!(median_share(&groups, b) <= limit, "{limit}");
            assert!(
                median_share(&groups, b * (1.0 - 1e-5)) > limit,
                "{limit}: not the smallest"
            );
        }
    }
}
