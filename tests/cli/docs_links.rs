//! Every relative Markdown link of `README.md`, `ARCHITECTURE.md` and `docs/*.md` points at a file or folder of the
//! repository (and a `#fragment` into a Markdown file at one of its headings), and every
//! repository path that their text names in backticks (a span whose first word starts with one
//! of [`PATH_PREFIXES`]) exists. Fenced code blocks are skipped: what they hold is commands and
//! code, not links.

use std::path::{Component, Path, PathBuf};

/// The top-level folders whose paths the text names in backticks.
const PATH_PREFIXES: &[&str] = &[
    "sampling/",
    "radiosity/",
    "src/",
    "tests/",
    "scripts/",
    "docs/",
    "benches/",
    "notebooks/",
];

/// The text with its fenced code blocks (```` ``` ```` … ```` ``` ````) removed.
fn prose(text: &str) -> String {
    let mut fenced = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            out.push('\n');
            continue;
        }
        if !fenced {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// The targets of the inline links and images `[text](target)` and `![alt](target)`.
fn link_targets(prose: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut rest = prose;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        if let Some(target) = rest[..end].split_whitespace().next() {
            targets.push(target.to_string());
        }
        rest = &rest[end..];
    }
    targets
}

/// Whether a link target points into the repository (not a web address).
fn is_relative(target: &str) -> bool {
    !(target.contains("://") || target.starts_with("mailto:"))
}

/// The fragment a heading gets, as GitHub makes it: lower case, letters, digits, `-` and `_`
/// kept, spaces turned into `-`, everything else dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// The fragments of the headings of a Markdown text (a repeated heading's second fragment gets
/// `-1`, as on GitHub).
fn fragments(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in prose(text).lines() {
        let hashes = line.len() - line.trim_start_matches('#').len();
        if (1..=6).contains(&hashes) && line[hashes..].starts_with(' ') {
            let base = slug(&line[hashes..]);
            let repeats = out
                .iter()
                .filter(|s| {
                    **s == base
                        || s.strip_prefix(&format!("{base}-"))
                            .is_some_and(|n| n.parse::<u32>().is_ok())
                })
                .count();
            out.push(if repeats == 0 {
                base
            } else {
                format!("{base}-{repeats}")
            });
        }
    }
    out
}

/// The repository paths named in backticks: the first word of each code span, when it starts
/// with one of [`PATH_PREFIXES`]. Spans are taken paragraph by paragraph, so that one stray
/// backtick cannot shift the rest of the file.
fn backticked_paths(prose: &str) -> Vec<String> {
    let mut paths = Vec::new();
    for paragraph in prose.split("\n\n") {
        for span in paragraph.split('`').skip(1).step_by(2) {
            let Some(word) = span.split_whitespace().next() else {
                continue;
            };
            let word = word.trim_end_matches([',', ';', ':', ')']);
            if PATH_PREFIXES.iter().any(|p| word.starts_with(p)) {
                paths.push(word.to_string());
            }
        }
    }
    paths
}

