//! Conservative bounds over a cluster of lights: bounding boxes, orientation cones, and the
//! cluster error bound of Walter et al. (2005, §4.1) — material × clamped geometry term ×
//! cluster intensity — which no light of the cluster can exceed at a given receiver.
//!
//! The cosine bounds use the paper's box trick: to bound the angle between an axis `a` and the
//! directions from a point towards a box, rotate the box into a frame whose z axis is `a`
//! (its rotated bounding box is `|R|·half-extent` around `R·centre`) and bound `z/|v|` over it.

use crate::lighttree::light::Receiver;
use crate::scene::brdf::{Specular, reflect};
use crate::scene::geometry::Aabb;
use glam::Vec3;
use std::f32::consts::PI;

/// Absolute slack added to every cosine bound: the exact contribution is computed in f32 with
/// another sequence of roundings (a few ulps), and a Phong exponent `n` multiplies a cosine's
/// relative error by `n`.
const COS_SLACK: f32 = 4e-6;
/// Relative slack of the final bound, for the roundings of the products.
const BOUND_SLACK: f32 = 1.0 + 1e-4;

/// The angle between two unit vectors, accurate near 0 and π (unlike `acos` of the dot).
#[inline]
pub fn angle_between(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

/// A cone of directions: every direction within `angle` radians of the unit `axis`. The
/// half-angle is kept as an angle, not a cosine: a cosine rounds small angles to 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Unit axis.
    pub axis: Vec3,
    /// Half-angle in radians (`≥ π`: the whole sphere).
    pub angle: f32,
}

impl Cone {
    /// The cone of one direction.
    pub fn direction(axis: Vec3) -> Self {
        Self { axis, angle: 0.0 }
    }

    /// Whether the unit direction `d` lies inside, up to `tol` radians.
    pub fn contains(&self, d: Vec3, tol: f32) -> bool {
        self.angle >= PI || angle_between(self.axis, d) <= self.angle + tol
    }

    /// The smallest cone holding both (the classic two-cone union, as pbrt-v4's
    /// `DirectionCone::Union`), widened by `slack` radians so that rounding never leaves a
    /// direction outside.
    pub fn union(&self, o: &Self, slack: f32) -> Self {
        let (ta, tb) = (self.angle, o.angle);
        if ta >= PI || tb >= PI {
            return Self {
                axis: self.axis,
                angle: PI,
            };
        }
        let td = angle_between(self.axis, o.axis);
        if td + tb <= ta {
            return Self {
                axis: self.axis,
                angle: (ta + slack).min(PI),
            };
        }
        if td + ta <= tb {
            return Self {
                axis: o.axis,
                angle: (tb + slack).min(PI),
            };
        }
        let t = 0.5 * (ta + td + tb);
        if t + slack >= PI {
            return Self {
                axis: self.axis,
                angle: PI,
            };
        }
        // Rotate self.axis towards o.axis by t − ta, in their common plane.
        let w = o.axis - self.axis * self.axis.dot(o.axis);
        let axis = if w.length_squared() > 1e-12 {
            let (s, c) = (t - ta).sin_cos();
            (self.axis * c + w.normalize() * s).normalize()
        } else {
            self.axis
        };
        // The half-angle actually needed around the rounded axis.
        let need = (angle_between(axis, self.axis) + ta).max(angle_between(axis, o.axis) + tb);
        Self {
            axis,
            angle: (need.max(t) + slack).min(PI),
        }
    }
}

/// An axis completed to an orthonormal frame `(t, b, a)`, with the absolute values of the three
/// vectors: what [`max_cos_to_box`] derives from its axis on every call, derived once when the
/// axis is fixed (a receiver's normal or mirror direction, for a whole cut).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisFrame {
    t: Vec3,
    b: Vec3,
    a: Vec3,
    t_abs: Vec3,
    b_abs: Vec3,
    a_abs: Vec3,
}

impl AxisFrame {
    /// The frame of the unit axis `a`.
    #[inline]
    pub fn new(a: Vec3) -> Self {
        let (t, b) = a.any_orthonormal_pair();
        Self {
            t,
            b,
            a,
            t_abs: t.abs(),
            b_abs: b.abs(),
            a_abs: a.abs(),
        }
    }

