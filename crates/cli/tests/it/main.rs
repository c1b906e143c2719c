//! End-to-end tests of the `crowdfit` binary.

// The Python package's pytest suite builds its wheel first (minutes): its module sorts
// first, so that libtest starts it first and the other tests run beside the build.
mod bindings;
mod compat;
mod conventions;
mod faults;
mod formats;
mod golden;
mod hostile;
mod import_inspect;
mod pipeline;
mod pixels;
mod simulate;
mod stages;
mod surfaces;
mod tune;
mod viewer;

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn crowdfit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crowdfit"))
        .args(args)
        .output()
        .expect("run crowdfit")
}

/// Runs crowdfit, asserts success, and returns its stderr.
pub fn run_ok(args: &[&str]) -> String {
    let o = crowdfit(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch folder under the target dir, removed when the test passes (a failed
/// test keeps it to look at, and so does every test with `CROWDFIT_KEEP_SCRATCH` set).
/// Kept, the suite's folders come to 1.4 GB, more than CI's disk once had to spare.
pub fn scratch(name: &str) -> Scratch {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    Scratch(d)
}

/// A test's scratch folder: a path, deleted on drop unless the test is failing.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() && std::env::var_os("CROWDFIT_KEEP_SCRATCH").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A graph trained on 150 s of the store-front scene (seed 3): `dir/train.csv`
/// preprocessed into `dir/g`. Returns the graph's path. Many tests fit with it.
pub fn storefront_graph(dir: &std::path::Path) -> String {
    let train = dir.join("train.csv");
    let g = dir.join("g");
    for args in [
        vec![
            "simulate",
            "storefront",
            "--seconds",
            "150",
            "--seed",
            "3",
            "--out",
            train.to_str().unwrap(),
        ],
        vec![
            "preprocess",
            train.to_str().unwrap(),
            "--out",
            g.to_str().unwrap(),
        ],
    ] {
        let o = crowdfit(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    g.join("graph.bin").to_str().unwrap().to_owned()
}

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// `$CROWDFIT_PYTHON` (else `target/venv/bin/python`, which `.ci/run` makes) when it can
/// import `modules` (comma separated).
pub fn venv_python(modules: &str) -> Option<PathBuf> {
    let p = std::env::var_os("CROWDFIT_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/venv/bin/python")
        });
    let ok = std::process::Command::new(&p)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(p)
}
