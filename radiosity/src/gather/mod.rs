//! Phase 2 of Instant Radiosity: gathering the VPLs into an image, behind one interface.
//!
//! A [`Gatherer`] turns a scene, a [`VplSet`], the [`GatherSettings`], a VPL range and a
//! progress sink into an [`Accumulation`]. Three implement it: [`LambertianGather`] (the CPU
//! fast path), [`GeneralGather`] (CPU, glossy, mirror and glass materials) and
//! [`crate::gather::gpu::GpuGather`] (wgpu).
//! [`TreeGather`] (lightcuts and stochastic lightcuts over a light tree) is the many-light one.
//! Each states its [`Capabilities`]; [`fit`] is the one place that matches them against a scene
//! and settings (refusing what a gatherer cannot do, or turning off what it does without), and
//! [`run`] the one entry point that checks, slices the VPLs into passes ([`PassSlicing`]) and
//! gathers. [`cpu_for`] picks the CPU gatherer a scene needs.
//!
//! # Passes: anti-aliasing and VPLs integrated together
//! The image is rendered in `M` passes. Pass `k` shoots one camera ray per pixel, through the
//! sub-pixel offset `k` (with [`AntiAliasing::Hammersley`], point `k` of a jittered Hammersley
//! set of `M` points, the same for the whole image: Keller's accumulation-buffer jitter), and
//! shades it with *slice* `k` of the VPLs only ([`PassSlicing`]). The slices partition the VPL
//! set, so the pixel value is `Σ_k Σ_{v∈slice k} c_v(x_k)`: inside a surface (where `x_k` barely
//! moves) exactly the full VPL sum, at edges the box-filtered mix of the surfaces —
//! anti-aliasing for the price of one camera ray per VPL slice, and every VPL is used once per
//! pixel.
//!
//! # Clamping
//! The geometry term `cosθx cosθy / r²` is clamped to `clamp / D²`, where `D` is the diagonal of
//! the scene's bounding box, so the bound is independent of the scene's units. The clamp removes
//! the bright splotches VPLs make on nearby surfaces (their 1/r² singularity) at the price of
//! darkening concave corners slightly; the energy it removes is counted and reported, and
//! added back by the bias compensation (`compensation.rs`) where the gatherer has it.
//!
//! # Adding a gatherer
//! A new way of gathering (lightcuts over a light tree of the VPLs, a GPU gather with
//! compensation, …) is a new file in this module with a type implementing [`Gatherer`]: its
//! [`Capabilities`], optionally [`Gatherer::prepare`] for per-render state (a light tree built
//! from the VPLs), and [`Gatherer::gather`]. The CPU kernels of this module (`point.rs`: the
//! VPL sum at a shading point; `compensation.rs`; `interleave.rs`; `offsets.rs`: sub-pixel
//! offsets) and [`PassSlicing`] are there to be shared.
//!
//! ```
//! use radiosity::gather::{self, cpu_for};
//! use radiosity::{RenderConfig, WalkSettings, cornell_box, walk};
//! let scene = cornell_box()?;
//! let mut cfg = RenderConfig { walk: WalkSettings { paths: 32, ..Default::default() }, ..Default::default() };
//! cfg.gather.width = 8;
//! cfg.gather.height = 8;
//! cfg.gather.passes = 4;
//! let vpls = walk(&scene, &cfg)?;
//! let mut g = cpu_for(&scene);
//! let fitted = gather::fit(g.as_ref(), &scene, &cfg.gather)?;
//! assert!(fitted.notes.is_empty()); // the Lambertian gatherer does all of it
//! let acc = gather::run(g.as_mut(), &scene, &vpls, &fitted.settings, &|_| {})?;
//! assert!(acc.image().is_finite());
//! # Ok::<(), radiosity::Error>(())
//! ```

