//! `--target-rmse`: independent batches until the estimated error meets the target.

use super::RenderArgs;
use super::record::TargetRecord;
use super::renderer::Renderer;
use anyhow::{Result, bail};
use radiosity::{Accumulation, RenderConfig};

/// The error-target settings `--target-rmse` asks for, checked against the rest.
pub(super) fn target_settings(
    a: &RenderArgs,
    config: &RenderConfig,
) -> Result<Option<radiosity::pipeline::target::TargetSettings>> {
    let Some(t) = a.target_rmse else {
        return Ok(None);
    };
    if config.gather.vpl_range.is_some() {
        bail!("--target-rmse renders whole images: it cannot be combined with --vpl-range");
    }
    if !config.sequence.is_randomized() {
        bail!(
            "--target-rmse needs a randomised sequence ('{}' gives the same VPLs for every batch): use lms-sobol, owen-sobol, scrambled-halton or random",
            config.sequence.name()
        );
    }
    let ts = radiosity::pipeline::target::TargetSettings {
        target: t,
        max_batches: a.max_batches,
        min_batches: 4.min(a.max_batches.max(2)),
    };
    ts.check()?;
    Ok(Some(ts))
}

/// Renders independent batches until the target is met; the mean and the record's part.
pub(super) fn render_to_target(
    r: &mut Renderer,
    ts: &radiosity::pipeline::target::TargetSettings,
    quiet: bool,
) -> Result<(Accumulation, TargetRecord)> {
    let (scene, s) = (r.scene, &r.config.gather);
    let mask = radiosity::reference::metrics::luminaire_mask(scene, s.width, s.height, 1)?;
    let pb = target_progress(quiet, ts);
    let hidden = indicatif::ProgressBar::hidden();
    let seed = r.config.seed;
    let out = radiosity::pipeline::target::render_to_target(
        ts,
        Some(&mask),
        // Batch 0 is the plain render with `seed`; the others are further scramblings.
        |b| {
            r.render(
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
    if !out.met && !quiet {
        eprintln!(
            "ir: warning: --target-rmse {} not met after {} batches (estimate {:.3}%)",
            ts.target,
            out.batches,
            100.0 * out.estimate()
        );
    }
    let record = TargetRecord {
        target_relative_rmse: ts.target,
        met: out.met,
        batches: out.batches,
        paths_per_batch: r.config.walk.paths,
        estimated_relative_rmse: out.estimate(),
        estimates: out.estimates.clone(),
        vpls_total: r.vpl_count,
        estimate_covers: "variance between independent batches, outside the luminaire and its 1-px border; not the clamp bias or the interleaving filter's blur",
    };
    Ok((out.mean, record))
}

/// The batches' progress bar (hidden with `quiet`).
fn target_progress(
    quiet: bool,
    ts: &radiosity::pipeline::target::TargetSettings,
) -> indicatif::ProgressBar {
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
