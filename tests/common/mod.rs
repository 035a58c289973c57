//! Helpers shared by the end-to-end tests: they run the real `fisx` binary.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

pub fn fisx() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fisx"))
}

/// Runs fisx with `args` in `cwd`; returns the output.
pub fn run(cwd: &Path, args: &[&str]) -> Output {
    fisx().current_dir(cwd).args(args).output().expect("fisx runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs and asserts success, returning stdout.
pub fn ok(cwd: &Path, args: &[&str]) -> String {
    let o = run(cwd, args);
    assert!(o.status.success(), "fisx {args:?} failed:\n{}\n{}", stdout(&o), stderr(&o));
    stdout(&o)
}