/// `path` (relative to the repository root, `/`-separated) with `.` and `..` resolved; `None`
/// if it leaves the repository.
fn normalise(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::Normal(s) => out.push(s),
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

/// Whether `rel` exists under `root`; a `*` in its last component matches any run of
/// characters (`notebooks/*.ipynb`).
fn exists(root: &Path, rel: &Path) -> bool {
    let name = rel.file_name().and_then(|n| n.to_str()).unwrap_or("");
    match name.split_once('*') {
        None => root.join(rel).exists(),
        Some((prefix, suffix)) => {
            let dir = root.join(rel.parent().unwrap_or(Path::new("")));
            std::fs::read_dir(dir).is_ok_and(|entries| {
                entries.flatten().any(|e| {
                    let n = e.file_name();
                    let n = n.to_string_lossy();
                    n.len() >= prefix.len() + suffix.len()
                        && n.starts_with(prefix)
                        && n.ends_with(suffix)
                })
            })
        }
    }
}

/// Checks the Markdown file `file` (relative to `root`) whose text is `text`: the number of
/// links and paths checked, and a line for each one that does not exist.
fn check(root: &Path, file: &Path, text: &str) -> (usize, Vec<String>) {
    let prose = prose(text);
    let dir = file.parent().unwrap_or(Path::new(""));
    let mut checked = 0;
    let mut broken = Vec::new();
    let links = link_targets(&prose)
        .into_iter()
        .filter(|t| is_relative(t))
        .map(|t| {
            let (path, fragment) = t.split_once('#').unwrap_or((&t, ""));
            let path = if path.is_empty() {
                file.to_path_buf()
            } else {
                dir.join(path)
            };
            (format!("link ({t})"), path, fragment.to_string())
        });
    let paths = backticked_paths(&prose)
        .into_iter()
        .map(|p| (format!("path `{p}`"), PathBuf::from(p), String::new()));
    for (what, path, fragment) in links.chain(paths) {
        let Some(rel) = normalise(&path) else {
            broken.push(format!("{}: {what} leaves the repository", file.display()));
            continue;
        };
        checked += 1;
        if rel != file && !exists(root, &rel) {
            broken.push(format!(
                "{}: {what}: no {} in the repository",
                file.display(),
                rel.display()
            ));
        } else if !fragment.is_empty() && rel.extension().is_some_and(|e| e == "md") {
            let target = if rel == file {
                text.to_string()
            } else {
                std::fs::read_to_string(root.join(&rel)).unwrap_or_default()
            };
            if !fragments(&target).contains(&fragment) {
                broken.push(format!(
                    "{}: {what}: no heading #{fragment} in {}",
                    file.display(),
                    rel.display()
                ));
            }
        }
    }
    (checked, broken)
}

/// `README.md`, `ARCHITECTURE.md` and every `docs/*.md`, relative to the repository root.
fn markdown_files(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md"), PathBuf::from("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("read docs/")
        .flatten()
        .map(|e| PathBuf::from("docs").join(e.file_name()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ir-docs-links-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("docs")).unwrap();
    std::fs::create_dir_all(dir.join("scripts")).unwrap();
    std::fs::write(
        dir.join("docs/a.md"),
        "# Top\n\n## The clamp's bias, 10/D²\n\n## Top\n",
    )
    .unwrap();
    std::fs::write(dir.join("docs/fig.png"), "").unwrap();
    std::fs::write(dir.join("scripts/run.py"), "").unwrap();
    dir
}

#[test]
fn links_and_paths_are_found_outside_code_blocks() {
    let text = "See [a](a.md#x), ![f](fig.png \"t\") and [web](https://example.org), [here](#y).\n\
                Run `scripts/run.py --fast`, `python3 scripts/no.py` and `ir points`;\n\
                `docs/` and `notebooks/*.ipynb` too.\n\n\
                ```\n[not](a link) `scripts/not.py`\n```\n";
    let p = prose(text);
    assert_eq!(
        link_targets(&p),
        ["a.md#x", "fig.png", "https://example.org", "#y"]
    );
    assert!(is_relative("#y") && is_relative("a.md") && !is_relative("https://example.org"));
    assert_eq!(
        fragments("# A `b` c\n```\n# not\n```\n## A b c\n#nope\n### It's 256²!\n"),
        ["a-b-c", "a-b-c-1", "its-256²"]
    );
    assert_eq!(
        backticked_paths(&p),
        ["scripts/run.py", "docs/", "notebooks/*.ipynb"]
    );
    assert_eq!(
        normalise(Path::new("docs/../radiosity/src/x.rs")),
        Some(PathBuf::from("radiosity/src/x.rs"))
    );
    assert_eq!(normalise(Path::new("docs/../../x")), None);
}

#[test]
fn a_missing_link_or_path_is_reported() {
    let root = scratch("missing");
    let file = Path::new("docs/b.md");
    let good = "# Here\n[a](a.md) ![f](./fig.png) [up](../docs/a.md#top) [b](a.md#the-clamps-bias-10d²)\n\
                [again](a.md#top-1) [self](#here) `scripts/run.py` `docs/*.md`";
    assert_eq!(check(&root, file, good), (8, vec![]));
    let (checked, broken) = check(
        &root,
        file,
        "[gone](gone.md) [a](a.md#nowhere) `scripts/gone.py` `docs/*.txt` [out](../../x.md)",
    );
    assert_eq!(checked, 4);
    assert_eq!(broken.len(), 5, "{broken:?}");
    assert!(broken[0].contains("docs/gone.md"), "{broken:?}");
    assert!(broken[1].contains("no heading #nowhere"), "{broken:?}");
    assert!(broken[2].contains("leaves the repository"), "{broken:?}");
    assert!(broken[3].contains("scripts/gone.py"), "{broken:?}");
    assert!(broken[4].contains("docs/*.txt"), "{broken:?}");
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn every_link_and_path_of_the_readme_the_architecture_and_the_docs_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = markdown_files(root);
    assert!(files.len() > 5, "too few Markdown files: {files:?}");
    let mut checked = 0;
    let mut broken = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(root.join(file)).expect("read a Markdown file");
        let (n, b) = check(root, file, &text);
        checked += n;
        broken.extend(b);
    }
    assert!(
        broken.is_empty(),
        "{} broken links or paths:\n{}",
        broken.len(),
        broken.join("\n")
    );
    assert!(checked > 100, "only {checked} links and paths checked");
}
