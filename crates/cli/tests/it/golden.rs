//! Golden outputs under fixtures/expected/, refreshed by `just bless` (never silently).

use crate::{crowdfit, fixture, scratch, stderr, stdout};

/// Compares `text` with fixtures/expected/`name`, or rewrites it when CROWDFIT_BLESS=1.
fn golden(name: &str, text: &str) {
    let path = fixture("expected").join(name);
    if std::env::var_os("CROWDFIT_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("{} missing; run `just bless`", path.display()));
    assert_eq!(
        text,
        want,
        "{} changed; if that is intended, run `just bless` and review the diff",
        path.display()
    );
}

/// The whole pipeline on one-minute scenes: the training scene's action table, the
/// preprocessing summary and the evaluation of a fit of a held-out scene.
#[test]
fn pipeline_outputs_match_the_golden_files() {
    let dir = scratch("golden");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    for (seed, name) in [("1", "train.csv"), ("2", "test.csv")] {
        let o = crowdfit(&[
            "simulate",
            "storefront",
            "--seconds",
            "60",
            "--seed",
            seed,
            "--out",
            &p(name),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = crowdfit(&["inspect", &p("train.csv"), "--paper"]);
    let inspect: String = stdout(&o)
        .lines()
        .skip(1)
        .map(|l| format!("{l}\n"))
        .collect();
    golden("storefront-60s-seed1.txt", &inspect);
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    golden("preprocess-60s-seed1.txt", &stdout(&o));
    let o = crowdfit(&[
        "fit",
        "--graph",
        &p("g/graph.bin"),
        "--input",
        &p("test.csv"),
        "--out",
        &p("fit.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["eval", "--truth", &p("test.csv"), "--fitted", &p("fit.csv")]);
    golden("eval-60s-seed2.md", &stdout(&o));
}
