//! The README's Rust snippets are the crates' examples, word for word, so that what a reader
//! copies is what `cargo test` compiles and CI runs.

use std::path::Path;

/// The fenced ```` ```rust ```` blocks of `text`, in order.
fn rust_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_end()) {
            (None, "```rust") => current = Some(String::new()),
            (Some(b), "```") => {
                blocks.push(std::mem::take(b));
                current = None;
            }
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            (None, _) => {}
        }
    }
    blocks
}

#[test]
fn the_readme_snippets_are_the_examples() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let blocks = rust_blocks(&readme);
    let examples = ["sampling/examples/rqmc.rs", "radiosity/examples/cornell.rs"];
    assert_eq!(blocks.len(), examples.len(), "{blocks:?}");
    for (block, file) in blocks.iter().zip(examples) {
        let code = std::fs::read_to_string(root.join(file)).unwrap();
        assert_eq!(block, &code, "the README's snippet differs from {file}");
        assert!(
            readme.contains(&format!("`{file}`")),
            "the README does not name {file}"
        );
    }
    assert_eq!(
        rust_blocks("a\n```rust\nfn f() {}\n```\n```\nx\n```\n"),
        ["fn f() {}\n"]
    );
}
