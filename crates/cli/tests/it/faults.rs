//! Faults: `preprocess` and `fit` killed (SIGKILL) at several moments leave every
//! artifact either the old complete one or the new complete one, and a rerun finishes
//! with the same bytes as a run never killed.

use std::process::Command;
use std::time::Duration;

use crate::{crowdfit, scratch, stderr};

/// Every `.bin` in `dir` decodes as the artifact kind its header names.
fn all_complete(dir: &std::path::Path) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with('.') || !name.ends_with(".bin") {
            continue;
        }
        let o = crowdfit(&["inspect", p.to_str().unwrap()]);
        assert!(o.status.success(), "{name} is not complete: {}", stderr(&o));
    }
}

#[test]
fn killed_runs_leave_complete_artifacts_and_reruns_finish() {
    let dir = scratch("faults");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "240",
        "--out",
        &p("train.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The reference: a run never killed.
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("ref")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = std::fs::read(dir.join("ref/graph.bin")).unwrap();
    let bin = env!("CARGO_BIN_EXE_crowdfit");
    for (i, ms) in [30u64, 120, 300, 700].into_iter().enumerate() {
        let out = p(&format!("k{i}"));
        let mut child = Command::new(bin)
            .args(["preprocess", &p("train.csv"), "--out", &out, "--force"])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        let _ = child.wait();
        let d = dir.join(format!("k{i}"));
        if d.exists() {
            all_complete(&d);
        }
        // The killed run's lock is stale: the rerun takes it over and finishes.
        let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &out]);
        assert!(
            o.status.success(),
            "rerun after a kill at {ms} ms: {}",
            stderr(&o)
        );
        assert_eq!(
            std::fs::read(d.join("graph.bin")).unwrap(),
            reference,
            "kill at {ms} ms"
        );
        let temps = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .count();
        assert_eq!(temps, 0, "kill at {ms} ms left temp files");
    }
    // fit: killed, the old output stays whole; rerun, the new one is complete.
    std::fs::write(dir.join("fit.csv"), "old\n").unwrap();
    let mut child = Command::new(bin)
        .args([
            "fit",
            "--graph",
            &p("ref/graph.bin"),
            "--input",
            &p("train.csv"),
            "--out",
            &p("fit.csv"),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(150));
    let _ = child.kill();
    let status = child.wait().unwrap();
    let text = std::fs::read_to_string(dir.join("fit.csv")).unwrap();
    if !status.success() {
        assert!(
            text == "old\n" || text.starts_with("frame,id,kind"),
            "a killed fit left a partial file"
        );
    }
    let o = crowdfit(&[
        "fit",
        "--graph",
        &p("ref/graph.bin"),
        "--input",
        &p("train.csv"),
        "--out",
        &p("fit.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read_to_string(dir.join("fit.csv"))
            .unwrap()
            .starts_with("frame,id,kind")
    );
}