pub mod accumulation;
pub mod caustics;
pub mod clamp_pilot;
pub(crate) mod compensation;
pub mod gpu;
pub(crate) mod interleave;
mod lambertian;
mod nonlambertian;
pub(crate) mod offsets;
pub mod passes;
pub mod settings;
mod tree;
pub(crate) mod unshadowed;
pub(crate) mod vpl_sum;

pub use accumulation::{Accumulation, PartSettings};
pub(crate) use interleave::{InterleaveGeometry, subset_shift, subset_slices};
pub use lambertian::LambertianGather;
pub use nonlambertian::{GeneralGather, ShadeOptions};
pub(crate) use offsets::pass_offsets;
pub use passes::{PassSlicing, pass_of};
pub(crate) use settings::validate;
pub use settings::{
    AntiAliasing, DEFAULT_CLAMP, DEFAULT_INTERLEAVE, DEFAULT_PASSES, GatherSettings, MAX_INTERLEAVE,
};
pub use tree::{
    DEFAULT_STOCHASTIC_SAMPLES, SURFACE_CLAMP_VPLS, TREE_CLAMP_VPLS, TreeGather, TreeMethod,
    TreeShading, TreeStats, tree_clamp,
};
pub(crate) use unshadowed::unshadowed_passes;

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::vpl::VplSet;
use std::ops::Range;

/// The progress sink of a gather: called with the number of image rows finished since its
/// last call (from any thread).
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// Which materials a gatherer shades.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Materials {
    /// Lambertian (diffuse) surfaces only.
    Lambertian,
    /// Lambertian and glossy surfaces: no ideal mirror or glass (no specular chains).
    Glossy,
    /// Lambertian, glossy, ideal-mirror and glass surfaces.
    All,
}

/// What a gatherer can do; [`fit`] matches it against a scene and settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// The materials it shades; a scene with others is refused.
    pub materials: Materials,
    /// Kollig–Keller bias compensation ([`GatherSettings::compensate`]); without it, a
    /// render asking for compensation runs without (and says so).
    pub compensation: bool,
    /// Interleaved sampling ([`GatherSettings::interleave`] > 1); without it, a render runs
    /// with `interleave = 1` (and says so).
    pub interleave: bool,
    /// Interleaved sampling in scenes with mirrors or glass (and no glossy lobe): only where
    /// the camera meets a Lambertian plane directly, the rest gathering every VPL.
    pub interleave_specular: bool,
    /// Per-pixel stratified sub-pixel offsets ([`AntiAliasing::Stratified`]); without it, such
    /// a render is refused.
    pub stratified: bool,
}

/// One gather: the scene, the VPLs, the settings, the VPL range (validated against the set)
/// and the VPLs' pass slicing.
#[derive(Clone, Debug)]
pub struct Job<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The whole VPL set of the walk.
    pub vpls: &'a VplSet,
    /// The settings (already [`fit`] to the gatherer).
    pub settings: &'a GatherSettings,
    /// The VPL indices to gather (`settings.vpl_range`, or all).
    pub range: Range<usize>,
    /// Which VPLs each pass gathers.
    pub slicing: &'a PassSlicing,
}

/// A way of gathering VPLs into an image.
pub trait Gatherer {
    /// A short name (`cpu-lambertian`, `cpu-general`, `gpu`), for records and messages.
    fn name(&self) -> &'static str;

    /// What it supports.
    fn capabilities(&self) -> Capabilities;

    /// The device it runs on, if not the CPU (for the render's record).
    fn device(&self) -> Option<String> {
        None
    }

    /// Builds per-render state from the VPLs (a light tree, device buffers, …) before
    /// [`Gatherer::gather`]; [`run`] calls it once per gather. Nothing by default.
    fn prepare(&mut self, job: &Job) -> Result<()> {
        let _ = job;
        Ok(())
    }

    /// What the light trees of a many-light gatherer cost ([`TreeGather`]); `None` for a
    /// gatherer without a tree.
    fn tree_stats(&self) -> Option<TreeStats> {
        None
    }

