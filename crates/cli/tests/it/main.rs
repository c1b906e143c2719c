//! End-to-end tests of the `crowdfit` binary.

mod conventions;
mod faults;
mod formats;
mod golden;
mod hostile;
mod import_inspect;
mod pipeline;
mod simulate;
mod stages;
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

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch folder under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}
