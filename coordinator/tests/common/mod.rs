//! Helpers shared by the binary's end-to-end tests: run the real `lbsweep`, make a fresh
//! temporary folder per test.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `lbsweep` binary built for these tests.
pub fn lbsweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lbsweep")).args(args).output().expect("run lbsweep")
}

/// A fresh, empty folder named after the test and this process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lbsweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
