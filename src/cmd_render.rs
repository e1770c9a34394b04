//! `ir render` (Instant Radiosity), `ir reference` (path-traced ground truth) and `ir merge`
//! (adding partial renders made with `--vpl-range`).
//!
//! Every image command writes three files with the same stem: a linear OpenEXR (`.exr`), a
//! tone-mapped sRGB PNG (`.png`) and a JSON record of the run (`.json`). Settings come from the
//! command line, else from the scene file's `[render]` table, else the built-in defaults.

use crate::output::{check_writable, write_atomic};
use anyhow::{Context, Result, bail};
use radiosity::loader::{RenderDefaults, load_scene};
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::render::{
    AntiAliasing, DEFAULT_CLAMP, DEFAULT_INTERLEAVE, DEFAULT_PASSES, GatherSettings, gather,
};
use radiosity::{Accumulation, Image, RenderConfig, Scene, WalkSettings};
use sampling::SequenceKind;
use serde_json::{Value, json};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Compute backend of the gathering phase.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Multi-threaded CPU renderer (rayon).
    Cpu,
    /// wgpu: a shadow-mapped render pass per group of VPLs, accumulated in f32 and folded
    /// into f64 (a real GPU, else lavapipe, else GL). Lambertian scenes; no bias compensation.
    Gpu,
}

impl Backend {
    fn name(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

/// Options shared by `render` and `reference`.
#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// `cornell` (the built-in measured Cornell box), `cornell-glossy` / `cornell-glossy-sharp`
    /// (glossy tall block, roughness 0.25 / 0.1), `cornell-mirror` (mirror tall block), a scene
    /// file (.toml/.json) or an .obj.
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
}

/// `ir render`: Instant Radiosity.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Compute backend.
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
    /// Number of light paths N (Keller's N; about N/(1−ρ̄) VPLs result) [default: 4096].
    #[arg(long)]
    pub vpls: Option<u32>,
    /// Largest number of bounces (0: direct light only) [default: until fractional absorption ends].
    #[arg(long)]
    pub bounces: Option<u32>,
    /// Sequence driving the walk: halton (the paper), scrambled-halton, owen-sobol, random, … [default: lms-sobol].
    #[arg(long)]
    pub sequence: Option<String>,
    /// Keller's ρ̄, the fraction of paths continued per bounce [default: the scene's mean reflectance].
    #[arg(long)]
    pub absorption: Option<f32>,
    /// Geometry-term bound in units of 1/D² (D: scene diagonal), or `none` [default: 10].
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
    /// 1 turns it off. Lambertian scenes, both backends [default: 3].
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
    /// Keep adding independent batches of `--vpls` light paths (each its own scrambling and
    /// sub-pixel offsets) until the relative RMSE estimated from their spread, outside the
    /// luminaire and its 1-px border, is at most this (e.g. 0.02); at least 4 batches. Needs a
    /// randomised sequence. The estimate is of the variance only, not of the bias that the
    /// clamp, the interleaving filter and too few VPLs per interleaved subset leave (see the
    /// README); --vpls is per batch.
    #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
    pub target_rmse: Option<f64>,
    /// With --target-rmse: stop after this many batches even if the target is not met.
    #[arg(long, default_value_t = 256)]
    pub max_batches: u32,
    /// Render only VPLs a..b (indices into the walk's VPL list) into a partial file for `ir merge`.
    #[arg(long, value_name = "A..B")]
    pub vpl_range: Option<String>,
    /// Output: FILE.exr or FILE.png (both are written, plus FILE.json); FILE.irpart with --vpl-range.
    #[arg(short, long, default_value = "cornell.exr")]
    pub output: PathBuf,
    /// Compare with a reference EXR (from `ir reference`; its .var.exr is used if present) and
    /// record the relative RMSE outside the luminaire and its one-pixel border.
    #[arg(long, value_name = "REF.exr")]
    pub compare: Option<PathBuf>,
}

