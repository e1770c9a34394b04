//! The unshadowed light of a pass's VPLs at a shading point: the control variate of the
//! interleaving filter ([`super::interleave`]). It is the VPL sum without its shadow rays, so
//! it costs one geometry term per VPL, and every VPL of the pass is summed at every pixel that
//! gathers one subset: the one loop of a gather that touches every VPL at every pixel. The
//! VPLs are therefore stored as structure of arrays and summed eight lanes at a time (AVX2
//! where the CPU has it), in f32 blocks added into f64, so that `10^6` VPLs in a pass do not
//! drift.

use super::vpl_sum::GatherVpl;
use crate::scene::SurfaceHit;
use glam::{DVec3, Vec3};

/// Lanes of the kernel: one AVX2 register of f32.
const LANES: usize = 8;
/// VPLs summed in f32 before the block is added into the f64 sums.
const BLOCK: usize = 256;

/// The VPLs of one pass, every subset's in turn, as structure of arrays padded to whole lanes
/// (padding VPLs have zero power and face away).
#[derive(Clone, Debug, Default)]
pub(crate) struct UnshadowedPass {
    pos: [Vec<f32>; 3],
    normal: [Vec<f32>; 3],
    power: [Vec<f32>; 3],
    subset: Vec<u32>,
    subsets: usize,
}

impl UnshadowedPass {
    /// One pass's subsets (powers scaled by the subset count, as the gather's).
    pub(crate) fn new(pass: &[Vec<GatherVpl>]) -> Self {
        let mut p = Self {
            subsets: pass.len(),
            ..Self::default()
        };
        let n: usize = pass.iter().map(Vec::len).sum();
        let padded = n.div_ceil(LANES) * LANES;
        for a in p.pos.iter_mut().chain(&mut p.normal).chain(&mut p.power) {
            a.reserve(padded);
        }
        p.subset.reserve(padded);
        for (j, slice) in pass.iter().enumerate() {
            for v in slice {
                p.push(v.position, v.normal, v.power, j as u32);
            }
        }
        while p.subset.len() < padded {
            p.push(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, u32::MAX);
        }
        p
    }

    fn push(&mut self, pos: Vec3, normal: Vec3, power: Vec3, subset: u32) {
        for k in 0..3 {
            self.pos[k].push(pos[k]);
            self.normal[k].push(normal[k]);
            self.power[k].push(power[k]);
        }
        self.subset.push(subset);
    }

    /// At a Lambertian hit with BRDF `f` (`ρ/π²`, the VPL intensity's `1/π` included): the
    /// unshadowed light `f · Σ power · min(G, bound)` of the whole pass (true powers) and of
    /// subset `own` alone (its powers scaled by the subset count), in the units of the
    /// gathered light.
    pub(crate) fn sums(&self, hit: &SurfaceHit, f: Vec3, own: usize, bound: f32) -> (DVec3, DVec3) {
        let (all, mine) = self.dispatch(hit.position, hit.normal, own as u32, bound);
        let f = f.as_dvec3();
        (f * all / self.subsets.max(1) as f64, f * mine)
    }

    fn dispatch(&self, x: Vec3, n: Vec3, own: u32, bound: f32) -> (DVec3, DVec3) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU was just checked to support AVX2, the only requirement of
                // the target-feature function.
                return unsafe { self.sums_avx2(x, n, own, bound) };
            }
        }
        self.sums_lanes(x, n, own, bound)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sums_avx2(&self, x: Vec3, n: Vec3, own: u32, bound: f32) -> (DVec3, DVec3) {
        self.sums_lanes(x, n, own, bound)
    }

    /// The kernel, written lane-wise so that it vectorises: `Σ power · min(G, bound)` over
    /// the VPLs that face the point and that it faces (`G = cosθ_x cosθ_y / r²`), for every
    /// VPL and for those of subset `own`.
    #[inline(always)]
    fn sums_lanes(&self, x: Vec3, n: Vec3, own: u32, bound: f32) -> (DVec3, DVec3) {
        let (mut all, mut mine) = (DVec3::ZERO, DVec3::ZERO);
        let len = self.subset.len();
        let [px, py, pz] = &self.pos;
        let [nx, ny, nz] = &self.normal;
        let [pr, pg, pb] = &self.power;
        let mut start = 0;
        while start < len {
            let end = (start + BLOCK).min(len);
            let mut acc = [[0.0f32; LANES]; 6];
            for c in (start..end).step_by(LANES) {
                // Whole lanes always exist (the arrays are padded); the fallbacks are never taken.
                let lanes = |a: &[f32]| -> [f32; LANES] {
                    a.get(c..c + LANES)
                        .and_then(|s| s.try_into().ok())
                        .unwrap_or([0.0; LANES])
                };
                let (px, py, pz) = (lanes(px), lanes(py), lanes(pz));
                let (nx, ny, nz) = (lanes(nx), lanes(ny), lanes(nz));
                let (pr, pg, pb) = (lanes(pr), lanes(pg), lanes(pb));
                let subset: [u32; LANES] = self
                    .subset
                    .get(c..c + LANES)
                    .and_then(|s| s.try_into().ok())
                    .unwrap_or([u32::MAX; LANES]);
                for l in 0..LANES {
                    let (dx, dy, dz) = (px[l] - x.x, py[l] - x.y, pz[l] - x.z);
                    let cx = n.x * dx + n.y * dy + n.z * dz;
                    let cy = -(nx[l] * dx + ny[l] * dy + nz[l] * dz);
                    let r2 = dx * dx + dy * dy + dz * dz;
                    // (cx/r²)(cy/r²) as the gather's: r⁴ would underflow first.
                    let inv = 1.0 / r2;
                    let g = (cx * inv) * (cy * inv);
                    // Facing each other, and not coincident (then g is not finite).
                    let ok = cx > 0.0 && cy > 0.0 && g < f32::INFINITY;
                    let gc = if ok { g.min(bound) } else { 0.0 };
                    let gm = if subset[l] == own { gc } else { 0.0 };
                    acc[0][l] += pr[l] * gc;
                    acc[1][l] += pg[l] * gc;
                    acc[2][l] += pb[l] * gc;
                    acc[3][l] += pr[l] * gm;
                    acc[4][l] += pg[l] * gm;
                    acc[5][l] += pb[l] * gm;
                }
            }
            let lane_sum = |a: &[f32; LANES]| a.iter().map(|&v| f64::from(v)).sum::<f64>();
            all += DVec3::new(lane_sum(&acc[0]), lane_sum(&acc[1]), lane_sum(&acc[2]));
            mine += DVec3::new(lane_sum(&acc[3]), lane_sum(&acc[4]), lane_sum(&acc[5]));
            start = end;
        }
        (all, mine)
    }
}

