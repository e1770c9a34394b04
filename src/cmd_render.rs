//! `ir render` (Instant Radiosity) and what the image commands share.
//!
//! Every image command writes three files with the same stem: a linear OpenEXR (`.exr`), a
//! tone-mapped sRGB PNG (`.png`) and a JSON record of the run (`.json`). Settings come from the
//! command line, else from the scene file's `[render]` table, else the built-in defaults
//! ([`radiosity::pipeline::config`] stacks the layers). The flags become one
//! [`RenderSettings`]; [`radiosity::pipeline`] renders them, and this module writes the files.

use crate::output::{OutputSet, check_writable};
use anyhow::{Context, Result, bail};
use radiosity::pipeline::config::{Clamp, RenderDefaults};
use radiosity::pipeline::target::TargetSettings;
use radiosity::pipeline::{self, Cull, OPEN_END, Render, RenderJob, RenderSettings};
use radiosity::scene::loader::load_scene_with;
use radiosity::shard::Shard;
use radiosity::{Image, Scene};
use serde_json::Value;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod camera;
mod compare;
mod cutmap;
mod method;
mod progress;
mod record;
mod vpl_export;
mod vpl_sampling;
use compare::{compare, load_reference};
pub use method::{GatherMethod, MethodArgs};
use progress::Progress;
use record::CommandRecord;

/// Compute backend of the gathering phase.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Multi-threaded CPU renderer (rayon).
    Cpu,
    /// wgpu: a shadow-mapped render pass per group of VPLs, accumulated in f32 and folded
    /// into f64 (a real GPU, else lavapipe, else GL). Every material: the CPU meanwhile adds the bias compensation and the light past mirrors and glass.
    Gpu,
}

impl Backend {
    /// The pipeline's backend, with the GPU's hemicube face if given.
    fn pipeline(self, shadow_face: Option<u32>) -> Result<pipeline::Backend> {
        match self {
            Backend::Cpu if shadow_face.is_some() => {
                bail!("--shadow-face sets the GPU's shadow maps; it needs --backend gpu")
            }
            Backend::Cpu => Ok(pipeline::Backend::Cpu),
            Backend::Gpu => Ok(pipeline::Backend::Gpu { shadow_face }),
        }
    }
}

/// Options shared by `render` and `reference`.
#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// `cornell` (the built-in measured Cornell box), `cornell-glossy` / `cornell-glossy-sharp`
    /// (glossy tall block, roughness 0.25 / 0.1), `cornell-mirror` (mirror tall block),
    /// `cornell-glass` (glass sphere), `cornell-spheres` (a mirror and a glass sphere, no
    /// blocks), `two-rooms` (two rooms joined by a door, lit from the
    /// room the camera is not in), a scene file (.toml/.json) or an .obj.
    #[arg(long, default_value = "cornell")]
    pub scene: String,
    /// Image width in pixels [default: 512].
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels [default: 512].
    #[arg(long)]
    pub height: Option<u32>,
    /// Seed of every randomised choice (scrambled sequences, sub-pixel jitter, path tracing) [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Multiplier applied before tone mapping the PNG (the EXR is always unscaled radiance).
    #[arg(long, default_value_t = 1.0, value_parser = crate::limits::positive_f32)]
    pub exposure: f32,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub camera: camera::CameraArgs,
}

