//! Helpers shared by the end-to-end tests of `ir`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `ir` under test with `args`.
pub fn ir(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ir"))
        .args(args)
        .output()
        .expect("run ir")
}

/// A fresh scratch directory for the test `name`: its own for every call, since every test
/// module of the package shares one process.
pub fn scratch(name: &str) -> PathBuf {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("ir-render-{name}-{}-{call}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path as the `&str` a command line takes.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
