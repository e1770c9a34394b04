//! Sub-pixel offsets of the passes.
//!
//! With [`AntiAliasing::Hammersley`] pass `k` shifts the whole image by point `k` of a jittered
//! Hammersley set of `M` points (Keller's accumulation-buffer jitter); with
//! [`AntiAliasing::Stratified`] each pixel has its own jittered grid of `M` strata, visited in
//! a per-pixel rotated order; with [`AntiAliasing::None`] every pass goes through the pixel
//! centre. Every gatherer takes its offsets from here, so their images agree pass by pass.

use super::{AntiAliasing, GatherSettings};
use crate::error::Result;
use crate::hash::{hash3, unit2};
use glam::Vec2;
use sampling::Sequence;

/// The whole-image sub-pixel offset of each pass: jittered-Hammersley point k for pass k, the
/// pixel centre without anti-aliasing, and nothing for stratified sampling (which draws its
/// offsets per pixel, see [`SubPixel`]).
///
/// One pass is the exception of the Hammersley pattern: the set's only point is
/// `(ξ_0, Φ_2(0)) = (ξ_0, 0)`, on the top edge of every pixel whatever the seed, so the image
/// would be the scene sampled along the pixels' upper boundaries (a 1×1 image looks along the
/// top edge of the field of view). Its `y` is therefore drawn uniformly from the seed as well:
/// the one point is then uniform over the pixel, the one-sample estimator of the box-filtered
/// pixel that M jittered points estimate with less variance (unbiased over seeds, as a
/// Cranley–Patterson shift of `y` makes it). The centre would be deterministic, but biased for
/// any pixel whose content is not symmetric about it, and it is what `--aa none` already
/// gives. With two passes or more the set's `y` values `Φ_2(k)` cover the pixel and are kept.
pub(crate) fn pass_offsets(s: &GatherSettings) -> Result<Vec<Vec2>> {
    let m = s.passes as usize;
    Ok(match s.aa {
        AntiAliasing::Hammersley if m == 1 => {
            let jh = sampling::JitteredHammersley::new(1, s.seed)?;
            vec![Vec2::new(jh.sample_f32(0, 0), one_pass_y(s.seed))]
        }
        AntiAliasing::Hammersley => {
            let jh = sampling::JitteredHammersley::new(m as u64, s.seed)?;
            (0..m as u64)
                .map(|k| Vec2::new(jh.sample_f32(k, 0), jh.sample_f32(k, 1)))
                .collect()
        }
        AntiAliasing::None => vec![Vec2::splat(0.5); m],
        AntiAliasing::Stratified => Vec::new(),
    })
}

/// Salt of the hash that draws the `y` offset of a one-pass Hammersley render (any constant
/// other than the keys the gather's other hashes use; see [`pass_offsets`]).
const ONE_PASS_SALT: u64 = 0x6f6e_655f_7061_7373; // "one_pass"

/// The `y` offset of a one-pass Hammersley render: uniform in `[0, 1)` from the seed (24 bits,
/// an exact `f32`).
fn one_pass_y(seed: u64) -> f32 {
    unit2(hash3(seed, ONE_PASS_SALT, 0)).y
}

/// The most square `a × b = m` grid (`a ≤ b`).
fn strata_grid(m: usize) -> (usize, usize) {
    let mut a = (m as f64).sqrt() as usize;
    while a > 1 && !m.is_multiple_of(a) {
        a -= 1;
    }
    let a = a.max(1);
    (a, m / a)
}

/// A jittered point in stratum `s` of the `a × b` grid.
fn stratified_offset((a, b): (usize, usize), s: usize, seed: u64, pixel: u64, k: u64) -> Vec2 {
    let j = unit2(hash3(seed, pixel, k));
    Vec2::new(
        ((s % a) as f32 + j.x) / a as f32,
        ((s / a) as f32 + j.y) / b as f32,
    )
}

/// The sub-pixel offset of every pixel and pass, for a gatherer that traces its own camera
/// rays.
pub(crate) struct SubPixel {
    aa: AntiAliasing,
    seed: u64,
    passes: usize,
    /// Whole-image offsets (empty for stratified sampling).
    offsets: Vec<Vec2>,
    grid: (usize, usize),
}

