//! The draw plan of the GPU gather, pure CPU code: which VPLs each pass draws, how a pass's
//! VPLs are grouped into hemicube render passes and shading draws, and the size of the
//! shadow atlas that holds one group's hemicubes.

use super::GpuSettings;
use crate::error::{Error, Result};
use crate::gather::PassSlicing;
use glam::Vec4;
use std::ops::Range;

/// Hemicube faces per VPL: front and four half side faces.
pub(super) const FACES: u32 = 5;

/// A VPL as its pass draws it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct PassVpl {
    /// Index in the VPL set.
    pub(super) index: usize,
    /// Position within its pass's slice, counted over the whole walk (also outside the
    /// gathered range), so that the interleaving subsets do not depend on the range.
    pub(super) position: u32,
}

/// The VPLs of `range` that each pass of `slicing` draws, in walk order, with their
/// positions in the whole pass (the CPU gathers' [`PassSlicing`], restricted to the range).
pub(super) fn pass_slices(slicing: &PassSlicing, range: Range<usize>) -> Vec<Vec<PassVpl>> {
    slicing
        .iter()
        .map(|(_, pass)| {
            pass.iter()
                .enumerate()
                .filter(|&(_, &i)| range.contains(&(i as usize)))
                .map(|(position, &i)| PassVpl {
                    index: i as usize,
                    position: position as u32,
                })
                .collect()
        })
        .collect()
}

/// A group of VPLs of one pass: one hemicube render pass, one camera render pass.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Group {
    /// Index of the first VPL (in the uploaded, pass-ordered VPL buffer).
    pub(super) first: u32,
    /// Number of VPLs (their hemicubes fill atlas slots `0..count`).
    pub(super) count: u32,
    /// Draw-table entry of the prepass and the emission.
    pub(super) head: u32,
    /// Draw-table entries of the shading draws.
    pub(super) chunks: Range<u32>,
    /// Whether this is the pass's first group (it adds the emission).
    pub(super) emit: bool,
}

/// The groups and the draw table of one gather.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct DrawPlan {
    /// In pass order; every pass has at least one group (which adds its emission).
    pub(super) groups: Vec<Group>,
    /// One entry per draw instance, as `shade.wgsl` reads it: pass (its camera), first VPL,
    /// VPL count (0 for a group's head), first VPL of the group (atlas slot 0).
    pub(super) draws: Vec<[u32; 4]>,
    /// The most VPLs of a group: the atlas's slots.
    pub(super) per_group: u32,
}

impl DrawPlan {
    /// The plan for passes of `lens[k]` VPLs each, stored pass after pass.
    ///
    /// A fold of the f32 targets can only happen between groups, so a group has at most
    /// `fold_every − 1` shading draws (plus the emission). [`Error::InvalidSetting`] when the
    /// VPLs' hemicube faces cannot be indexed by a `u32` draw instance.
    pub(super) fn new(lens: &[usize], g: &GpuSettings) -> Result<Self> {
        let largest = lens.iter().copied().max().unwrap_or(0);
        let total: usize = lens.iter().sum();
        if total as u64 * u64::from(FACES) > u64::from(u32::MAX) {
            return Err(Error::InvalidSetting {
                name: "vpls",
                reason: format!("{total} VPLs are more than one GPU gather can index"),
            });
        }
        let per_draw = g.vpls_per_draw.max(1);
        let per_group = g.vpls_per_group.min(largest.max(1) as u32).min(
            g.fold_every
                .saturating_sub(1)
                .max(1)
                .saturating_mul(per_draw),
        );
        let per_group = per_group.max(1);
        let mut draws: Vec<[u32; 4]> = Vec::new();
        let mut groups: Vec<Group> = Vec::new();
        let mut start = 0u32;
        for (k, &len) in lens.iter().enumerate() {
            let end = start + len as u32;
            let mut g0 = start;
            loop {
                let g1 = (g0 + per_group).min(end);
                let head = draws.len() as u32;
                draws.push([k as u32, g0, 0, g0]);
                let c0 = draws.len() as u32;
                let mut c = g0;
                while c < g1 {
                    let c1 = (c + per_draw).min(g1);
                    draws.push([k as u32, c, c1 - c, g0]);
                    c = c1;
                }
                groups.push(Group {
                    first: g0,
                    count: g1 - g0,
                    head,
                    chunks: c0..draws.len() as u32,
                    emit: g0 == start,
                });
                g0 = g1;
                if g0 >= end {
                    break;
                }
            }
            start = end;
        }
        Ok(Self {
            groups,
            draws,
            per_group,
        })
    }
}

