//! Plots of the convergence studies with plotters: PNG (bitmap backend, text rasterised with
//! ab_glyph from a bundled DejaVu Sans, so no system font library is needed; encoded by
//! `image`) and SVG, each drawn in memory and written whole.

use crate::output::OutputSet;
use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use radiosity::convergence::Series;
use std::path::Path;

/// DejaVu Sans (Bitstream Vera licence, see `DejaVuSans-LICENSE.txt` beside it): bundled so
/// that PNG text renders the same on a headless machine without fontconfig.
static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters; call once before [`figure`].
pub fn register_font() -> Result<()> {
    plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the bundled plot font is invalid"))
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("plot: {e}")
}

/// One colour per sequence name, the same in every panel and figure.
fn color(sequence: &str) -> RGBColor {
    const ORDER: [&str; 21] = [
        "random",
        "halton",
        "scrambled-halton",
        "sobol",
        "owen-sobol",
        "hammersley",
        "jittered-hammersley",
        "stratified",
        "scrambled-halton-clamped",
        "ir-cpu",
        "ir-gpu",
        "shift-interlaced-sobol-a1",
        "shift-interlaced-sobol-a2",
        "shift-interlaced-sobol-a3",
        "lms-interlaced-sobol-a2",
        "lms-interlaced-sobol-a3",
        "ir-lightcuts",
        "ir-stochastic",
        "ir-bidirectional",
        "ir-metropolis",
        "path-tracer",
    ];
    const COLORS: [RGBColor; 21] = [
        RGBColor(120, 120, 120),
        RGBColor(31, 119, 180),
        RGBColor(23, 190, 207),
        RGBColor(214, 39, 40),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(188, 189, 34),
        RGBColor(0, 128, 128),
        RGBColor(0, 0, 160),
        RGBColor(255, 152, 150),
        RGBColor(128, 0, 64),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(23, 190, 207),
        RGBColor(0, 0, 0),
    ];
    // Unknown names share the last colour (black) with the path tracer; every series that
    // `ir converge` writes is listed.
    let i = ORDER
        .iter()
        .position(|&n| n == sequence)
        .unwrap_or(ORDER.len() - 1);
    COLORS[i]
}

/// Writes `stem.png`/`stem.svg` (RMSE against N, with fits and 95 % bands; only when
/// `against_n`) and `stem_time.png`/`stem_time.svg` (RMSE against wall time), one panel per case.
pub fn figure(
    set: &mut OutputSet,
    stem: &Path,
    title: &str,
    series: &[&Series],
    against_n: bool,
) -> Result<()> {
    let mut cases: Vec<&str> = Vec::new();
    for s in series {
        if !cases.contains(&s.case.as_str()) {
            cases.push(&s.case);
        }
    }
    if cases.is_empty() {
        return Ok(());
    }
    let cols = cases.len().min(4);
    let rows = cases.len().div_ceil(cols);
    // At least two panels wide, so that a one-panel figure still has room for its title.
    let size = (cols.max(2) as u32 * 440, rows as u32 * 360 + 40);
    let name = stem
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    for time in [false, true].into_iter().filter(|&t| t || against_n) {
        let base = if time {
            format!("{name}_time")
        } else {
            name.clone()
        };
        let png = stem.with_file_name(format!("{base}.png"));
        let svg = stem.with_file_name(format!("{base}.svg"));
        let t = if time {
            format!("{title} against wall time")
        } else {
            title.to_string()
        };
        // Drawn into memory, then written as whole files: an interrupted run leaves no half plot.
        let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
        draw(
            BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area(),
            &t,
            &cases,
            series,
            time,
            (rows, cols),
        )?;
        let image = image::RgbImage::from_raw(size.0, size.1, rgb)
            .context("the plot's pixel buffer does not match its size")?;
        set.add(&png, |w| {
            let mut bytes = std::io::Cursor::new(Vec::new());
            image.write_to(&mut bytes, image::ImageFormat::Png)?;
            Ok(w.write_all(bytes.get_ref())?)
        })?;
        let mut text = String::new();
        draw(
            SVGBackend::with_string(&mut text, size).into_drawing_area(),
            &t,
            &cases,
            series,
            time,
            (rows, cols),
        )?;
        set.add(&svg, |w| Ok(w.write_all(text.as_bytes())?))?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    cases: &[&str],
    series: &[&Series],
    time: bool,
    grid: (usize, usize),
) -> Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FAMILY, 22)).map_err(err)?;
    let panels = root.split_evenly(grid);
    for (panel, case) in panels.iter().zip(cases) {
        let ss: Vec<&Series> = series.iter().copied().filter(|s| s.case == *case).collect();
        let pts = |s: &Series| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .filter(|p| p.rmse > 0.0 && p.wall_s > 0.0)
                .map(|p| (if time { p.wall_s } else { p.n as f64 }, p.rmse))
                .collect()
        };
        let all: Vec<(f64, f64)> = ss.iter().flat_map(|s| pts(s)).collect();
        if all.is_empty() {
            continue;
        }
        let fold = |f: fn(f64, f64) -> f64, init: f64, pick: fn(&(f64, f64)) -> f64| {
            all.iter().map(pick).fold(init, f)
        };
        let (x0, x1) = (
            fold(f64::min, f64::INFINITY, |p| p.0),
            fold(f64::max, 0.0, |p| p.0),
        );
        let (y0, y1) = (
            fold(f64::min, f64::INFINITY, |p| p.1),
            fold(f64::max, 0.0, |p| p.1),
        );
        // Pad by a factor so markers and bands at the ends stay inside the frame.
        let (x0, x1, y0, y1) = (x0 / 1.3, x1 * 1.3, y0 / 2.0, y1 * 2.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(*case, (FAMILY, 17))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(if time { "wall time [s]" } else { "N" })
            // Few labels: a log axis spanning under a decade otherwise labels every minor tick.
            .x_labels(6)
            .y_labels(6)
            .y_desc("RMSE")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style((FAMILY, 12))
            .axis_desc_style((FAMILY, 13))
            .draw()
            .map_err(err)?;
        for s in &ss {
            let c = color(&s.sequence);
            let data = pts(s);
            if data.is_empty() {
                continue;
            }
            if let (false, Some(f)) = (time, &s.fit) {
                let (n0, n1) = (data[0].0, data[data.len() - 1].0);
                let steps = 24;
                let ns: Vec<f64> = (0..=steps)
                    .map(|i| n0 * (n1 / n0).powf(i as f64 / steps as f64))
                    .collect();
                let mut band: Vec<(f64, f64)> = ns.iter().map(|&n| (n, f.band(n).1)).collect();
                band.extend(ns.iter().rev().map(|&n| (n, f.band(n).0)));
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
                    .map_err(err)?;
                chart
                    .draw_series(DashedLineSeries::new(
                        [(n0, f.predict(n0)), (n1, f.predict(n1))],
                        6,
                        4,
                        c.stroke_width(1),
                    ))
                    .map_err(err)?;
            }
            let label = match &s.fit {
                Some(f) => format!("{}: {:.2} ± {:.2}", s.sequence, f.slope, f.slope_se),
                None => s.sequence.clone(),
            };
            chart
                .draw_series(LineSeries::new(data.iter().copied(), c.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            chart
                .draw_series(data.iter().map(|&p| Circle::new(p, 2, c.filled())))
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font((FAMILY, 11))
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