/// `ir render`: Instant Radiosity.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Compute backend.
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
    /// GPU backend: side of a hemicube shadow-map face in texels (even) [default: chosen per
    /// render by a pilot against ray-traced visibility, 128 to 512 on a software rasteriser,
    /// to 1024 on a GPU; the record's `gatherer_choices` gives it].
    #[arg(long, value_name = "TEXELS")]
    pub shadow_face: Option<u32>,
    #[command(flatten)]
    pub method: MethodArgs,
    #[command(flatten)]
    pub sampling: vpl_sampling::VplSamplingArgs,
    /// Number of light paths N (Keller's N; about N/(1−ρ̄) VPLs result; `--vpls` is an older
    /// name) [default: 4096].
    #[arg(long, visible_alias = "vpls")]
    pub paths: Option<u32>,
    /// Largest number of bounces (0: direct light only) [default: until fractional absorption ends].
    #[arg(long)]
    pub bounces: Option<u32>,
    /// Sequence driving the walk: halton (the paper), scrambled-halton, owen-sobol, random, … [default: lms-sobol].
    #[arg(long)]
    pub sequence: Option<String>,
    /// Keller's ρ̄, the fraction of paths continued per bounce [default: the scene's mean reflectance].
    #[arg(long, value_parser = crate::limits::f32_in_range)]
    pub absorption: Option<f32>,
    /// Geometry-term bound in units of 1/D² (D: scene diagonal), `auto` (10, or with a tree
    /// --gather one per 96 VPLs, or per 24 VPLs of a pass with --tree-shading passes; raised
    /// where a pilot estimates it would remove over 10% of the VPL light), or `none`
    /// [default: auto].
    #[arg(long)]
    pub clamp: Option<String>,
    /// Sub-pixel pattern: hammersley (whole-image shift per pass), stratified (per pixel), none [default: hammersley].
    #[arg(long)]
    pub aa: Option<String>,
    /// Passes M: sub-pixel samples per pixel, each with 1/M of the VPLs [default: 64].
    #[arg(long)]
    pub passes: Option<u32>,
    /// Interleaved sampling: tile side n (each pixel gathers 1/n² of every pass's VPLs, then a
    /// geometry-aware filter averages the irradiance over its n×n neighbours on the same surface);
    /// 1 turns it off. Lambertian scenes, both backends; glossy and mirror scenes render with 1
    /// (and the record says so) [default: 3].
    #[arg(long)]
    pub interleave: Option<u32>,
    /// Do not add back the light the clamp removes (Kollig–Keller bias compensation is on by default).
    #[arg(long)]
    pub no_compensation: bool,
    /// Cull VPLs that face away from every surface a coarse grid of camera rays sees (zero-power
    /// VPLs are always skipped). A heuristic: a receiver smaller than the 32×32 probe grid
    /// can be missed.
    #[arg(long)]
    pub cull: bool,
    /// Also cull VPLs whose estimated contribution is below this fraction of the average
    /// VPL's; the estimated share of the light dropped is reported.
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub cull_threshold: Option<f64>,
    /// Keep adding independent batches of `--paths` light paths (each its own scrambling and
    /// sub-pixel offsets) until the relative RMSE estimated from their spread, outside the
    /// luminaire and its 1-px border, is at most this (e.g. 0.02); at least 4 batches. Needs a
    /// randomised sequence. The estimate is of the variance only, not of the bias that the
    /// clamp, the interleaving filter and too few VPLs per interleaved subset leave (see
    /// docs/renderer.md); --paths is per batch.
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub target_rmse: Option<f64>,
    /// With --target-rmse: stop after this many batches even if the target is not met (the
    /// images are then written and the command fails).
    #[arg(long, default_value_t = 256)]
    pub max_batches: u32,
    /// Render only VPLs a..b (indices into the walk's VPL list; `a..`: to the last one) into a
    /// partial file for `ir merge`.
    #[arg(long, value_name = "A..B")]
    pub vpl_range: Option<String>,
    /// Render only the K-th of N equal ranges of the walk's VPL list, as --vpl-range does.
    #[arg(long, value_name = "K/N", value_parser = crate::cmd_converge::parse_shard,
          conflicts_with_all = ["vpl_range", "target_rmse"])]
    pub shard: Option<Shard>,
    /// Output: FILE.exr or FILE.png (both are written, plus FILE.json); FILE.irpart with --vpl-range.
    #[arg(short, long, default_value = "cornell.exr")]
    pub output: PathBuf,
    /// Compare with a reference EXR (from `ir reference`; its .var.exr is used if present) and
    /// record the relative RMSE outside the luminaire and its one-pixel border, and the fraction
    /// of those pixels off by more than --compare-threshold.
    #[arg(long, value_name = "REF.exr")]
    pub compare: Option<PathBuf>,
}

/// The three output paths of an image command.
pub(crate) struct Outputs {
    pub(crate) exr: PathBuf,
    pub(crate) png: PathBuf,
    pub(crate) json: PathBuf,
}

