//! [`Accumulation`]: the f64 sums a gather produces, and the exact merge of partial renders.
//!
//! A render can be restricted to a range of VPL indices (in [`crate::VplSet::vpls`] order).
//! Partial accumulations hold f64 sums, so [`Accumulation::merge`] of the parts of a VPL range
//! partition reproduces the full render (up to f64 rounding).

use super::{AntiAliasing, GatherSettings};
use crate::error::{Error, Result};
use crate::image::Image;
use glam::DVec3;
use std::ops::Range;

/// The gather settings that change a part's sums, beyond the size and passes that
/// [`Accumulation`] holds itself: parts merge only where these agree. (The walk's own settings
/// are not seen by the gather; the CLI records them with each part.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartSettings {
    /// Sub-pixel pattern.
    pub aa: AntiAliasing,
    /// Geometry-term bound (`None`: no clamp).
    pub clamp: Option<f32>,
    /// Seed of the sub-pixel jitter.
    pub seed: u64,
    /// Interleaving tile side actually gathered with.
    pub interleave: u32,
    /// Whether the bias compensation ran.
    pub compensate: bool,
}

impl PartSettings {
    /// The record of the settings `s` a gather ran with.
    pub fn of(s: &GatherSettings) -> Self {
        Self {
            aa: s.aa,
            clamp: s.clamp,
            seed: s.seed,
            interleave: s.interleave,
            compensate: s.compensate,
        }
    }

    /// The first field in which `self` and `o` differ, with both values.
    fn differs(&self, o: &Self) -> Option<(&'static str, String, String)> {
        let opt = |c: Option<f32>| c.map_or("none".to_string(), |c| c.to_string());
        if self.aa != o.aa {
            return Some(("aa", self.aa.name().into(), o.aa.name().into()));
        }
        if self.clamp.map(f32::to_bits) != o.clamp.map(f32::to_bits) {
            return Some(("clamp", opt(self.clamp), opt(o.clamp)));
        }
        if self.seed != o.seed {
            return Some(("seed", self.seed.to_string(), o.seed.to_string()));
        }
        if self.interleave != o.interleave {
            let i = |v: u32| v.to_string();
            return Some(("interleave", i(self.interleave), i(o.interleave)));
        }
        if self.compensate != o.compensate {
            let b = |v: bool| v.to_string();
            return Some(("compensate", b(self.compensate), b(o.compensate)));
        }
        None
    }
}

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
    /// The settings the part was gathered with (`None`: not recorded, as in partial-render
    /// files written before they were).
    pub settings: Option<PartSettings>,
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
    ///
    /// Parts that differ in size, passes, VPL count or any recorded [`PartSettings`] field
    /// (or of which only some record their settings) are refused with
    /// [`Error::PartsDiffer`] naming the field.
    pub fn merge(parts: &[Accumulation]) -> Result<Accumulation> {
        let first = parts
            .first()
            .ok_or_else(|| Error::Partial("nothing to merge".into()))?;
        let mut out = first.clone();
        for p in &parts[1..] {
            check_same(first, p)?;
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
        // An empty range holds no VPL and overlaps nothing: kept, it would sort among the
        // others by its start alone and make the result depend on the order of the parts.
        out.vpl_ranges.retain(|r| !r.is_empty());
        out.vpl_ranges.sort_by_key(|r| (r.start, r.end));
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

/// Refuses to merge `p` into `first` if any recorded setting differs.
fn check_same(first: &Accumulation, p: &Accumulation) -> Result<()> {
    let differ = |field: &'static str, a: String, b: String| {
        Err(Error::PartsDiffer {
            field,
            first: a,
            other: b,
        })
    };
    let size = |a: &Accumulation| format!("{}×{}", a.width, a.height);
    if (p.width, p.height) != (first.width, first.height) {
        return differ("size", size(first), size(p));
    }
    if p.passes != first.passes {
        return differ("passes", first.passes.to_string(), p.passes.to_string());
    }
    if p.total_vpls != first.total_vpls {
        let (a, b) = (first.total_vpls, p.total_vpls);
        return differ("total VPLs", a.to_string(), b.to_string());
    }
    match (&first.settings, &p.settings) {
        (Some(a), Some(b)) => match a.differs(b) {
            Some((field, x, y)) => differ(field, x, y),
            None => Ok(()),
        },
        (None, None) => Ok(()),
        (a, b) => {
            let rec = |s: &Option<PartSettings>| {
                if s.is_some() {
                    "recorded"
                } else {
                    "not recorded"
                }
            };
            differ("settings", rec(a).into(), rec(b).into())
        }
    }
}

/// Per-row energy statistics of a gather (light as the channel mean of pixel sums).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct RowStats {
    /// Light the clamped VPL sums kept.
    pub(crate) kept: f64,
    /// Light the clamp removed.
    pub(crate) clamped: f64,
    /// Light the compensation added back.
    pub(crate) compensated: f64,
    /// Shadow rays traced.
    pub(crate) shadow_rays: u64,
}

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
        let total = stats.iter().fold(RowStats::default(), |a, b| RowStats {
            kept: a.kept + b.kept,
            clamped: a.clamped + b.clamped,
            compensated: a.compensated + b.compensated,
            shadow_rays: a.shadow_rays + b.shadow_rays,
        });
        Self {
            width: s.width,
            height: s.height,
            passes: s.passes,
            vpl_ranges: vec![range],
            total_vpls,
            vpl_sum,
            emitted_sum,
            kept_energy: total.kept,
            clamped_energy: total.clamped,
            compensated_energy: total.compensated,
            shadow_rays: total.shadow_rays,
            settings: Some(PartSettings::of(s)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1×1 part of a 200-VPL walk over `range`, its pixel sum the range's length.
    fn part(range: Range<usize>) -> Accumulation {
        let s = GatherSettings {
            width: 1,
            height: 1,
            ..GatherSettings::default()
        };
        let sum = DVec3::splat(range.len() as f64);
        Accumulation::from_rows(&s, range, 200, vec![sum], vec![DVec3::ZERO], &[])
    }

    #[test]
    fn empty_parts_merge_in_any_order() {
        let parts = [part(0..100), part(100..200), part(100..100), part(0..0)];
        // Every order of the four parts: the same complete merge.
        let mut order = [0usize, 1, 2, 3];
        for _ in 0..24 {
            let ps: Vec<Accumulation> = order.iter().map(|&i| parts[i].clone()).collect();
            let m = Accumulation::merge(&ps).unwrap_or_else(|e| panic!("{order:?}: {e}"));
            assert!(m.is_complete(), "{order:?}");
            assert_eq!(m.vpl_ranges, [0..100, 100..200]);
            assert_eq!(m.vpl_sum[0], DVec3::splat(200.0));
            next_permutation(&mut order);
        }
        // Non-empty overlaps are still refused, in either order.
        for ps in [[part(0..100), part(50..150)], [part(50..150), part(0..100)]] {
            assert!(Accumulation::merge(&ps).is_err());
        }
    }

    fn next_permutation(v: &mut [usize]) {
        let Some(i) = (1..v.len()).rev().find(|&i| v[i - 1] < v[i]) else {
            v.reverse();
            return;
        };
        let j = (i..v.len()).rev().find(|&j| v[j] > v[i - 1]).unwrap();
        v.swap(i - 1, j);
        v[i..].reverse();
    }
}