/// `ir reference`: the unbiased path tracer.
#[derive(clap::Args, Debug)]
pub struct ReferenceArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Samples per pixel [default: 256].
    #[arg(long)]
    pub spp: Option<u32>,
    /// Largest number of bounces after the camera hit (for comparisons with `render --bounces`) [default: unbounded].
    #[arg(long)]
    pub bounces: Option<u32>,
    /// Output FILE.exr or FILE.png (writes FILE.exr, FILE.png, FILE.json and FILE.var.exr,
    /// the per-pixel variance of the mean).
    #[arg(short, long, default_value = "reference.exr")]
    pub output: PathBuf,
}

/// `ir merge`: add partial renders.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Partial files written by `ir render --vpl-range` (together covering every VPL).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output FILE.exr or FILE.png (both written, plus FILE.json).
    #[arg(short, long, default_value = "merged.exr")]
    pub output: PathBuf,
    /// Multiplier applied before tone mapping the PNG.
    #[arg(long, default_value_t = 1.0, value_parser = crate::limits::positive_f32)]
    pub exposure: f32,
    /// Accept a set of parts that does not cover every VPL (the image is then a partial sum).
    #[arg(long)]
    pub allow_incomplete: bool,
}

/// The three output paths of an image command.
struct Outputs {
    exr: PathBuf,
    png: PathBuf,
    json: PathBuf,
}

fn outputs(path: &Path) -> Result<Outputs> {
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

fn load(spec: &str) -> Result<(Scene, RenderDefaults, String)> {
    if radiosity::cornell::CORNELL_VARIANTS.contains(&spec) {
        return Ok((
            radiosity::cornell::cornell_variant(spec)?,
            RenderDefaults::default(),
            spec.into(),
        ));
    }
    let (s, d) =
        load_scene(Path::new(spec)).with_context(|| format!("cannot load scene '{spec}'"))?;
    Ok((s, d, spec.to_string()))
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    crate::limits::check_threads(threads)?;
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}

fn progress_bar(rows: u64, quiet: bool, msg: &'static str) -> indicatif::ProgressBar {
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

fn target_progress(quiet: bool, ts: &radiosity::target::TargetSettings) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(u64::from(ts.max_batches));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("batches {pos} (at most {len}), {elapsed}: {msg}")
    {
        pb.set_style(style);
    }
    pb.set_message(format!("target {:.3}%", 100.0 * ts.target));
    pb
}

fn size(c: &CommonArgs, d: &RenderDefaults) -> (usize, usize) {
    (
        c.width.or(d.width).unwrap_or(512) as usize,
        c.height.or(d.height).unwrap_or(512) as usize,
    )
}

fn write_images(o: &Outputs, im: &Image, exposure: f32, record: &Value) -> Result<()> {
    write_atomic(&o.exr, |w| Ok(radiosity::io::write_exr(im, w)?))?;
    write_atomic(&o.png, |w| Ok(radiosity::io::write_png(im, exposure, w)?))?;
    write_json(&o.json, record)
}

fn write_json(path: &Path, record: &Value) -> Result<()> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, record)?;
        writeln!(w)?;
        Ok(())
    })
}

/// Parses `a..b`.
fn parse_range(s: &str) -> Result<Range<usize>> {
    let (a, b) = s
        .split_once("..")
        .with_context(|| format!("--vpl-range '{s}' is not of the form A..B"))?;
    let a: usize = a
        .trim()
        .parse()
        .with_context(|| format!("--vpl-range: bad start '{a}'"))?;
    let b: usize = b
        .trim()
        .parse()
        .with_context(|| format!("--vpl-range: bad end '{b}'"))?;
    if a > b {
        bail!("--vpl-range {a}..{b} is empty backwards (start > end)");
    }
    Ok(a..b)
}

fn parse_clamp(s: &str) -> Result<Option<f32>> {
    if matches!(s, "none" | "off" | "inf") {
        return Ok(None);
    }
    let x: f32 = s
        .parse()
        .with_context(|| format!("--clamp '{s}' is neither a number nor 'none'"))?;
    if x.is_nan() || x <= 0.0 || !x.is_finite() {
        bail!("--clamp {s} must be a positive number (or 'none')");
    }
    Ok(Some(x))
}

