//! Shared helpers of the command line's tests: arguments in, the `meshshot` binary's run, its
//! checked outcome and scratch paths under the target dir out; and the library tests' helpers
//! (`core/tests/common`: the reference data, image comparison), one copy for both packages.
#![allow(dead_code)]

#[path = "../../core/tests/common/mod.rs"]
mod library;
// Not every test file uses them.
#[allow(unused_imports)]
pub use library::*;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_meshshot");

/// Runs `meshshot` with `args` and returns what it did (whatever its exit code).
pub fn meshshot<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().expect("run meshshot")
}

/// Runs `meshshot` with `args`, which must succeed (exit code 0).
pub fn ok(args: &[&str]) -> Output {
    let out = meshshot(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "meshshot {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `meshshot` with `args`, which must fail as the command line does on an error (exit code
/// 2) with `needle` in its message.
pub fn fails(args: &[&str], needle: &str) {
    let out = meshshot(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "meshshot {args:?}: {err}");
    assert!(
        err.contains(needle),
        "meshshot {args:?}: {err:?} lacks {needle:?}"
    );
}

/// What a run wrote to stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// This test binary's scratch folder under the target dir (`target/tmp/<test file>`), created.
fn scratch() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The path of a scratch file `name` (its folder exists; the file may be left from a run
/// before).
pub fn tmp(name: &str) -> PathBuf {
    scratch().join(name)
}

/// A scratch folder `name`, fresh and empty.
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = scratch().join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as the `&str` argument lists take (test paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