    /// [`max_cos_to_box`] of this axis over the box `[lo, hi]`.
    ///
    /// ```
    /// use radiosity::lighttree::bounds::{AxisFrame, max_cos_to_box};
    /// use glam::Vec3;
    /// let (a, lo, hi) = (Vec3::Y, Vec3::new(1.0, 1.0, -1.0), Vec3::new(2.0, 3.0, 1.0));
    /// assert_eq!(AxisFrame::new(a).max_cos(lo, hi), max_cos_to_box(a, lo, hi));
    /// ```
    #[inline]
    pub fn max_cos(&self, lo: Vec3, hi: Vec3) -> f32 {
        let c = (lo + hi) * 0.5;
        let h = (hi - lo) * 0.5;
        let rc = Vec3::new(self.t.dot(c), self.b.dot(c), self.a.dot(c));
        let rh = Vec3::new(self.t_abs.dot(h), self.b_abs.dot(h), self.a_abs.dot(h))
            * (1.0 + 4.0 * f32::EPSILON)
            + rc.abs() * (4.0 * f32::EPSILON);
        let (rlo, rhi) = (rc - rh, rc + rh);
        let zmax = rhi.z;
        let min_sq = |l: f32, h: f32| {
            if l <= 0.0 && h >= 0.0 {
                0.0
            } else {
                (l * l).min(h * h)
            }
        };
        let max_sq = |l: f32, h: f32| (l * l).max(h * h);
        let cos = if zmax > 0.0 {
            let s = min_sq(rlo.x, rhi.x) + min_sq(rlo.y, rhi.y);
            zmax / (s + zmax * zmax).sqrt()
        } else {
            let s = max_sq(rlo.x, rhi.x) + max_sq(rlo.y, rhi.y);
            let d = (s + zmax * zmax).sqrt();
            if d > 0.0 { zmax / d } else { 1.0 }
        };
        if cos.is_nan() {
            1.0
        } else {
            (cos + COS_SLACK).min(1.0)
        }
    }
}

/// An upper bound on `a·v/|v|` over the vectors `v` of the box `[lo, hi]`, in `[−1, 1]` (1 when
/// the box holds the origin: no direction is excluded).
#[inline]
pub fn max_cos_to_box(a: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    AxisFrame::new(a).max_cos(lo, hi)
}

/// Upper bound on `cos θ_y = n_y·(x − y)/|x − y|` over the lights `y` in `bx` whose normals lie
/// in `cone` (the angle to the directions towards `x`, less the cone's half-angle), at least 0.
#[inline]
pub fn cone_cos_bound(cone: &Cone, bx: &Aabb, x: Vec3) -> f32 {
    if cone.angle >= PI {
        return 1.0;
    }
    let cd = max_cos_to_box(cone.axis, x - bx.max, x - bx.min);
    let (sc, cc) = cone.angle.sin_cos();
    if cd >= cc {
        return 1.0;
    }
    // cos(θ_d − θ_c) with θ_d > θ_c.
    let sd = (1.0 - cd * cd).max(0.0).sqrt();
    (cd * cc + sd * sc + COS_SLACK).clamp(0.0, 1.0)
}

/// The receiver's side of every cluster bound, derived once per receiver: the frames of its
/// normal and of its mirror direction (for a glossy lobe), and its Lambertian term. A cut
/// bounds hundreds of clusters at one receiver, and these would otherwise be derived again
/// for each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReceiverBounds {
    position: Vec3,
    normal: AxisFrame,
    /// Whether the receiver is seen from its front (else nothing lights it).
    facing: bool,
    diffuse: Vec3,
    /// The mirror direction's frame, `ρs` and the exponent `n`, and `(n + 2)/(2π)`.
    glossy: Option<(AxisFrame, Vec3, f32, f32)>,
}

impl ReceiverBounds {
    /// The bounds' view of `rx`.
    ///
    /// ```
    /// use radiosity::scene::brdf::Brdf;
    /// use radiosity::lighttree::bounds::{Cone, ReceiverBounds, cluster_bound};
    /// use radiosity::scene::geometry::Aabb;
    /// use radiosity::lighttree::Receiver;
    /// use glam::Vec3;
    /// let rx = Receiver { position: Vec3::ZERO, normal: Vec3::Y, wo: Vec3::Y,
    ///     brdf: Brdf::lambertian(Vec3::splat(0.5)) };
    /// let (bx, cone) = (Aabb { min: Vec3::new(-1.0, 2.0, -1.0), max: Vec3::new(1.0, 2.5, 1.0) },
    ///     Cone { axis: -Vec3::Y, angle: 0.3 });
    /// let b = ReceiverBounds::new(&rx).cluster_bound(&bx, &cone, Vec3::ONE, f32::INFINITY);
    /// assert_eq!(b, cluster_bound(&rx, &bx, &cone, Vec3::ONE, f32::INFINITY));
    /// ```
    #[inline]
    pub fn new(rx: &Receiver) -> Self {
        let glossy = match rx.brdf.specular {
            Specular::Glossy {
                reflectance,
                exponent,
            } => Some((
                AxisFrame::new(reflect(rx.wo, rx.normal)),
                reflectance,
                exponent,
                (exponent + 2.0) / (2.0 * PI),
            )),
            _ => None,
        };
        Self {
            position: rx.position,
            normal: AxisFrame::new(rx.normal),
            facing: rx.normal.dot(rx.wo) > 0.0,
            diffuse: rx.brdf.diffuse * (1.0 / PI),
            glossy,
        }
    }

