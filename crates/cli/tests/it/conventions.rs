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
    // Only warnings get through -q.
    assert!(
        stderr(&o).lines().all(|l| l.starts_with("warning:")),
        "{}",
        stderr(&o)
    );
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
    // Progress bars are drawn on terminals only: captured stderr has none.
    let o = crowdfit(&[
        "fit",
        "--graph",
        &p("g/graph.bin"),
        "--input",
        &p("t.csv"),
        "--out",
        &p("f.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains('\r') && !stderr(&o).contains("=>"),
        "{:?}",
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
fn a_default_shown_is_a_value_that_parses() {
    let o = crowdfit(&["simulate", "--help"]);
    let help = stdout(&o);
    assert!(help.contains("[default: 7,10,14,17]"), "{help}");
    let dir = scratch("conventions-window");
    let out = dir.join("s.csv");
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "5",
        "--window-x",
        "7,10,14,17",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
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

/// Each silent surprise of the issue now says itself.
#[test]
fn surprises_are_said() {
    let dir = scratch("conventions-surprises");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let ok = |args: &[&str]| {
        let o = crowdfit(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        stderr(&o)
    };
    let e = ok(&[
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--out",
        &p("s.csv"),
    ]);
    assert!(e.contains("6 groups"), "{e}");
    // Groups go beside a CSV, in the format --groups reads back.
    let groups = std::fs::read_to_string(p("s.groups.txt")).unwrap();
    assert_eq!(groups.lines().count(), 6, "{groups}");
    let e = ok(&[
        "import",
        &p("s.csv"),
        "--groups",
        &p("s.groups.txt"),
        "--out",
        &p("again.csv"),
    ]);
    assert!(e.contains("6 groups"), "{e}");
    let e = ok(&["simulate", "rules", "--seconds", "20", "--out", &p("r.csv")]);
    assert!(!e.contains("warning"), "{e}");
    // An untagged input makes a graph that tags nothing.
    let e = ok(&["preprocess", &p("r.csv"), "--out", &p("g1")]);
    assert!(e.contains("warning: the inputs have no action tags"), "{e}");
    // A validity region from a handful of examples.
    let e = ok(&["preprocess", &p("s.csv"), "--out", &p("g2")]);
    assert!(e.contains("has a validity region from only"), "{e}");
    // Fewer inputs than last time: the old scene artifact goes.
    ok(&["preprocess", &p("s.csv"), &p("r.csv"), "--out", &p("g3")]);
    assert!(dir.join("g3/scene-01-r.bin").exists());
    let e = ok(&["preprocess", &p("s.csv"), "--out", &p("g3")]);
    assert!(
        e.contains("removed") && !dir.join("g3/scene-01-r.bin").exists(),
        "{e}"
    );
    // Files of different people.
    let o = crowdfit(&["eval", "--truth", &p("s.csv"), "--fitted", &p("r.csv")]);
    assert!(
        stderr(&o).contains("warning:") && stderr(&o).contains("shares 0 person ids"),
        "{}",
        stderr(&o)
    );
    // Flags a kind ignores.
    let e = ok(&[
        "simulate",
        "flock",
        "--seconds",
        "5",
        "--rate",
        "talk=3",
        "--out",
        &p("f.csv"),
    ]);
    assert!(
        e.contains("warning: --rate applies to `storefront` only"),
        "{e}"
    );
}
