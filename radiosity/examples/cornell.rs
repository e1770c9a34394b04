//! The built-in Cornell box through the whole pipeline, as `ir render` runs it, to a PNG:
//! `cargo run --release -p radiosity --example cornell -- box.png`.
use radiosity::pipeline::{GatherMethod, RenderSettings, VplSampling, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let png = std::env::args().nth(1).unwrap_or_else(|| "box.png".into());
    let scene = radiosity::cornell_box()?;
    let mut settings = RenderSettings::default(); // ir render's defaults: 4,096 paths, 64 passes, …
    settings.config.gather.width = 128;
    settings.config.gather.height = 128;
    settings.sampling = VplSampling::Bidirectional(Default::default());
    settings.gather = GatherMethod::lightcuts();
    let out = render(&scene, &settings, &())?; // `&()`: no progress reports
    println!(
        "{} VPLs, {} shadow rays",
        out.record.vpl_count, out.record.shadow_rays
    );
    let image = out.accumulation.image();
    radiosity::output::write_png(&image, 1.0, &mut std::fs::File::create(&png)?)?;
    Ok(())
}