pub(crate) fn outputs(path: &Path) -> Result<Outputs> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("exr") | Some("png") => {}
        _ => bail!("output '{}' must end in .exr or .png", path.display()),
    }
    let o = Outputs {
        exr: path.with_extension("exr"),
        png: path.with_extension("png"),
        json: path.with_extension("json"),
    };
    for p in [&o.exr, &o.png, &o.json] {
        check_writable(p)?;
    }
    Ok(o)
}

pub(crate) fn load(spec: &str) -> Result<(Scene, RenderDefaults, String)> {
    if let Some((s, d)) = radiosity::scene::builtin::scene(spec)? {
        return Ok((s, d, spec.into()));
    }
    // A bare name (no extension, no directory) that is not a file was meant as a built-in.
    let bare = Path::new(spec).extension().is_none() && !spec.contains(std::path::MAIN_SEPARATOR);
    if bare && !Path::new(spec).exists() {
        let names: Vec<_> = radiosity::scene::builtin::names().collect();
        bail!(
            "unknown scene '{spec}': not a built-in scene ({}) and no such file",
            names.join(", ")
        );
    }
    let (s, d) = load_scene_with(Path::new(spec), &crate::limits::read_scene_text)
        .with_context(|| format!("cannot load scene '{spec}'"))?;
    for note in s.notes() {
        eprintln!("ir: warning: {note}");
    }
    Ok((s, d, spec.to_string()))
}

pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    crate::limits::check_threads(threads)?;
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}

pub(crate) fn progress_bar(rows: u64, quiet: bool, msg: &'static str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(rows);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} rows, {elapsed} (eta {eta})",
    ) {
        pb.set_style(style);
    }
    pb.set_message(msg);
    pb
}

pub(crate) fn write_images(o: &Outputs, im: &Image, exposure: f32, record: &Value) -> Result<()> {
    // One output set: the EXR, PNG and JSON are all new, or (on a failure) all as before.
    let mut set = OutputSet::new();
    stage_images(&mut set, o, im, exposure, record)?;
    set.commit()
}

