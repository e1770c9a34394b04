//! `ir converge`: the convergence studies of [`radiosity::convergence`], written as CSV + JSON
//! (one row per sequence × N × repetition), plotted (PNG and SVG) and summarised as a table of
//! fitted slopes.
//!
//! Files, for each study `S` in `-o DIR` (default `out/converge`):
//! * `S.csv`: the rows (`study,case,dims,sequence,n,rep,seed,estimate,exact,error,wall_s`);
//! * `S.json`: the settings, the series (RMSE by N) with their fits, and the rows;
//! * `S_<group>.png|svg`: log–log RMSE against N, one panel per case, with the fitted lines
//!   and their 95 % confidence bands; `S_<group>_time.png|svg`: RMSE against wall time.

mod parts;
mod plot;

use crate::output::OutputSet;
use anyhow::{Context, Result};
use radiosity::convergence::images::{
    CornellStudy, StudyScene, TimeStudy, equal_error_speedup, error_at_time,
};
use radiosity::convergence::integrals::{IntegralStudy, PixelStudy, expected_slope};
use radiosity::convergence::parts::PartRows;
use radiosity::convergence::{Row, Series, summarise, to_csv};
use radiosity::shard::Shard;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A study of `ir converge`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Study {
    /// Study 1: Genz integrands in d = 2…32, disc and triangle indicators in 2-D, interlaced
    /// Sobol nets of order 1…3 on smooth 2-D (and, in the full study, 3-D) integrands.
    Integrals,
    /// Study 2: anti-aliasing of pixels crossed by an edge.
    Pixels,
    /// Study 3: the Cornell box image error against the number of VPLs.
    Cornell,
    /// Study 4: error against wall time, Instant Radiosity against the path tracer.
    Time,
}

impl Study {
    const ALL: [Study; 4] = [Study::Integrals, Study::Pixels, Study::Cornell, Study::Time];

    /// The study called `name`, as [`Study::name`] writes it.
    fn from_name(name: &str) -> Option<Study> {
        Study::ALL.into_iter().find(|s| s.name() == name)
    }

    fn name(self) -> &'static str {
        match self {
            Study::Integrals => "integrals",
            Study::Pixels => "pixels",
            Study::Cornell => "cornell",
            Study::Time => "time",
        }
    }
}

/// The scene of study 4.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeScene {
    /// The Cornell box; the second error measure leaves out the luminaire (case `masked`).
    Cornell,
    /// The two rooms; the second error measure covers the pixels that see room A (case
    /// `room-a`).
    TwoRooms,
}

impl From<TimeScene> for StudyScene {
    fn from(s: TimeScene) -> StudyScene {
        match s {
            TimeScene::Cornell => StudyScene::Cornell,
            TimeScene::TwoRooms => StudyScene::TwoRooms,
        }
    }
}

