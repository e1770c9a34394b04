//! Test integrands with known integrals over `[0,1)^d`, for measuring convergence rates.
//!
//! * Genz's six families ([`GenzFamily`]): oscillatory, product peak, corner peak, Gaussian,
//!   C0 (continuous, kinked) and discontinuous, in any dimension, with parameters drawn from a
//!   seed and normalised so that `Σ a_i` equals the family's difficulty ([`GenzFamily::difficulty`]).
//! * Indicators in 2-D: a disc, a triangle and a half-plane clipped to the unit square (the last
//!   is a pixel crossed by an edge: its integral is the pixel's exact coverage).
//!
//! Every integrand's exact value is computed in closed form, except the corner peak's, which is
//! reduced to a one-dimensional integral of a positive, analytic function (see
//! [`Integrand::exact`]): the textbook inclusion–exclusion formula has `2^d` alternating terms
//! and loses every digit long before `d = 32`.
//!
//! ```
//! use sampling::cubature::integrands::{GenzFamily, Integrand};
//! let f = Integrand::genz(GenzFamily::Gaussian, 4, 7).unwrap();
//! assert_eq!(f.dims(), 4);
//! let disc = Integrand::disc([0.5, 0.5], 0.25).unwrap();
//! assert!((disc.exact() - std::f64::consts::PI / 16.0).abs() < 1e-15);
//! assert_eq!(disc.eval(&[0.5, 0.5]), 1.0);
//! ```

use crate::{Error, Result};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use statrs::function::erf::erf;
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// Genz's test families (Genz 1984/1987), named as in his test package.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GenzFamily {
    /// `cos(2π u_1 + Σ a_i x_i)`: smooth, oscillating.
    Oscillatory,
    /// `Π 1 / (a_i^{-2} + (x_i − u_i)^2)`: smooth, one peak.
    ProductPeak,
    /// `(1 + Σ a_i x_i)^{−(d+1)}`: smooth, peak at the origin corner.
    CornerPeak,
    /// `exp(−Σ a_i² (x_i − u_i)²)`: smooth.
    Gaussian,
    /// `exp(−Σ a_i |x_i − u_i|)`: continuous, with kinks (C0).
    C0,
    /// `exp(Σ a_i x_i)` for `x_1 ≤ u_1, x_2 ≤ u_2`, else 0: discontinuous.
    Discontinuous,
}

impl GenzFamily {
    /// All families, in the order of [`GenzFamily::NAMES`].
    pub const ALL: [GenzFamily; 6] = [
        GenzFamily::Oscillatory,
        GenzFamily::ProductPeak,
        GenzFamily::CornerPeak,
        GenzFamily::Gaussian,
        GenzFamily::C0,
        GenzFamily::Discontinuous,
    ];
    /// The names [`FromStr`] accepts.
    pub const NAMES: [&'static str; 6] = [
        "oscillatory",
        "product-peak",
        "corner-peak",
        "gaussian",
        "c0",
        "discontinuous",
    ];

    /// The name.
    pub fn name(self) -> &'static str {
        let i = Self::ALL.iter().position(|&f| f == self).unwrap_or(0);
        Self::NAMES[i]
    }

    /// `Σ a_i` of the family: the difficulties commonly used with Genz's package
    /// (9.0, 7.25, 1.85, 7.03, 20.4, 4.3). Keeping the sum fixed as `d` grows keeps the
    /// integrands' variation bounded, so they stay meaningful tests in 32 dimensions.
    pub fn difficulty(self) -> f64 {
        match self {
            GenzFamily::Oscillatory => 9.0,
            GenzFamily::ProductPeak => 7.25,
            GenzFamily::CornerPeak => 1.85,
            GenzFamily::Gaussian => 7.03,
            GenzFamily::C0 => 20.4,
            GenzFamily::Discontinuous => 4.3,
        }
    }

    /// Whether the family is infinitely differentiable (the QMC theory of `O(N^{-1})` and,
    /// for scrambled nets, `O(N^{-3/2})` applies).
    pub fn is_smooth(self) -> bool {
        !matches!(self, GenzFamily::C0 | GenzFamily::Discontinuous)
    }
}

