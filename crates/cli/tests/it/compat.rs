//! Graphs that survive upgrades (`docs/formats.md`, "Compatibility"): a graph of the
//! previous schema, made by an earlier crowdfit, loads migrated and fits the bytes that
//! crowdfit fitted; `crowdfit upgrade` rewrites it in the current schema.

use std::path::PathBuf;

use crate::{crowdfit, scratch, stderr, stdout};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/graphs")
        .join(name)
}

fn fit(graph: &std::path::Path, out: &std::path::Path) -> Vec<u8> {
    let o = crowdfit(&[
        "-q",
        "fit",
        "--graph",
        graph.to_str().unwrap(),
        "--input",
        fixture("held.csv").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::read(out).unwrap()
}

#[test]
fn graphs_of_the_previous_schemas_fit_as_the_crowdfits_that_made_them() {
    let dir = scratch("compat-v8");
    // Schema 8 (31df734) fitted the bytes schema 7 (d39ee1d) fitted, with its clocked
    // learned timing; schema 9 (2f7557d) decided on events.
    let expected = std::fs::read(fixture("fit-v7-seed3.csv")).unwrap();
    let got = fit(&fixture("tiny-v8.bin"), &dir.join("fit8.csv"));
    assert!(
        got == expected,
        "the migrated schema-8 graph fits other tags than 31df734 did"
    );
    let expected9 = std::fs::read(fixture("fit-v9-seed3.csv")).unwrap();
    let got = fit(&fixture("tiny-v9.bin"), &dir.join("fit9.csv"));
    assert!(
        got == expected9,
        "the migrated schema-9 graph fits other tags than 2f7557d did"
    );
    assert!(expected9 != expected);
}

#[test]
fn upgrade_rewrites_an_old_graph_in_the_current_schema() {
    let dir = scratch("compat-upgrade");
    let up = dir.join("up.bin");
    let o = crowdfit(&[
        "upgrade",
        fixture("tiny-v8.bin").to_str().unwrap(),
        "--out",
        up.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("from schema 8 to 10"), "{}", stderr(&o));
    let header = std::fs::read(&up).unwrap();
    assert_eq!(&header[0..4], b"CFGR");
    assert_eq!(u32::from_le_bytes(header[8..12].try_into().unwrap()), 10);
    let expected = std::fs::read(fixture("fit-v7-seed3.csv")).unwrap();
    assert!(fit(&up, &dir.join("fit.csv")) == expected);
    // The upgraded file is current: upgrading it again says so.
    let again = dir.join("again.bin");
    let o = crowdfit(&[
        "upgrade",
        up.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success() && stderr(&o).contains("already schema 10"));
    // Over itself, or from a file that is no graph: refused, nothing written.
    let o = crowdfit(&[
        "upgrade",
        up.to_str().unwrap(),
        "--out",
        up.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let o = crowdfit(&[
        "upgrade",
        fixture("held.csv").to_str().unwrap(),
        "--out",
        dir.join("bad.bin").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("held.csv"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("bad.bin").exists());
}

#[test]
fn simulate_orca_with_a_behaviour_graph_writes_actions_the_viewer_plays() {
    let dir = scratch("closed-loop-cli");
    let out = dir.join("orca.csv");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "-q",
        "simulate",
        "orca",
        "--agents",
        "12",
        "--seconds",
        "20",
        "--behaviour",
        &s(&fixture("tiny-v8.bin")),
        "--out",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("frame,id,kind,x,y,action,target"),
        "{}",
        &text[..60]
    );
    let acting = text
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(5).is_some_and(|a| !a.is_empty()))
        .count();
    assert!(acting > 100, "{acting} rows with an action");
    let html = dir.join("orca.html");
    let o = crowdfit(&["-q", "render", "viewer", &s(&out), "--out", &s(&html)]);
    assert!(o.status.success() && html.exists(), "{}", stderr(&o));
    // A behaviour that is no graph: refused, naming it.
    let o = crowdfit(&[
        "simulate",
        "orca",
        "--behaviour",
        &s(&fixture("held.csv")),
        "--out",
        &s(&dir.join("bad.csv")),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("held.csv"),
        "{}",
        stderr(&o)
    );
}

/// The commands of `docs/runtime.md`, "The closed loop": the corridor, its graph, an ORCA
/// crowd walking by it; the same seed gives the same file.
#[test]
fn the_corridor_trains_a_graph_the_closed_loop_walks_by() {
    let dir = scratch("corridor-cli");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_owned();
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    for out in [&a, &b] {
        let o = crowdfit(&[
            "-q",
            "simulate",
            "corridor",
            "--seconds",
            "120",
            "--out",
            &s(out),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let text = std::fs::read_to_string(&a).unwrap();
    assert!(
        text == std::fs::read_to_string(&b).unwrap(),
        "deterministic"
    );
    for action in [",phone", ",wait"] {
        assert!(text.contains(action), "{action} missing");
    }
    let g = dir.join("g");
    let o = crowdfit(&["-q", "preprocess", &s(&a), "--out", &s(&g)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["inspect", &s(&g.join("graph.bin"))]);
    let table = stdout(&o);
    let wait = table
        .lines()
        .find(|l| l.starts_with("wait"))
        .unwrap_or_default();
    assert!(wait.contains('%'), "wait's locomotion: {table}");
    let loop_csv = dir.join("loop.csv");
    let o = crowdfit(&[
        "-q",
        "simulate",
        "orca",
        "--agents",
        "20",
        "--seconds",
        "30",
        "--behaviour",
        &s(&g.join("graph.bin")),
        "--out",
        &s(&loop_csv),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let tagged = std::fs::read_to_string(&loop_csv).unwrap();
    assert!(tagged.contains(",phone") || tagged.contains(",wait"));
}