    /// An upper bound on `f_x(ω_i, ω_o)` (per channel) and on `cos θ_x`, over the directions
    /// `ω_i` from the receiver towards the box ([`receiver_bound`]).
    #[inline]
    pub fn material(&self, bx: &Aabb) -> (Vec3, f32) {
        let (lo, hi) = (bx.min - self.position, bx.max - self.position);
        let cos_x = self.normal.max_cos(lo, hi).max(0.0);
        if cos_x <= 0.0 || !self.facing {
            return (Vec3::ZERO, 0.0);
        }
        let mut f = self.diffuse;
        if let Some((frame, reflectance, exponent, norm)) = self.glossy {
            // cos α = reflect(ω_o)·ω_i, bounded over the box like any cosine.
            let ca = frame.max_cos(lo, hi);
            if ca > 0.0 {
                f += reflectance * (norm * ca.powf(exponent));
            }
        }
        (f, cos_x)
    }

    /// The material bound and both cosine bounds towards the box, or `None` where one of
    /// them rules out any light: what the cluster bound and the importance share.
    #[inline]
    fn factors(&self, bx: &Aabb, cone: &Cone) -> Option<(Vec3, f32, f32)> {
        let (f, cos_x) = self.material(bx);
        if cos_x <= 0.0 || f == Vec3::ZERO {
            return None;
        }
        let cos_y = cone_cos_bound(cone, bx, self.position);
        (cos_y > 0.0).then_some((f, cos_x, cos_y))
    }

    /// [`cluster_bound`] at this receiver.
    #[inline]
    pub fn cluster_bound(&self, bx: &Aabb, cone: &Cone, intensity: Vec3, clamp: f32) -> Vec3 {
        let Some((f, cos_x, cos_y)) = self.factors(bx, cone) else {
            return Vec3::ZERO;
        };
        let d2 = bx.distance_squared(self.position);
        let g = if d2 > 0.0 {
            (cos_x * cos_y / d2).min(clamp)
        } else {
            clamp
        };
        f * intensity * (g * BOUND_SLACK)
    }

    /// [`importance`] at this receiver.
    #[inline]
    pub fn importance(&self, bx: &Aabb, cone: &Cone, intensity: Vec3, clamp: f32) -> f64 {
        let Some((f, cos_x, cos_y)) = self.factors(bx, cone) else {
            return 0.0;
        };
        let d2 = f64::from(bx.centre().distance_squared(self.position))
            .max(f64::from(bx.half_diagonal_squared()))
            .max(1e-30);
        let g = (f64::from(cos_x) * f64::from(cos_y) / d2).min(f64::from(clamp));
        let fi = f * intensity;
        f64::from(fi.x + fi.y + fi.z) * g
    }
}

/// The receiver's part of a cluster bound: an upper bound on `f_x(ω_i, ω_o)` (per channel) and
/// on `cos θ_x`, over the directions `ω_i` from the receiver towards the box.
#[inline]
pub fn receiver_bound(rx: &Receiver, bx: &Aabb) -> (Vec3, f32) {
    ReceiverBounds::new(rx).material(bx)
}

/// Walter et al.'s cluster error bound at `rx`: per channel, no light `y` of the cluster (box
/// `bx`, normals in `cone`, intensity bounds summing to `intensity`) contributes more, and
/// neither does their sum: `f_max ⊙ intensity · min(cos_x,max · cos_y,max / d_min², clamp)`.
#[inline]
pub fn cluster_bound(rx: &Receiver, bx: &Aabb, cone: &Cone, intensity: Vec3, clamp: f32) -> Vec3 {
    ReceiverBounds::new(rx).cluster_bound(bx, cone, intensity, clamp)
}

/// Yuksel's importance of a cluster for stochastic selection: the bound's material and cosine
/// factors over a *typical* rather than the smallest distance, `max(d_centre², r²)` (`r`: half
/// diagonal), so that clusters holding the receiver do not all weigh the clamp. Zero only
/// where [`cluster_bound`] is zero, so sampling by it stays unbiased.
#[inline]
pub fn importance(rx: &Receiver, bx: &Aabb, cone: &Cone, intensity: Vec3, clamp: f32) -> f64 {
    ReceiverBounds::new(rx).importance(bx, cone, intensity, clamp)
}