    /// The mean cut size of every pixel of the last gather of a many-light gatherer
    /// ([`TreeGather::pixel_cut_sizes`]); `None` for a gatherer without a tree.
    fn pixel_cut_sizes(&self) -> Option<&[f32]> {
        None
    }

    /// Seconds the last gather spent in each of its concurrent parts (a GPU gather and a
    /// CPU compensation, …), for the record; empty for a gatherer of one part.
    fn part_times(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }

    /// Settings the gatherer chose itself for the last gather (the GPU's hemicube face, …),
    /// for the record; empty for a gatherer that chooses none.
    fn choices(&self) -> Vec<(&'static str, serde_json::Value)> {
        Vec::new()
    }

    /// Gathers `job.range` of the VPLs; calls `progress` as image rows finish.
    fn gather(&mut self, job: &Job, progress: Progress) -> Result<Accumulation>;
}

/// Settings fit to a gatherer: what will actually run, and one note per setting that was
/// turned off because the gatherer does not have it.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    /// The settings that run.
    pub settings: GatherSettings,
    /// What was turned off, one sentence each (empty if nothing).
    pub notes: Vec<String>,
}

/// The one check of a gatherer against a scene and settings. Refuses (with one message naming
/// the gatherer and what it lacks) a scene whose materials it cannot shade and a sub-pixel
/// pattern it cannot draw; turns off, with a note, compensation and interleaving where it has
/// neither (the image is then what the gatherer can make, and the returned settings say so).
pub fn fit(gatherer: &dyn Gatherer, scene: &Scene, s: &GatherSettings) -> Result<Fitted> {
    let caps = gatherer.capabilities();
    let name = gatherer.name();
    let refuse = |what: &str, instead: &str| Error::Unsupported {
        gatherer: name,
        reason: format!("{what}; {instead}"),
    };
    if caps.materials == Materials::Lambertian && !scene.is_lambertian() {
        return Err(refuse(
            "it shades Lambertian surfaces only and this scene has glossy, mirror or glass \
             materials",
            "use the CPU backend",
        ));
    }
    if caps.materials == Materials::Glossy && scene.has_specular() {
        return Err(refuse(
            "it shades Lambertian and glossy surfaces only and this scene has mirror or glass \
             materials",
            "use the CPU backend",
        ));
    }
    if !caps.stratified && s.aa == AntiAliasing::Stratified {
        return Err(refuse(
            "it shifts the whole image per pass, so it cannot draw per-pixel stratified offsets",
            "use --aa hammersley or none",
        ));
    }
    let mut settings = s.clone();
    let mut notes = Vec::new();
    if !caps.compensation && s.compensate {
        settings.compensate = false;
        notes.push(format!(
            "the {name} gatherer has no bias compensation; rendering without it"
        ));
    }
    if !caps.interleave && s.interleave > 1 {
        settings.interleave = 1;
        notes.push(format!(
            "the {name} gatherer does not interleave; rendering with interleave 1 instead of {}",
            s.interleave
        ));
    } else if s.interleave > 1
        && (scene.has_glossy() || (scene.has_specular() && !caps.interleave_specular))
    {
        // The filter demodulates the diffuse albedo (radiance = ρ · irradiance) at each
        // pixel's first hit, which a view-dependent lobe or a specular chain breaks.
        settings.interleave = 1;
        notes.push(format!(
            "interleaving filters diffuse light only and this scene has glossy, mirror or glass \
             materials; the {name} gatherer renders with interleave 1 instead of {}",
            s.interleave
        ));
    }
    Ok(Fitted { settings, notes })
}