impl fmt::Display for GenzFamily {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for GenzFamily {
    type Err = Error;
    /// ```
    /// use sampling::cubature::integrands::GenzFamily;
    /// assert_eq!("c0".parse::<GenzFamily>().unwrap(), GenzFamily::C0);
    /// assert!("c1".parse::<GenzFamily>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        Self::NAMES
            .iter()
            .position(|&n| n == s)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| {
                Error::InvalidParameter(format!(
                    "unknown Genz family '{s}' (expected one of: {})",
                    Self::NAMES.join(", ")
                ))
            })
    }
}

/// An integrand on `[0,1)^d` with its exact integral.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrand {
    /// A Genz family with its parameters `a` (scales) and `u` (shifts).
    Genz {
        /// The family.
        family: GenzFamily,
        /// Scale parameters, positive, summing to [`GenzFamily::difficulty`].
        a: Vec<f64>,
        /// Shift parameters in `[0, 1)`.
        u: Vec<f64>,
    },
    /// The indicator of the disc `|x − center| < radius` (must lie inside the unit square).
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// The indicator of a triangle inside the unit square.
    Triangle {
        /// Vertices.
        vertices: [[f64; 2]; 3],
    },
    /// The indicator of the half-plane `n · (x − p) ≤ 0` with `n = (cos θ, sin θ)`, over the
    /// unit square: a pixel crossed by a straight edge.
    HalfPlane {
        /// A point of the edge.
        point: [f64; 2],
        /// Direction of the outward normal, radians.
        angle: f64,
    },
}

impl Integrand {
    /// A member of `family` in `dims` dimensions with parameters drawn from `seed`:
    /// `u_i` uniform in `[0,1)`, `a_i ∝ w_i` with `w_i` uniform in `[0.1, 1)`, scaled so that
    /// `Σ a_i` is the family's difficulty. The oscillatory family uses `u_1 = 0`, so its
    /// integral is `cos(Σa/2) Π sinc(a_i/2)`.
    pub fn genz(family: GenzFamily, dims: usize, seed: u64) -> Result<Self> {
        if dims == 0 {
            return Err(Error::ZeroDimensions);
        }
        let mut rng = SmallRng::seed_from_u64(seed ^ 0x6765_6e7a_0000_0000);
        let w: Vec<f64> = (0..dims).map(|_| rng.random_range(0.1..1.0)).collect();
        let sum: f64 = w.iter().sum();
        let a: Vec<f64> = w.iter().map(|w| w / sum * family.difficulty()).collect();
        let mut u: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
        if family == GenzFamily::Oscillatory {
            u[0] = 0.0;
        }
        if family == GenzFamily::Discontinuous {
            // Keep the discontinuities inside the cube, away from its faces, so that they matter.
            for x in u.iter_mut().take(2) {
                *x = 0.2 + 0.6 * *x;
            }
        }
        Ok(Integrand::Genz { family, a, u })
    }

    /// The indicator of a disc, which must lie inside the unit square (so that its integral is `πr²`).
    pub fn disc(center: [f64; 2], radius: f64) -> Result<Self> {
        let inside = center
            .iter()
            .all(|&c| c.is_finite() && c - radius >= 0.0 && c + radius <= 1.0);
        if radius.is_nan() || radius <= 0.0 || !inside {
            return Err(Error::InvalidParameter(format!(
                "the disc at {center:?} with radius {radius} is not a non-empty disc inside the unit square"
            )));
        }
        Ok(Integrand::Disc { center, radius })
    }

    /// The indicator of a triangle, which must lie inside the unit square and have positive area.
    pub fn triangle(vertices: [[f64; 2]; 3]) -> Result<Self> {
        let inside = vertices.iter().flatten().all(|&c| (0.0..=1.0).contains(&c));
        let t = Integrand::Triangle { vertices };
        if !inside || t.exact().is_nan() || t.exact() <= 1e-12 {
            return Err(Error::InvalidParameter(format!(
                "the triangle {vertices:?} is not a non-degenerate triangle inside the unit square"
            )));
        }
        Ok(t)
    }

    /// The half-plane indicator `n·(x − point) ≤ 0`, `n = (cos angle, sin angle)`; `point` must
    /// be inside the unit square, so the edge crosses the pixel.
    pub fn half_plane(point: [f64; 2], angle: f64) -> Result<Self> {
        if !point.iter().all(|c| (0.0..=1.0).contains(c)) || !angle.is_finite() {
            return Err(Error::InvalidParameter(format!(
                "the edge through {point:?} at angle {angle} does not cross the unit square"
            )));
        }
        Ok(Integrand::HalfPlane { point, angle })
    }

