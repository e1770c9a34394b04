//! The caustics at the camera's hits: density estimation of the caustic photons
//! ([`crate::vpl::photons`]) with the radius reduced from pass to pass — stochastic progressive
//! photon mapping (Hachisuka & Jensen 2009).
//!
//! Each pixel keeps its own statistics over the passes: a radius `R`, a photon count `N` and
//! the accumulated weighted flux `τ`. Pass `k` gathers, at that pass's camera hit `x` (after
//! the camera ray's specular chain, with its throughput `t`), the `M` photons of batch `k`
//! within `R` of `x` on the same side of a surface of similar orientation, `Φ = Σ t·f(ω_p, ω_o)·Φ_p`;
//! then
//!
//! `N' = N + αM`, `R'² = R²·N'/(N + M)`, `τ' = (τ + Φ)·R'²/R²`,
//!
//! and after the last pass the pixel's caustic radiance is `τ/(πR²)` (the photons' flux is
//! already normalised over the batches). The radius shrinks where photons are dense, so the
//! blur of the density estimate, `O(R²)`, vanishes as passes are added while the variance
//! still falls (`α < 1` keeps a fraction of the new photons in every shrink); where photons
//! are sparse the radius stays near its start. With `α = 2/3` the estimate is consistent
//! (Knaus & Zwicker 2011 give the rate).

use crate::scene::SurfaceHit;
use crate::scene::brdf::Brdf;
use crate::vpl::photons::{CausticPhotons, Photon};
use glam::{DVec3, IVec3, Vec3};

/// Photon paths per render, spread over the passes' batches (at least one each, so the walk's
/// time and memory stay bounded whatever the number of passes): the photon walk and its
/// lookups cost about 1.1 s of a default 64² render of the glass box (2.5–3 s here), much less
/// than the gather at 256².
pub const PHOTON_PATHS: u32 = 1 << 20;

/// The starting radius in pixels: the footprint of `RADIUS_PIXELS` pixels at the distance of
/// the pixel's first camera hit, so the blur starts at about a pixel whatever the image size.
pub const RADIUS_PIXELS: f32 = 1.5;

/// The largest starting radius, as a fraction of the scene's diagonal (the grid's cell), for
/// small images and far surfaces.
pub const MAX_RADIUS: f32 = 0.01;

/// The fraction of each pass's photons kept when the radius shrinks.
pub const ALPHA: f64 = 2.0 / 3.0;

/// Least cosine between a photon's surface normal and the shading point's: a photon on the
/// wall next to a crease does not light the floor.
const NORMAL_COS: f32 = 0.5;

/// One batch's photons in a hashed uniform grid.
#[derive(Clone, Debug, Default)]
struct BatchGrid {
    /// Slot `s` holds `photons[starts[s]..starts[s + 1]]`.
    starts: Vec<u32>,
    photons: Vec<Photon>,
}

/// Every batch's photons in a hashed grid of cells as wide as the starting radius, so a
/// query of any smaller radius reads at most 2 × 2 × 2 cells.
#[derive(Clone, Debug, Default)]
pub struct PhotonGrids {
    cell: f32,
    grids: Vec<BatchGrid>,
}

impl PhotonGrids {
    /// The grids of `photons` with cells of side `cell` (the starting radius).
    pub fn new(photons: &CausticPhotons, cell: f32) -> Self {
        let grids = (0..photons.batches())
            .map(|k| BatchGrid::new(photons.batch(k), cell))
            .collect();
        Self { cell, grids }
    }

    fn cell_of(&self, p: Vec3) -> IVec3 {
        cell_of(p, self.cell)
    }

    /// Calls `f` for each photon of batch `k` within `sqrt(r2)` (≤ the cell) of `x`.
    fn for_each_near(&self, k: usize, x: Vec3, r2: f32, mut f: impl FnMut(&Photon)) {
        let Some(grid) = self.grids.get(k) else {
            return;
        };
        if grid.photons.is_empty() {
            return;
        }
        let r = r2.sqrt();
        let lo = self.cell_of(x - Vec3::splat(r));
        let hi = self.cell_of(x + Vec3::splat(r));
        for cx in lo.x..=hi.x {
            for cy in lo.y..=hi.y {
                for cz in lo.z..=hi.z {
                    let c = IVec3::new(cx, cy, cz);
                    for p in grid.slot(c) {
                        // A slot holds every cell that hashes there: keep this cell's only.
                        if self.cell_of(p.position) == c && (p.position - x).length_squared() < r2 {
                            f(p);
                        }
                    }
                }
            }
        }
    }
}

/// The grid cell of side `cell` holding `p`.
fn cell_of(p: Vec3, cell: f32) -> IVec3 {
    (p / cell).floor().as_ivec3()
}

fn slot_hash(c: IVec3) -> u64 {
    crate::hash::hash3(c.x as u32 as u64, c.y as u32 as u64, c.z as u32 as u64)
}

