//! The VPL-to-pass slicing: which VPLs each of the `M` passes gathers.
//!
//! Pass `k` shades with *slice* `k` of the VPLs only. Slice `k` holds, for every depth `j`, the
//! VPLs of the paths `i` with `⌊i·M/N_j⌋ = k`: a contiguous block of each depth's paths, which
//! for a low-discrepancy sequence is itself well distributed over the light and the
//! directions. The slices partition the VPL set, so every VPL is used once per pixel (see
//! [`crate::gather`] for why that anti-aliases for free).
//!
//! [`PassSlicing`] is the one place that maps VPLs to passes, and the one place that checks a
//! VPL's depth against the walk's depth counts: a hand-built [`VplSet`] with a depth the walk
//! never recorded is a typed error, not an out-of-bounds index.

use crate::error::{Error, Result};
use crate::vpl::VplSet;

/// The slice (pass) VPL `path` at depth `depth` belongs to: `⌊path·M / N_depth⌋`.
///
/// ```
/// use radiosity::gather::pass_of;
/// // 8 paths at this depth, 4 passes: two consecutive paths per pass.
/// assert_eq!((0..8).map(|i| pass_of(i, 8, 4)).collect::<Vec<_>>(), [0, 0, 1, 1, 2, 2, 3, 3]);
/// ```
pub fn pass_of(path: u32, depth_count: u64, passes: u32) -> u32 {
    ((u64::from(path) * u64::from(passes)) / depth_count.max(1)) as u32
}

/// The VPLs of every pass, as indices into [`VplSet::vpls`], in walk order within a pass.
///
/// Built once per VPL set and pass count; a gatherer restricted to a VPL range filters the
/// indices (the position of a VPL within its pass is counted over the whole walk, so that a
/// partial render assigns it the same interleaving subset as the full render does).
///
/// ```
/// use radiosity::gather::PassSlicing;
/// use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
/// let scene = cornell_box()?;
/// let cfg = RenderConfig { walk: WalkSettings { paths: 64, ..Default::default() }, ..Default::default() };
/// let vpls = walk(&scene, &cfg)?;
/// let slicing = PassSlicing::new(&vpls, 4)?;
/// assert_eq!(slicing.passes(), 4);
/// // The slices partition the VPL set.
/// assert_eq!(slicing.counts().sum::<usize>(), vpls.vpls.len());
/// // 64 depth-0 paths over 4 passes: pass 1 holds the light vertices of paths 16..32 (and,
/// // from each deeper depth, its own quarter of that depth's paths).
/// let lights: Vec<u32> = slicing.pass(1).iter().map(|&i| vpls.vpls[i as usize])
///     .filter(|v| v.depth == 0).map(|v| v.path).collect();
/// assert_eq!(lights, (16..32).collect::<Vec<u32>>());
/// # Ok::<(), radiosity::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassSlicing {
    /// `starts[k]..starts[k + 1]` is pass `k`'s part of `order` (`M + 1` entries).
    starts: Vec<usize>,
    /// VPL indices grouped by pass, walk order within each pass.
    order: Vec<u32>,
}