/// The shadow atlas: a grid of `cols × rows` slots of `3S × S` texels, one hemicube each
/// (`S` = `face`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Atlas {
    /// Side of a hemicube's front face in texels.
    pub(super) face: u32,
    pub(super) cols: u32,
    pub(super) rows: u32,
}

impl Atlas {
    /// The smallest atlas of `slots` hemicubes that is as wide as the texture limit allows.
    /// [`Error::InvalidSetting`] when it does not fit in `max_texture × max_texture`.
    pub(super) fn new(slots: u32, face: u32, max_texture: u32) -> Result<Self> {
        let block = 3 * u64::from(face);
        if face == 0 || block > u64::from(max_texture) {
            return Err(Error::InvalidSetting {
                name: "shadow-size",
                reason: format!(
                    "a hemicube of 3 × {face} texels does not fit the texture limit {max_texture}"
                ),
            });
        }
        let cols = slots.min(max_texture / (3 * face)).max(1);
        let rows = slots.div_ceil(cols);
        if u64::from(rows) * u64::from(face) > u64::from(max_texture) {
            return Err(Error::InvalidSetting {
                name: "vpls-per-group",
                reason: format!(
                    "{slots} hemicubes of {face}² texels do not fit in a {max_texture}×{max_texture} \
                     atlas"
                ),
            });
        }
        Ok(Self { face, cols, rows })
    }

    /// The most hemicubes of `face`² texels that one `max_texture × max_texture` atlas holds.
    pub(super) fn capacity(face: u32, max_texture: u32) -> u32 {
        let cols = u64::from(max_texture) / (3 * u64::from(face.max(1)));
        let rows = u64::from(max_texture) / u64::from(face.max(1));
        (cols * rows).min(u64::from(u32::MAX)) as u32
    }

    /// Width and height in texels.
    pub(super) fn size(&self) -> (u32, u32) {
        (self.cols * 3 * self.face, self.rows * self.face)
    }