/// Runs `ir render`.
pub fn run_render(a: RenderArgs) -> Result<()> {
    let t0 = Instant::now();
    let range = a.vpl_range.as_deref().map(parse_range).transpose()?;
    let partial_out = a.output.with_extension("irpart");
    let out = if range.is_some() {
        if a.output.extension().and_then(|e| e.to_str()) != Some("irpart") {
            bail!("with --vpl-range the output is a partial file: give -o FILE.irpart");
        }
        check_writable(&partial_out)?;
        check_writable(&a.output.with_extension("json"))?;
        None
    } else {
        Some(outputs(&a.output)?)
    };
    let (scene, d, scene_name) = load(&a.common.scene)?;
    let t_scene = t0.elapsed().as_secs_f64();
    let (width, height) = size(&a.common, &d);
    let sequence: SequenceKind = match a.sequence.as_deref().or(d.sequence.as_deref()) {
        Some(s) => s.parse()?,
        None => radiosity::DEFAULT_SEQUENCE,
    };
    let clamp = match &a.clamp {
        Some(s) => parse_clamp(s)?,
        None => Some(d.clamp.unwrap_or(DEFAULT_CLAMP)),
    };
    let aa: AntiAliasing =
        a.aa.as_deref()
            .or(d.aa.as_deref())
            .unwrap_or("hammersley")
            .parse()?;
    let seed = a.common.seed.or(d.seed).unwrap_or(0);
    let config = RenderConfig {
        walk: WalkSettings {
            paths: a.vpls.or(d.vpls).unwrap_or(radiosity::DEFAULT_PATHS),
            max_bounces: a.bounces.or(d.bounces),
            absorption: a.absorption,
        },
        sequence,
        seed,
        gather: GatherSettings {
            width,
            height,
            passes: a.passes.or(d.passes).unwrap_or(DEFAULT_PASSES),
            aa,
            clamp,
            seed,
            vpl_range: range.clone(),
            // Kollig–Keller compensation is CPU-only (the GPU gather refuses it).
            compensate: !a.no_compensation && a.backend == Backend::Cpu,
            interleave: a.interleave.unwrap_or(DEFAULT_INTERLEAVE),
        },
    };
    radiosity::camera::check_resolution(width, height)?;
    let rho = radiosity::vpl::resolve_absorption(&scene, &config.walk)?;
    let total_vpls: u64 =
        radiosity::vpl::depth_counts(config.walk.paths, rho, config.walk.max_bounces)
            .iter()
            .sum();
    crate::limits::check_memory(
        radiosity::memory::gather_bytes(width, height, total_vpls),
        &format!("a {width}×{height} render of {total_vpls} VPLs"),
    )?;
    let reference = match &a.compare {
        Some(p) => Some(load_reference(p, width, height)?),
        None => None,
    };
    let target = match a.target_rmse {
        Some(t) => {
            if range.is_some() {
                bail!("--target-rmse renders whole images: it cannot be combined with --vpl-range");
            }
            if !sequence.is_randomized() {
                bail!(
                    "--target-rmse needs a randomised sequence ('{}' gives the same VPLs for every batch): use lms-sobol, owen-sobol, scrambled-halton or random",
                    sequence.name()
                );
            }
            let ts = radiosity::target::TargetSettings {
                target: t,
                max_batches: a.max_batches,
                min_batches: 4.min(a.max_batches.max(2)),
            };
            ts.check()?;
            Some(ts)
        }
        None => None,
    };
    let pool = pool(a.common.threads)?;
    let threads = pool.current_num_threads();
    if a.backend == Backend::Gpu && (scene.has_glossy() || scene.has_mirror()) {
        bail!(
            "the GPU backend renders Lambertian scenes only; use --backend cpu for glossy or mirror materials"
        );
    }
    let mut gpu = match a.backend {
        Backend::Cpu => None,
        Backend::Gpu => {
            if !a.no_compensation && !a.common.quiet {
                eprintln!("ir: the GPU backend has no bias compensation; rendering without it");
            }
            let gpu = radiosity::gpu::GpuRenderer::new()?;
            eprintln!("ir: GPU adapter: {}", gpu.adapter());
            Some(gpu)
        }
    };
    let adapter = gpu.as_ref().map(|g| g.adapter().to_string());
    // One whole render (walk, culling, gather) with the walk and the gather seeded by `seed`.
    let (mut t_walk, mut t_gather) = (0.0f64, 0.0f64);
    let mut cull_report = None;
    let mut vpl_count = 0usize;
    let mut depth_counts = Vec::new();
    let mut absorption = 0.0f32;
    let mut render_once = |seed: u64, pb: &indicatif::ProgressBar| -> Result<Accumulation> {
        let mut config = config.clone();
        config.seed = seed;
        config.gather.seed = seed;
        let t1 = Instant::now();
        let vpls = pool.install(|| radiosity::walk(&scene, &config))?;
        let vpls = if a.cull || a.cull_threshold.is_some() {
            let cs = radiosity::cull::CullSettings {
                facing: a.cull,
                threshold: a.cull_threshold,
                secondary: config.gather.compensate || scene.has_mirror(),
                clamp,
                ..Default::default()
            };
            let (v, r) = radiosity::cull::cull(&scene, &vpls, &cs)?;
            cull_report = Some(r);
            v
        } else {
            vpls
        };
        t_walk += t1.elapsed().as_secs_f64();
        vpl_count += vpls.vpls.len();
        depth_counts.clone_from(&vpls.depth_counts);
        absorption = vpls.absorption;
        let t2 = Instant::now();
        let acc = match gpu.as_mut() {
            None => pool.install(|| gather(&scene, &vpls, &config.gather, &|n| pb.inc(n)))?,
            Some(gpu) => {
                let acc = gpu.gather(
                    &scene,
                    &vpls,
                    &config.gather,
                    &radiosity::gpu::GpuSettings::default(),
                )?;
                pb.inc(config.gather.height as u64);
                acc
            }
        };
        t_gather += t2.elapsed().as_secs_f64();
        Ok(acc)
    };
    let mut target_record = None;
    let acc = match &target {
        None => {
            let pb = progress_bar(height as u64, a.common.quiet, "gathering");
            let acc = render_once(seed, &pb)?;
            pb.finish_and_clear();
            acc
        }
        Some(ts) => {
            let mask = radiosity::metrics::luminaire_mask(&scene, width, height, 1)?;
            let pb = target_progress(a.common.quiet, ts);
            let hidden = indicatif::ProgressBar::hidden();
            let out = radiosity::target::render_to_target(
                ts,
                Some(&mask),
                // Batch 0 is the plain render with `seed`; the others are further scramblings.
                |b| {
                    render_once(
                        seed.wrapping_add(b.wrapping_mul(0x9e37_79b9_7f4a_7c15)),
                        &hidden,
                    )
                },
                &|b, e| {
                    pb.set_position(u64::from(b));
                    if e.is_finite() {
                        pb.set_message(format!("estimated relative RMSE {:.3}%", 100.0 * e));
                    }
                },
            )?;
            pb.finish_and_clear();
            if !out.met && !a.common.quiet {
                eprintln!(
                    "ir: warning: --target-rmse {} not met after {} batches (estimate {:.3}%)",
                    ts.target,
                    out.batches,
                    100.0 * out.estimate()
                );
            }
            target_record = Some(json!({
                "target_relative_rmse": ts.target,
                "met": out.met,
                "batches": out.batches,
                "paths_per_batch": config.walk.paths,
                "estimated_relative_rmse": out.estimate(),
                "estimates": out.estimates,
                "vpls_total": vpl_count,
                "estimate_covers": "variance between independent batches, outside the luminaire and its 1-px border; not the clamp bias or the interleaving filter's blur",
            }));
            out.mean
        }
    };
    let settings = json!({
        "scene": scene_name,
        "backend": a.backend.name(),
        "adapter": adapter,
        "width": width,
        "height": height,
        "paths": config.walk.paths,
        "bounces": config.walk.max_bounces,
        "absorption": absorption,
        "sequence": sequence.name(),
        "clamp": clamp,
        "aa": aa.name(),
        "passes": config.gather.passes,
        "interleave": config.gather.interleave,
        "compensation": config.gather.compensate,
        "seed": seed,
    });
    let mut record = json!({
        "command": "render",
        "settings": settings,
        "vpl_count": vpl_count,
        "depth_counts": depth_counts,
        "vpl_range": range.as_ref().map(|r| [r.start, r.end]),
        "threads": threads,
        "time_s": { "scene": t_scene, "walk": t_walk, "gather": t_gather, "total": t0.elapsed().as_secs_f64() },
        "clamped_energy_fraction": acc.clamped_fraction(),
        "compensated_energy_fraction": acc.compensated_fraction(),
        "shadow_rays": acc.shadow_rays,
        "ns_per_vpl_pixel": t_gather * 1e9 * threads as f64 / (vpl_count.max(1) as f64 * (width * height) as f64),
    });
    if let Some(t) = target_record {
        record["target"] = t;
    }
    if let Some(r) = &cull_report {
        record["cull"] = json!({
            "input_vpls": r.input,
            "zero_power": r.zero_power,
            "facing_away": r.facing_away,
            "below_threshold": r.below_threshold,
            "receivers": r.receivers,
            "facing_skipped": r.facing_skipped,
            "threshold_energy_fraction_estimate": r.threshold_energy_fraction,
        });
    }
    if let Some(out) = out {
        let image = acc.image();
        if let Some((r, var)) = &reference {
            record["compare"] = compare(&scene, &image, r, var.as_ref())?;
        }
        write_images(&out, &image, a.common.exposure, &record)?;
        if !a.common.quiet {
            eprintln!(
                "ir: {} VPLs from {} paths{}, walk {:.3} s, gather {:.2} s, clamp removed {:.2}% of the VPL light; wrote {}",
                vpl_count,
                config.walk.paths,
                record["target"]["batches"]
                    .as_u64()
                    .map_or(String::new(), |b| format!(" × {b} batches")),
                t_walk,
                t_gather,
                100.0 * acc.clamped_fraction(),
                out.exr.display()
            );
            if let Some(c) = record.get("compare") {
                eprintln!("ir: vs reference: {c}");
            }
        }
    } else {
        write_atomic(&partial_out, |w| {
            Ok(radiosity::io::write_partial(&acc, &settings, w)?)
        })?;
        write_json(&a.output.with_extension("json"), &record)?;
    }
    Ok(())
}

