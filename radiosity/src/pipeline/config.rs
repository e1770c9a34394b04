//! Render settings in layers: the command line over the scene file's `[render]` table over the
//! built-in defaults ([`crate::RenderConfig::default`]). [`RenderDefaults`] is one optional
//! layer, typed (names are parsed when the layer is read, so a bad name in a scene file is an
//! error when the scene is loaded); [`RenderDefaults::over`] stacks two layers and
//! [`RenderDefaults::config`] fills what no layer sets from the defaults — the one place where
//! the defaults are applied.

use crate::error::{Error, Result};
use crate::gather::AntiAliasing;
use crate::gather::GatherSettings;
use crate::vpl::WalkSettings;
use sampling::SequenceKind;
use serde::{Deserialize, Deserializer};
use std::str::FromStr;

/// Default number of light paths `N` (with the Cornell box's `ρ̄ ≈ 0.58`, about 7 900 VPLs;
/// measured in `docs/renderer.md`).
pub const DEFAULT_PATHS: u32 = 4096;
/// Default walk sequence: Sobol with random linear scrambling and a digital shift, the most
/// accurate of the sequences measured against the path-traced reference
/// (`docs/renderer.md`).
pub const DEFAULT_SEQUENCE: SequenceKind = SequenceKind::LmsSobol;

/// Everything an Instant Radiosity render needs besides the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderConfig {
    /// Phase 1 settings.
    pub walk: WalkSettings,
    /// The sequence driving the walk.
    pub sequence: SequenceKind,
    /// Seed of randomised sequences (the gather's jitter has its own, in `gather.seed`).
    pub seed: u64,
    /// Phase 2 settings.
    pub gather: GatherSettings,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            walk: WalkSettings {
                paths: DEFAULT_PATHS,
                ..WalkSettings::default()
            },
            sequence: DEFAULT_SEQUENCE,
            seed: 0,
            gather: GatherSettings::default(),
        }
    }
}

/// The geometry-term clamp as a setting: a bound in units of `1/D²`, the scale-following
/// default, or off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clamp {
    /// No clamping.
    Off,
    /// `G ≤ bound / D²` (positive), as given.
    Bound(f32),
    /// The default: `G ≤` [`crate::gather::DEFAULT_CLAMP`]`/D²`, raised where a pilot
    /// estimates that it would remove more than
    /// [`crate::gather::clamp_pilot::DEFAULT_CLAMP_SHARE`] of the VPL light (see [`crate::gather::clamp_pilot`]).
    Auto,
}

impl Clamp {
    /// As [`crate::GatherSettings::clamp`]: the bound before any raise [`Clamp::Auto`] makes.
    pub fn bound(self) -> Option<f32> {
        match self {
            Clamp::Off => None,
            Clamp::Bound(b) => Some(b),
            Clamp::Auto => Some(crate::gather::DEFAULT_CLAMP),
        }
    }

    /// The largest share of the VPL light the clamp may remove, for [`Clamp::Auto`] only
    /// (an explicit bound is used as given).
    pub fn share_limit(self) -> Option<f64> {
        (self == Clamp::Auto).then_some(crate::gather::clamp_pilot::DEFAULT_CLAMP_SHARE)
    }

    /// The clamp of a bound given as a number: positive, and rounded to the `f32` the gather
    /// computes in. A bound beyond the largest `f32` (`1e300`, `inf`) is no clamp: the geometry
    /// term is an `f32`, so such a bound can never bind, and refusing it while `inf` means
    /// "none" would treat two bounds that mean the same thing differently. A bound that rounds
    /// to zero (below the smallest positive `f32`) is refused, as zero is.
    ///
    /// ```
    /// use radiosity::pipeline::config::Clamp;
    /// assert_eq!(Clamp::from_number(10.0).unwrap(), Clamp::Bound(10.0));
    /// assert_eq!(Clamp::from_number(1e300).unwrap(), Clamp::Off);
    /// assert_eq!(Clamp::from_number(f64::INFINITY).unwrap(), Clamp::Off);
    /// for bad in [0.0, -1.0, 1e-50, f64::NAN, f64::NEG_INFINITY] {
    ///     assert!(Clamp::from_number(bad).is_err(), "{bad}");
    /// }
    /// ```
    pub fn from_number(b: f64) -> Result<Self> {
        let bad = |reason: String| {
            Err(Error::InvalidSetting {
                name: "clamp",
                reason,
            })
        };
        if b.is_nan() || b <= 0.0 {
            return bad(format!(
                "{} is not a bound: give a positive number, 'auto' or 'none'",
                sampling::float::Shown(b)
            ));
        }
        if b > f64::from(f32::MAX) {
            return Ok(Clamp::Off);
        }
        let bound = b as f32;
        if bound == 0.0 {
            return bad(format!(
                "{b:e} is below the smallest positive f32 ({:e}), so the bound would be zero",
                f32::from_bits(1)
            ));
        }
        Ok(Clamp::Bound(bound))
    }
}

