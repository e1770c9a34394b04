//! `ir render` (Instant Radiosity) and what the image commands share.
//!
//! Every image command writes three files with the same stem: a linear OpenEXR (`.exr`), a
//! tone-mapped sRGB PNG (`.png`) and a JSON record of the run (`.json`). Settings come from the
//! command line, else from the scene file's `[render]` table, else the built-in defaults
//! ([`radiosity::config`] stacks the layers). The gather goes through
//! [`radiosity::gather`]: the backend picks a gatherer, [`radiosity::gather::fit`] fits the
//! settings to it, and the record states the settings that ran.

use crate::output::{check_writable, write_atomic};
use anyhow::{Context, Result, bail};
use radiosity::config::Clamp;
use radiosity::convergence::shard::Shard;
use radiosity::gather::{self, Gatherer};
use radiosity::loader::{RenderDefaults, load_scene_with};
use radiosity::{Accumulation, Image, RenderConfig, Scene, WalkPlan};
use serde_json::Value;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod camera;
mod compare;
mod cutmap;
mod method;
mod record;
mod renderer;
mod target;
mod vpl_export;
mod vpl_sampling;
use compare::{compare, load_reference};
pub use method::{GatherMethod, MethodArgs};
use record::{CullRecord, RenderRecord, SettingsRecord, Times};
use renderer::{OPEN_END, Renderer};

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
    fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }

    /// The gatherer of this backend for `scene`; `shadow_face` fixes the GPU's hemicube face
    /// (else a pilot chooses it per gather).
    fn gatherer(self, scene: &Scene, shadow_face: Option<u32>) -> Result<Box<dyn Gatherer + Send>> {
        Ok(match self {
            Backend::Cpu => gather::cpu_for(scene),
            Backend::Gpu => Box::new(radiosity::gpu_compensated::GpuCompensatedGather::new(
                radiosity::gpu_gather::GpuGather::new(radiosity::gpu::GpuSettings {
                    shadow_size: shadow_face,
                    ..Default::default()
                })?,
            )),
        })
    }
}

/// Options shared by `render` and `reference`.
#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// `cornell` (the built-in measured Cornell box), `cornell-glossy` / `cornell-glossy-sharp`
    /// (glossy tall block, roughness 0.25 / 0.1), `cornell-mirror` (mirror tall block),
    /// `cornell-glass` (glass sphere), `two-rooms` (two rooms joined by a door, lit from the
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
    #[arg(long)]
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
    /// clamp, the interleaving filter and too few VPLs per interleaved subset leave (see the
    /// README); --paths is per batch.
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub target_rmse: Option<f64>,
    /// With --target-rmse: stop after this many batches even if the target is not met.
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
    if let Some((s, d)) = radiosity::builtin::scene(spec)? {
        return Ok((s, d, spec.into()));
    }
    // A bare name (no extension, no directory) that is not a file was meant as a built-in.
    let bare = Path::new(spec).extension().is_none() && !spec.contains(std::path::MAIN_SEPARATOR);
    if bare && !Path::new(spec).exists() {
        let names: Vec<_> = radiosity::builtin::names().collect();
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
    let mut set = crate::output::OutputSet::new();
    set.add(&o.exr, |w| Ok(radiosity::io::write_exr(im, w)?))?;
    set.add(&o.png, |w| Ok(radiosity::io::write_png(im, exposure, w)?))?;
    set.add(&o.json, |w| {
        serde_json::to_writer_pretty(&mut *w, record)?;
        writeln!(w)?;
        Ok(())
    })?;
    set.commit()
}