/// Gathers with `gatherer`: checks the settings (they must already [`fit`]: anything `fit`
/// would turn off is an error here), slices the VPLs into passes, prepares and gathers.
pub fn run(
    gatherer: &mut dyn Gatherer,
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    progress: Progress,
) -> Result<Accumulation> {
    let fitted = fit(gatherer, scene, s)?;
    if let Some(note) = fitted.notes.first() {
        return Err(Error::Unsupported {
            gatherer: gatherer.name(),
            reason: format!("{note} (fit the settings first)"),
        });
    }
    let range = validate(s, vpls)?;
    let slicing = PassSlicing::new(vpls, s.passes)?;
    let job = Job {
        scene,
        vpls,
        settings: s,
        range,
        slicing: &slicing,
    };
    gatherer.prepare(&job)?;
    gatherer.gather(&job, progress)
}

/// What the CPU gatherer `scene` needs ([`cpu_for`]) adds beyond the VPL sums and the
/// emission at the camera rays' first hits, for a gatherer that computes those elsewhere (the
/// GPU's rasteriser): the Kollig–Keller compensation, and with mirrors or glass the light past
/// the camera chains' specular bounces and the caustic photons. It adds to the other gatherer's
/// uncompensated first-hit gather of the same VPLs and settings to give the CPU's render.
pub(crate) fn gather_beyond_first_hits(job: &Job, progress: Progress) -> Result<Accumulation> {
    if !job.scene.is_lambertian() {
        nonlambertian::gather_beyond_first_hits(job, progress)
    } else {
        lambertian::gather_compensation(job, progress)
    }
}

/// The CPU gatherer `scene` needs: [`LambertianGather`] for a Lambertian scene, else
/// [`GeneralGather`] (with the specular chains only if the scene has a mirror or glass).
pub fn cpu_for(scene: &Scene) -> Box<dyn Gatherer + Send> {
    if !scene.is_lambertian() {
        Box::new(GeneralGather::for_scene(scene))
    } else {
        Box::new(LambertianGather)
    }
}