    /// Rectangle `(x, y, width, height)` of hemicube face `f` of slot `slot` (as in
    /// `shade.wgsl`'s `face_rect`): the front face, then the upper and lower halves of two
    /// columns holding the four half side faces.
    pub(super) fn face_rect(&self, slot: u32, f: u32) -> Vec4 {
        let s = self.face as f32;
        let bx = (slot % self.cols) as f32 * 3.0 * s;
        let by = (slot / self.cols) as f32 * s;
        match f {
            0 => Vec4::new(bx, by, s, s),
            1 => Vec4::new(bx + s, by, s, 0.5 * s),
            2 => Vec4::new(bx + s, by + 0.5 * s, s, 0.5 * s),
            3 => Vec4::new(bx + 2.0 * s, by, s, 0.5 * s),
            _ => Vec4::new(bx + 2.0 * s, by + 0.5 * s, s, 0.5 * s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gather::pass_of;
    use crate::vpl::{Vpl, VplSet};
    use glam::Vec3;
    use proptest::prelude::*;

    fn settings(per_group: u32, per_draw: u32, fold_every: u32) -> GpuSettings {
        GpuSettings {
            vpls_per_group: per_group,
            vpls_per_draw: per_draw,
            fold_every,
            ..GpuSettings::default()
        }
    }

    /// Checks the plan's invariants for passes of `lens` VPLs.
    fn check_plan(lens: &[usize], g: &GpuSettings) {
        let plan = DrawPlan::new(lens, g).unwrap();
        assert!(plan.per_group >= 1 && plan.per_group <= g.vpls_per_group);
        let total: usize = lens.iter().sum();
        // Each VPL in exactly one shading draw, that of its own pass and group.
        let mut drawn = vec![0u32; total];
        let mut start = 0u32;
        let mut groups = plan.groups.iter().peekable();
        for (k, &len) in lens.iter().enumerate() {
            let end = start + len as u32;
            let mut emits = 0;
            let mut next = start;
            while let Some(grp) = groups.next_if(|grp| plan.draws[grp.head as usize][0] == k as u32)
            {
                assert_eq!(grp.first, next, "groups of a pass are contiguous");
                assert!(grp.count <= plan.per_group);
                assert!(
                    grp.count > 0 || len == 0,
                    "no empty group in a non-empty pass"
                );
                emits += usize::from(grp.emit);
                assert_eq!(grp.emit, grp.first == start);
                assert_eq!(
                    plan.draws[grp.head as usize],
                    [k as u32, grp.first, 0, grp.first]
                );
                assert!(grp.chunks.start == grp.head + 1);
                if g.fold_every > 1 {
                    assert!((grp.chunks.len() as u32) < g.fold_every);
                }
                for c in grp.chunks.clone() {
                    let [pass, first, count, slot0] = plan.draws[c as usize];
                    assert_eq!((pass, slot0), (k as u32, grp.first));
                    assert!(count >= 1 && count <= g.vpls_per_draw);
                    assert!(first >= grp.first && first + count <= grp.first + grp.count);
                    for v in first..first + count {
                        drawn[v as usize] += 1;
                    }
                }
                next = grp.first + grp.count;
            }
            assert_eq!(emits, 1, "pass {k} adds its emission once");
            assert_eq!(next, end, "the groups of pass {k} cover its VPLs");
            start = end;
        }
        assert!(groups.next().is_none());
        assert!(
            drawn.iter().all(|&n| n == 1),
            "every VPL drawn exactly once"
        );
        // Head and chunk entries are the whole table.
        let entries: usize = plan.groups.iter().map(|g| 1 + g.chunks.len()).sum();
        assert_eq!(entries, plan.draws.len());
    }

    #[test]
    fn no_vpls_still_emit_once_per_pass() {
        let plan = DrawPlan::new(&[0, 0, 0], &GpuSettings::default()).unwrap();
        assert_eq!(plan.per_group, 1);
        assert_eq!(plan.groups.len(), 3);
        assert!(
            plan.groups
                .iter()
                .all(|g| g.emit && g.count == 0 && g.chunks.is_empty())
        );
        check_plan(&[0, 0, 0], &GpuSettings::default());
        check_plan(&[], &GpuSettings::default());
    }

    #[test]
    fn one_huge_pass() {
        let g = GpuSettings::default();
        let plan = DrawPlan::new(&[100_000], &g).unwrap();
        assert_eq!(plan.per_group, 64);
        assert_eq!(plan.groups.len(), 100_000usize.div_ceil(64));
        check_plan(&[100_000], &g);
        check_plan(&[0, 100_000, 1], &settings(7, 3, 2));
    }

    #[test]
    fn groups_leave_room_for_the_emission_before_a_fold() {
        // fold_every 3: at most 2 shading draws of 4 VPLs a group.
        let plan = DrawPlan::new(&[20], &settings(64, 4, 3)).unwrap();
        assert_eq!(plan.per_group, 8);
        // fold_every 1: one draw a group (the fold then follows every group).
        let plan = DrawPlan::new(&[20], &settings(64, 4, 1)).unwrap();
        assert_eq!(plan.per_group, 4);
        // Few VPLs: the atlas is no larger than the largest pass.
        let plan = DrawPlan::new(&[3, 5, 2], &settings(64, 4, 256)).unwrap();
        assert_eq!(plan.per_group, 5);
    }

    #[test]
    fn too_many_vpls_is_an_error() {
        let n = (u32::MAX / FACES) as usize + 1;
        assert!(matches!(
            DrawPlan::new(&[n], &GpuSettings::default()),
            Err(Error::InvalidSetting { name: "vpls", .. })
        ));
        assert!(DrawPlan::new(&[n - 1], &settings(64, 64, 256)).is_ok());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn plan_draws_every_vpl_once(
            lens in proptest::collection::vec(0usize..300, 0..6),
            per_group in 1u32..80,
            per_draw in 1u32..40,
            fold_every in 1u32..6,
        ) {
            check_plan(&lens, &settings(per_group, per_draw, fold_every));
        }

        #[test]
        fn atlas_respects_the_texture_limit(
            slots in 1u32..5000,
            half in 1u32..600,
            max_texture in 64u32..16385,
        ) {
            let face = 2 * half;
            match Atlas::new(slots, face, max_texture) {
                Ok(a) => {
                    let (w, h) = a.size();
                    prop_assert!(w <= max_texture && h <= max_texture);
                    prop_assert!(a.cols * a.rows >= slots);
                    // No row more than needed.
                    prop_assert!((a.rows - 1) * a.cols < slots);
                    for slot in [0, slots / 2, slots - 1] {
                        for f in 0..FACES {
                            let r = a.face_rect(slot, f);
                            prop_assert!(r.x >= 0.0 && r.y >= 0.0);
                            prop_assert!(r.x + r.z <= w as f32 && r.y + r.w <= h as f32);
                        }
                    }
                }
                Err(Error::InvalidSetting { .. }) => {
                    // Only when even the widest atlas would be too tall.
                    let cols = (max_texture / (3 * face)).max(1);
                    prop_assert!(
                        3 * face > max_texture
                            || u64::from(slots.div_ceil(cols)) * u64::from(face)
                                > u64::from(max_texture)
                    );
                }
                Err(e) => prop_assert!(false, "unexpected error {e}"),
            }
        }
    }

    #[test]
    fn atlas_faces_tile_their_slots() {
        // Three slots of face 4 in one row: the 15 face rectangles are disjoint and cover the
        // 36 × 4 texels exactly.
        let a = Atlas::new(3, 4, 1000).unwrap();
        assert_eq!((a.cols, a.rows, a.size()), (3, 1, (36, 4)));
        let mut cover = [0u8; 36 * 4];
        for slot in 0..3 {
            for f in 0..FACES {
                let r = a.face_rect(slot, f);
                for y in r.y as usize..(r.y + r.w) as usize {
                    for x in r.x as usize..(r.x + r.z) as usize {
                        cover[y * 36 + x] += 1;
                    }
                }
            }
        }
        assert!(cover.iter().all(|&c| c == 1));
        // A narrow limit wraps the slots into rows.
        let a = Atlas::new(5, 4, 24).unwrap();
        assert_eq!((a.cols, a.rows, a.size()), (2, 3, (24, 12)));
        assert_eq!(a.face_rect(3, 0), Vec4::new(12.0, 4.0, 4.0, 4.0));
        // Six rows of 4 texels fit in 24, seven do not.
        assert_eq!(Atlas::capacity(4, 24), 12);
        assert!(Atlas::new(12, 4, 24).is_ok());
        assert!(matches!(
            Atlas::new(13, 4, 24),
            Err(Error::InvalidSetting {
                name: "vpls-per-group",
                ..
            })
        ));
        assert!(Atlas::new(1, 10, 24).is_err());
    }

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
    fn slices_follow_pass_of_and_count_positions_over_the_walk() {
        // 8 paths, depth 0 for all, depth 1 for 4 of them: N_0 = 8, N_1 = 4.
        let mut v: Vec<Vpl> = (0..8).map(|p| vpl(p, 0)).collect();
        v.extend((0..4).map(|p| vpl(p, 1)));
        let set = VplSet {
            vpls: v,
            depth_counts: vec![8, 4],
            absorption: 0.5,
        };
        let passes = 4;
        let all = pass_slices(&PassSlicing::new(&set, passes).unwrap(), 0..12);
        assert_eq!(all.len(), 4);
        let mut seen = [0usize; 12];
        for (k, slice) in all.iter().enumerate() {
            for (j, pv) in slice.iter().enumerate() {
                let x = &set.vpls[pv.index];
                let n = set.depth_counts[x.depth as usize];
                assert_eq!(pass_of(x.path, n, passes) as usize, k);
                assert_eq!(pv.position as usize, j);
                seen[pv.index] += 1;
            }
            // Path order within a pass.
            assert!(slice.windows(2).all(|w| w[0].index < w[1].index));
        }
        assert!(seen.iter().all(|&s| s == 1));
        // Pass 0: paths 0, 1 at depth 0 and path 0 at depth 1.
        let idx: Vec<usize> = all[0].iter().map(|p| p.index).collect();
        assert_eq!(idx, [0, 1, 8]);
        // A range keeps the positions the whole walk gives.
        let part = pass_slices(&PassSlicing::new(&set, passes).unwrap(), 1..9);
        assert_eq!(part[0], [all[0][1], all[0][2]]);
        assert!(part.iter().flatten().all(|p| (1..9).contains(&p.index)));
        assert_eq!(part.iter().map(Vec::len).sum::<usize>(), 8);
        // More passes than paths: the empty passes stay (they still add the emission).
        let many = pass_slices(&PassSlicing::new(&set, 16).unwrap(), 0..12);
        assert_eq!(many.len(), 16);
        assert_eq!(many.iter().map(Vec::len).sum::<usize>(), 12);
    }

    #[test]
    fn an_empty_range_keeps_every_pass() {
        let set = VplSet {
            vpls: vec![vpl(0, 0), vpl(0, 1)],
            depth_counts: vec![1, 1],
            absorption: 0.5,
        };
        let slicing = PassSlicing::new(&set, 2).unwrap();
        assert_eq!(pass_slices(&slicing, 0..0), vec![Vec::<PassVpl>::new(); 2]);
    }
}