impl FromStr for Clamp {
    type Err = Error;
    /// A positive number, `auto`, or `none` / `off` / `inf` (as a number beyond the largest
    /// `f32` is, see [`Clamp::from_number`]).
    ///
    /// ```
    /// use radiosity::pipeline::config::Clamp;
    /// assert_eq!("10".parse::<Clamp>().unwrap(), Clamp::Bound(10.0));
    /// assert_eq!("none".parse::<Clamp>().unwrap(), Clamp::Off);
    /// assert_eq!("auto".parse::<Clamp>().unwrap(), Clamp::Auto);
    /// assert_eq!("1e300".parse::<Clamp>().unwrap(), "inf".parse::<Clamp>().unwrap());
    /// assert!("0".parse::<Clamp>().is_err() && "abc".parse::<Clamp>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        if matches!(s, "none" | "off" | "inf") {
            return Ok(Clamp::Off);
        }
        if s == "auto" {
            return Ok(Clamp::Auto);
        }
        let b: f64 = s.parse().map_err(|_| Error::InvalidSetting {
            name: "clamp",
            reason: format!("'{s}' is neither a number nor 'auto' or 'none'"),
        })?;
        Clamp::from_number(b)
    }
}

impl<'de> Deserialize<'de> for Clamp {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Name(String),
        }
        match Raw::deserialize(d)? {
            Raw::Number(b) => Clamp::from_number(b),
            Raw::Name(s) => s.parse(),
        }
        .map_err(serde::de::Error::custom)
    }
}

/// Deserialises an optional name through [`FromStr`].
fn parsed<'de, D, T>(d: D) -> std::result::Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: FromStr,
    T::Err: std::fmt::Display,
{
    Option::<String>::deserialize(d)?
        .map(|s| s.parse().map_err(serde::de::Error::custom))
        .transpose()
}

/// One layer of render settings (a scene file's `[render]` table, or the command line);
/// `None` means "not set here".
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RenderDefaults {
    /// Image width.
    pub width: Option<u32>,
    /// Image height.
    pub height: Option<u32>,
    /// Number of light paths `N` (`vpls` is accepted as an older name).
    #[serde(alias = "vpls")]
    pub paths: Option<u32>,
    /// Largest number of bounces.
    pub bounces: Option<u32>,
    /// The walk's sequence, by name.
    #[serde(default, deserialize_with = "parsed")]
    pub sequence: Option<SequenceKind>,
    /// Keller's `ρ̄` (the fraction of paths continued per bounce).
    #[serde(default, deserialize_with = "crate::scene::file_numbers::opt_f32")]
    pub absorption: Option<f32>,
    /// Geometry-term clamp: a bound in `1/D²` units, `"auto"` (the default), or `"none"`.
    pub clamp: Option<Clamp>,
    /// Sub-pixel pattern, by name.
    #[serde(default, deserialize_with = "parsed")]
    pub aa: Option<AntiAliasing>,
    /// Number of passes.
    pub passes: Option<u32>,
    /// Interleaving tile side (1: off).
    pub interleave: Option<u32>,
    /// Kollig–Keller bias compensation.
    pub compensation: Option<bool>,
    /// Seed (of the walk's scrambling, the sub-pixel jitter and the path tracer).
    pub seed: Option<u64>,
    /// Samples per pixel of `ir reference`.
    pub spp: Option<u32>,
}

impl RenderDefaults {
    /// `self` where it sets a field, else `below`.
    pub fn over(&self, below: &RenderDefaults) -> RenderDefaults {
        RenderDefaults {
            width: self.width.or(below.width),
            height: self.height.or(below.height),
            paths: self.paths.or(below.paths),
            bounces: self.bounces.or(below.bounces),
            sequence: self.sequence.or(below.sequence),
            absorption: self.absorption.or(below.absorption),
            clamp: self.clamp.or(below.clamp),
            aa: self.aa.or(below.aa),
            passes: self.passes.or(below.passes),
            interleave: self.interleave.or(below.interleave),
            compensation: self.compensation.or(below.compensation),
            seed: self.seed.or(below.seed),
            spp: self.spp.or(below.spp),
        }
    }

