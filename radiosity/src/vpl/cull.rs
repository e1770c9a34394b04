//! Culling VPLs that cannot (or barely) contribute, before the gather.
//!
//! * **Zero power**: a VPL with neither diffuse power nor glossy incident flux (always
//!   dropped; exact).
//! * **Facing away** (optional): a VPL lights only the half-space in front of its surface, and
//!   only surfaces whose visible side faces it. A coarse grid of camera rays (following
//!   mirror and glass chains) finds the triangles the camera sees; when the gather also evaluates the VPLs at
//!   points the camera does not see (bias compensation), one cosine-sampled
//!   secondary ray per probe adds the triangles those land on. A VPL is dropped when no such
//!   triangle has a vertex in front of the VPL while the VPL is in front of the triangle's seen
//!   side. This is exact for the triangles found; a triangle smaller than the probe spacing can
//!   be missed (hence *optional*), and the energy of the dropped VPLs is not estimated because
//!   on the found receivers it is zero.
//! * **Relative threshold** (optional): a VPL whose estimated contribution — the unoccluded
//!   clamped sum `Σ_x f_x · I_v · min(G, bound)` over the probe hits — is below `threshold` times
//!   that of the average VPL is dropped, and the estimated share of the light dropped is
//!   reported ([`CullReport::threshold_energy_fraction`]).
//!
//! Culling keeps [`VplSet::depth_counts`], so the surviving VPLs keep their powers and passes;
//! VPL indices (`--vpl-range`) then refer to the culled set.

use crate::error::{Error, Result};
use crate::hash::{hash3, unit2};
use crate::scene::Scene;
use crate::scene::brdf::phong_lobe;
use crate::scene::geometry::mean3;
use crate::scene::geometry::{Frame, Ray, offset_origin};
use crate::vpl::{Vpl, VplSet};
use glam::Vec3;
use std::f32::consts::PI;

/// Largest number of receiver triangles the facing test checks each VPL against; with more
/// the facing test is skipped (reported), as it would cost more than it saves.
pub const MAX_RECEIVERS: usize = 4096;

/// What to cull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CullSettings {
    /// Drop VPLs facing away from every receiver triangle found by the probes.
    pub facing: bool,
    /// Drop VPLs whose estimated contribution is below this fraction of the average VPL's.
    pub threshold: Option<f64>,
    /// Probe grid: `probes × probes` camera rays.
    pub probes: usize,
    /// Also probe one secondary ray per camera hit (needed when the gather compensates the
    /// clamp, which evaluates VPLs at points the camera does not see).
    pub secondary: bool,
    /// The gather's clamp (`1/D²` units; `None`: unclamped), for the contribution estimate.
    pub clamp: Option<f32>,
}

impl Default for CullSettings {
    fn default() -> Self {
        Self {
            facing: true,
            threshold: None,
            probes: 32,
            secondary: true,
            clamp: Some(crate::gather::DEFAULT_CLAMP),
        }
    }
}

/// What culling removed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CullReport {
    /// VPLs before culling.
    pub input: usize,
    /// Dropped for zero power.
    pub zero_power: usize,
    /// Dropped as facing away from every receiver.
    pub facing_away: usize,
    /// Dropped below the relative threshold.
    pub below_threshold: usize,
    /// Receiver triangles (seen sides) the facing test used.
    pub receivers: usize,
    /// Whether the facing test was skipped (too many receivers, or not asked for).
    pub facing_skipped: bool,
    /// Estimated fraction of the VPL light (before the threshold) that the threshold dropped.
    pub threshold_energy_fraction: f64,
}

impl CullReport {
    /// VPLs kept.
    pub fn kept(&self) -> usize {
        self.input - self.zero_power - self.facing_away - self.below_threshold
    }
}

/// A probe hit: the probe, the (triangle, front side) it hit, and whether it came from the
/// camera (else a secondary ray).
type ProbeHit = (Probe, (u32, bool), bool);

#[derive(Clone, Copy)]
struct Probe {
    position: Vec3,
    normal: Vec3,
    wo: Vec3,
    weight: Vec3,
    brdf: crate::scene::brdf::Brdf,
}

impl CullSettings {
    /// Checks the probe grid (`1..=4096` per side) and the threshold (finite, `≥ 0`).
    ///
    /// ```
    /// use radiosity::vpl::cull::CullSettings;
    /// assert!(CullSettings::default().check().is_ok());
    /// assert!(CullSettings { threshold: Some(-1.0), ..Default::default() }.check().is_err());
    /// ```
    pub fn check(&self) -> Result<()> {
        if self.probes == 0 || self.probes > 4096 {
            return Err(Error::InvalidSetting {
                name: "cull-probes",
                reason: format!("{} is outside 1..=4096", self.probes),
            });
        }
        if let Some(t) = self.threshold.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(Error::InvalidSetting {
                name: "cull-threshold",
                reason: format!(
                    "{} must be a finite non-negative fraction",
                    sampling::float::Shown(t)
                ),
            });
        }
        Ok(())
    }
}