type RefPair = (Image, Option<Image>);

fn load_reference(p: &Path, width: usize, height: usize) -> Result<RefPair> {
    let r = radiosity::io::read_image(p)
        .with_context(|| format!("cannot read reference '{}'", p.display()))?;
    if (r.width, r.height) != (width, height) {
        bail!(
            "reference '{}' is {}×{}, the render {width}×{height}",
            p.display(),
            r.width,
            r.height
        );
    }
    let vp = p.with_extension("var.exr");
    let var = if vp.is_file() {
        Some(radiosity::io::read_image(&vp)?)
    } else {
        None
    };
    Ok((r, var))
}

fn compare(scene: &Scene, im: &Image, r: &Image, var: Option<&Image>) -> Result<Value> {
    let mask = radiosity::metrics::luminaire_mask(scene, im.width, im.height, 1)?;
    let raw = radiosity::metrics::relative_rmse(im, r, Some(&mask))?;
    let mut v = json!({ "relative_rmse_raw": raw, "mask": "outside the luminaire and its one-pixel border",
        "pixels_compared": mask.iter().filter(|&&m| m).count() });
    if let Some(var) = var {
        let (corr, _, noise) = radiosity::metrics::relative_rmse_debiased(im, r, var, Some(&mask))?;
        v["relative_rmse_noise_corrected"] = json!(corr);
        v["reference_noise"] = json!(noise);
    }
    Ok(v)
}