    /// A pixel crossed by a random edge: `point` uniform in the square, `angle` uniform in `[0, 2π)`.
    pub fn random_edge(seed: u64) -> Self {
        let mut rng = SmallRng::seed_from_u64(seed ^ 0x6564_6765_0000_0000);
        Integrand::HalfPlane {
            point: [rng.random(), rng.random()],
            angle: rng.random::<f64>() * 2.0 * PI,
        }
    }

    /// The number of coordinates the integrand reads.
    pub fn dims(&self) -> usize {
        match self {
            Integrand::Genz { a, .. } => a.len(),
            _ => 2,
        }
    }

    /// Whether the integrand is smooth (see [`GenzFamily::is_smooth`]); indicators are not.
    pub fn is_smooth(&self) -> bool {
        matches!(self, Integrand::Genz { family, .. } if family.is_smooth())
    }

    /// A short name, e.g. `gaussian-d8` or `disc`.
    pub fn name(&self) -> String {
        match self {
            Integrand::Genz { family, a, .. } => format!("{family}-d{}", a.len()),
            Integrand::Disc { .. } => "disc".into(),
            Integrand::Triangle { .. } => "triangle".into(),
            Integrand::HalfPlane { .. } => "edge".into(),
        }
    }

    /// `f(x)`. `x` must have at least [`Integrand::dims`] coordinates (extra ones are ignored).
    ///
    /// # Panics
    /// If `x` is shorter than [`Integrand::dims`].
    #[inline]
    pub fn eval(&self, x: &[f64]) -> f64 {
        match self {
            Integrand::Genz { family, a, u } => {
                let x = &x[..a.len()];
                match family {
                    GenzFamily::Oscillatory => {
                        (2.0 * PI * u[0] + a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()).cos()
                    }
                    GenzFamily::ProductPeak => a
                        .iter()
                        .zip(u)
                        .zip(x)
                        .map(|((a, u), x)| 1.0 / (a.powi(-2) + (x - u).powi(2)))
                        .product(),
                    GenzFamily::CornerPeak => {
                        let s: f64 = a.iter().zip(x).map(|(a, x)| a * x).sum();
                        (1.0 + s).powi(-(a.len() as i32 + 1))
                    }
                    GenzFamily::Gaussian => (-a
                        .iter()
                        .zip(u)
                        .zip(x)
                        .map(|((a, u), x)| (a * (x - u)).powi(2))
                        .sum::<f64>())
                    .exp(),
                    GenzFamily::C0 => (-a
                        .iter()
                        .zip(u)
                        .zip(x)
                        .map(|((a, u), x)| a * (x - u).abs())
                        .sum::<f64>())
                    .exp(),
                    GenzFamily::Discontinuous => {
                        if x[0] > u[0] || (x.len() > 1 && x[1] > u[1]) {
                            0.0
                        } else {
                            a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>().exp()
                        }
                    }
                }
            }
            Integrand::Disc { center, radius } => {
                let (dx, dy) = (x[0] - center[0], x[1] - center[1]);
                f64::from(u8::from(dx * dx + dy * dy < radius * radius))
            }
            Integrand::Triangle {
                vertices: [p, q, r],
            } => {
                // Inside when the point is on the same side of all three edges (either orientation).
                let e = |a: &[f64; 2], b: &[f64; 2]| {
                    (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0])
                };
                let (s1, s2, s3) = (e(p, q), e(q, r), e(r, p));
                let inside =
                    (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) || (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0);
                f64::from(u8::from(inside))
            }
            Integrand::HalfPlane { point, angle } => {
                let (s, c) = angle.sin_cos();
                f64::from(u8::from(
                    c * (x[0] - point[0]) + s * (x[1] - point[1]) <= 0.0,
                ))
            }
        }
    }

    /// The scale relative errors are measured against: `|exact|`, except for the oscillatory
    /// family, whose integral `cos(2πu_1 + Σa/2) Π sinc(a_i/2)` can come arbitrarily close to
    /// zero for a given draw of `a` (in 2-D with `Σ a = 9` it is −0.003 for some seeds), which
    /// would make "relative error" measure the draw rather than the method. There it is the
    /// integrand's L2 norm `(∫ f²)^{1/2}`, in closed form.
    ///
    /// ```
    /// use sampling::cubature::integrands::{GenzFamily, Integrand};
    /// let g = Integrand::genz(GenzFamily::Gaussian, 3, 1).unwrap();
    /// assert_eq!(g.error_scale(), g.exact().abs());
    /// let o = Integrand::genz(GenzFamily::Oscillatory, 2, 1).unwrap();
    /// assert!(o.error_scale() > 0.3 && o.error_scale() <= 1.0);
    /// ```
    pub fn error_scale(&self) -> f64 {
        match self {
            Integrand::Genz {
                family: GenzFamily::Oscillatory,
                a,
                u,
            } => {
                // cos² θ = (1 + cos 2θ)/2, and ∫ cos(2θ) is the oscillatory integral with 2a.
                let phase = 4.0 * PI * u[0] + a.iter().sum::<f64>();
                (0.5 + 0.5 * phase.cos() * a.iter().map(|&a| sinc(a)).product::<f64>()).sqrt()
            }
            _ => self.exact().abs(),
        }
    }

    /// The exact integral over `[0,1)^d`.
    ///
    /// For the corner peak, `(1+s)^{−(d+1)} = (1/d!) ∫_0^∞ t^d e^{−t(1+s)} dt` turns the
    /// `d`-dimensional integral into `E[Π φ(T a_i)]` with `T ~ Gamma(d+1, 1)` and
    /// `φ(z) = (1 − e^{−z})/z`: a positive, analytic 1-D integrand, integrated to near
    /// machine precision by composite Gauss–Legendre quadrature.
    pub fn exact(&self) -> f64 {
        match self {
            Integrand::Genz { family, a, u } => match family {
                GenzFamily::Oscillatory => {
                    // ∫ e^{i a x} dx = e^{i a/2} sin(a/2)/(a/2): the phases add, the moduli multiply.
                    let phase = 2.0 * PI * u[0] + a.iter().sum::<f64>() / 2.0;
                    phase.cos() * a.iter().map(|&a| sinc(a / 2.0)).product::<f64>()
                }
                GenzFamily::ProductPeak => a
                    .iter()
                    .zip(u)
                    .map(|(a, u)| a * ((a * (1.0 - u)).atan() + (a * u).atan()))
                    .product(),
                GenzFamily::CornerPeak => corner_peak_integral(a),
                GenzFamily::Gaussian => a
                    .iter()
                    .zip(u)
                    .map(|(a, u)| PI.sqrt() / (2.0 * a) * (erf(a * (1.0 - u)) + erf(a * u)))
                    .product(),
                GenzFamily::C0 => a
                    .iter()
                    .zip(u)
                    .map(|(a, u)| -((-a * u).exp_m1() + (-a * (1.0 - u)).exp_m1()) / a)
                    .product(),
                GenzFamily::Discontinuous => a
                    .iter()
                    .enumerate()
                    .map(|(i, a)| {
                        let upper = if i < 2 { u[i] } else { 1.0 };
                        (a * upper).exp_m1() / a
                    })
                    .product(),
            },
            Integrand::Disc { radius, .. } => PI * radius * radius,
            Integrand::Triangle {
                vertices: [p, q, r],
            } => 0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])).abs(),
            Integrand::HalfPlane { point, angle } => half_plane_coverage(*point, *angle),
        }
    }
}