impl BatchGrid {
    fn new(photons: &[Photon], cell: f32) -> Self {
        if photons.is_empty() {
            return Self::default();
        }
        let slots = (2 * photons.len()).next_power_of_two();
        let mask = slots as u64 - 1;
        let slot = |p: &Photon| (slot_hash(cell_of(p.position, cell)) & mask) as usize;
        let mut starts = vec![0u32; slots + 1];
        for p in photons {
            starts[slot(p) + 1] += 1;
        }
        for s in 0..slots {
            starts[s + 1] += starts[s];
        }
        let mut fill = starts.clone();
        let mut sorted = vec![photons[0]; photons.len()];
        for p in photons {
            let s = slot(p);
            sorted[fill[s] as usize] = *p;
            fill[s] += 1;
        }
        Self {
            starts,
            photons: sorted,
        }
    }

    fn slot(&self, c: IVec3) -> &[Photon] {
        let mask = self.starts.len() as u64 - 2;
        let s = (slot_hash(c) & mask) as usize;
        &self.photons[self.starts[s] as usize..self.starts[s + 1] as usize]
    }
}

/// One pixel's progressive statistics (see the module).
#[derive(Clone, Copy, Debug)]
pub struct Progressive {
    n: f64,
    r2: f64,
    tau: DVec3,
}

impl Progressive {
    /// The statistics before the first pass, with starting radius `radius`.
    pub fn new(radius: f32) -> Self {
        Self {
            n: 0.0,
            r2: f64::from(radius) * f64::from(radius),
            tau: DVec3::ZERO,
        }
    }

    /// Pass `k`: gathers batch `k`'s photons at the camera hit `hit` seen along `wo` with
    /// throughput `throughput`, and shrinks the radius. Returns the photons gathered.
    pub fn add(
        &mut self,
        grids: &PhotonGrids,
        k: usize,
        hit: &SurfaceHit,
        wo: Vec3,
        brdf: &Brdf,
        throughput: Vec3,
    ) -> usize {
        let mut phi = Vec3::ZERO;
        let mut m = 0usize;
        grids.for_each_near(k, hit.position, self.r2 as f32, |p| {
            if p.normal.dot(hit.normal) > NORMAL_COS {
                phi += brdf.eval(hit.normal, p.incoming, wo) * p.flux;
                m += 1;
            }
        });
        if m > 0 {
            let m = m as f64;
            let n = self.n + ALPHA * m;
            let shrink = n / (self.n + m);
            self.r2 *= shrink;
            self.tau = (self.tau + (throughput * phi).as_dvec3()) * shrink;
            self.n = n;
        }
        m
    }

    /// The caustic radiance after the passes so far, `τ/(πR²)`.
    pub fn radiance(&self) -> DVec3 {
        self.tau / (std::f64::consts::PI * self.r2)
    }
}

/// What a gather needs for its caustics: every pass's photons in their grids, the largest
/// starting radius and the pixels' angle.
#[derive(Clone, Debug)]
pub(crate) struct Caustics {
    pub grids: PhotonGrids,
    max_radius: f32,
    pixel_angle: f32,
}

impl Caustics {
    /// Traces the caustic photons for `job` (one batch per pass, the VPL walk's `ρ̄` and
    /// bounce limit, seeded by the gather's seed; `windows` are the mirrors whose virtual
    /// images carry what those photons would; `pixel_angle` the camera frame's), or `None` if
    /// the scene has no mirror or glass.
    pub fn trace(
        job: &super::Job,
        windows: &crate::trace::mirror_images::MirrorImages,
        pixel_angle: f32,
    ) -> crate::error::Result<Option<Self>> {
        let scene = job.scene;
        if !scene.has_specular() {
            return Ok(None);
        }
        let vpls = job.vpls;
        // The walk's bound on bounces, if it had one: its depth counts stop before
        // fractional absorption would have.
        let natural = crate::vpl::depth_counts(
            vpls.paths().clamp(1, u64::from(u32::MAX)) as u32,
            vpls.absorption,
            None,
        );
        let max_bounces =
            (vpls.depth_counts.len() < natural.len()).then(|| vpls.max_depth() as u32);
        let passes = job.settings.passes;
        let plan = crate::vpl::photons::PhotonPlan {
            paths_per_batch: (PHOTON_PATHS / passes.max(1)).max(1),
            batches: passes,
            absorption: vpls.absorption,
            max_bounces,
        };
        let photons =
            crate::vpl::photons::caustic_photons(scene, &plan, windows, job.settings.seed)?;
        let max_radius = MAX_RADIUS * scene.bounds().diagonal();
        Ok(Some(Self {
            grids: PhotonGrids::new(&photons, max_radius),
            max_radius,
            pixel_angle,
        }))
    }

    /// The starting radius of a pixel whose first camera hit is at distance `distance`.
    pub fn radius_at(&self, distance: f32) -> f32 {
        let r = RADIUS_PIXELS * distance * self.pixel_angle;
        if r.is_finite() && r > 0.0 {
            r.min(self.max_radius)
        } else {
            self.max_radius
        }
    }
}
