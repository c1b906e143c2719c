//! Hostile inputs through the command line: errors, never panics; memory that follows the
//! rows read, not the frame span.

use crate::{crowdfit, scratch, stderr, stdout};

const H: &str = "frame,id,kind,x,y,action\n";

/// Two rows a billion frames apart: extract, inspect and fit finish (they used to
/// allocate a vector per frame of the span: 9 GB).
#[test]
fn a_billion_frame_span_costs_nothing() {
    let dir = scratch("hostile-span");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    std::fs::write(
        dir.join("g.csv"),
        format!("{H}0,p1,person,0,0,\n1000000000,p1,person,1,0,\n"),
    )
    .unwrap();
    let o = crowdfit(&["extract", &p("g.csv"), "--out", &p("e.bin")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["inspect", &p("g.csv")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("over the 2 frames anyone is present"),
        "{}",
        stdout(&o)
    );
}

/// Frames i64::MIN and i64::MAX for one id: a clear error naming file and line.
#[test]
fn extreme_frames_are_an_error_not_a_panic() {
    let dir = scratch("hostile-extreme");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    std::fs::write(
        dir.join("x.csv"),
        format!(
            "{H}{},p1,person,0,0,\n{},p1,person,1,0,\n",
            i64::MIN,
            i64::MAX
        ),
    )
    .unwrap();
    for args in [
        vec!["inspect", &p("x.csv") as &str],
        vec!["extract", &p("x.csv"), "--out", &p("e.bin")],
    ] {
        let o = crowdfit(&args);
        assert!(!o.status.success());
        let e = stderr(&o);
        assert!(e.contains("x.csv:2") && e.contains("within ±2^53"), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(!dir.join("e.bin").exists());
}

/// An OS error is printed once, and zero agents is an error, not one agent.
#[test]
fn messages_say_things_once_and_zero_means_zero() {
    let dir = scratch("hostile-messages");
    let o = crowdfit(&[
        "extract",
        "/nonexistent/in.csv",
        "--out",
        dir.join("e.bin").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
    let o = crowdfit(&[
        "simulate",
        "flock",
        "--agents",
        "0",
        "--out",
        dir.join("f.csv").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--agents"), "{}", stderr(&o));
    assert!(!dir.join("f.csv").exists());
}

/// A folder another live run is writing is refused; a killed run's lock is taken over and
/// released at the end.
#[test]
fn an_output_folder_has_one_writer() {
    let dir = scratch("hostile-lock");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "30",
        "--out",
        &p("train.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::create_dir_all(dir.join("g")).unwrap();
    let mut other = std::process::Command::new("sleep")
        .arg("30")
        .spawn()
        .unwrap();
    std::fs::write(dir.join("g/.crowdfit.lock"), other.id().to_string()).unwrap();
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    let _ = other.kill();
    let _ = other.wait();
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("another crowdfit run") && e.contains(".crowdfit.lock"),
        "{e}"
    );
    assert!(!dir.join("g/graph.bin").exists());
    // The holder is gone now: its lock is stale.
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("g/graph.bin").exists());
    assert!(
        !dir.join("g/.crowdfit.lock").exists(),
        "released at the end"
    );
}

/// Stages of two runs cannot be mixed: maps of other examples are refused by `cluster`
/// and `graph`.
#[test]
fn stage_inputs_are_checked_against_their_provenance() {
    let dir = scratch("hostile-mixed");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    for (seed, name) in [("1", "a"), ("2", "b")] {
        let csv = p(&format!("{name}.csv"));
        let o = crowdfit(&[
            "simulate",
            "storefront",
            "--seconds",
            "30",
            "--seed",
            seed,
            "--out",
            &csv,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = crowdfit(&["preprocess", &csv, "--out", &p(name)]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = crowdfit(&[
        "cluster",
        &p("b/examples.bin"),
        "--maps",
        &p("a/maps.bin"),
        "--out",
        &p("mixed.bin"),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("was made from another examples"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("mixed.bin").exists());
    let o = crowdfit(&[
        "graph",
        &p("b/examples.bin"),
        "--maps",
        &p("b/maps.bin"),
        "--clusters",
        &p("a/clusters.bin"),
        "--out",
        &p("mixed-graph.bin"),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("was made from another"),
        "{}",
        stderr(&o)
    );
}

/// One person tagged with 5,000 distinct actions: a clear error at extraction (maps of
/// that many actions took 9.3 GB and wrote an artifact no reader accepts).
#[test]
fn too_many_actions_are_refused_before_any_map() {
    let dir = scratch("hostile-actions");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let mut text = String::from(H);
    for f in 0..5000 {
        text.push_str(&format!("{f},p1,person,{},0,a{f}\n", f as f64 * 0.05));
    }
    std::fs::write(dir.join("many.csv"), text).unwrap();
    let o = crowdfit(&["preprocess", &p("many.csv"), "--out", &p("g")]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("5001 distinct actions") && e.contains("at most 64"),
        "{e}"
    );
    assert!(!dir.join("g/maps.bin").exists());
}

/// `--out` naming the input (or a link to it) once replaced it silently: a JuPedSim
/// file lost its geometry and other tables, a CSV its true tags. It is refused, and the
/// input is left as it was.
#[test]
fn an_output_over_the_input_is_refused_and_the_input_kept() {
    let dir = scratch("hostile-out-is-input");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let g = crate::storefront_graph(&dir);
    let input = p("train.csv");
    let before = std::fs::read(&input).unwrap();
    for args in [
        vec!["fit", "--graph", &g, "--input", &input, "--out", &input],
        vec!["import", &input, "--out", &input],
        vec![
            "annotate",
            &input,
            "--convention",
            "abreast",
            "--out",
            &input,
        ],
    ] {
        let o = crowdfit(&args);
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("is the input") && e.contains("train.csv"),
            "{args:?}: {e}"
        );
        assert_eq!(
            std::fs::read(&input).unwrap(),
            before,
            "{args:?} changed the input"
        );
    }
    #[cfg(unix)]
    {
        let link = p("link.csv");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let o = crowdfit(&["import", &link, "--out", &input]);
        assert!(!o.status.success() && stderr(&o).contains("is the input"));
        assert_eq!(std::fs::read(&input).unwrap(), before);
    }
}

/// crowdfit with `stdin` as its standard input.
fn with_stdin(args: &[&str], stdin: &[u8]) -> std::process::Output {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_crowdfit"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader may stop early (that is the point); a closed pipe is no failure here.
    let _ = child.stdin.take().unwrap().write_all(stdin);
    child.wait_with_output().unwrap()
}

/// One huge field aborted the process (a 1 GB id on stdin, a 50 MB ndjson scene name):
/// a line past the limit is an error naming its line, an id past 4 KiB too.
#[test]
fn a_huge_field_is_an_error_naming_its_line() {
    let dir = scratch("hostile-huge-field");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let huge = "x".repeat(crowdfit_pipeline::traj::MAX_LINE_BYTES + 10);
    let csv = format!("frame,id,kind,x,y,action\n0,a,person,0,0,\n1,{huge},person,0,0,\n");
    let o = with_stdin(
        &["import", "-", "--format", "csv", "--out", &p("o.csv")],
        csv.as_bytes(),
    );
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("line 3") && e.contains("longer than"),
        "{e}"
    );
    assert!(!dir.join("o.csv").exists());
    let long_id = "y".repeat(crowdfit_pipeline::traj::MAX_ID_BYTES + 1);
    std::fs::write(
        p("id.csv"),
        format!("frame,id,kind,x,y,action\n0,{long_id},person,0,0,\n"),
    )
    .unwrap();
    let o = crowdfit(&["import", &p("id.csv"), "--out", &p("o.csv")]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("id.csv:2") && e.contains("at most 4096"),
        "{e}"
    );
    let nd: String = (0..3)
        .map(|k| format!("{{\"scene\": {{\"id\": {k}, \"p\": 1, \"s\": 0, \"e\": 10, \"fps\": 2.5, \"tag\": \"{huge}\"}}}}\n"))
        .collect();
    std::fs::write(p("big.ndjson"), nd).unwrap();
    let o = crowdfit(&["import", &p("big.ndjson"), "--out", &p("o.csv")]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("big.ndjson:1") && e.contains("longer than"),
        "{e}"
    );
}

/// A UTF-8 byte-order mark was accepted in CSV but refused in ndjson and Vadere files.
#[test]
fn a_byte_order_mark_is_no_content_in_any_text_format() {
    let dir = scratch("hostile-bom");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let vadere = std::fs::read(crate::fixture("vadere/postvis.traj")).unwrap();
    let mut with_bom = "\u{feff}".as_bytes().to_vec();
    with_bom.extend_from_slice(&vadere);
    std::fs::write(p("bom.traj"), &with_bom).unwrap();
    let o = crowdfit(&["import", &p("bom.traj"), "--out", &p("v.csv")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["import", &p("v.csv"), "--out", &p("v.ndjson")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut nd = "\u{feff}".as_bytes().to_vec();
    nd.extend_from_slice(&std::fs::read(p("v.ndjson")).unwrap());
    std::fs::write(p("bom.ndjson"), nd).unwrap();
    let o = crowdfit(&["import", &p("bom.ndjson"), "--out", &p("n.csv")]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A named pipe was opened twice (digested, then read): `<(cat a.csv)` read as empty and
/// a FIFO waited for ever. It is read once.
#[cfg(unix)]
#[test]
fn a_named_pipe_is_read_once() {
    use std::process::{Command, Stdio};
    let dir = scratch("hostile-fifo");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let csv = "frame,id,kind,x,y,action\n0,a,person,0,0,\n1,a,person,0.05,0,\n2,a,person,0.1,0,\n";
    if !Command::new("mkfifo")
        .arg(p("in.csv"))
        .status()
        .is_ok_and(|s| s.success())
    {
        println!("skipped: no mkfifo");
        return;
    }
    let fifo = p("in.csv");
    let writer = std::thread::spawn(move || std::fs::write(fifo, csv).unwrap());
    let mut child = Command::new(env!("CARGO_BIN_EXE_crowdfit"))
        .args([
            "import",
            &p("in.csv"),
            "--format",
            "csv",
            "--out",
            &p("out.csv"),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed().as_secs() > 60 {
            let _ = child.kill();
            panic!("import of a named pipe did not finish in 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    writer.join().unwrap();
    assert!(status.success());
    let out = std::fs::read_to_string(p("out.csv")).unwrap();
    assert_eq!(out.lines().count(), 4, "{out}");
}
