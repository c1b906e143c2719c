//! A command line like its neighbours: -q and -v, completions, a man page, help on every
//! flag (a unit test of the binary), `-` for stdout.

use crate::{crowdfit, scratch, stderr, stdout};

#[test]
fn quiet_prints_nothing_but_verbose_prints_the_notes() {
    let dir = scratch("conventions-q");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "-q",
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--out",
        &p("s.csv"),
    ]);
    assert!(o.status.success());
    assert_eq!(stderr(&o), "", "-q prints nothing on success");
    let o = crowdfit(&["preprocess", &p("s.csv"), "--out", &p("g"), "-q"]);
    assert!(o.status.success());
    assert_eq!(stderr(&o), "");
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--out",
        &p("t.csv"),
    ]);
    assert!(stderr(&o).contains("simulated"), "{}", stderr(&o));
    let o = crowdfit(&["-v", "preprocess", &p("t.csv"), "--out", &p("g2")]);
    assert!(o.status.success());
    let loud = stderr(&o);
    let o = crowdfit(&["preprocess", &p("t.csv"), "--out", &p("g3")]);
    assert!(
        loud.lines().count() > stderr(&o).lines().count(),
        "-v prints more:\n{loud}\n---\n{}",
        stderr(&o)
    );
    // Errors still print under -q, with a failing exit.
    let o = crowdfit(&[
        "-q",
        "fit",
        "--graph",
        &p("nope.bin"),
        "--input",
        &p("s.csv"),
        "--out",
        &p("f.csv"),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("nope.bin"));
    let o = crowdfit(&["-q", "-v", "inspect", &p("s.csv")]);
    assert!(!o.status.success(), "-q and -v conflict");
}

#[test]
fn completions_and_man_pages() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let o = crowdfit(&["completions", shell]);
        assert!(o.status.success(), "{shell}: {}", stderr(&o));
        let s = stdout(&o);
        assert!(
            s.contains("crowdfit") && s.contains("preprocess"),
            "{shell}"
        );
    }
    let o = crowdfit(&["man"]);
    let s = stdout(&o);
    assert!(
        s.contains(".TH crowdfit 1") && s.contains("preprocess"),
        "{s}"
    );
    let dir = scratch("conventions-man");
    let o = crowdfit(&["man", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for page in ["crowdfit.1", "crowdfit-fit.1", "crowdfit-render-viewer.1"] {
        assert!(dir.join(page).exists(), "{page}");
    }
}