/// `sin(x)/x`, exact at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// `(1 − e^{−z})/z` without cancellation.
fn phi(z: f64) -> f64 {
    if z < 1e-12 {
        1.0 - z / 2.0
    } else {
        -(-z).exp_m1() / z
    }
}

/// `∫_{[0,1]^d} (1 + a·x)^{−(d+1)} dx = E[Π φ(T a_i)]`, `T ~ Gamma(d+1, 1)`.
fn corner_peak_integral(a: &[f64]) -> f64 {
    let d = a.len() as f64;
    // The Gamma(d+1) density is negligible (< e^{-60} relative) past mean + 12·sd + 60.
    let hi = (d + 1.0) + 12.0 * (d + 1.0).sqrt() + 60.0;
    let ln_gamma = statrs::function::gamma::ln_gamma(d + 1.0);
    let density = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            (d * t.ln() - t - ln_gamma).exp()
        }
    };
    let f = |t: f64| density(t) * a.iter().map(|&ai| phi(t * ai)).product::<f64>();
    gauss_legendre(f, 0.0, hi, 2000)
}

/// Composite 5-point Gauss–Legendre quadrature of `f` on `[lo, hi]` with `panels` panels.
fn gauss_legendre(f: impl Fn(f64) -> f64, lo: f64, hi: f64, panels: usize) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let h = (hi - lo) / panels as f64;
    let mut sum = crate::cubature::rqmc::Neumaier::default();
    for k in 0..panels {
        let mid = lo + (k as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W) {
            sum.add(w * f(mid + 0.5 * h * x));
        }
    }
    sum.value() * 0.5 * h
}