    /// The render configuration: every field this layer sets, the rest from
    /// [`RenderConfig::default`]. The seed seeds both the walk and the sub-pixel jitter.
    ///
    /// ```
    /// use radiosity::pipeline::config::RenderDefaults;
    /// let file = RenderDefaults { width: Some(64), passes: Some(8), ..Default::default() };
    /// let cli = RenderDefaults { passes: Some(16), ..Default::default() };
    /// let cfg = cli.over(&file).config();
    /// assert_eq!((cfg.gather.width, cfg.gather.passes), (64, 16));
    /// assert_eq!(cfg.walk.paths, radiosity::DEFAULT_PATHS);
    /// ```
    pub fn config(&self) -> RenderConfig {
        let d = RenderConfig::default();
        let seed = self.seed.unwrap_or(d.seed);
        let (width, height) = self.size(d.gather.width, d.gather.height);
        RenderConfig {
            walk: WalkSettings {
                paths: self.paths.unwrap_or(d.walk.paths),
                max_bounces: self.bounces.or(d.walk.max_bounces),
                absorption: self.absorption.or(d.walk.absorption),
            },
            sequence: self.sequence.unwrap_or(d.sequence),
            seed,
            gather: GatherSettings {
                width,
                height,
                passes: self.passes.unwrap_or(d.gather.passes),
                aa: self.aa.unwrap_or(d.gather.aa),
                clamp: self.clamp.map_or(d.gather.clamp, Clamp::bound),
                seed,
                vpl_range: d.gather.vpl_range,
                compensate: self.compensation.unwrap_or(d.gather.compensate),
                interleave: self.interleave.unwrap_or(d.gather.interleave),
            },
        }
    }

    /// The clamp this layer sets, [`Clamp::Auto`] where none does.
    pub fn clamp_setting(&self) -> Clamp {
        self.clamp.unwrap_or(Clamp::Auto)
    }

    /// The reference path tracer's settings: size, samples and seed from the layers, the rest
    /// from [`crate::reference::ReferenceSettings::default`] (a scene file's `bounces` are the
    /// Instant Radiosity walk's, not the reference's).
    pub fn reference(&self) -> crate::reference::ReferenceSettings {
        let d = crate::reference::ReferenceSettings::default();
        let (width, height) = self.size(d.width, d.height);
        crate::reference::ReferenceSettings {
            width,
            height,
            spp: self.spp.unwrap_or(d.spp),
            seed: self.seed.unwrap_or(d.seed),
            max_bounces: d.max_bounces,
            mirror_nee: d.mirror_nee,
        }
    }

    fn size(&self, width: usize, height: usize) -> (usize, usize) {
        (
            self.width.map_or(width, |w| w as usize),
            self.height.map_or(height, |h| h as usize),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_file_table_parses_typed_values() {
        let t: RenderDefaults = toml::from_str(
            "vpls = 100\nsequence = 'halton'\naa = 'none'\nclamp = 'none'\ninterleave = 1\nabsorption = 0.5\ncompensation = false\n",
        )
        .unwrap();
        assert_eq!(t.paths, Some(100));
        assert_eq!(t.sequence, Some(SequenceKind::Halton));
        assert_eq!(t.aa, Some(AntiAliasing::None));
        assert_eq!(t.clamp, Some(Clamp::Off));
        let cfg = t.config();
        assert_eq!(cfg.gather.clamp, None);
        assert_eq!(cfg.gather.interleave, 1);
        assert_eq!(cfg.walk.absorption, Some(0.5));
        assert!(!cfg.gather.compensate);
        let n: RenderDefaults = toml::from_str("paths = 7\nclamp = 3.5").unwrap();
        assert_eq!((n.paths, n.clamp), (Some(7), Some(Clamp::Bound(3.5))));
        for bad in [
            "sequence = 'sobolev'",
            "aa = 'x'",
            "clamp = 0",
            "clamp = 'abc'",
            "spam = 1",
        ] {
            assert!(toml::from_str::<RenderDefaults>(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn nothing_set_gives_the_defaults() {
        assert_eq!(RenderDefaults::default().config(), RenderConfig::default());
        assert_eq!(
            RenderDefaults::default().reference(),
            crate::reference::ReferenceSettings::default()
        );
    }
}