/// Stages the EXR, PNG and JSON of an image command in `set`, beside the command's other
/// outputs, to be committed with them.
pub(crate) fn stage_images(
    set: &mut OutputSet,
    o: &Outputs,
    im: &Image,
    exposure: f32,
    record: &Value,
) -> Result<()> {
    set.add(&o.exr, |w| Ok(radiosity::output::write_exr(im, w)?))?;
    set.add(&o.png, |w| {
        Ok(radiosity::output::write_png(im, exposure, w)?)
    })?;
    set.add(&o.json, |w| {
        serde_json::to_writer_pretty(&mut *w, record)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Stages the JSON `record` for `path` in `set`.
fn stage_json(set: &mut OutputSet, path: &Path, record: &Value) -> Result<()> {
    set.add(path, |w| {
        serde_json::to_writer_pretty(&mut *w, record)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Parses `a..b`, or `a..` (to the last VPL of the walk: its end is [`OPEN_END`]).
fn parse_range(s: &str) -> Result<Range<usize>> {
    let (a, b) = s
        .split_once("..")
        .with_context(|| format!("--vpl-range '{s}' is not of the form A..B"))?;
    let a: usize = a
        .trim()
        .parse()
        .with_context(|| format!("--vpl-range: bad start '{a}'"))?;
    let b: usize = match b.trim() {
        "" => OPEN_END,
        b => b
            .parse()
            .with_context(|| format!("--vpl-range: bad end '{b}'"))?,
    };
    if a > b {
        bail!("--vpl-range {a}..{b} is empty backwards (start > end)");
    }
    Ok(a..b)
}

impl CommonArgs {
    /// The command line's layer of the shared settings.
    pub(crate) fn layer(&self) -> RenderDefaults {
        RenderDefaults {
            width: self.width,
            height: self.height,
            seed: self.seed,
            ..Default::default()
        }
    }
}

impl RenderArgs {
    /// The command line's layer of render settings (names parsed here, so a bad one is
    /// reported before the scene is rendered).
    fn layer(&self) -> Result<RenderDefaults> {
        let parse_clamp = |s: &str| -> Result<Clamp> {
            // The library's reason already says what a bound must be; the flag and the text
            // given are all the command line adds.
            s.parse().map_err(|e| match e {
                radiosity::Error::InvalidSetting { reason, .. } => {
                    anyhow::anyhow!("--clamp '{s}': {reason}")
                }
                e => anyhow::anyhow!("--clamp '{s}': {e}"),
            })
        };
        Ok(RenderDefaults {
            paths: self.paths,
            bounces: self.bounces,
            sequence: self.sequence.as_deref().map(str::parse).transpose()?,
            absorption: self.absorption,
            clamp: self.clamp.as_deref().map(parse_clamp).transpose()?,
            aa: self.aa.as_deref().map(str::parse).transpose()?,
            passes: self.passes,
            interleave: self.interleave,
            compensation: self.no_compensation.then_some(false),
            ..self.common.layer()
        })
    }

    /// The render settings of these flags over the scene file's layer `file`, the VPL range
    /// `range` given.
    fn settings(
        &self,
        file: &RenderDefaults,
        range: Option<Range<usize>>,
    ) -> Result<RenderSettings> {
        let layer = self.layer()?.over(file);
        let mut config = layer.config();
        config.gather.vpl_range = range;
        let target = self.target_rmse.map(|t| TargetSettings {
            target: t,
            max_batches: self.max_batches,
            min_batches: 4.min(self.max_batches.max(2)),
        });
        Ok(RenderSettings {
            sampling: self.sampling.settings(config.walk.paths)?,
            config,
            auto_clamp: layer.clamp_setting() == Clamp::Auto,
            reverse: self.sampling.reverse()?,
            gather: self.method.method()?,
            backend: self.backend.pipeline(self.shadow_face)?,
            cull: (self.cull || self.cull_threshold.is_some()).then_some(Cull {
                facing: self.cull,
                threshold: self.cull_threshold,
            }),
            shard: self.shard,
            target,
            keep_vpls: self.sampling.vpls_out.is_some(),
        })
    }
}

impl RenderArgs {
    /// The settings and the camera these flags give the built-in Cornell box, checked as a
    /// render checks them before its work, without rendering: for the fuzz targets, which
    /// push the flags' numbers through the arithmetic they feed.
    pub fn checked_settings(&self) -> Result<(RenderSettings, radiosity::Camera)> {
        let (mut scene, file) =
            radiosity::scene::builtin::scene("cornell")?.context("the built-in Cornell box")?;
        self.common.camera.apply(&mut scene)?;
        let range = self.vpl_range.as_deref().map(parse_range).transpose()?;
        let settings = self.settings(&file, range)?;
        settings.check().map_err(in_flags)?;
        Ok((settings, *scene.camera()))
    }
}

/// A pipeline error in the words of the command line: a setting the pipeline refused is
/// named by its flag where `ir render` has one.
fn in_flags(e: radiosity::Error) -> anyhow::Error {
    use clap::CommandFactory;
    if let radiosity::Error::InvalidSetting { name, reason } = &e {
        let cli = crate::Cli::command();
        let flag = cli
            .find_subcommand("render")
            .is_some_and(|r| r.get_arguments().any(|a| a.get_long() == Some(*name)));
        if flag {
            return anyhow::anyhow!("--{name}: {reason}");
        }
    }
    e.into()
}

/// Where a render goes: whole images, or a partial file (with its JSON record).
enum Destination {
    Images(Outputs),
    Partial { part: PathBuf, json: PathBuf },
}

impl Destination {
    fn new(output: &Path, partial: bool) -> Result<Self> {
        if !partial {
            return Ok(Destination::Images(outputs(output)?));
        }
        if output.extension().and_then(|e| e.to_str()) != Some("irpart") {
            bail!("with --vpl-range or --shard the output is a partial file: give -o FILE.irpart");
        }
        let (part, json) = (
            output.with_extension("irpart"),
            output.with_extension("json"),
        );
        check_writable(&part)?;
        check_writable(&json)?;
        Ok(Destination::Partial { part, json })
    }

    /// Its files, each with what it is as a message names it.
    fn files(&self) -> Vec<(&'static str, &Path)> {
        match self {
            Destination::Images(o) => vec![
                ("the EXR of -o", &o.exr),
                ("the PNG of -o", &o.png),
                ("the JSON record of -o", &o.json),
            ],
            Destination::Partial { part, json } => {
                vec![("-o", part), ("the JSON record of -o", json)]
            }
        }
    }
}

/// Runs `ir render`.
pub fn run_render(a: RenderArgs) -> Result<()> {
    let t0 = Instant::now();
    let range = a.vpl_range.as_deref().map(parse_range).transpose()?;
    let partial = range.is_some() || a.shard.is_some();
    let dest = Destination::new(&a.output, partial)?;
    a.method
        .check_outputs(&a.output, partial, a.compare.is_some())?;
    // Every file the render writes, checked together before any work: each writable, and no
    // two the same file.
    let mut files = dest.files();
    let cut_map = a.method.cut_map.as_deref().map(cutmap::Files::new);
    if let Some(c) = &cut_map {
        files.extend([
            ("--cut-map", c.png),
            ("the values EXR of --cut-map", &c.exr),
        ]);
    }
    let vpls_out = a.sampling.vpls_out.as_deref();
    files.extend(vpls_out.map(|p| ("--vpls-out", p)));
    // The reference of --compare, and the variance image read beside it, are inputs.
    let var = a.compare.as_ref().map(|p| p.with_extension("var.exr"));
    let inputs: Vec<(&str, &Path)> = [
        a.compare.as_deref().map(|p| ("--compare", p)),
        var.as_deref()
            .map(|p| ("the variance image of --compare", p)),
    ]
    .into_iter()
    .flatten()
    .collect();
    crate::output::check_outputs(&files, &inputs)?;
    let (mut scene, file, scene_name) = load(&a.common.scene)?;
    a.common.camera.apply(&mut scene)?;
    let t_scene = t0.elapsed().as_secs_f64();
    let settings = a.settings(&file, range)?;
    let job = RenderJob::new(&scene, &settings).map_err(in_flags)?;
    crate::limits::check_memory(job.memory_bytes(), &job.memory_description())?;
    let (width, height) = (settings.config.gather.width, settings.config.gather.height);
    let reference = match &a.compare {
        Some(p) => Some(load_reference(p, width, height)?),
        None => None,
    };
    let pool = pool(a.common.threads)?;
    let progress = Progress::new(height, settings.target.as_ref(), a.common.quiet);
    let render = pool.install(|| job.run(&progress)).map_err(in_flags);
    progress.finish();
    let mut render = render?;
    // An unmet error target fails the command once the images are written, as an exhausted
    // budget fails `ir integrate` after the result is printed: a script sees the exit status.
    let unmet = render.record.target.as_ref().and_then(|t| t.unmet());
    for w in render
        .warnings
        .iter()
        .filter(|w| Some(*w) != unmet.as_ref())
    {
        eprintln!("ir: warning: {w}");
    }
    render.record.settings.scene = scene_name;
    render.record.time_s.scene = t_scene;
    render.record.time_s.total = t0.elapsed().as_secs_f64();
    // One output set: the images or the part, the record, the cut map and the VPLs are all
    // new, or (on a failure) all as before. The VPLs go last, since standard output (`-`)
    // cannot be taken back.
    let mut set = OutputSet::new();
    let summary = match &dest {
        Destination::Images(out) => {
            let cut_map = cut_map.as_ref();
            stage_render(&mut set, &a, &scene, &render, reference, cut_map, out)?
        }
        Destination::Partial { part, json } => {
            let settings = serde_json::to_value(&render.record.settings)?;
            set.add(part, |w| {
                Ok(radiosity::output::write_partial(
                    &render.accumulation,
                    &settings,
                    w,
                )?)
            })?;
            let record = CommandRecord {
                command: "render",
                render: &render.record,
                compare: None,
            };
            stage_json(&mut set, json, &serde_json::to_value(&record)?)?;
            Vec::new()
        }
    };
    if let (Some(path), Some(vpls)) = (vpls_out, &render.vpls) {
        vpl_export::stage(&mut set, path, vpls)?;
    }
    set.commit()?;
    if !a.common.quiet {
        for line in summary {
            eprintln!("{line}");
        }
    }
    if let Some(m) = unmet {
        bail!(
            "{m}; the images are written, their record says met: false (raise --max-batches or \
             --paths)"
        );
    }
    Ok(())
}

/// Stages a whole render's images, its comparison with the reference and its cut map in
/// `set`; returns the summary lines to print once the set is committed.
fn stage_render(
    set: &mut OutputSet,
    a: &RenderArgs,
    scene: &Scene,
    render: &Render,
    reference: Option<compare::RefPair>,
    cut_map: Option<&cutmap::Files>,
    out: &Outputs,
) -> Result<Vec<String>> {
    let image = render.accumulation.image();
    camera::warn_if_black(&image);
    let compare = match &reference {
        Some((r, var)) => Some(compare(
            scene,
            &image,
            r,
            var.as_ref(),
            a.method.compare_threshold(),
        )?),
        None => None,
    };
    let mut record = render.record.clone();
    if let (Some(files), Some(t)) = (cut_map, &mut record.lightcuts) {
        let (w, h) = (record.settings.width, record.settings.height);
        let sizes = render.cut_sizes.as_deref();
        let map = cutmap::stage(set, files, sizes, record.settings.gatherer, w, h)?;
        t.cut_map = Some(serde_json::to_value(map)?);
    }
    let full = CommandRecord {
        command: "render",
        render: &record,
        compare,
    };
    stage_images(
        set,
        out,
        &image,
        a.common.exposure,
        &serde_json::to_value(&full)?,
    )?;
    Ok(summary(&full, &out.exr))
}

/// The one-line summary of a finished render (and the comparison, if any).
fn summary(record: &CommandRecord, exr: &Path) -> Vec<String> {
    let r = record.render;
    let mut lines = vec![format!(
        "ir: {} VPLs from {} paths{}, walk {:.3} s, gather {:.2} s, clamp removed {:.2}% of the VPL light; wrote {}",
        r.vpl_count,
        r.settings.paths,
        r.target
            .as_ref()
            .map_or(String::new(), |t| format!(" × {} batches", t.batches)),
        r.time_s.walk,
        r.time_s.gather,
        100.0 * r.clamped_energy_fraction,
        exr.display()
    )];
    if let Some(c) = &record.compare {
        lines.push(format!("ir: vs reference: {c}"));
    }
    lines
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, Parser};

    /// The `[default: …]` each flag's help states is the default the render runs with.
    #[test]
    fn help_states_the_defaults_that_run() {
        let d = radiosity::RenderConfig::default();
        let cli = crate::Cli::command();
        let render = cli.find_subcommand("render").expect("render");
        let help = |flag: &str| -> String {
            let arg = render
                .get_arguments()
                .find(|a| a.get_long() == Some(flag))
                .unwrap_or_else(|| panic!("--{flag}"));
            arg.get_long_help()
                .or(arg.get_help())
                .map(|h| h.to_string())
                .unwrap_or_default()
        };
        let expect = [
            ("paths", d.walk.paths.to_string()),
            ("passes", d.gather.passes.to_string()),
            ("interleave", d.gather.interleave.to_string()),
            ("width", d.gather.width.to_string()),
            ("height", d.gather.height.to_string()),
            ("seed", d.seed.to_string()),
            ("sequence", d.sequence.name().to_string()),
            ("aa", d.gather.aa.name().to_string()),
            ("clamp", "auto".to_string()),
        ];
        // `auto` is the configured bound, raised to keep the pilot's share within the limit.
        let auto = radiosity::scene::loader::RenderDefaults::default().clamp_setting();
        assert_eq!(auto.bound(), d.gather.clamp);
        let clamp = help("clamp");
        let (bound, share) = (
            auto.bound().expect("a bound"),
            auto.share_limit().expect("a limit"),
        );
        assert!(clamp.contains(&format!("`auto` ({bound},")), "{clamp}");
        assert!(
            clamp.contains(&format!("over {}%", 100.0 * share)),
            "{clamp}"
        );
        for (flag, value) in expect {
            let h = help(flag);
            assert!(h.contains(&format!("[default: {value}]")), "--{flag}: {h}");
        }
        // The old name of --paths still parses.
        let a = crate::Cli::try_parse_from(["ir", "render", "--vpls", "12"]).expect("--vpls");
        match a.command {
            crate::Command::Render(r) => assert_eq!(r.paths, Some(12)),
            _ => panic!("not render"),
        }
    }
}