pub(crate) fn write_json(path: &Path, record: &Value) -> Result<()> {
    write_atomic(path, |w| {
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
    /// VPL culling as `--cull` and `--cull-threshold` ask for it (`None`: off): secondary
    /// probes when the gather also evaluates VPLs at points the camera does not see
    /// (compensation, mirrors), and the gather's clamp for the contribution estimate.
    fn cull_settings(
        &self,
        config: &RenderConfig,
        scene: &Scene,
    ) -> Option<radiosity::cull::CullSettings> {
        (self.cull || self.cull_threshold.is_some()).then(|| radiosity::cull::CullSettings {
            facing: self.cull,
            threshold: self.cull_threshold,
            secondary: config.gather.compensate || scene.has_specular(),
            clamp: config.gather.clamp,
            ..Default::default()
        })
    }

    /// The command line's layer of render settings (names parsed here, so a bad one is
    /// reported before the scene is rendered).
    fn layer(&self) -> Result<RenderDefaults> {
        let parse_clamp = |s: &str| -> Result<Clamp> {
            s.parse().with_context(|| {
                format!("--clamp '{s}' must be a positive number, 'auto' or 'none'")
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
}

/// The settings part of the record, as the render runs them (`config` already fit to the
/// gatherer; the clamp is the requested one until the pilot has chosen).
fn settings_record(
    a: &RenderArgs,
    scene: &Scene,
    scene_name: String,
    gatherer: &dyn Gatherer,
    adapter: Option<String>,
    config: &RenderConfig,
    plan: &WalkPlan,
) -> SettingsRecord {
    SettingsRecord {
        scene: scene_name,
        camera: scene.camera().into(),
        backend: a.backend.name(),
        gatherer: gatherer.name(),
        gather_method: a.method.gather.name(),
        adapter,
        width: config.gather.width,
        height: config.gather.height,
        paths: config.walk.paths,
        bounces: config.walk.max_bounces,
        absorption: plan.absorption,
        sequence: config.sequence.name(),
        clamp: config.gather.clamp,
        aa: config.gather.aa.name(),
        passes: config.gather.passes,
        interleave: config.gather.interleave,
        compensation: config.gather.compensate,
        seed: config.seed,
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
    let (mut scene, file, scene_name) = load(&a.common.scene)?;
    a.common.camera.apply(&mut scene)?;
    let t_scene = t0.elapsed().as_secs_f64();
    let layer = a.layer()?.over(&file);
    let mut config = layer.config();
    config.gather.vpl_range = range.clone();
    let (width, height) = (config.gather.width, config.gather.height);
    radiosity::camera::check_resolution(width, height)?;
    let sampling = a.sampling.settings(config.walk.paths)?;
    let selection = sampling.selection();
    let plan = WalkPlan::new(&scene, &vpl_sampling::candidate_walk(&config, selection)?)?;
    let reverse = a.sampling.reverse()?;
    let total_vpls = sampling.planned_vpls(&scene, &config.walk, &plan)?
        + reverse.map_or(0, |r| u64::from(r.count));
    a.method.check_memory(width, height, total_vpls)?;
    if layer.clamp_setting() == Clamp::Auto {
        config.gather.clamp = Some(a.method.auto_clamp(total_vpls, config.gather.passes));
    }
    let reference = match &a.compare {
        Some(p) => Some(load_reference(p, width, height)?),
        None => None,
    };
    let target = target::target_settings(&a, &config)?;
    let pool = pool(a.common.threads)?;
    let gatherer = a.method.gatherer(a.backend, &scene, a.shadow_face)?;
    let adapter = gatherer.device();
    if let Some(d) = &adapter {
        eprintln!("ir: GPU adapter: {d}");
    }
    let fitted = gather::fit(gatherer.as_ref(), &scene, &config.gather)?;
    if !a.common.quiet {
        for note in &fitted.notes {
            eprintln!("ir: {note}");
        }
    }
    config.gather = fitted.settings;
    let mut settings = settings_record(
        &a,
        &scene,
        scene_name,
        gatherer.as_ref(),
        adapter,
        &config,
        &plan,
    );
    let cull = a.cull_settings(&config, &scene);
    let mut r = Renderer {
        scene: &scene,
        config: &config,
        plan: &plan,
        pool: &pool,
        gatherer,
        cull,
        cull_report: None,
        clamp_limit: layer.clamp_setting().share_limit(),
        clamp_choice: None,
        selection,
        selection_report: None,
        metropolis: sampling.metropolis(),
        metropolis_report: None,
        reverse,
        reverse_report: None,
        t_walk: 0.0,
        t_gather: 0.0,
        vpl_count: 0,
        depth_counts: Vec::new(),
        range: None,
        shard: a.shard,
        vpls_out: vpl_export::target(a.sampling.vpls_out.as_deref())?,
        vpl_power: [0.0; 3],
    };
    let (acc, target_record) = match &target {
        None => {
            let pb = progress_bar(height as u64, a.common.quiet, "gathering");
            let acc = r.render(config.seed, &pb)?;
            pb.finish_and_clear();
            (acc, None)
        }
        Some(ts) => {
            let (acc, t) = target::render_to_target(&mut r, ts, a.common.quiet)?;
            (acc, Some(t))
        }
    };
    settings.clamp = r.clamp_used();
    renderer::clamp_warning(&r, &acc);
    let threads = pool.current_num_threads();
    let times = Times {
        scene: t_scene,
        walk: r.t_walk,
        gather: r.t_gather,
        total: t0.elapsed().as_secs_f64(),
    };
    let mut record = render_record(&a, &scene, &settings, &r, &acc, threads, times);
    record.target = target_record;
    let out = match dest {
        Destination::Images(out) => out,
        Destination::Partial { part, json } => {
            let settings = serde_json::to_value(&settings)?;
            write_atomic(&part, |w| {
                Ok(radiosity::io::write_partial(&acc, &settings, w)?)
            })?;
            return write_json(&json, &serde_json::to_value(&record)?);
        }
    };
    let image = acc.image();
    camera::warn_if_black(&image);
    if let Some((r, var)) = &reference {
        let threshold = a.method.compare_threshold();
        record.compare = Some(compare(&scene, &image, r, var.as_ref(), threshold)?);
    }
    if let (Some(p), Some(t)) = (&a.method.cut_map, &mut record.lightcuts) {
        t.cut_map = Some(cutmap::write(p, r.gatherer.as_ref(), width, height)?);
    }
    write_images(
        &out,
        &image,
        a.common.exposure,
        &serde_json::to_value(&record)?,
    )?;
    if !a.common.quiet {
        print_summary(&record, config.walk.paths, &acc, &out.exr);
    }
    Ok(())
}

/// The record of a finished render `acc` by `r` with `settings`, before its error target,
/// comparison and cut map.
fn render_record<'a>(
    a: &RenderArgs,
    scene: &Scene,
    settings: &'a SettingsRecord,
    r: &'a Renderer,
    acc: &Accumulation,
    threads: usize,
    times: Times,
) -> RenderRecord<'a> {
    RenderRecord {
        command: "render",
        settings,
        triangles: scene.triangle_count(),
        vpl_count: r.vpl_count,
        vpl_power: r.vpl_power,
        depth_counts: &r.depth_counts,
        vpl_range: r.range.as_ref().map(|r| [r.start, r.end]),
        threads,
        time_s: times,
        clamped_energy_fraction: acc.clamped_fraction(),
        compensated_energy_fraction: acc.compensated_fraction(),
        vpl_sampling: r.sampling_record(),
        reverse_vpls: r.reverse_record(),
        clamp_pilot: r.clamp_record(),
        shadow_rays: acc.shadow_rays,
        ns_per_vpl_pixel: r.t_gather * 1e9 * threads as f64
            / (r.vpl_count.max(1) as f64 * (acc.width * acc.height) as f64),
        target: None,
        cull: r.cull_report.as_ref().map(CullRecord::from),
        lightcuts: method::TreeRecord::of(&a.method, r.gatherer.as_ref(), acc),
        gather_parts_s: r.gatherer.part_times().into_iter().collect(),
        gatherer_choices: r.gatherer.choices().into_iter().collect(),
        compare: None,
    }
}

/// The one-line summary of a finished render on stderr (and the comparison, if any).
fn print_summary(record: &RenderRecord, paths: u32, acc: &Accumulation, exr: &Path) {
    eprintln!(
        "ir: {} VPLs from {} paths{}, walk {:.3} s, gather {:.2} s, clamp removed {:.2}% of the VPL light; wrote {}",
        record.vpl_count,
        paths,
        record
            .target
            .as_ref()
            .map_or(String::new(), |t| format!(" × {} batches", t.batches)),
        record.time_s.walk,
        record.time_s.gather,
        100.0 * acc.clamped_fraction(),
        exr.display()
    );
    if let Some(c) = &record.compare {
        eprintln!("ir: vs reference: {c}");
    }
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
        let auto = radiosity::loader::RenderDefaults::default().clamp_setting();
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
