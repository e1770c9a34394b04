//! `ir render` and `ir reference` on inputs at the edges of what they take: emission far past
//! any light, scenes that reflect nothing, a single pass, clamp bounds beyond `f32`, camera
//! vectors that are zero or overflow, and an error target that is not met. Each is one clear
//! error line before any work, or a finite image.

use crate::common::{ir, s, scratch};
use radiosity::output::read_image;

/// The standard error of a run that must succeed.
fn ok(args: &[&str]) -> String {
    let out = ir(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {err}");
    err
}

/// With one pass the default pattern samples the whole pixel: a 1×1 Cornell box is lit, and
/// the top row of an 8×8 one is lit whatever the seed (the pattern's one point sat on the
/// pixels' top edge).
#[test]
fn a_single_pass_samples_inside_the_pixel() {
    let dir = scratch("inputs-one-pass");
    let one = dir.join("one.exr");
    let err = ok(&[
        "render",
        "--width",
        "1",
        "--height",
        "1",
        "--passes",
        "1",
        "--paths",
        "64",
        "-q",
        "-o",
        s(&one),
    ]);
    assert!(!err.contains("black"), "{err}");
    assert!(read_image(&one).unwrap().pixels[0].min_element() > 0.0);
    for seed in ["0", "1", "2"] {
        let o = dir.join(format!("eight-{seed}.exr"));
        ok(&[
            "render",
            "--width",
            "8",
            "--height",
            "8",
            "--passes",
            "1",
            "--paths",
            "64",
            "--seed",
            seed,
            "-q",
            "-o",
            s(&o),
        ]);
        let image = read_image(&o).unwrap();
        let top_lit = (0..8)
            .filter(|&x| image.get(x, 0).max_element() > 0.0)
            .count();
        assert!(top_lit >= 4, "seed {seed}: {top_lit} of the top row lit");
    }
    std::fs::remove_dir_all(&dir).ok();
}