/// `ir converge`: measure convergence rates and error against run time.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// `merge`: combine the parts of sharded studies.
    #[command(subcommand)]
    pub action: Option<Action>,
    /// Run the reduced studies (about a minute for all four on 2 cores; the full ones take tens
    /// of minutes, most of it the path-traced references, which are cached in the output
    /// directory and reused).
    #[arg(long)]
    pub quick: bool,
    /// Studies to run, comma-separated or repeated [default: all].
    #[arg(long = "study", value_enum, value_delimiter = ',')]
    pub studies: Vec<Study>,
    /// Output directory (created if missing).
    #[arg(short, long, default_value = "out/converge")]
    pub out: PathBuf,
    /// Base seed of the randomisations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Repetitions (studies 1 and 3) or edges (study 2), instead of the preset's.
    #[arg(long)]
    pub reps: Option<u32>,
    /// Largest log2 N of studies 1 and 2, instead of the preset's.
    #[arg(long)]
    pub log2_max: Option<u32>,
    /// Write CSV and JSON only.
    #[arg(long)]
    pub no_plots: bool,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Study 4 also times Instant Radiosity on the wgpu backend (series `ir-gpu`, its defaults:
    /// the CPU's compensation runs beside the GPU gather); fails if no adapter exists.
    #[arg(long)]
    pub gpu: bool,
    /// Study 4 also times Instant Radiosity with the light-tree gatherers at these light-path
    /// counts (series `ir-lightcuts` and `ir-stochastic`, default error and cut size).
    #[arg(long, value_name = "N,…", value_delimiter = ',')]
    pub tree_paths: Vec<u32>,
    /// Study 4 also times Instant Radiosity with the VPLs sampled where the camera looks, at
    /// these light-path counts (series `ir-bidirectional` and `ir-metropolis`, the default
    /// parameters of `ir render --vpl-sampling bidirectional|metropolis`).
    #[arg(long, value_name = "N,…", value_delimiter = ',')]
    pub sampling_paths: Vec<u32>,
    /// Study 4's scene: the Cornell box, or the two rooms (error also over the pixels whose
    /// primary hit is in room A).
    #[arg(long, value_enum, default_value = "cornell")]
    pub scene: TimeScene,
    /// Study 4's image side (width = height), instead of the preset's.
    #[arg(long, value_name = "PIXELS")]
    pub size: Option<usize>,
    /// Run only part K of N of each study's work list (units i with i mod N = K − 1), written
    /// as `S.part.csv` + `S.part.json` for `ir converge merge`. Seeds do not depend on the
    /// part. The path-traced references of studies 3 and 4 are only read (see
    /// --reference-only).
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Compute (or check) the cached references of studies 3 and 4 and stop: run once before
    /// the parts of a sharded run.
    #[arg(long, conflicts_with = "shard")]
    pub reference_only: bool,
    /// Directory of the cached references [default: the output directory].
    #[arg(long, value_name = "DIR")]
    pub reference_cache: Option<PathBuf>,
}

/// The subcommands of `ir converge`.
#[derive(clap::Subcommand, Debug)]
pub enum Action {
    /// Combine the parts written with --shard into the CSV, JSON and plots of the whole run.
    Merge(parts::MergeArgs),
}

/// Parses `K/N` for clap (its message without the setting's name: clap adds the flag's).
pub(crate) fn parse_shard(s: &str) -> std::result::Result<Shard, String> {
    s.parse().map_err(|e: radiosity::Error| match e {
        radiosity::Error::InvalidSetting { reason, .. } => reason,
        e => e.to_string(),
    })
}

/// A study with its settings resolved (preset plus overrides), checked before anything runs.
enum Prepared {
    Integrals(IntegralStudy),
    Pixels(PixelStudy),
    Cornell(CornellStudy),
    Time(TimeStudy),
}

/// The quick or the full preset of a study.
fn preset<T>(quick: bool, quick_preset: fn() -> T, full_preset: fn() -> T) -> T {
    if quick { quick_preset() } else { full_preset() }
}

impl Prepared {
    fn new(study: Study, args: &Args) -> Prepared {
        match study {
            Study::Integrals => {
                let mut s = preset(args.quick, IntegralStudy::quick, IntegralStudy::full);
                s.seed = args.seed;
                if let Some(r) = args.reps {
                    s.reps = r;
                }
                if let Some(k) = args.log2_max {
                    s.log2_max = k;
                }
                Prepared::Integrals(s)
            }
            Study::Pixels => {
                let mut s = preset(args.quick, PixelStudy::quick, PixelStudy::full);
                s.seed = args.seed;
                if let Some(r) = args.reps {
                    s.edges = r;
                }
                if let Some(k) = args.log2_max {
                    s.log2_max = k;
                }
                Prepared::Pixels(s)
            }
            Study::Cornell => {
                let mut s = preset(args.quick, CornellStudy::quick, CornellStudy::full);
                s.seed = args.seed;
                if let Some(r) = args.reps {
                    s.reps = r;
                }
                Prepared::Cornell(s)
            }
            Study::Time => {
                let mut s = preset(args.quick, TimeStudy::quick, TimeStudy::full);
                s.seed = args.seed;
                if args.gpu {
                    s.gpu_paths = s.paths.clone();
                }
                s.tree_paths = args.tree_paths.clone();
                s.sampling_paths = args.sampling_paths.clone();
                s.scene = args.scene.into();
                if let Some(side) = args.size {
                    (s.width, s.height) = (side, side);
                }
                Prepared::Time(s)
            }
        }
    }