/// Runs `ir reference`.
pub fn run_reference(a: ReferenceArgs) -> Result<()> {
    let t0 = Instant::now();
    let out = outputs(&a.output)?;
    let var_path = a.output.with_extension("var.exr");
    check_writable(&var_path)?;
    let (scene, d, scene_name) = load(&a.common.scene)?;
    let (width, height) = size(&a.common, &d);
    let s = ReferenceSettings {
        width,
        height,
        spp: a.spp.or(d.spp).unwrap_or(256),
        seed: a.common.seed.or(d.seed).unwrap_or(0),
        max_bounces: a.bounces,
    };
    radiosity::camera::check_resolution(width, height)?;
    crate::limits::check_memory(
        radiosity::memory::reference_bytes(width, height),
        &format!("a {width}×{height} reference"),
    )?;
    let pool = pool(a.common.threads)?;
    let pb = progress_bar(height as u64, a.common.quiet, "path tracing");
    let t1 = Instant::now();
    let r = pool.install(|| path_trace(&scene, &s, &|n| pb.inc(n)))?;
    let t_trace = t1.elapsed().as_secs_f64();
    pb.finish_and_clear();
    let mask = radiosity::metrics::luminaire_mask(&scene, width, height, 1)?;
    let noise = {
        let (mut v, mut n) = (0.0f64, 0.0f64);
        for (i, &inside) in mask.iter().enumerate() {
            if inside {
                let s = r.variance.pixels[i].as_dvec3();
                v += s.x + s.y + s.z;
                n += r.mean.pixels[i].as_dvec3().length_squared();
            }
        }
        // No lit pixel outside the luminaire (a tiny image): the relative noise is undefined.
        if n > 0.0 { Some((v / n).sqrt()) } else { None }
    };
    let record = json!({
        "command": "reference",
        "settings": { "scene": scene_name, "width": width, "height": height, "spp": s.spp, "seed": s.seed, "bounces": s.max_bounces,
                      "estimator": "path tracing, NEE + cosine sampling, Russian roulette after 3 bounces" },
        "threads": pool.current_num_threads(),
        "time_s": { "trace": t_trace, "total": t0.elapsed().as_secs_f64() },
        "relative_noise_outside_luminaire": noise,
    });
    write_atomic(&var_path, |w| Ok(radiosity::io::write_exr(&r.variance, w)?))?;
    write_images(&out, &r.mean, a.common.exposure, &record)?;
    if !a.common.quiet {
        eprintln!(
            "ir: {} spp in {t_trace:.1} s, relative noise {}; wrote {}",
            s.spp,
            noise.map_or("n/a".to_string(), |x| format!("{:.3}%", 100.0 * x)),
            out.exr.display()
        );
    }
    Ok(())
}

