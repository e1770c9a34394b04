//! Small geometric value types shared by the BVH, the walk and the integrators:
//! rays, axis-aligned boxes, orthonormal frames and the geometry term.

use glam::Vec3;

/// A ray `origin + t·dir`; `dir` need not be normalised (shadow rays use the segment
/// vector, so `t = 1` is the far end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction (any length > 0).
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// An axis-aligned bounding box; the empty box has `min = +inf`, `max = -inf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// Grows the box to contain `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// The smallest box containing both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Edge lengths (zero or negative for an empty box).
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// Length of the diagonal: the scene's size scale.
    pub fn diagonal(&self) -> f32 {
        self.extent().max(Vec3::ZERO).length()
    }

    /// Half the surface area (the SAH only needs ratios); 0 for an empty box.
    pub fn half_area(&self) -> f32 {
        let e = self.extent();
        if e.x < 0.0 || e.y < 0.0 || e.z < 0.0 {
            return 0.0;
        }
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    /// Largest absolute coordinate of the box: floating-point error in positions scales with it.
    pub fn max_abs(&self) -> f32 {
        self.min.abs().max(self.max.abs()).max_element()
    }

    /// The box of one point.
    pub fn point(p: Vec3) -> Self {
        Self { min: p, max: p }
    }

    /// Whether `p` lies inside (boundary included).
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Squared distance from `p` to the box (zero inside).
    #[inline]
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        let d = (self.min - p).max(p - self.max).max(Vec3::ZERO);
        d.length_squared()
    }

    /// The centre.
    pub fn centre(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Squared half diagonal.
    pub fn half_diagonal_squared(&self) -> f32 {
        ((self.max - self.min) * 0.5).length_squared()
    }
}

/// An orthonormal frame around a unit normal, used to map local (z-up) directions
/// from the hemisphere warps into world space.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    t: Vec3,
    b: Vec3,
    n: Vec3,
}

impl Frame {
    /// A frame with `n` (unit length) as its z axis.
    pub fn from_normal(n: Vec3) -> Self {
        let (t, b) = n.any_orthonormal_pair();
        Self { t, b, n }
    }

    /// Maps a local direction (z along the normal) to world space.
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

/// The unclamped geometry term `cosθx·cosθy / r²` between point `x` with unit normal `nx`
/// and point `y` with unit normal `ny`, counting only the sides that face each other
/// (zero if either faces away).
///
/// It is symmetric in its two endpoints, the reciprocity that makes light transport
/// between two surface points independent of direction:
/// ```
/// use glam::Vec3;
/// use radiosity::scene::geometry::geometry_term;
/// let (x, nx) = (Vec3::ZERO, Vec3::Y);
/// let (y, ny) = (Vec3::new(1.0, 2.0, 0.0), Vec3::new(0.0, -1.0, 0.0));
/// assert_eq!(geometry_term(x, nx, y, ny), geometry_term(y, ny, x, nx));
/// // Two facing points at distance 2 along their normals: 1·1 / 4.
/// assert_eq!(geometry_term(Vec3::ZERO, Vec3::Y, 2.0 * Vec3::Y, -Vec3::Y), 0.25);
/// ```
pub fn geometry_term(x: Vec3, nx: Vec3, y: Vec3, ny: Vec3) -> f32 {
    let d = y - x;
    let r2 = d.length_squared();
    if r2 <= 0.0 || !r2.is_finite() {
        return 0.0;
    }
    // cos·cos/r² = (nx·d)(−ny·d)/r⁴: one division, no square root.
    let cx = nx.dot(d);
    let cy = -ny.dot(d);
    if cx <= 0.0 || cy <= 0.0 {
        return 0.0;
    }
    (cx * cy) / (r2 * r2)
}

/// A ray origin moved off the surface at `p` along the normal `n` by `eps`, onto the side
/// `towards` points to. Offsetting along the normal (not along the ray) keeps grazing
/// rays from re-hitting their own surface however small the angle.
pub fn offset_origin(p: Vec3, n: Vec3, towards: Vec3, eps: f32) -> Vec3 {
    if n.dot(towards) >= 0.0 {
        p + n * eps
    } else {
        p - n * eps
    }
}

/// Mean of the three components (the channel mean of a colour).
pub(crate) fn mean3(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

/// What the integrators need of a triangle besides its vertices.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriInfo {
    pub(crate) normal: Vec3,
    pub(crate) area: f32,
    pub(crate) material: u32,
    pub(crate) mesh: u32,
}
