use std::process::Command;

use crate::{crowdfit, scratch, stderr, stdout};

/// A small tune on a tiny input: folds of whole tracks, the report files, the same
/// scores at 1 and 2 threads, the second run reusing the fold artifacts, and
/// `preprocess --tune` writing a graph whose provenance holds the chosen W_none.
#[test]
fn tiny_tune_is_deterministic_cached_and_recorded() {
    let dir = scratch("tune");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "150",
        "--seed",
        "3",
        "--out",
        &p("train.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tune = |threads: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_crowdfit"))
            .env("RAYON_NUM_THREADS", threads)
            .args(["tune", &p("train.csv"), "--out", out, "--grid", "tiny"])
            .output()
            .expect("run crowdfit")
    };
    let o = tune("2", &p("t2"));
    assert!(o.status.success(), "{}", stderr(&o));
    let chosen = stdout(&o);
    assert!(chosen.contains("- graph W_none: "), "{chosen}");
    let md = std::fs::read_to_string(dir.join("t2/tune.md")).unwrap();
    assert!(md.contains("tracks 1-"), "{md}");
    assert!(md.contains("**chosen**"), "{md}");
    // Stage 1: 2 similarity modes; stage 2: W_none 1.4 at the best (1 was scored); each
    // on 4 folds and pooled.
    let csv = std::fs::read_to_string(dir.join("t2/tune.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 5, "{csv}");
    assert_eq!(csv.lines().filter(|l| l.contains(",pooled,")).count(), 3);
    assert!(dir.join("t2/tune.png").exists() && dir.join("t2/tune.svg").exists());
    for f in [
        "examples.bin",
        "maps.bin",
        "clusters-sym-uniform-scored.bin",
    ] {
        assert!(dir.join("t2/folds/fold-4").join(f).exists(), "{f}");
    }
    // One thread: the same scores, byte for byte.
    let o = tune("1", &p("t1"));
    assert!(o.status.success(), "{}", stderr(&o));
    let csv1 = std::fs::read_to_string(dir.join("t1/tune.csv")).unwrap();
    assert_eq!(csv, csv1);
    // Again into the same folder: the fold artifacts are up to date.
    let o = tune("2", &p("t2"));
    assert!(stderr(&o).contains("up to date"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("t2/tune.csv")).unwrap(),
        csv
    );

    // preprocess --tune: the graph carries the chosen parameters.
    let o = crowdfit(&[
        "preprocess",
        &p("train.csv"),
        "--out",
        &p("pp"),
        "--tune",
        "--grid",
        "tiny",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let w = chosen
        .lines()
        .find_map(|l| l.strip_prefix("- graph W_none: "))
        .unwrap()
        .trim()
        .to_owned();
    let o = crowdfit(&["inspect", &p("pp/graph.bin")]);
    let text = stdout(&o);
    assert!(
        text.contains(&format!("none_weight = {w}")),
        "W_none {w} not in the provenance:\n{text}"
    );
    assert!(dir.join("pp/tune.md").exists());
}

#[test]
fn tune_refuses_a_budget_of_nothing_and_too_few_tracks() {
    let dir = scratch("tune-bad");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    std::fs::write(
        dir.join("two.csv"),
        "frame,id,kind,x,y,action\n0,a,person,0,0,\n1,a,person,0.05,0,\n0,b,person,5,0,\n1,b,person,5.05,0,\n",
    )
    .unwrap();
    let o = crowdfit(&["tune", &p("two.csv"), "--out", &p("t")]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("too few for 4 folds"), "{}", stderr(&o));
    let o = crowdfit(&["tune", &p("two.csv"), "--out", &p("t"), "--budget", "0"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--budget"), "{}", stderr(&o));
}