/// Gathers on the CPU with the gatherer `scene` needs ([`cpu_for`]), its settings [`fit`]
/// (a glossy, mirror or glass scene runs without interleaving).
///
/// ```
/// use radiosity::{RenderConfig, WalkSettings, cornell_box, gather, walk};
/// let scene = cornell_box()?;
/// let mut cfg = RenderConfig { walk: WalkSettings { paths: 16, ..Default::default() }, ..Default::default() };
/// cfg.gather.width = 4;
/// cfg.gather.height = 4;
/// cfg.gather.passes = 2;
/// let vpls = walk(&scene, &cfg)?;
/// assert!(gather::cpu(&scene, &vpls, &cfg.gather, &|_| {})?.image().is_finite());
/// # Ok::<(), radiosity::Error>(())
/// ```
pub fn cpu(
    scene: &Scene,
    vpls: &VplSet,
    s: &GatherSettings,
    progress: Progress,
) -> Result<Accumulation> {
    let mut g = cpu_for(scene);
    let fitted = fit(g.as_ref(), scene, s)?;
    run(g.as_mut(), scene, vpls, &fitted.settings, progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gatherer with chosen capabilities that records what it was asked.
    struct Probe {
        caps: Capabilities,
        prepared: usize,
        ranges: Vec<Range<usize>>,
    }

    impl Gatherer for Probe {
        fn name(&self) -> &'static str {
            "probe"
        }
        fn capabilities(&self) -> Capabilities {
            self.caps
        }
        fn prepare(&mut self, _job: &Job) -> Result<()> {
            self.prepared += 1;
            Ok(())
        }
        fn gather(&mut self, job: &Job, _progress: Progress) -> Result<Accumulation> {
            self.ranges.push(job.range.clone());
            LambertianGather.gather(job, &|_| {})
        }
    }

    fn probe(caps: Capabilities) -> Probe {
        Probe {
            caps,
            prepared: 0,
            ranges: Vec::new(),
        }
    }

    const NOTHING: Capabilities = Capabilities {
        materials: Materials::Lambertian,
        compensation: false,
        interleave: false,
        interleave_specular: false,
        stratified: false,
    };

    fn small() -> GatherSettings {
        GatherSettings {
            width: 4,
            height: 4,
            passes: 2,
            ..GatherSettings::default()
        }
    }

    #[test]
    fn fit_refuses_materials_and_stratified_and_turns_off_the_rest() {
        let glossy = crate::scene::cornell::cornell_variant("cornell-glossy").unwrap();
        let e = fit(&probe(NOTHING), &glossy, &small()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::Unsupported {
                    gatherer: "probe",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("Lambertian"), "{e}");
        let box_ = crate::cornell_box().unwrap();
        let strat = GatherSettings {
            aa: AntiAliasing::Stratified,
            ..small()
        };
        assert!(fit(&probe(NOTHING), &box_, &strat).is_err());
        let f = fit(&probe(NOTHING), &box_, &small()).unwrap();
        assert!(!f.settings.compensate && f.settings.interleave == 1);
        assert_eq!(f.notes.len(), 2, "{:?}", f.notes);
        // What the gatherer has passes through untouched.
        let all = Capabilities {
            materials: Materials::All,
            compensation: true,
            interleave: true,
            interleave_specular: false,
            stratified: true,
        };
        let f = fit(&probe(all), &box_, &strat).unwrap();
        assert_eq!((f.settings, f.notes.len()), (strat.clone(), 0));
        // A glossy scene is never interleaved: the filter is for diffuse light.
        let f = fit(&probe(all), &glossy, &strat).unwrap();
        assert_eq!(f.settings.interleave, 1);
        assert!(
            f.notes.len() == 1 && f.notes[0].contains("glossy"),
            "{:?}",
            f.notes
        );
        let mirror = crate::scene::cornell::cornell_variant("cornell-mirror").unwrap();
        assert_eq!(
            fit(&probe(all), &mirror, &strat)
                .unwrap()
                .settings
                .interleave,
            1
        );
        // Lambertian-and-glossy gatherers take the glossy box and refuse a mirror.
        let some = Capabilities {
            materials: Materials::Glossy,
            ..all
        };
        assert!(fit(&probe(some), &glossy, &small()).is_ok());
        let e = fit(&probe(some), &mirror, &small()).unwrap_err();
        assert!(e.to_string().contains("mirror or glass"), "{e}");
    }

    #[test]
    fn run_checks_prepares_once_and_passes_the_validated_range() {
        let scene = crate::cornell_box().unwrap();
        let cfg = crate::RenderConfig {
            walk: crate::WalkSettings {
                paths: 16,
                ..Default::default()
            },
            ..Default::default()
        };
        let vpls = crate::walk(&scene, &cfg).unwrap();
        let mut p = probe(Capabilities {
            interleave: true,
            compensation: true,
            ..NOTHING
        });
        let acc = run(&mut p, &scene, &vpls, &small(), &|_| {}).unwrap();
        assert!(acc.is_complete());
        let part = GatherSettings {
            vpl_range: Some(3..7),
            ..small()
        };
        run(&mut p, &scene, &vpls, &part, &|_| {}).unwrap();
        assert_eq!(p.ranges, [0..vpls.vpls.len(), 3..7]);
        assert_eq!(p.prepared, 2);
        // Settings that do not fit are an error in `run` (fit them first).
        let mut none = probe(NOTHING);
        assert!(matches!(
            run(&mut none, &scene, &vpls, &small(), &|_| {}),
            Err(Error::Unsupported { .. })
        ));
        assert!(none.ranges.is_empty());
    }

    #[test]
    fn the_cpu_gatherer_follows_the_materials() {
        let glossy = crate::scene::cornell::cornell_variant("cornell-glossy").unwrap();
        assert_eq!(cpu_for(&glossy).name(), "cpu-general");
        assert_eq!(
            cpu_for(&crate::cornell_box().unwrap()).name(),
            "cpu-lambertian"
        );
    }
}