    fn check(&self) -> radiosity::Result<()> {
        match self {
            Prepared::Integrals(s) => s.check(),
            Prepared::Pixels(s) => s.check(),
            Prepared::Cornell(s) => s.check(),
            Prepared::Time(s) => s.check(),
        }
    }
}

impl Prepared {
    /// The settings as the JSON output records them.
    fn settings(&self) -> serde_json::Value {
        match self {
            Prepared::Integrals(s) => json!({
                "families": s.families.iter().map(|f| f.name()).collect::<Vec<_>>(),
                "dims": s.dims, "indicators": s.indicators,
                "sequences": s.sequences.iter().map(|k| k.name()).collect::<Vec<_>>(),
                "log2_min": s.log2_min, "log2_max": s.log2_max, "reps": s.reps, "seed": s.seed,
                "higher_order": s.higher_order.iter().map(|n| n.to_string()).collect::<Vec<_>>(),
                "higher_order_dims": s.higher_order_dims,
                "higher_order_log2_max": s.higher_order.iter().map(|n| s.log2_max.min(n.log2_cap())).collect::<Vec<_>>(),
                "randomisation": "seeded scrambling for randomised kinds; Cranley–Patterson rotation for halton, sobol, hammersley; a digital shift (after linear scrambling for lms) for the interlaced nets",
                "error": "relative |estimate - exact| / |exact| (oscillatory: / L2 norm of the integrand)",
            }),
            Prepared::Pixels(s) => json!({
                "edges": s.edges,
                "samplers": s.samplers.iter().map(|k| k.name()).collect::<Vec<_>>(),
                "log2_min": s.log2_min, "log2_max": s.log2_max, "seed": s.seed,
                "error": "absolute |estimate - coverage| of the unit pixel",
            }),
            Prepared::Cornell(s) => json!({
                "scene": "cornell", "width": s.width, "height": s.height, "paths": s.paths,
                "sequences": s.sequences.iter().map(|k| k.name()).collect::<Vec<_>>(),
                "reps": s.reps, "passes": s.passes, "reference_spp": s.reference_spp,
                "clamp_floor": s.clamp_floor, "seed": s.seed,
                "n": "nominal number of VPLs, sum over j of floor(N rho^j): the same for every sequence",
                "error": "relative RMSE against the path-traced reference, its noise subtracted; all pixels, or without the luminaire and its 1-pixel border (masked); masked-bias: error of the mean of the repetitions",
            }),
            Prepared::Time(s) => json!({
                "scene": s.scene.name(), "width": s.width, "height": s.height, "paths": s.paths, "spp": s.spp,
                "gpu_paths": s.gpu_paths, "tree_paths": s.tree_paths, "sampling_paths": s.sampling_paths,
                "sequence": s.sequence.name(), "reference_spp": s.reference_spp, "seed": s.seed,
                "n": "nominal VPLs of Keller's walk at the series' light-path count (every ir-* series) or samples per pixel (path-tracer)",
                "error": format!("relative RMSE against the path-traced reference, its noise subtracted; all: all pixels; {}", s.scene.mask_description()),
                "wall_s": "whole render on all threads (ir-gpu: walk + GPU gather, device created beforehand; ir-bidirectional, ir-metropolis: candidate walk and selection, or chain, + gather)",
            }),
        }
    }

