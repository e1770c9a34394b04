//! [`Accumulation`]: the f64 sums a gather produces, and the exact merge of partial renders.
//!
//! A render can be restricted to a range of VPL indices (in [`crate::VplSet::vpls`] order).
//! Partial accumulations hold f64 sums, so [`Accumulation::merge`] of the parts of a VPL range
//! partition reproduces the full render (up to f64 rounding).

use super::GatherSettings;
use crate::error::{Error, Result};
use crate::image::Image;
use glam::DVec3;
use std::ops::Range;

/// The f64 sums of a (possibly partial) render; [`Accumulation::image`] turns them into radiance.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulation {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Number of passes.
    pub passes: u32,
    /// VPL index ranges covered (sorted, disjoint).
    pub vpl_ranges: Vec<Range<usize>>,
    /// Size of the full VPL set.
    pub total_vpls: usize,
    /// Per pixel: `Σ_k Σ_{v ∈ slice k ∩ range}` VPL radiance (not divided by the passes).
    pub vpl_sum: Vec<DVec3>,
    /// Per pixel: `Σ_k` emitted radiance seen directly (divide by `passes`).
    pub emitted_sum: Vec<DVec3>,
    /// Channel-mean VPL radiance summed over pixels, after clamping.
    pub kept_energy: f64,
    /// Channel-mean VPL radiance the clamp removed, summed over pixels.
    pub clamped_energy: f64,
    /// Channel-mean radiance the bias compensation added back, summed over pixels.
    pub compensated_energy: f64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
}

impl Accumulation {
    /// The radiance image: `emitted_sum / passes + vpl_sum`.
    pub fn image(&self) -> Image {
        let inv = 1.0 / f64::from(self.passes);
        let pixels = self
            .vpl_sum
            .iter()
            .zip(&self.emitted_sum)
            .map(|(v, e)| (*v + *e * inv).as_vec3())
            .collect();
        Image {
            width: self.width,
            height: self.height,
            pixels,
        }
    }

    /// Fraction of the VPL light the clamp removed, `clamped / (kept + clamped)`.
    pub fn clamped_fraction(&self) -> f64 {
        let t = self.kept_energy + self.clamped_energy;
        if t > 0.0 {
            self.clamped_energy / t
        } else {
            0.0
        }
    }

    /// Fraction of the clamped-away light the compensation restored (≈ 1 when it works;
    /// it is a Monte Carlo estimate, so it fluctuates).
    pub fn compensated_fraction(&self) -> f64 {
        if self.clamped_energy > 0.0 {
            self.compensated_energy / self.clamped_energy
        } else {
            0.0
        }
    }

    /// Whether the VPL ranges cover the whole set `0..total_vpls`.
    pub fn is_complete(&self) -> bool {
        let mut next = 0;
        for r in &self.vpl_ranges {
            if r.start != next {
                return false;
            }
            next = r.end;
        }
        next == self.total_vpls
    }

    /// Adds partial renders of the same scene and settings with disjoint VPL ranges. The
    /// directly seen emission, which every part computes identically, is taken once.
    pub fn merge(parts: &[Accumulation]) -> Result<Accumulation> {
        let first = parts
            .first()
            .ok_or_else(|| Error::Partial("nothing to merge".into()))?;
        let mut out = first.clone();
        for p in &parts[1..] {
            if (p.width, p.height, p.passes, p.total_vpls)
                != (first.width, first.height, first.passes, first.total_vpls)
            {
                return Err(Error::Partial(format!(
                    "parts differ: {}×{}, {} passes, {} VPLs vs {}×{}, {} passes, {} VPLs",
                    p.width,
                    p.height,
                    p.passes,
                    p.total_vpls,
                    first.width,
                    first.height,
                    first.passes,
                    first.total_vpls
                )));
            }
            if p.emitted_sum != first.emitted_sum {
                return Err(Error::Partial(
                    "parts were rendered with different cameras or sub-pixel offsets".into(),
                ));
            }
            for (a, b) in out.vpl_sum.iter_mut().zip(&p.vpl_sum) {
                *a += *b;
            }
            out.kept_energy += p.kept_energy;
            out.clamped_energy += p.clamped_energy;
            out.compensated_energy += p.compensated_energy;
            out.shadow_rays += p.shadow_rays;
            out.vpl_ranges.extend(p.vpl_ranges.iter().cloned());
        }
        out.vpl_ranges.sort_by_key(|r| r.start);
        for w in out.vpl_ranges.windows(2) {
            if w[1].start < w[0].end {
                return Err(Error::Partial(format!(
                    "VPL ranges {:?} and {:?} overlap",
                    w[0], w[1]
                )));
            }
        }
        Ok(out)
    }
}

/// Per-row energy statistics of a gather: kept, clamped and compensated light, shadow rays.
pub(crate) type RowStats = (f64, f64, f64, u64);

impl Accumulation {
    /// The accumulation of a gather over `range` from its pixel sums and per-row statistics
    /// (shared by the Lambertian and the general CPU loops).
    pub(crate) fn from_rows(
        s: &GatherSettings,
        range: Range<usize>,
        total_vpls: usize,
        vpl_sum: Vec<DVec3>,
        emitted_sum: Vec<DVec3>,
        stats: &[RowStats],
    ) -> Self {
        let (kept_energy, clamped_energy, compensated_energy, shadow_rays) =
            stats.iter().fold((0.0, 0.0, 0.0, 0), |a, b| {
                (a.0 + b.0, a.1 + b.1, a.2 + b.2, a.3 + b.3)
            });
        Self {
            width: s.width,
            height: s.height,
            passes: s.passes,
            vpl_ranges: vec![range],
            total_vpls,
            vpl_sum,
            emitted_sum,
            kept_energy,
            clamped_energy,
            compensated_energy,
            shadow_rays,
        }
    }
}
