//! The Python package (`python/`, docs/python.md): `pip install ./python` into the virtual
//! environment `.ci/run` makes, then its pytest suite there (every function, bad input,
//! the live JuPedSim loop).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Python that has pytest, maturin, jupedsim and pedpy (`.ci/run` makes target/venv).
fn python() -> Option<PathBuf> {
    crate::venv_python("pytest, maturin, jupedsim, pedpy")
}

/// PATH with the environment's own bin folder first (where pip and maturin are).
fn path_with(python: &Path) -> std::ffi::OsString {
    let bin = python.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut dirs = vec![bin];
    if let Some(p) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

fn run(root: &Path, cmd: &mut Command, what: &str) -> String {
    let o = cmd
        .current_dir(root)
        .output()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{what} failed:\n{text}");
    text
}

#[test]
fn python_package_passes_its_pytest_suite() {
    let Some(python) = python() else {
        assert!(
            std::env::var_os("CROWDFIT_REQUIRE_PYTHON").is_none(),
            "pytest, jupedsim and pedpy must be importable here (.ci/run installs them into target/venv)"
        );
        println!("skipped: no Python with pytest, jupedsim and pedpy (.ci/run makes target/venv)");
        return;
    };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let root = root.canonicalize().expect("the repository");
    // maturin (from the environment: no download per build) builds the extension with
    // cargo; its own target folder keeps the build between runs.
    run(
        &root,
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "--no-build-isolation",
                "./python",
            ])
            .env("CARGO_TARGET_DIR", root.join("target/python"))
            .env("PATH", path_with(&python)),
        "pip install ./python",
    );
    let out = run(
        &root,
        Command::new(&python)
            .args([
                "-m",
                "pytest",
                "-q",
                "-p",
                "no:cacheprovider",
                "python/tests",
            ])
            // The live loop's viewer check runs the binary.
            .env("CROWDFIT_BIN", env!("CARGO_BIN_EXE_crowdfit")),
        "pytest python/tests",
    );
    println!("{out}");
    assert!(out.contains("passed"), "{out}");
    assert!(!out.contains("skipped"), "no pytest may skip here:\n{out}");
}