/// Culls `vpls` for the scene's camera (see the module documentation).
pub fn cull(scene: &Scene, vpls: &VplSet, s: &CullSettings) -> Result<(VplSet, CullReport)> {
    s.check()?;
    let probes = probe(scene, s)?;
    let mut report = CullReport {
        input: vpls.vpls.len(),
        ..Default::default()
    };
    // Receivers: (triangle, seen side) pairs.
    let mut recv: Vec<(u32, bool)> = probes.iter().map(|p| p.1).collect();
    recv.sort_unstable();
    recv.dedup();
    report.receivers = recv.len();
    let facing = s.facing && recv.len() <= MAX_RECEIVERS;
    report.facing_skipped = !facing;
    let receivers: Vec<([Vec3; 3], Vec3)> = recv
        .iter()
        .map(|&(t, front)| {
            let n = scene.triangle_normal(t as usize);
            (scene.triangle(t as usize), if front { n } else { -n })
        })
        .collect();
    let diag = scene.bounds().diagonal();
    let bound = s.clamp.map_or(f32::INFINITY, |c| c / (diag * diag));
    let mut kept: Vec<Vpl> = Vec::with_capacity(vpls.vpls.len());
    for v in &vpls.vpls {
        if v.power == Vec3::ZERO && v.incident == Vec3::ZERO {
            report.zero_power += 1;
            continue;
        }
        if facing
            && !receivers.iter().any(|(t, n)| {
                n.dot(v.position - t[0]) > 0.0
                    && t.iter().any(|p| v.normal.dot(*p - v.position) > 0.0)
            })
        {
            report.facing_away += 1;
            continue;
        }
        kept.push(*v);
    }
    if let Some(t) = s.threshold {
        let camera: Vec<Probe> = probes.iter().filter(|p| p.2).map(|p| p.0).collect();
        let est: Vec<f64> = kept
            .iter()
            .map(|v| estimate(scene, v, &camera, bound))
            .collect();
        let total: f64 = est.iter().sum();
        if total > 0.0 && !kept.is_empty() {
            let cut = t * total / kept.len() as f64;
            let mut dropped = 0.0;
            let mut out = Vec::with_capacity(kept.len());
            for (v, e) in kept.into_iter().zip(&est) {
                if *e < cut {
                    dropped += e;
                    report.below_threshold += 1;
                } else {
                    out.push(v);
                }
            }
            kept = out;
            report.threshold_energy_fraction = dropped / total;
        }
    }
    Ok((
        VplSet {
            vpls: kept,
            depth_counts: vpls.depth_counts.clone(),
            absorption: vpls.absorption,
        },
        report,
    ))
}

/// The probe hits: `(probe, (triangle, front side), from the camera)`.
fn probe(scene: &Scene, s: &CullSettings) -> Result<Vec<ProbeHit>> {
    let res = s.probes;
    let frame = scene.camera().frame(res, res)?;
    let eps = scene.ray_epsilon();
    let mut out = Vec::with_capacity(res * res * 2);
    for row in 0..res {
        for col in 0..res {
            let ray = frame.ray(col as f32 + 0.5, row as f32 + 0.5);
            let mut weight = Vec3::ONE;
            let key = hash3(0x0063_6861_696e, (row * res + col) as u64, 0);
            let radiance = crate::scene::dielectric::Transport::Radiance;
            let Some((hit, ray)) = crate::trace::specular_chain::follow_specular(
                scene,
                ray,
                &mut weight,
                radiance,
                key,
            ) else {
                continue;
            };
            let brdf = scene.material(hit.material).brdf();
            let p = Probe {
                position: hit.position,
                normal: hit.normal,
                wo: -ray.dir.normalize(),
                weight,
                brdf,
            };
            out.push((p, (hit.triangle, hit.front_face), true));
            if s.secondary {
                let u = unit2(hash3(0x0070_726f_6265, (row * res + col) as u64, 0));
                let dir = Frame::from_normal(hit.normal)
                    .to_world(sampling::warp::cosine_hemisphere_f32(u));
                let r = Ray::new(offset_origin(hit.position, hit.normal, dir, eps), dir);
                let mut w2 = Vec3::ONE;
                if let Some((y, r)) = crate::trace::specular_chain::follow_specular(
                    scene,
                    r,
                    &mut w2,
                    radiance,
                    key ^ 1,
                ) {
                    let q = Probe {
                        position: y.position,
                        normal: y.normal,
                        wo: -r.dir.normalize(),
                        weight: w2,
                        brdf: scene.material(y.material).brdf(),
                    };
                    out.push((q, (y.triangle, y.front_face), false));
                }
            }
        }
    }
    Ok(out)
}

/// Unoccluded, clamped contribution of `v` summed over the probes (channel mean).
fn estimate(scene: &Scene, v: &Vpl, probes: &[Probe], bound: f32) -> f64 {
    let lobe = v.delayed_lobe(scene);
    let mut sum = 0.0f64;
    for p in probes {
        let d = v.position - p.position;
        let cx = p.normal.dot(d);
        let cy = -v.normal.dot(d);
        if cx <= 0.0 || cy <= 0.0 {
            continue;
        }
        let r2 = d.length_squared();
        let g = ((cx / r2) * (cy / r2)).min(bound);
        if !g.is_finite() {
            continue;
        }
        let wi = d / r2.sqrt();
        let mut intensity = v.power / PI;
        if let Some((ks, n)) = lobe {
            intensity += v.incident * phong_lobe(ks, n, v.normal, v.incoming, -wi);
        }
        sum += f64::from(mean3(
            p.weight * p.brdf.eval(p.normal, wi, p.wo) * intensity * g,
        ));
    }
    sum
}