/// Every pass's [`UnshadowedPass`].
pub(crate) fn unshadowed_passes(slices: &[Vec<Vec<GatherVpl>>]) -> Vec<UnshadowedPass> {
    slices.iter().map(|p| UnshadowedPass::new(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar definition, in f64.
    fn brute(pass: &[Vec<GatherVpl>], x: Vec3, n: Vec3, own: usize, bound: f32) -> (DVec3, DVec3) {
        let (mut all, mut mine) = (DVec3::ZERO, DVec3::ZERO);
        for (j, slice) in pass.iter().enumerate() {
            for v in slice {
                let d = (v.position - x).as_dvec3();
                let cx = n.as_dvec3().dot(d);
                let cy = -v.normal.as_dvec3().dot(d);
                if cx <= 0.0 || cy <= 0.0 {
                    continue;
                }
                let r2 = d.length_squared();
                let g = ((cx / r2) * (cy / r2)).min(f64::from(bound));
                all += v.power.as_dvec3() * g;
                if j == own {
                    mine += v.power.as_dvec3() * g;
                }
            }
        }
        (all / pass.len() as f64, mine)
    }

    fn hit(x: Vec3, n: Vec3) -> SurfaceHit {
        SurfaceHit {
            position: x,
            normal: n,
            front_face: true,
            t: 1.0,
            triangle: 0,
            material: 0,
        }
    }

    #[test]
    fn the_lane_sums_are_the_scalar_sums_with_the_clamp_facing_and_coincident_vpls() {
        // Four subsets of VPLs around a floor point: above and facing it, below it, facing
        // away, one on the point itself, and two close enough for the clamp; 1,000 of them,
        // so several blocks and a ragged last lane group.
        let x = Vec3::new(0.5, 0.0, -0.25);
        let mut pass = vec![Vec::new(); 4];
        for i in 0..1000u32 {
            let t = i as f32 * 0.618_034;
            let (s, c) = t.sin_cos();
            let position = match i % 7 {
                0 => x,
                1 => x + Vec3::new(0.01 * c, 0.005, 0.01 * s),
                2 => x + Vec3::new(c, -0.5, s),
                _ => x + Vec3::new(2.0 * c, 1.0 + (t * 0.1).fract(), 2.0 * s),
            };
            let normal = if i % 5 == 0 {
                Vec3::Y
            } else {
                (x - position).normalize_or(Vec3::NEG_Y)
            };
            pass[(i % 4) as usize].push(GatherVpl {
                position,
                normal,
                power: Vec3::new(1.0, 0.5, 0.25) * (1.0 + (i % 3) as f32),
            });
        }
        let soa = UnshadowedPass::new(&pass);
        assert_eq!(soa.subset.len() % LANES, 0);
        let f = Vec3::new(0.7, 0.6, 0.5);
        for (own, bound) in [(0, f32::INFINITY), (3, 10.0), (1, 0.1)] {
            let (all, mine) = soa.sums(&hit(x, Vec3::Y), f, own, bound);
            let (ba, bm) = brute(&pass, x, Vec3::Y, own, bound);
            let (ba, bm) = (ba * f.as_dvec3(), bm * f.as_dvec3());
            assert!(ba.min_element() > 0.0 && bm.min_element() > 0.0);
            for (got, want) in [(all, ba), (mine, bm)] {
                let err = ((got - want) / want).abs().max_element();
                assert!(
                    err < 1e-5,
                    "own {own}, bound {bound}: {got} vs {want} ({err:e})"
                );
            }
        }
        // An empty pass sums to zero.
        let empty = UnshadowedPass::new(&[Vec::new(), Vec::new()]);
        assert_eq!(
            empty.sums(&hit(x, Vec3::Y), f, 0, 1.0),
            (DVec3::ZERO, DVec3::ZERO)
        );
    }
}