impl PassSlicing {
    /// Slices `vpls` into `passes` passes. Errors if `passes` is 0, if the set has more than
    /// `u32::MAX` VPLs, or if a VPL's depth has no entry in [`VplSet::depth_counts`].
    pub fn new(vpls: &VplSet, passes: u32) -> Result<Self> {
        if passes == 0 {
            return Err(Error::InvalidSetting {
                name: "passes",
                reason: "there must be at least one pass".into(),
            });
        }
        if u32::try_from(vpls.vpls.len()).is_err() {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!(
                    "{} VPLs are more than one gather can index",
                    vpls.vpls.len()
                ),
            });
        }
        let m = passes as usize;
        let mut pass = Vec::with_capacity(vpls.vpls.len());
        let mut starts = vec![0usize; m + 1];
        for (i, v) in vpls.vpls.iter().enumerate() {
            let Some(&count) = vpls.depth_counts.get(v.depth as usize) else {
                return Err(Error::InvalidSetting {
                    name: "vpls",
                    reason: format!(
                        "VPL {i} has depth {} but the walk records only {} depths",
                        v.depth,
                        vpls.depth_counts.len()
                    ),
                });
            };
            // A path index beyond its depth's count (only in a hand-built set) goes last.
            let k = (pass_of(v.path, count, passes) as usize).min(m - 1);
            pass.push(k as u32);
            starts[k + 1] += 1;
        }
        for k in 0..m {
            starts[k + 1] += starts[k];
        }
        let mut next = starts.clone();
        let mut order = vec![0u32; vpls.vpls.len()];
        for (i, &k) in pass.iter().enumerate() {
            order[next[k as usize]] = i as u32;
            next[k as usize] += 1;
        }
        Ok(Self { starts, order })
    }

    /// Number of passes `M`.
    pub fn passes(&self) -> usize {
        self.starts.len() - 1
    }

    /// The VPL indices of pass `k`, in walk order (empty for `k ≥ M`).
    pub fn pass(&self, k: usize) -> &[u32] {
        match (self.starts.get(k), self.starts.get(k + 1)) {
            (Some(&a), Some(&b)) => &self.order[a..b],
            _ => &[],
        }
    }

    /// The number of VPLs of each pass.
    pub fn counts(&self) -> impl Iterator<Item = usize> + '_ {
        self.starts.windows(2).map(|w| w[1] - w[0])
    }

    /// The passes in order, each with its VPL indices.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &[u32])> + '_ {
        (0..self.passes()).map(|k| (k, self.pass(k)))
    }

    /// The largest pass.
    pub fn largest(&self) -> usize {
        self.counts().max().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vpl::Vpl;
    use glam::Vec3;

    fn vpl(path: u32, depth: u32) -> Vpl {
        Vpl {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            incoming: Vec3::ZERO,
            power: Vec3::ONE,
            incident: Vec3::ZERO,
            material: 0,
            path,
            depth,
        }
    }

    #[test]
    fn slices_partition_the_set_in_walk_order() {
        // 4 paths, 2 of them continued to depth 1, in walk order (path by path).
        let set = VplSet {
            vpls: vec![
                vpl(0, 0),
                vpl(0, 1),
                vpl(1, 0),
                vpl(1, 1),
                vpl(2, 0),
                vpl(3, 0),
            ],
            depth_counts: vec![4, 2],
            absorption: 0.5,
        };
        let s = PassSlicing::new(&set, 2).unwrap();
        // Depth 0: paths 0, 1 → pass 0, paths 2, 3 → pass 1; depth 1: path 0 → 0, path 1 → 1.
        assert_eq!(s.pass(0), [0, 1, 2]);
        assert_eq!(s.pass(1), [3, 4, 5]);
        assert!(s.pass(2).is_empty());
        assert_eq!(s.counts().collect::<Vec<_>>(), [3, 3]);
        assert_eq!(s.largest(), 3);
        // One pass holds everything, in walk order.
        assert_eq!(
            PassSlicing::new(&set, 1).unwrap().pass(0),
            [0, 1, 2, 3, 4, 5]
        );
        // More passes than paths: every index appears exactly once.
        let many = PassSlicing::new(&set, 16).unwrap();
        let mut all: Vec<u32> = many.iter().flat_map(|(_, p)| p.iter().copied()).collect();
        all.sort_unstable();
        assert_eq!(all, [0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn a_depth_without_a_count_is_a_typed_error() {
        let set = VplSet {
            vpls: vec![vpl(0, 0), vpl(0, 3)],
            depth_counts: vec![1, 1],
            absorption: 0.5,
        };
        let e = PassSlicing::new(&set, 4).unwrap_err();
        assert!(
            matches!(e, Error::InvalidSetting { name: "vpls", .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("depth 3"), "{e}");
        assert!(PassSlicing::new(&set, 0).is_err());
    }

    #[test]
    fn a_path_beyond_its_count_goes_to_the_last_pass() {
        let set = VplSet {
            vpls: vec![vpl(0, 0), vpl(9, 0)],
            depth_counts: vec![2],
            absorption: 0.5,
        };
        let s = PassSlicing::new(&set, 2).unwrap();
        assert_eq!(s.pass(0), [0]);
        assert_eq!(s.pass(1), [1]);
    }
}
