//! The caustic photon walk (Jensen 1996): light paths traced as the VPL walk traces them, which
//! keep, instead of VPLs, the *photons*: the flux arriving at a non-specular surface through at
//! least one specular bounce (mirror or glass) since the path left a luminaire or a diffuse
//! or glossy vertex (`L S⁺ D` and `L … D S⁺ D` paths).
//!
//! No VPL connection carries that light: a shadow ray stops at a mirror or a glass surface. So
//! the photons are its only estimator; the gather adds them by density estimation at the
//! camera's non-specular hits, with the radius reduced from pass to pass
//! ([`crate::gather::caustics`], progressive photon mapping). The one exception is the light
//! of a luminaire reflected once by a planar mirror that has a virtual-image window
//! ([`crate::trace::mirror_images`]): the windows carry it exactly, so no photon does.
//!
//! The walk is split into one batch per gather pass: batch `k` is points `k·B … (k+1)·B − 1`
//! of an Owen-scrambled Sobol sequence (each batch a scrambled net), with fractional
//! absorption inside each batch as in Keller's walk: of the `B` paths, all leave the luminaire
//! and `⌊B·ρ̄^j⌋` make their `j`-th diffuse or glossy bounce. A photon's flux is divided by that
//! count times the number of batches, so the photons of all batches together estimate the
//! caustic flux once; each batch alone estimates it once per batch.

use crate::error::Result;
use crate::scene::Scene;
use crate::trace::mirror_images::MirrorImages;
use crate::vpl::emission_aim::EmissionAim;
use crate::vpl::walk::{Arrival, PathSink, PathSpec, trace_path};
use crate::vpl::{Vpl, depth_counts};
use glam::Vec3;
use rayon::prelude::*;
use sampling::{SequenceKind, SequenceOptions, build_sequence};

/// Salt of the photon walk's sequence seed (ASCII "photons!").
const PHOTON_SALT: u64 = 0x7068_6f74_6f6e_7321;

/// One caustic photon: flux that arrived at a non-specular surface through a specular chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    /// Where it landed.
    pub position: Vec3,
    /// Unit normal of the surface on the side the photon arrived from.
    pub normal: Vec3,
    /// Unit direction back along its last segment (towards the chain it came through).
    pub incoming: Vec3,
    /// Its flux (per channel), normalised over all batches (see the module).
    pub flux: Vec3,
}

/// How many photon paths to trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotonPlan {
    /// Photon paths per batch `B` (one batch per gather pass).
    pub paths_per_batch: u32,
    /// Number of batches (the gather's passes).
    pub batches: u32,
    /// Keller's `ρ̄` for the bounces (the VPL walk's).
    pub absorption: f32,
    /// Most diffuse or glossy bounces after leaving the luminaire (`None`: until fractional
    /// absorption leaves no path); a photon lands at most one segment past the last bounce.
    pub max_bounces: Option<u32>,
}

/// The caustic photons of every batch, batch by batch.
#[derive(Clone, Debug, Default)]
pub struct CausticPhotons {
    /// The photons, batch 0's first.
    pub photons: Vec<Photon>,
    /// Batch `k`'s photons are `photons[starts[k]..starts[k + 1]]`.
    pub starts: Vec<usize>,
    /// Photon paths traced in all.
    pub paths: u64,
}

impl CausticPhotons {
    /// The photons of batch `k` (empty past the last batch).
    pub fn batch(&self, k: usize) -> &[Photon] {
        match (self.starts.get(k), self.starts.get(k + 1)) {
            (Some(&a), Some(&b)) => &self.photons[a..b],
            _ => &[],
        }
    }

    /// Number of batches.
    pub fn batches(&self) -> usize {
        self.starts.len().saturating_sub(1)
    }
}

/// Keeps the arrivals that are caustic photons.
struct PhotonSink<'a> {
    windows: &'a MirrorImages,
    photons: Vec<Photon>,
}

