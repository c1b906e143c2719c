//! `crowdfit render viewer` in a real browser: headless Chromium (Debian's `chromium`)
//! driven by playwright-core (`tools/viewer-test`), both installed by `.ci/run`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{crowdfit, run_ok, scratch, stderr, storefront_graph};

fn tool_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tools/viewer-test")
}

/// Why the browser test cannot run here, if it cannot.
fn missing() -> Option<String> {
    if Command::new("node").arg("--version").output().is_err() {
        return Some("node is not installed".into());
    }
    if !Path::new("/usr/bin/chromium").exists() {
        return Some("/usr/bin/chromium is not installed (apt-get install chromium)".into());
    }
    if !tool_dir().join("node_modules/playwright-core").exists() {
        return Some("playwright-core is not installed (npm ci --prefix tools/viewer-test)".into());
    }
    None
}

/// True when the browser checks can run; otherwise says why and, under `.ci/run`
/// (`CROWDFIT_REQUIRE_BROWSER=1`), fails.
fn browser_ready() -> bool {
    match missing() {
        None => true,
        Some(why) => {
            assert!(
                std::env::var_os("CROWDFIT_REQUIRE_BROWSER").is_none(),
                "the browser test must run here: {why}"
            );
            println!("skipped: {why}");
            false
        }
    }
}