/// Runs `ir merge`.
pub fn run_merge(a: MergeArgs) -> Result<()> {
    let out = outputs(&a.output)?;
    let mut parts = Vec::new();
    let mut meta: Option<Value> = None;
    for p in &a.inputs {
        let f = std::fs::File::open(p).with_context(|| format!("cannot open '{}'", p.display()))?;
        let (acc, m) = radiosity::io::read_partial(&mut std::io::BufReader::new(f))
            .with_context(|| format!("'{}'", p.display()))?;
        match &meta {
            None => meta = Some(m),
            Some(first) if *first != m => {
                bail!(
                    "'{}' was rendered with other settings ({m}) than '{}' ({first})",
                    p.display(),
                    a.inputs[0].display()
                )
            }
            Some(_) => {}
        }
        parts.push(acc);
    }
    let merged = Accumulation::merge(&parts)?;
    if !merged.is_complete() && !a.allow_incomplete {
        bail!(
            "the parts cover VPLs {:?} of 0..{}; add the missing ranges or pass --allow-incomplete",
            merged.vpl_ranges,
            merged.total_vpls
        );
    }
    let record = json!({
        "command": "merge",
        "inputs": a.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "settings": meta,
        "vpl_ranges": merged.vpl_ranges.iter().map(|r| [r.start, r.end]).collect::<Vec<_>>(),
        "total_vpls": merged.total_vpls,
        "complete": merged.is_complete(),
        "clamped_energy_fraction": merged.clamped_fraction(),
        "compensated_energy_fraction": merged.compensated_fraction(),
        "shadow_rays": merged.shadow_rays,
    });
    write_images(&out, &merged.image(), a.exposure, &record)
}