impl SubPixel {
    pub(crate) fn new(s: &GatherSettings) -> Result<Self> {
        let passes = s.passes as usize;
        Ok(Self {
            aa: s.aa,
            seed: s.seed,
            passes,
            offsets: pass_offsets(s)?,
            grid: strata_grid(passes),
        })
    }

    /// The rotation of pixel `pixel`'s strata (so neighbouring pixels visit them in
    /// different orders); only stratified sampling uses it.
    #[inline]
    pub(crate) fn shift(&self, pixel: u64) -> usize {
        (hash3(self.seed, pixel, u64::MAX) % self.passes as u64) as usize
    }

    /// The offset of pass `k` at `pixel`, whose [`SubPixel::shift`] is `shift`.
    #[inline]
    pub(crate) fn offset(&self, pixel: u64, shift: usize, k: usize) -> Vec2 {
        match self.aa {
            AntiAliasing::Stratified => stratified_offset(
                self.grid,
                (k + shift) % self.passes,
                self.seed,
                pixel,
                k as u64,
            ),
            _ => self.offsets[k],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hammersley(passes: u32, seed: u64) -> Vec<Vec2> {
        let s = GatherSettings {
            passes,
            seed,
            aa: AntiAliasing::Hammersley,
            ..Default::default()
        };
        pass_offsets(&s).unwrap()
    }

    /// One pass: the one point is uniform over the pixel across seeds (its `y` was `Φ_2(0) = 0`,
    /// the pixel's top edge, for every seed).
    #[test]
    fn a_single_pass_samples_the_whole_pixel_over_seeds() {
        let n = 4096;
        let (mut sum, mut below_half) = (Vec2::ZERO, [0usize; 2]);
        for seed in 0..n {
            let o = hammersley(1, seed);
            assert_eq!(o.len(), 1);
            let p = o[0];
            assert!(
                (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y),
                "{p}"
            );
            sum += p;
            below_half[0] += usize::from(p.x < 0.5);
            below_half[1] += usize::from(p.y < 0.5);
        }
        let mean = sum / n as f32;
        // Uniform: mean 1/2 with standard error 1/sqrt(12 n) ≈ 0.0045; 5 of them allowed.
        assert!(
            (mean - Vec2::splat(0.5)).abs().max_element() < 0.023,
            "{mean}"
        );
        for b in below_half {
            assert!((b as f64 / n as f64 - 0.5).abs() < 0.04, "{below_half:?}");
        }
    }

    /// Two passes or more keep the jittered Hammersley set's points exactly.
    #[test]
    fn several_passes_are_the_jittered_hammersley_points() {
        for (m, seed) in [(2, 0), (7, 3), (64, 11), (64, 0)] {
            let jh = sampling::JitteredHammersley::new(u64::from(m), seed).unwrap();
            let want: Vec<Vec2> = (0..u64::from(m))
                .map(|k| Vec2::new(jh.sample_f32(k, 0), jh.sample_f32(k, 1)))
                .collect();
            assert_eq!(hammersley(m, seed), want, "M = {m}, seed {seed}");
        }
    }

    #[test]
    fn strata_grids_are_the_most_square_factorisations() {
        assert_eq!(strata_grid(1), (1, 1));
        assert_eq!(strata_grid(64), (8, 8));
        assert_eq!(strata_grid(12), (3, 4));
        assert_eq!(strata_grid(7), (1, 7));
    }

    #[test]
    fn stratified_offsets_fill_their_strata() {
        let s = GatherSettings {
            passes: 12,
            aa: AntiAliasing::Stratified,
            ..Default::default()
        };
        let sp = SubPixel::new(&s).unwrap();
        let (a, b) = strata_grid(12);
        let mut seen = [false; 12];
        for k in 0..12 {
            let o = sp.offset(5, sp.shift(5), k);
            assert!(
                (0.0..1.0).contains(&o.x) && (0.0..1.0).contains(&o.y),
                "{o}"
            );
            let cell = (o.y * b as f32) as usize * a + (o.x * a as f32) as usize;
            assert!(!seen[cell], "stratum {cell} twice");
            seen[cell] = true;
        }
    }
}
