//! `ir reference` (path-traced ground truth) and `ir merge` (adding partial renders made with
//! `ir render --vpl-range`).

use crate::cmd_render::{CommonArgs, load, outputs, pool, progress_bar, write_images};
use crate::output::{OutputSet, check_writable};
use anyhow::{Context, Result, bail};
use radiosity::Accumulation;
use radiosity::reference::{ReferenceSettings, path_trace};
use radiosity::scene::loader::RenderDefaults;
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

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

/// Runs `ir reference`.
pub fn run_reference(a: ReferenceArgs) -> Result<()> {
    let t0 = Instant::now();
    let out = outputs(&a.output)?;
    let var_path = a.output.with_extension("var.exr");
    check_writable(&var_path)?;
    let (mut scene, file, scene_name) = load(&a.common.scene)?;
    a.common.camera.apply(&mut scene)?;
    let given = RenderDefaults {
        spp: a.spp,
        ..a.common.layer()
    };
    let s = ReferenceSettings {
        max_bounces: a.bounces,
        ..given.over(&file).reference()
    };
    let (width, height) = (s.width, s.height);
    radiosity::scene::camera::check_resolution(width, height)?;
    crate::limits::check_memory(
        radiosity::pipeline::memory::reference_bytes(width, height),
        &format!("a {width}×{height} reference"),
    )?;
    let pool = pool(a.common.threads)?;
    let pb = progress_bar(height as u64, a.common.quiet, "path tracing");
    let t1 = Instant::now();
    let r = pool.install(|| path_trace(&scene, &s, &|n| pb.inc(n)))?;
    let t_trace = t1.elapsed().as_secs_f64();
    pb.finish_and_clear();
    let mask = radiosity::reference::metrics::luminaire_mask(&scene, width, height, 1)?;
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
    // The four files as one set: all new, or (on a failure) all as before.
    let mut set = OutputSet::new();
    set.add(&out.exr, |w| Ok(radiosity::output::write_exr(&r.mean, w)?))?;
    set.add(&out.png, |w| {
        Ok(radiosity::output::write_png(&r.mean, a.common.exposure, w)?)
    })?;
    set.add(&out.json, |w| {
        serde_json::to_writer_pretty(&mut *w, &record)?;
        writeln!(w)?;
        Ok(())
    })?;
    set.add(&var_path, |w| {
        Ok(radiosity::output::write_exr(&r.variance, w)?)
    })?;
    set.commit()?;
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
        let (acc, m) = radiosity::output::read_partial(&mut std::io::BufReader::new(f))
            .with_context(|| format!("'{}'", p.display()))?;
        match &meta {
            None => meta = Some(m),
            Some(first) if *first != m => {
                bail!(
                    "'{}' was rendered with other settings than '{}': {}",
                    p.display(),
                    a.inputs[0].display(),
                    settings_diff(first, &m)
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

/// Differences listed by [`settings_diff`] before the rest are only counted.
const DIFF_SHOWN: usize = 3;

/// The settings that differ between `first` and `other` (JSON objects, compared field by
/// field and nested fields by dotted path), as `field OTHER instead of FIRST`: the first few,
/// each value cut short, so that a mismatch reads as one line.
fn settings_diff(first: &Value, other: &Value) -> String {
    let mut out = Vec::new();
    diff_into("settings", Some(first), Some(other), &mut out);
    let more = out.len().saturating_sub(DIFF_SHOWN);
    out.truncate(DIFF_SHOWN);
    let mut line = out.join(", ");
    if more > 0 {
        line.push_str(&format!(" and {more} more"));
    }
    line
}

fn diff_into(path: &str, a: Option<&Value>, b: Option<&Value>, out: &mut Vec<String>) {
    if let (Some(Value::Object(x)), Some(Value::Object(y))) = (a, b) {
        let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
        for k in keys {
            let p = if path == "settings" {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            diff_into(&p, x.get(k), y.get(k), out);
        }
    } else if a != b {
        out.push(format!("{path} {} instead of {}", brief(b), brief(a)));
    }
}

/// A JSON value for a one-line message: at most 40 characters, `absent` for a missing field.
fn brief(v: Option<&Value>) -> String {
    let Some(v) = v else {
        return "absent".into();
    };
    let s = v.to_string();
    if s.chars().count() <= 40 {
        s
    } else {
        s.chars().take(39).chain(['…']).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_diff_names_the_fields_with_both_values() {
        let a = json!({"seed": 0, "clamp": null, "scene": {"name": "cornell", "tris": 36}});
        let b = json!({"seed": 9, "clamp": 5.0, "scene": {"name": "cornell", "tris": 38}});
        assert_eq!(
            settings_diff(&a, &b),
            "clamp 5.0 instead of null, scene.tris 38 instead of 36, seed 9 instead of 0"
        );
        let c = json!({"seed": 1, "clamp": null, "scene": {"name": "x".repeat(60)}, "new": 1});
        let d = settings_diff(&a, &c);
        assert!(
            d.starts_with("new 1 instead of absent, scene.name \"xxx"),
            "{d}"
        );
        assert!(d.contains("…") && d.ends_with(" and 1 more"), "{d}");
    }
}
