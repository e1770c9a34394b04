//! The progress of `ir render` on standard error: the bar of image rows or of error-target
//! batches, the GPU adapter and the notes of the pipeline.

use super::progress_bar;
use radiosity::pipeline::RenderProgress;
use radiosity::pipeline::target::TargetSettings;

/// The progress of `ir render` on stderr: a bar of image rows, or with an error target one
/// of batches (the rows of each batch's gather are not shown), and the notes.
pub(super) struct Progress {
    rows: indicatif::ProgressBar,
    batches: Option<indicatif::ProgressBar>,
    quiet: bool,
}

impl Progress {
    pub(super) fn new(height: usize, target: Option<&TargetSettings>, quiet: bool) -> Self {
        let batches = target.map(|ts| {
            if quiet {
                return indicatif::ProgressBar::hidden();
            }
            let pb = indicatif::ProgressBar::new(u64::from(ts.max_batches));
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "batches {pos} (at most {len}), {elapsed}: {msg}",
            ) {
                pb.set_style(style);
            }
            pb.set_message(format!("target {:.3}%", 100.0 * ts.target));
            pb
        });
        let rows = match batches {
            Some(_) => indicatif::ProgressBar::hidden(),
            None => progress_bar(height as u64, quiet, "gathering"),
        };
        Self {
            rows,
            batches,
            quiet,
        }
    }

    pub(super) fn finish(&self) {
        self.rows.finish_and_clear();
        if let Some(b) = &self.batches {
            b.finish_and_clear();
        }
    }
}

impl RenderProgress for Progress {
    fn rows(&self, n: u64) {
        self.rows.inc(n);
    }

    fn device(&self, name: &str) {
        eprintln!("ir: GPU adapter: {name}");
    }

    fn note(&self, note: &str) {
        if !self.quiet {
            eprintln!("ir: {note}");
        }
    }

    fn batch(&self, batch: u32, estimate: f64) {
        if let Some(pb) = &self.batches {
            pb.set_position(u64::from(batch) + 1);
            if estimate.is_finite() {
                pb.set_message(format!("estimated relative RMSE {:.3}%", 100.0 * estimate));
            }
        }
    }
}
