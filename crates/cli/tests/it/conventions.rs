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
fn messages_speak_plainly() {
    let dir = scratch("conventions-messages");
    let out = dir.join("t.csv");
    let one = dir.join("one.csv");
    std::fs::write(
        &one,
        "frame,id,kind,x,y,action\n0,w,poi,1,1,\n0,a,person,0,0,\n1,a,person,0.05,0,\n",
    )
    .unwrap();
    let o = crowdfit(&[
        "import",
        one.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(
        e.contains("(annotated CSV): 1 person, 1 POI, 0 groups"),
        "{e}"
    );
    assert!(!e.contains("Csv") && !e.contains("{"), "no Rust names: {e}");
    // render maps takes a graph as well as a maps artifact.
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--out",
        &p("s.csv"),
    ]);
    assert!(o.status.success());
    let o = crowdfit(&["preprocess", &p("s.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["render", "maps", &p("g/graph.bin"), "--out", &p("pics")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("pics/map_talk_left_person.png").exists());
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