/// Runs the checker on `spec`; returns its JSON report.
fn check(dir: &Path, spec: serde_json::Value) -> serde_json::Value {
    let path = dir.join("spec.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let o = Command::new("node")
        .arg(tool_dir().join("check.mjs"))
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_viewer_draws_what_the_csv_says_and_answers_a_click() {
    if !browser_ready() {
        return;
    }
    let dir = scratch("viewer");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let g = storefront_graph(&dir);
    run_ok(&[
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--seed",
        "6",
        "--out",
        &p("test.csv"),
    ]);
    run_ok(&[
        "fit",
        "--graph",
        &g,
        "--input",
        &p("test.csv"),
        "--out",
        &p("fit.csv"),
        "--explain",
        &p("why.jsonl"),
    ]);
    run_ok(&[
        "fit",
        "--graph",
        &g,
        "--input",
        &p("test.csv"),
        "--out",
        &p("random.csv"),
        "--method",
        "random",
    ]);
    run_ok(&[
        "render",
        "viewer",
        &p("fit.csv"),
        &p("test.csv"),
        &p("random.csv"),
        "--graph",
        &g,
        "--explain",
        &p("why.jsonl"),
        "--labels",
        "action graph,truth,random",
        "--out",
        &p("view.html"),
    ]);
    let html = std::fs::read_to_string(p("view.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network"
    );
    for frame in [700, 1300] {
        let r = check(
            &dir,
            serde_json::json!({
                "html": p("view.html"),
                "csv": [p("fit.csv"), p("test.csv"), p("random.csv")],
                "frame": frame,
                "click": true,
                "screenshot": p(&format!("view-{frame}.png")),
            }),
        );
        println!("{r}");
        assert!(r["agents_checked"].as_u64().unwrap() > 10, "{r}");
        assert!(r["clicked"].is_string(), "{r}");
    }
    // Bad input: files of different tracks, a missing file.
    let o = crowdfit(&[
        "render",
        "viewer",
        &p("fit.csv"),
        &p("train.csv"),
        "--out",
        &p("x.html"),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("the same tracks"), "{}", stderr(&o));
    let o = crowdfit(&["render", "viewer", &p("nope.csv"), "--out", &p("x.html")]);
    assert!(
        !o.status.success() && stderr(&o).contains("nope.csv"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("x.html").exists(), "nothing written on an error");
}

/// A crowd of `n` agents walking across a square for `frames` frames, acting in turns.
fn synthetic_crowd(path: &Path, n: usize, frames: i64) {
    let actions = ["", "phone", "talk_left", "look_right", "look_down"];
    let side = (n as f64).sqrt().ceil() as usize;
    let mut s = String::from("frame,id,kind,x,y,action\n");
    for f in 0..frames {
        for i in 0..n {
            let (gx, gy) = ((i % side) as f64 * 2.0, (i / side) as f64 * 2.0);
            let t = f as f64 / 25.0;
            let dir = if i % 2 == 0 { 1.0 } else { -1.0 };
            let x = gx + dir * 1.2 * t;
            let y = gy + 0.3 * (t + i as f64).sin();
            let a = actions[((f / 50) as usize + i) % actions.len()];
            s.push_str(&format!("{f},a{i:04},person,{x:.3},{y:.3},{a}\n"));
        }
    }
    std::fs::write(path, s).unwrap();
}

/// The 1,000-agent crowd is drawn whole and plays; its frame intervals and draw times are
/// printed, not asserted: a timed test fails on a busy machine (it did, at 30 fps, while
/// another build used the second core). `docs/results.md`, "The viewer", records them.
#[test]
fn a_thousand_agents_are_drawn_and_play() {
    if !browser_ready() {
        return;
    }
    let dir = scratch("viewer-1000");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    synthetic_crowd(&dir.join("crowd.csv"), 1000, 250);
    run_ok(&[
        "render",
        "viewer",
        &p("crowd.csv"),
        "--out",
        &p("view.html"),
    ]);
    let r = check(
        &dir,
        serde_json::json!({
            "html": p("view.html"),
            "csv": [p("crowd.csv")],
            "frame": 100,
            "measure_ms": 3000,
        }),
    );
    println!("{r}");
    assert_eq!(r["agents_checked"], 1000, "{r}");
    let m = &r["measure"];
    assert_eq!(m["agents"], 1000, "{r}");
    assert!(
        m["frames"].as_u64().is_some_and(|f| f > 0),
        "it played: {r}"
    );
}

#[test]
fn a_twenty_minute_scene_stays_small() {
    if !browser_ready() {
        return;
    }
    let dir = scratch("viewer-20min");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let g = storefront_graph(&dir);
    run_ok(&[
        "simulate",
        "storefront",
        "--seconds",
        "1200",
        "--seed",
        "2",
        "--out",
        &p("test.csv"),
    ]);
    for m in ["random", "random-vm"] {
        run_ok(&[
            "fit",
            "--graph",
            &g,
            "--input",
            &p("test.csv"),
            "--out",
            &p(&format!("{m}.csv")),
            "--method",
            m,
        ]);
    }
    run_ok(&[
        "render",
        "viewer",
        &p("test.csv"),
        &p("random.csv"),
        &p("random-vm.csv"),
        "--graph",
        &g,
        "--out",
        &p("view.html"),
    ]);
    let bytes = std::fs::metadata(p("view.html")).unwrap().len();
    let r = check(
        &dir,
        serde_json::json!({
            "html": p("view.html"),
            "csv": [p("test.csv"), p("random.csv"), p("random-vm.csv")],
            "frame": 15000,
        }),
    );
    let people = std::fs::read_to_string(p("test.csv"))
        .unwrap()
        .lines()
        .filter(|l| l.contains(",person,"))
        .map(|l| l.split(',').nth(1).unwrap().to_owned())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    println!("20-minute scene, {people} people, 3 panels: {bytes} bytes; {r}");
    assert!(people >= 250, "{people}");
    assert!(bytes < 10_000_000, "{bytes} bytes");
    // The time to open it is printed above (`open_ms`), not asserted: see the 1,000-agent
    // test.
}

/// Ids, actions and POI names that once broke the page: `<!--<script>` swallowed the
/// viewer's script, `__DATA__` in the title received the data, and clicking an agent
/// named like an object's method (`constructor`, `__proto__`, `toString`) threw.
#[test]
fn hostile_names_do_not_break_the_viewer() {
    if !browser_ready() {
        return;
    }
    let dir = scratch("viewer-hostile");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let g = storefront_graph(&dir);
    let ids = [
        "constructor",
        "__proto__",
        "toString",
        "<!--<script>",
        "__DATA__",
    ];
    let mut csv =
        String::from("frame,id,kind,x,y,action,target\n0,\"__DATA__\u{2028}<!--\",poi,5,4,,\n");
    for f in 0..80 {
        for (i, id) in ids.iter().enumerate() {
            let x = 0.05 * f64::from(f);
            csv.push_str(&format!("{f},{id},person,{x},{},,\n", 3.0 * i as f64));
        }
    }
    std::fs::write(p("hostile.csv"), csv).unwrap();
    run_ok(&[
        "fit",
        "--graph",
        &g,
        "--input",
        &p("hostile.csv"),
        "--out",
        &p("fit.csv"),
        "--explain",
        &p("why.jsonl"),
    ]);
    run_ok(&[
        "render",
        "viewer",
        &p("fit.csv"),
        &p("hostile.csv"),
        "--graph",
        &g,
        "--explain",
        &p("why.jsonl"),
        "--title",
        "__DATA__ <!--<script>",
        "--out",
        &p("view.html"),
    ]);
    let r = check(
        &dir,
        serde_json::json!({
            "html": p("view.html"),
            "csv": [p("fit.csv"), p("hostile.csv")],
            "frame": 60,
            "click_ids": ids,
        }),
    );
    println!("{r}");
    assert_eq!(r["clicked_ids"], ids.len(), "{r}");
}
