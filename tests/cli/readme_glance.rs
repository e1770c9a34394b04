//! Every command of the README's "`ir` at a glance" section, run as written.
//!
//! The section is the first thing a new user copies into a shell, so it must work: each
//! indented line is one shell command line, run by `bash` in one scratch directory (later
//! lines may read what earlier ones wrote), with the `ir` under test first on `PATH`. Each
//! must exit 0, and every file it names with `-o` must exist afterwards.

use std::path::{Path, PathBuf};
use std::process::Command;

const SECTION: &str = "## `ir` at a glance";

/// The indented command lines of the section, in order.
fn glance_commands(readme: &str) -> Vec<String> {
    let start = readme
        .find(SECTION)
        .expect("README.md has an \"`ir` at a glance\" section");
    let body = &readme[start + SECTION.len()..];
    let end = body.find("\n## ").unwrap_or(body.len());
    body[..end]
        .lines()
        .filter(|l| l.starts_with("    ") && !l.trim().is_empty())
        .map(|l| l.trim().to_string())
        .collect()
}

/// The paths a command line names with `-o` (relative to the scratch directory).
fn outputs(line: &str) -> Vec<String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    words
        .windows(2)
        .filter(|w| w[0] == "-o" || w[0] == "--output")
        .map(|w| w[1].to_string())
        .collect()
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ir-readme-glance-{}", std::process::id()));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_section_is_found_and_parsed() {
    let text = "intro\n## `ir` at a glance\n\n    ir a -o x.npy\n    ir b   # note\n\nprose\n## next\n    not me\n";
    assert_eq!(glance_commands(text), ["ir a -o x.npy", "ir b   # note"]);
    assert_eq!(
        outputs("ir a -o x.npy && ir m -o y.exr"),
        ["x.npy", "y.exr"]
    );
}

#[test]
fn every_command_of_the_readme_glance_section_succeeds() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("read README.md");
    let commands = glance_commands(&readme);
    assert!(
        commands.len() >= 5,
        "the section lists too few commands: {commands:?}"
    );
    let ir = Path::new(env!("CARGO_BIN_EXE_ir"));
    let bin_dir = ir.parent().expect("ir has a parent directory");
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let dir = scratch();
    for line in &commands {
        assert!(
            line.starts_with("ir "),
            "a glance line should start with `ir`: {line}"
        );
        let out = Command::new("bash")
            .args(["-e", "-o", "pipefail", "-c", line])
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .expect("run bash");
        assert!(
            out.status.success(),
            "`{line}` failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        for file in outputs(line) {
            assert!(dir.join(&file).exists(), "`{line}` did not write {file}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
