//! The settings of the gathering phase, shared by every gatherer, and their validation.

use crate::error::{Error, Result};
use crate::scene::camera::check_resolution;
use crate::vpl::VplSet;
use std::ops::Range;
use std::str::FromStr;

/// Default geometry-term clamp, in units of `1/D²` (`D`: scene diagonal): `G ≤ 10/D²`, i.e.
/// the clamp acts only where two facing points are closer than `D/√10 ≈ 0.32·D` (300 mm in the
/// Cornell box). With the bias compensation on (the default) the light it removes is added back
/// by short cosine-sampled paths, so a strong clamp removes the VPL splotches without darkening
/// corners. Chosen by measurement against the path-traced reference (`docs/renderer.md`).
pub const DEFAULT_CLAMP: f32 = 10.0;
/// Default number of passes `M` (sub-pixel samples, and compensation rays per pixel). More
/// passes cost little — one camera ray and one compensation ray per pixel and pass, while the
/// VPLs are split between the passes — and reduce the compensation's grain (measured in
/// `docs/renderer.md`).
pub const DEFAULT_PASSES: u32 = 64;

/// Default interleaving tile side (see [`GatherSettings::interleave`]).
pub const DEFAULT_INTERLEAVE: u32 = 3;
/// Largest interleaving tile side.
pub const MAX_INTERLEAVE: u32 = 8;

/// How the sub-pixel positions of the passes are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AntiAliasing {
    /// Pass `k` shifts the whole image by point `k` of a jittered Hammersley set (Keller).
    #[default]
    Hammersley,
    /// Per-pixel supersampling: each pixel has its own jittered (stratified) sub-pixel grid,
    /// decorrelated from its neighbours'.
    Stratified,
    /// Every pass through the pixel centre (aliased; for comparisons).
    None,
}

impl AntiAliasing {
    /// Names accepted by [`FromStr`].
    pub const NAMES: [&'static str; 3] = ["hammersley", "stratified", "none"];

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            AntiAliasing::Hammersley => "hammersley",
            AntiAliasing::Stratified => "stratified",
            AntiAliasing::None => "none",
        }
    }
}

impl FromStr for AntiAliasing {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hammersley" => Ok(AntiAliasing::Hammersley),
            "stratified" => Ok(AntiAliasing::Stratified),
            "none" => Ok(AntiAliasing::None),
            _ => Err(Error::InvalidSetting {
                name: "aa",
                reason: format!(
                    "unknown anti-aliasing '{s}' (expected one of: {})",
                    Self::NAMES.join(", ")
                ),
            }),
        }
    }
}

/// Settings of the gathering phase.
#[derive(Clone, Debug, PartialEq)]
pub struct GatherSettings {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Number of passes `M` (sub-pixel samples, and VPL slices).
    pub passes: u32,
    /// Sub-pixel pattern.
    pub aa: AntiAliasing,
    /// Geometry-term bound in units of `1/D²`; `None` disables clamping.
    pub clamp: Option<f32>,
    /// Seed of the sub-pixel jitter.
    pub seed: u64,
    /// Render only these VPL indices (`None`: all).
    pub vpl_range: Option<Range<usize>>,
    /// Add back the light the clamp removed with Kollig & Keller's bias compensation
    /// (one cosine-sampled ray per camera hit and pass, recursing only where the clamp acts).
    pub compensate: bool,
    /// Interleaved sampling (Keller & Heidrich 2001) with a geometry-aware filter (Wald et
    /// al. 2002): with tile side `n > 1`, pixel `(x, y)` gathers only one VPL subset of each
    /// pass, `(y mod n)·n + (x mod n)` rotated per pass (its power scaled by `n²`), and what
    /// its shadow rays removed is then averaged over the `(2⌊n/2⌋+1)²` neighbours on the same
    /// surface, whose subsets together cover every VPL, while its unshadowed light from every
    /// VPL is kept exactly (`gather::interleave`). Each pixel costs `1/n²` of the shadow rays,
    /// and the light of all VPLs and `n²` times the compensation rays are averaged into it.
    /// The filter weights depend only on camera geometry, so partial renders still merge
    /// exactly.
    /// `1` turns it off. A gatherer without interleaving (see
    /// [`crate::gather::Capabilities::interleave`]) runs with `1`.
    pub interleave: u32,
}

impl Default for GatherSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            passes: DEFAULT_PASSES,
            aa: AntiAliasing::Hammersley,
            clamp: Some(DEFAULT_CLAMP),
            seed: 0,
            vpl_range: None,
            compensate: true,
            interleave: DEFAULT_INTERLEAVE,
        }
    }
}

/// Checks gather settings; returns the VPL range to render.
pub(crate) fn validate(s: &GatherSettings, vpls: &VplSet) -> Result<Range<usize>> {
    check_resolution(s.width, s.height)?;
    if s.passes == 0 || s.passes > 1 << 16 {
        return Err(Error::InvalidSetting {
            name: "passes",
            reason: format!("{} is outside 1..=65536", s.passes),
        });
    }
    if s.interleave == 0 || s.interleave > MAX_INTERLEAVE {
        return Err(Error::InvalidSetting {
            name: "interleave",
            reason: format!("{} is outside 1..={MAX_INTERLEAVE}", s.interleave),
        });
    }
    if let Some(c) = s.clamp.filter(|c| c.is_nan() || *c <= 0.0) {
        return Err(Error::InvalidSetting {
            name: "clamp",
            reason: format!("the bound {c} must be positive (or none)"),
        });
    }
    let n = vpls.vpls.len();
    let r = s.vpl_range.clone().unwrap_or(0..n);
    if r.start > r.end || r.end > n {
        return Err(Error::InvalidSetting {
            name: "vpl-range",
            reason: format!(
                "{}..{} is not inside the {n} VPLs of this walk (0..{n})",
                r.start, r.end
            ),
        });
    }
    Ok(r)
}