impl PathSink for PhotonSink<'_> {
    fn vpl(&mut self, _v: Vpl) {}

    fn arrival(&mut self, a: &Arrival) {
        if a.chain.bounces == 0 || a.flux == Vec3::ZERO {
            return;
        }
        // A luminaire's light reflected once by a windowed planar mirror: the virtual images
        // carry it.
        let windowed = a.from_depth == 0
            && a.chain.bounces == 1
            && a.chain.mirrors_only
            && a.chain.first.is_some_and(|t| self.windows.has_window(t));
        if !windowed {
            self.photons.push(Photon {
                position: a.hit.position,
                normal: a.hit.normal,
                incoming: a.incoming,
                flux: a.flux,
            });
        }
    }
}

/// Traces the caustic photon walk of `plan` on `scene` (see the module); `windows` are the
/// planar mirrors whose virtual images carry the luminaires' light via one reflection, and
/// `seed` scrambles the sequence. A scene without mirrors or glass has no caustic photons and
/// traces nothing.
///
/// ```
/// use radiosity::trace::mirror_images::MirrorImages;
/// use radiosity::vpl::photons::{PhotonPlan, caustic_photons};
/// let scene = radiosity::scene::cornell::cornell_variant("cornell-glass")?;
/// let plan = PhotonPlan { paths_per_batch: 256, batches: 4, absorption: 0.5, max_bounces: None };
/// let photons = caustic_photons(&scene, &plan, &MirrorImages::new(&scene), 7)?;
/// assert_eq!((photons.batches(), photons.paths), (4, 1024));
/// assert!(!photons.batch(0).is_empty()); // light focused by the sphere
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn caustic_photons(
    scene: &Scene,
    plan: &PhotonPlan,
    windows: &MirrorImages,
    seed: u64,
) -> Result<CausticPhotons> {
    let b = plan.paths_per_batch;
    if !scene.has_specular() || b == 0 || plan.batches == 0 {
        return Ok(CausticPhotons {
            starts: vec![0; plan.batches as usize + 1],
            ..CausticPhotons::default()
        });
    }
    // Segment j leaves vertex j (0: the luminaire): all B paths make segment 0, ⌊B·ρ̄^j⌋
    // of them segment j.
    let segments = depth_counts(b, plan.absorption, plan.max_bounces);
    let scale = plan.batches as f32;
    // divisors[v]: what the flux arriving at vertex v is divided by (index 0 is the luminaire).
    let divisors: Vec<f32> = std::iter::once(1.0)
        .chain(segments.iter().map(|&n| n as f32 * scale))
        .collect();
    let dims = 2 * segments.len() + 2;
    let total = u64::from(b) * u64::from(plan.batches);
    let opts = SequenceOptions {
        seed: seed ^ PHOTON_SALT,
        skip: 0,
        count: Some(total),
    };
    let seq = build_sequence(SequenceKind::OwenSobol, dims, &opts)?;
    let specular = scene.has_specular();
    let aim = EmissionAim::new(scene);
    let batches: Vec<Vec<Photon>> = (0..plan.batches)
        .into_par_iter()
        .map(|k| {
            let mut sink = PhotonSink {
                windows,
                photons: Vec::new(),
            };
            for l in 0..u64::from(b) {
                let i = u64::from(k) * u64::from(b) + l;
                let path = PathSpec {
                    key: i ^ PHOTON_SALT,
                    index: l as u32,
                    bounces: segments.iter().take_while(|&&n| l < n).count(),
                    divisors: &divisors,
                    specular,
                    aim: aim.as_ref(),
                };
                trace_path(scene, &|d| seq.sample_f32(i, d), &path, &mut sink);
            }
            sink.photons
        })
        .collect();
    let mut starts = Vec::with_capacity(batches.len() + 1);
    let mut photons = Vec::with_capacity(batches.iter().map(Vec::len).sum());
    starts.push(0);
    for batch in batches {
        photons.extend(batch);
        starts.push(photons.len());
    }
    Ok(CausticPhotons {
        photons,
        starts,
        paths: total,
    })
}