    /// Runs part `shard` of the study; the references are computed when missing only if
    /// `compute_reference`.
    fn run(&self, cache: &Path, shard: Shard, compute_reference: bool) -> Result<PartRows> {
        Ok(match self {
            Prepared::Integrals(s) => s.run_shard(shard)?,
            Prepared::Pixels(s) => s.run_shard(shard)?,
            Prepared::Cornell(s) => s.run_shard(
                &radiosity::cornell_box()?,
                Some(cache),
                shard,
                compute_reference,
            )?,
            Prepared::Time(s) => s.run_shard(Some(cache), shard, compute_reference)?,
        })
    }

    /// Computes the study's cached reference if it has one and it is missing.
    fn make_reference(&self, cache: &Path) -> Result<bool> {
        match self {
            Prepared::Cornell(s) => s.reference(&radiosity::cornell_box()?, Some(cache))?,
            Prepared::Time(s) => s.reference(Some(cache))?,
            _ => return Ok(false),
        };
        Ok(true)
    }
}

/// Creates `dir` (an error if it is a file) and checks that files can be created in it.
fn create_dir(dir: &Path, what: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!("the {what} '{}' is a file", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the {what} '{}'", dir.display()))?;
    crate::output::check_dir_writable(dir)
}

/// Runs `ir converge`.
pub fn run(args: Args) -> Result<()> {
    // The tables of a merge and of a whole run go to standard output: a closed one fails
    // before the work (a part or the references alone print no table).
    if let Some(Action::Merge(m)) = args.action {
        crate::output::check_stdout()?;
        return parts::merge(m);
    }
    crate::limits::check_threads(args.threads)?;
    if let Some(t) = args.threads {
        // A second initialisation (impossible here: one command per process) would only keep the first.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global();
    }
    let studies = if args.studies.is_empty() {
        Study::ALL.to_vec()
    } else {
        args.studies.clone()
    };
    // Every setting is checked before the output directory is created or anything runs.
    let prepared: Vec<(Study, Prepared)> = studies
        .iter()
        .map(|&s| (s, Prepared::new(s, &args)))
        .collect();
    for (_, p) in &prepared {
        p.check()?;
    }
    let cache = args.reference_cache.clone().unwrap_or(args.out.clone());
    if args.reference_only {
        create_dir(&cache, "reference cache")?;
        for (study, p) in &prepared {
            if p.make_reference(&cache)? {
                eprintln!(
                    "ir converge: reference of {} in {}",
                    study.name(),
                    cache.display()
                );
            }
        }
        return Ok(());
    }
    if args.shard.is_none() {
        crate::output::check_stdout()?;
    }
    create_dir(&args.out, "output directory")?;
    if let Some(shard) = args.shard {
        for (study, p) in &prepared {
            let t = Instant::now();
            let part = p
                .run(&cache, shard, false)
                .with_context(|| format!("{} part {shard}", study.name()))?;
            let elapsed = t.elapsed().as_secs_f64();
            parts::write_part(
                &args.out,
                study.name(),
                args.quick,
                p.settings(),
                shard,
                &part,
                elapsed,
            )?;
        }
        eprintln!("ir converge: wrote part {shard} to {}", args.out.display());
        return Ok(());
    }
    if !args.no_plots {
        plot::register_font()?;
    }
    for (study, prepared) in prepared {
        let t = Instant::now();
        let rows = prepared.run(&cache, Shard::WHOLE, true)?.into_rows();
        let elapsed = t.elapsed().as_secs_f64();
        let doc = Summary {
            study,
            quick: args.quick,
            settings: prepared.settings(),
            elapsed,
            shards: None,
        };
        finish(&args.out, &doc, &rows, args.no_plots)?;
    }
    println!();
    eprintln!("ir converge: wrote {}", args.out.display());
    Ok(())
}

/// What the JSON output says about a study besides its rows and series.
struct Summary {
    study: Study,
    quick: bool,
    settings: serde_json::Value,
    /// Seconds: the run's, or the sum of its parts'.
    elapsed: f64,
    /// The number of parts a merged study came from.
    shards: Option<u32>,
}

/// Writes a study's CSV, JSON and plots and prints its tables.
/// The files go out as one [`OutputSet`]: a study's CSV, JSON and plots are all new, or (when
/// one of them fails) all as they were.
fn finish(dir: &Path, doc: &Summary, rows: &[Row], no_plots: bool) -> Result<()> {
    let name = doc.study.name();
    let series = summarise(rows, expected_slope);
    let mut set = OutputSet::new();
    write_outputs(&mut set, dir, doc, rows, &series)?;
    if !no_plots {
        plot_study(&mut set, dir, doc, &series)?;
    }
    set.commit()?;
    print_table(name, &series, doc.elapsed);
    if doc.study == Study::Time {
        print_ratios(&series);
    }
    Ok(())
}

fn write_outputs(
    set: &mut OutputSet,
    dir: &Path,
    doc: &Summary,
    rows: &[Row],
    series: &[Series],
) -> Result<()> {
    let name = doc.study.name();
    let csv = to_csv(rows);
    set.add(&dir.join(format!("{name}.csv")), |w| {
        Ok(w.write_all(csv.as_bytes())?)
    })?;
    let mut json = json!({
        "study": name,
        "quick": doc.quick,
        "settings": doc.settings,
        "wall_s": doc.elapsed,
        "threads": rayon::current_num_threads(),
        "series": series,
        "rows": rows,
    });
    if let Some(n) = doc.shards {
        json["shards"] = json!(n);
        json["wall_s_is"] = json!("the sum of the parts' wall times");
    }
    set.add(&dir.join(format!("{name}.json")), |w| {
        Ok(serde_json::to_writer(w, &json)?)
    })
}

fn plot_study(set: &mut OutputSet, dir: &Path, doc: &Summary, series: &[Series]) -> Result<()> {
    match doc.study {
        Study::Integrals => {
            let mut dims: Vec<usize> = series.iter().map(|s| s.dims).collect();
            dims.sort_unstable();
            dims.dedup();
            for d in dims {
                let group: Vec<&Series> = series.iter().filter(|s| s.dims == d).collect();
                let title = format!("Integrals with known values, d = {d}: relative RMSE");
                plot::figure(
                    set,
                    &dir.join(format!("integrals_d{d}")),
                    &title,
                    &group,
                    true,
                )?;
            }
        }
        Study::Pixels => {
            let group: Vec<&Series> = series.iter().collect();
            plot::figure(
                set,
                &dir.join("pixels"),
                "Pixels crossed by an edge: coverage RMSE",
                &group,
                true,
            )?;
        }
        Study::Cornell => {
            let group: Vec<&Series> = series.iter().collect();
            plot::figure(
                set,
                &dir.join("cornell"),
                "Cornell box: relative RMSE against the number of VPLs",
                &group,
                true,
            )?;
        }
        Study::Time => {
            // VPLs and samples per pixel share no axis: only the time plot is meaningful.
            let group: Vec<&Series> = series.iter().collect();
            let scene = match doc.settings["scene"].as_str() {
                Some("two-rooms") => "Two rooms",
                _ => "Cornell box",
            };
            let title = format!("{scene}: Instant Radiosity and path tracing");
            plot::figure(set, &dir.join("time"), &title, &group, false)?;
        }
    }
    Ok(())
}

/// The slope table: one line per series, with the fitted rate, its standard error and 95 %
/// interval, the rate theory expects, and the RMSE at the largest N.
fn print_table(name: &str, series: &[Series], elapsed: f64) {
    println!("\n{name} ({elapsed:.1} s): RMSE ∝ N^slope, least squares on log–log data");
    println!(
        "{:<22} {:<25} {:>7} {:>6} {:>17} {:>8} {:>10}",
        "case", "sequence", "slope", "±se", "95% CI", "theory", "rmse@Nmax"
    );
    for s in series {
        let last = s.points.last().map_or(f64::NAN, |p| p.rmse);
        let theory = s
            .expected_slope
            .map_or("—".to_string(), |e| format!("{e:.2}"));
        match &s.fit {
            Some(f) => println!(
                "{:<22} {:<25} {:>7.3} {:>6.3} [{:>6.3}, {:>6.3}] {:>8} {:>10.2e}",
                s.case,
                s.sequence,
                f.slope,
                f.slope_se,
                f.slope_ci_low,
                f.slope_ci_high,
                theory,
                last
            ),
            None => println!(
                "{:<22} {:<25} {:>7} {:>6} {:>17} {:>8} {:>10.2e}",
                s.case, s.sequence, "—", "", "", theory, last
            ),
        }
    }
}

/// Equal-error speed-ups of Instant Radiosity (CPU, and GPU when measured) over the path
/// tracer, at each path-traced render's error, and equal-time error ratios at each IR render's
/// time.
fn print_ratios(series: &[Series]) {
    // `all`, then the scene's mask (`masked` or `room-a`), in the order of the rows.
    let mut cases: Vec<&str> = Vec::new();
    for s in series {
        if !cases.contains(&s.case.as_str()) {
            cases.push(&s.case);
        }
    }
    for case in cases {
        let find = |seq: &str| series.iter().find(|s| s.case == case && s.sequence == seq);
        let curve = |seq: &str| -> Vec<(f64, f64)> {
            find(seq)
                .map(|s| s.points.iter().map(|p| (p.wall_s, p.rmse)).collect())
                .unwrap_or_default()
        };
        let pt = curve("path-tracer");
        let pt_n: Vec<u64> = find("path-tracer")
            .map(|s| s.points.iter().map(|p| p.n).collect())
            .unwrap_or_default();
        let fast_series = [
            "ir-cpu",
            "ir-gpu",
            "ir-lightcuts",
            "ir-stochastic",
            "ir-bidirectional",
            "ir-metropolis",
        ];
        for fast in fast_series {
            let ir = curve(fast);
            if ir.is_empty() {
                continue;
            }
            println!("\n{case} pixels: equal-error speed-up of {fast} over the path tracer");
            for (&(t, e), n) in pt.iter().zip(&pt_n) {
                match equal_error_speedup(&pt, &ir, e) {
                    Some(x) => println!(
                        "  path tracer {n:>5} spp: error {:>6.2} % in {t:>8.3} s; {fast} speed-up {x:>6.2}×",
                        100.0 * e
                    ),
                    None => {
                        // No crossing to interpolate: either IR's cheapest run is already
                        // better (a lower bound on the speed-up) or IR never gets there.
                        let cheapest = ir.iter().copied().min_by(|a, b| a.0.total_cmp(&b.0));
                        match cheapest {
                            Some((t_ir, e_ir)) if e_ir <= e => println!(
                                "  path tracer {n:>5} spp: error {:>6.2} % in {t:>8.3} s; {fast}'s cheapest run ({t_ir:.3} s, {:.2} %) is already better: speed-up ≥ {:.2}×",
                                100.0 * e,
                                100.0 * e_ir,
                                t / t_ir
                            ),
                            _ => println!(
                                "  path tracer {n:>5} spp: error {:>6.2} % in {t:>8.3} s; {fast} does not reach it in the measured range",
                                100.0 * e
                            ),
                        }
                    }
                }
            }
            for &(t, e) in &ir {
                if let Some(ept) = error_at_time(&pt, t) {
                    println!(
                        "  at {t:>8.3} s: {fast} error {:>6.2} %, path tracer {:>6.2} % ({:.1}× {fast}'s)",
                        100.0 * e,
                        100.0 * ept,
                        ept / e
                    );
                }
            }
        }
    }
}