/// Area of `{x ∈ [0,1]² : n·(x − p) ≤ 0}` by clipping the square (Sutherland–Hodgman) and the
/// shoelace formula.
fn half_plane_coverage(p: [f64; 2], angle: f64) -> f64 {
    let (s, c) = angle.sin_cos();
    let side = |v: [f64; 2]| c * (v[0] - p[0]) + s * (v[1] - p[1]);
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut poly: Vec<[f64; 2]> = Vec::with_capacity(5);
    for i in 0..4 {
        let (a, b) = (square[i], square[(i + 1) % 4]);
        let (sa, sb) = (side(a), side(b));
        if sa <= 0.0 {
            poly.push(a);
        }
        if (sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0) {
            let t = sa / (sa - sb);
            poly.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    let n = poly.len();
    let twice: f64 = (0..n)
        .map(|i| poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1])
        .sum();
    (0.5 * twice).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tensor Gauss–Legendre rule in 2-D, split at the shifts `u` (where C0 has its kinks):
    /// checks the closed forms independently of them.
    fn quad2(f: &Integrand) -> f64 {
        let Integrand::Genz { u, .. } = f else {
            unreachable!()
        };
        let gl = |g: &dyn Fn(f64) -> f64, s: f64| {
            gauss_legendre(g, 0.0, s, 100) + gauss_legendre(g, s, 1.0, 100)
        };
        let inner = |x: f64| gl(&|y| f.eval(&[x, y]), u[1]);
        gl(&inner, u[0])
    }

    #[test]
    fn smooth_genz_closed_forms_match_quadrature_in_2d() {
        for family in GenzFamily::ALL
            .into_iter()
            .filter(|f| f.is_smooth() || *f == GenzFamily::C0)
        {
            for seed in 0..3 {
                let f = Integrand::genz(family, 2, seed).unwrap();
                let (q, e) = (quad2(&f), f.exact());
                assert!(
                    ((q - e) / e).abs() < 1e-11,
                    "{family} seed {seed}: quadrature {q}, exact {e}"
                );
            }
        }
    }

    #[test]
    fn oscillatory_l2_norm_matches_quadrature() {
        for seed in 0..3 {
            let f = Integrand::genz(GenzFamily::Oscillatory, 2, seed).unwrap();
            let q = gauss_legendre(
                |x| gauss_legendre(|y| f.eval(&[x, y]).powi(2), 0.0, 1.0, 100),
                0.0,
                1.0,
                100,
            );
            assert!(
                (q.sqrt() - f.error_scale()).abs() < 1e-12,
                "{} vs {}",
                q.sqrt(),
                f.error_scale()
            );
        }
    }

    #[test]
    fn discontinuous_closed_form_matches_quadrature_over_its_support() {
        let f = Integrand::genz(GenzFamily::Discontinuous, 2, 5).unwrap();
        let Integrand::Genz { u, .. } = &f else {
            unreachable!()
        };
        // Integrate only over [0,u1]×[0,u2], where it is smooth.
        let q = gauss_legendre(
            |x| gauss_legendre(|y| f.eval(&[x, y]), 0.0, u[1], 50),
            0.0,
            u[0],
            50,
        );
        assert!(((q - f.exact()) / f.exact()).abs() < 1e-12);
    }

    #[test]
    fn corner_peak_matches_inclusion_exclusion_in_low_dimensions() {
        // ∫ (1+a·x)^{-(d+1)} = 1/(d! Πa) Σ_{S⊆[d]} (−1)^{|S|} / (1 + Σ_{i∈S} a_i): exact in
        // rational arithmetic, and accurate in f64 for small d with a_i of order one.
        for d in 1..=4usize {
            let f = Integrand::genz(GenzFamily::CornerPeak, d, 11).unwrap();
            let Integrand::Genz { a, .. } = &f else {
                unreachable!()
            };
            let mut s = 0.0;
            for mask in 0u32..1 << d {
                let sum: f64 = (0..d).filter(|i| mask >> i & 1 == 1).map(|i| a[i]).sum();
                s += if mask.count_ones() % 2 == 0 {
                    1.0
                } else {
                    -1.0
                } / (1.0 + sum);
            }
            let fact: f64 = (1..=d).map(|k| k as f64).product();
            let ie = s / (fact * a.iter().product::<f64>());
            assert!(
                ((f.exact() - ie) / ie).abs() < 1e-10,
                "d={d}: {} vs {ie}",
                f.exact()
            );
        }
    }

    #[test]
    fn corner_peak_in_32_dimensions_agrees_with_monte_carlo() {
        let f = Integrand::genz(GenzFamily::CornerPeak, 32, 3).unwrap();
        let est = crate::rqmc_estimate(
            |r| crate::Sobol::scrambled(32, crate::SobolScramble::Owen { seed: r }),
            1 << 13,
            16,
            0.999,
            |x| f.eval(x),
        )
        .unwrap();
        // A 99.9 % interval, narrow enough (±10 %) that covering the value is a real check
        // (the heavy corner makes this family the hardest of the six in 32-D).
        assert!(est.covers(f.exact()), "{est:?} vs {}", f.exact());
        assert!(
            (est.ci_high - est.ci_low) / f.exact() < 0.2,
            "{est:?} vs {}",
            f.exact()
        );
    }

    #[test]
    fn half_plane_coverage_known_cases() {
        // Vertical edge through x = 0.3, normal +x: the left part, area 0.3.
        assert!((half_plane_coverage([0.3, 0.5], 0.0) - 0.3).abs() < 1e-15);
        // Diagonal through the centre: half the square.
        assert!((half_plane_coverage([0.5, 0.5], PI / 4.0) - 0.5).abs() < 1e-15);
        // Corner triangle: normal (1,1)/√2 through (0.25,0): x+y ≤ 0.25, area 0.25²/2.
        assert!((half_plane_coverage([0.25, 0.0], PI / 4.0) - 0.03125).abs() < 1e-15);
        // Complementary half-planes cover the square.
        for seed in 0..50 {
            let Integrand::HalfPlane { point, angle } = Integrand::random_edge(seed) else {
                unreachable!()
            };
            let sum = half_plane_coverage(point, angle) + half_plane_coverage(point, angle + PI);
            assert!((sum - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn indicators_match_a_fine_grid() {
        let shapes = [
            Integrand::disc([0.53, 0.47], 0.31).unwrap(),
            Integrand::triangle([[0.1, 0.15], [0.9, 0.3], [0.35, 0.85]]).unwrap(),
            Integrand::random_edge(9),
        ];
        let n = 2000;
        for f in &shapes {
            let mut hits = 0.0;
            for i in 0..n {
                for j in 0..n {
                    hits += f.eval(&[(i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64]);
                }
            }
            let grid = hits / (n * n) as f64;
            // A midpoint grid errs by about perimeter × spacing / 2 at worst; far less on average.
            assert!(
                (grid - f.exact()).abs() < 1e-4,
                "{}: grid {grid}, exact {}",
                f.name(),
                f.exact()
            );
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        assert!(matches!(
            Integrand::genz(GenzFamily::C0, 0, 0),
            Err(Error::ZeroDimensions)
        ));
        assert!(Integrand::disc([0.1, 0.5], 0.2).is_err());
        assert!(Integrand::disc([0.5, 0.5], f64::NAN).is_err());
        assert!(Integrand::triangle([[0.1, 0.1], [0.2, 0.2], [0.3, 0.3]]).is_err());
        assert!(Integrand::triangle([[0.1, 0.1], [1.2, 0.2], [0.3, 0.9]]).is_err());
        assert!(Integrand::half_plane([1.5, 0.5], 0.0).is_err());
    }

    #[test]
    fn parameters_follow_the_normalisation() {
        for family in GenzFamily::ALL {
            let Integrand::Genz { a, u, .. } = Integrand::genz(family, 16, 2).unwrap() else {
                unreachable!()
            };
            assert!((a.iter().sum::<f64>() - family.difficulty()).abs() < 1e-12);
            assert!(a.iter().all(|&a| a > 0.0) && u.iter().all(|u| (0.0..1.0).contains(u)));
        }
        assert_eq!(
            Integrand::genz(GenzFamily::Gaussian, 3, 4),
            Integrand::genz(GenzFamily::Gaussian, 3, 4)
        );
    }
}
