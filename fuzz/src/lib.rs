//! The bodies of the fuzz targets, one function per target taking the raw input. Each must
//! return normally for every input (errors are fine, panics and aborts are the bugs).
//!
//! The same file is compiled into the stable test `tests/cli/fuzz_corpus.rs` of the main
//! package, which feeds it every file of `fuzz/corpus/<target>/`, so CI replays the corpus
//! (the seeds and every crash input found) without nightly or libFuzzer.

use std::path::{Path, PathBuf};

/// Names of the targets, as in `fuzz/Cargo.toml` and `fuzz/corpus/`.
pub const TARGETS: [&str; 6] = [
    "scene_file",
    "obj_mtl",
    "point_file",
    "partial_file",
    "cli_args",
    "numeric_args",
];

/// Runs the target `name` on `data`; `false` if there is no such target.
pub fn run_target(name: &str, data: &[u8]) -> bool {
    match name {
        "scene_file" => scene_file(data),
        "obj_mtl" => obj_mtl(data),
        "point_file" => point_file(data),
        "partial_file" => partial_file(data),
        "cli_args" => cli_args(data),
        "numeric_args" => numeric_args(data),
        _ => return false,
    }
    true
}

/// The TOML/JSON scene file: the first byte picks the format (even: TOML, odd: JSON), the rest
/// is the text; a parsed file has its camera built and its material overrides applied.
pub fn scene_file(data: &[u8]) {
    let Some((&format, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let path = if format % 2 == 0 {
        "fuzz.toml"
    } else {
        "fuzz.json"
    };
    if let Ok(file) = radiosity::scene::loader::parse_scene_file(Path::new(path), text) {
        let _ = file.camera.camera();
        for spec in file.materials.values() {
            let mut m = radiosity::Material::emissive(
                "m",
                radiosity::glam::Vec3::splat(0.5),
                radiosity::glam::Vec3::ZERO,
            );
            let _ = spec.apply(&mut m);
        }
    }
}

/// A scratch directory for this process and thread (the OBJ loader reads files).
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "ir-fuzz-obj-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// OBJ + MTL: the input up to the first NUL byte is `fuzz.obj`, the rest `fuzz.mtl` (which
/// the OBJ names with `mtllib fuzz.mtl`). A scene that loads is rendered at 2×2 with a few
/// VPLs, which must give finite pixels.
pub fn obj_mtl(data: &[u8]) {
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let dir = scratch();
    let obj_path = dir.join("fuzz.obj");
    if std::fs::write(&obj_path, obj).is_err() || std::fs::write(dir.join("fuzz.mtl"), mtl).is_err()
    {
        return;
    }
    let Ok((scene, _)) = radiosity::scene::loader::load_scene(&obj_path) else {
        return;
    };
    let mut cfg = radiosity::RenderConfig::default();
    cfg.walk.paths = 4;
    cfg.walk.max_bounces = Some(3);
    cfg.gather.width = 2;
    cfg.gather.height = 2;
    cfg.gather.passes = 1;
    if let Ok((_, acc)) = radiosity::pipeline::walk_and_gather(&scene, &cfg) {
        let image = acc.image();
        assert!(
            image.is_finite(),
            "a loaded scene rendered non-finite pixels"
        );
    }
}

/// The CSV / `.npy` reader of `ir discrepancy`; a set that parses is measured (star with a
/// small budget, and L2-star).
pub fn point_file(data: &[u8]) {
    use sampling::discrepancy::{L2Method, Method, StarOptions, measure};
    let Ok(points) = instant_radiosity::pointfile::parse(data) else {
        return;
    };
    let options = StarOptions {
        exact_work_limit: 1e5,
        max_cells: 64,
        tolerance: 0.0,
    };
    for method in [Method::Star, Method::L2(L2Method::L2Star)] {
        let _ = measure(&points, method, false, &options);
    }
}

/// The partial-render files of `ir merge`; one that reads is merged with itself and imaged.
pub fn partial_file(data: &[u8]) {
    let mut input = data;
    let Ok((acc, _)) = radiosity::output::read_partial(&mut input) else {
        return;
    };
    let _ = acc.image();
    let _ = radiosity::Accumulation::merge(&[acc.clone(), acc]);
}

/// Command-line parsing: the input split at NUL bytes and newlines into arguments after
/// `ir`. Errors must render as one line.
pub fn cli_args(data: &[u8]) {
    use clap::Parser;
    let text = String::from_utf8_lossy(data);
    let args = std::iter::once("ir").chain(text.split(['\0', '\n']));
    match instant_radiosity::Cli::try_parse_from(args) {
        Ok(cli) => {
            let _ = format!("{cli:?}");
        }
        Err(e) => {
            let line = instant_radiosity::clap_error_line(&e);
            assert!(!line.contains('\n'), "a multi-line error: {line:?}");
        }
    }
}

/// The numbers of a command line pushed through the arithmetic they feed, in-process and
/// with small budgets (the input split as in [`cli_args`]): `lattice cbc`'s count and weights
/// through the CBC construction (errors never NaN), `integrate`'s tolerances and integrand
/// through the net rule with at most 2^11 points (a finite estimate and bound), and
/// `points`' count, skip and dimension through the sequence at its first and last index
/// (points in `[0, 1)`), and `render`'s clamp, camera vectors, field of view, absorption
/// and error target through the settings and the camera they give the Cornell box (a finite
/// camera frame, a positive finite clamp). Typed errors are fine; panics, NaN and hangs are
/// the bugs.
pub fn numeric_args(data: &[u8]) {
    use clap::Parser;
    use instant_radiosity::Command;
    let text = String::from_utf8_lossy(data);
    let args = std::iter::once("ir").chain(text.split(['\0', '\n']));
    let Ok(cli) = instant_radiosity::Cli::try_parse_from(args) else {
        return;
    };
    match cli.command {
        Command::Lattice(a) => {
            let instant_radiosity::cmd_lattice::LatticeCommand::Cbc(c) = a.command;
            // Counts past the construction's limit are refused before any work, so any count
            // is safe here; the dimension is capped to keep one input fast.
            let dims = c.dims.min(32);
            let weights = match c.weights.len() {
                0 => sampling::lattice::Weights::inverse_square(dims),
                _ => sampling::lattice::Weights(
                    (0..dims).map(|j| c.weights[j % c.weights.len()]).collect(),
                ),
            };
            if c.count > 1 << 14 && c.count <= sampling::lattice::CBC_MAX_POINTS {
                return;
            }
            if let Ok(rule) = sampling::lattice::cbc(dims, c.count, &weights, c.smoothness) {
                assert!(rule.errors.iter().all(|e| !e.is_nan()), "NaN P_alpha");
                assert!(rule.log10_errors.iter().all(|e| !e.is_nan() || dims == 0));
            }
        }
        Command::Integrate(a) => {
            use sampling::cubature::{NetRule, Tolerance, cub_net_g};
            let tol = Tolerance {
                abs: a.abs_tol.unwrap_or(0.0),
                rel: a.rel_tol.unwrap_or(0.0),
            };
            let dims = a.dims.min(1024);
            let Ok(net) = sampling::Sobol::scrambled(
                dims.max(1),
                sampling::SobolScramble::Lms { seed: a.seed },
            ) else {
                return;
            };
            let rule = NetRule {
                m_init: 10,
                m_limit: 11,
            };
            let r = if a.integrand == "keister" {
                cub_net_g(&net, sampling::normal::keister, tol, rule)
            } else {
                let Ok(family) = a.integrand.parse() else {
                    return;
                };
                let Ok(g) = sampling::cubature::integrands::Integrand::genz(family, dims, a.seed)
                else {
                    return;
                };
                cub_net_g(&net, |x| g.eval(x), tol, rule)
            };
            if let Ok(r) = r {
                assert!(r.estimate.is_finite() && !r.error_bound.is_nan());
                assert!(r.n <= 1 << 11);
            }
        }
        Command::Points(a) => {
            let Ok(kind) = a.sequence.parse::<sampling::SequenceKind>() else {
                return;
            };
            let options = sampling::SequenceOptions {
                seed: a.seed,
                skip: a.skip,
                count: Some(a.count),
            };
            let Ok(seq) = sampling::build_sequence(kind, a.dims.min(64), &options) else {
                return;
            };
            let last = a.count.saturating_sub(1);
            for i in [0, last / 2, last] {
                if sampling::Sequence::len(&seq).is_some_and(|n| i >= n) {
                    continue;
                }
                for d in 0..sampling::Sequence::dims(&seq) {
                    let x = sampling::Sequence::sample(&seq, i, d);
                    assert!((0.0..1.0).contains(&x), "point {i} dim {d}: {x}");
                }
            }
        }
        Command::Render(a) => {
            if let Ok((s, camera)) = a.checked_settings() {
                let frame = [camera.position, camera.direction, camera.up];
                assert!(frame.iter().all(|v| v.is_finite()), "camera {camera:?}");
                assert!((camera.direction.length() - 1.0).abs() < 1e-3, "{camera:?}");
                assert!((camera.up.length() - 1.0).abs() < 1e-3, "{camera:?}");
                if let Some(b) = s.config.gather.clamp {
                    assert!(b.is_finite() && b > 0.0, "clamp {b}");
                }
                if let Some(t) = &s.target {
                    assert!(t.target > 0.0 && t.target < 1.0, "target {}", t.target);
                }
            }
        }
        _ => {}
    }
}
