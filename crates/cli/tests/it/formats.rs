//! The field's formats: JuPedSim SQLite (made by the real jupedsim, read back by the real
//! PedPy), TrajNet++ ndjson, Vadere postvis.traj, and `-` for stdin and stdout.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::{crowdfit, fixture, run_ok, scratch, stderr, stdout, storefront_graph};

/// Person rows of a CSV as (frame, id) → (x, y, action).
fn people(csv: &str) -> std::collections::BTreeMap<(i64, String), (f64, f64, String)> {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (cf, ci, ck, cx, cy, ca) = (
        col("frame"),
        col("id"),
        col("kind"),
        col("x"),
        col("y"),
        col("action"),
    );
    lines
        .filter_map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[ck] == "person").then(|| {
                (
                    (v[cf].parse().unwrap(), v[ci].to_owned()),
                    (
                        v[cx].parse().unwrap(),
                        v[cy].parse().unwrap(),
                        v[ca].to_owned(),
                    ),
                )
            })
        })
        .collect()
}

fn same_people(a: &str, b: &str, what: &str) {
    let (pa, pb) = (people(a), people(b));
    assert_eq!(pa.len(), pb.len(), "{what}: row counts");
    for ((k, va), (kb, vb)) in pa.iter().zip(&pb) {
        assert_eq!(k, kb, "{what}");
        assert!(
            (va.0 - vb.0).abs() < 1e-3 && (va.1 - vb.1).abs() < 1e-3 && va.2 == vb.2,
            "{what}: {k:?}: {va:?} against {vb:?}"
        );
    }
}

#[test]
fn fitted_tracks_round_trip_through_ndjson_and_sqlite() {
    let dir = scratch("formats-round-trip");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let g = storefront_graph(&dir);
    run_ok(&[
        "simulate",
        "storefront",
        "--seconds",
        "60",
        "--seed",
        "7",
        "--out",
        &p("crowd.csv"),
    ]);
    for out in ["fit.csv", "fit.ndjson", "fit.sqlite"] {
        run_ok(&[
            "fit",
            "--graph",
            &g,
            "--input",
            &p("crowd.csv"),
            "--out",
            &p(out),
        ]);
    }
    let fit = std::fs::read_to_string(p("fit.csv")).unwrap();
    assert!(
        people(&fit).values().any(|v| !v.2.is_empty()),
        "the fit acts"
    );
    for f in ["fit.ndjson", "fit.sqlite"] {
        let msg = run_ok(&["import", &p(f), "--out", &p(&format!("{f}.csv"))]);
        let back = std::fs::read_to_string(p(&format!("{f}.csv"))).unwrap();
        same_people(&fit, &back, f);
        println!("{f}: {msg}");
    }
    // SQLite keeps the POIs too; ndjson has no place for them, and --pois brings them.
    let back = std::fs::read_to_string(p("fit.sqlite.csv")).unwrap();
    assert_eq!(back.matches(",poi,").count(), fit.matches(",poi,").count());
    std::fs::write(p("pois.csv"), "id,x,y\nwindow1,7,4\nkiosk,12.5,0.5\n").unwrap();
    run_ok(&[
        "import",
        &p("fit.ndjson"),
        "--pois",
        &p("pois.csv"),
        "--out",
        &p("withpois.csv"),
    ]);
    let with = std::fs::read_to_string(p("withpois.csv")).unwrap();
    assert!(with.contains("kiosk,poi,12.5,0.5"), "{}", &with[..200]);
    // A POI file with a bad number names its line.
    std::fs::write(p("bad.csv"), "id,x,y\nk,1,oops\n").unwrap();
    let o = crowdfit(&[
        "import",
        &p("fit.ndjson"),
        "--pois",
        &p("bad.csv"),
        "--out",
        &p("x.csv"),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("line 2"),
        "{}",
        stderr(&o)
    );
    // `-`: CSV from stdin, to stdout; the same bytes as through files.
    let mut child = Command::new(env!("CARGO_BIN_EXE_crowdfit"))
        .args(["fit", "--graph", &g, "--input", "-", "--out", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let crowd = std::fs::read(p("crowd.csv")).unwrap();
    {
        use std::io::Write;
        child.stdin.take().unwrap().write_all(&crowd).unwrap();
    }
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let piped = String::from_utf8(o.stdout).unwrap();
    same_people(&fit, &piped, "stdin → stdout");
    assert!(!dir.join("-").exists(), "`-` is not a file name");
    // ndjson to stdout, read back.
    let o = crowdfit(&[
        "import",
        &p("fit.csv"),
        "--out",
        "-",
        "--out-format",
        "ndjson",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let nd = stdout(&o);
    assert!(nd.starts_with("{\"scene\""), "{}", &nd[..80.min(nd.len())]);
    std::fs::write(p("piped.ndjson"), &nd).unwrap();
    run_ok(&["import", &p("piped.ndjson"), "--out", &p("piped.csv")]);
    same_people(
        &fit,
        &std::fs::read_to_string(p("piped.csv")).unwrap(),
        "ndjson on stdout",
    );
    let o = crowdfit(&[
        "import",
        &p("fit.csv"),
        "--out",
        "-",
        "--out-format",
        "sqlite",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("stdout"),
        "{}",
        stderr(&o)
    );
    let o = crowdfit(&["import", &p("crowd.csv"), "--out", &p("x.txt")]);
    assert!(
        !o.status.success() && stderr(&o).contains(".ndjson"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn vadere_postvis_reads_as_tracks() {
    let dir = scratch("formats-vadere");
    let out = dir.join("v.csv");
    let src = fixture("vadere/postvis.traj");
    let msg = run_ok(&[
        "import",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        msg.contains("Vadere postvis.traj") && msg.contains("2 people"),
        "{msg}"
    );
    let rows = people(&std::fs::read_to_string(&out).unwrap());
    // Pedestrian 1 starts at (1, 2) at 0 s and walks 1.2 m/s along y = 2.
    // Vadere numbers its pedestrians; crowdfit names them p1, p2 so they read as text.
    let first = &rows[&(0, "p1".to_owned())];
    assert!((first.0 - 1.0).abs() < 1e-9 && (first.1 - 2.0).abs() < 1e-9);
    let later = &rows[&(10, "p1".to_owned())];
    assert!((later.0 - (1.0 + 1.2 * 0.4)).abs() < 1e-3, "{later:?}");
    // Pedestrian 2 appears at 0.3 s: from frame 8.
    let second: Vec<i64> = rows
        .keys()
        .filter(|(_, id)| id == "p2")
        .map(|k| k.0)
        .collect();
    assert_eq!(second.first(), Some(&8), "{second:?}");
    let o = crowdfit(&["inspect", src.to_str().unwrap()]);
    assert!(stdout(&o).contains("Vadere"), "{}", stdout(&o));
}

/// The Python that has jupedsim and pedpy (`.ci/run` makes target/venv).
fn python() -> Option<PathBuf> {
    crate::venv_python("jupedsim, pedpy")
}

fn tool(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/jupedsim-test")
        .join(name)
}

fn py(python: &Path, args: &[&Path]) -> String {
    let o = Command::new(python).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn jupedsim_simulates_crowdfit_fits_pedpy_reads() {
    let Some(python) = python() else {
        assert!(
            std::env::var_os("CROWDFIT_REQUIRE_PYTHON").is_none(),
            "jupedsim and pedpy must be importable here (.ci/run installs them into target/venv)"
        );
        println!("skipped: no Python with jupedsim and pedpy (.ci/run makes target/venv)");
        return;
    };
    let dir = scratch("formats-jupedsim");
    let p = |n: &str| dir.join(n);
    py(&python, &[&tool("simulate.py"), &p("sim.sqlite")]);
    let s = |x: &Path| x.to_str().unwrap().to_owned();
    let g = storefront_graph(&dir);
    let fit = |out: &str, method: &str| {
        let (input, out) = (s(&p("sim.sqlite")), s(&p(out)));
        run_ok(&[
            "fit", "--graph", &g, "--input", &input, "--out", &out, "--method", method,
        ])
    };
    // The random baseline acts on any crowd, so the actions table surely has rows.
    let msg = fit("fitted.sqlite", "random");
    assert!(msg.contains("30 people"), "{msg}");
    let out = py(
        &python,
        &[&tool("check.py"), &p("fitted.sqlite"), &p("sim.sqlite")],
    );
    println!("{out}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["people"], 30, "{v}");
    assert_eq!(v["max_position_difference_m"], 0.0, "{v}");
    assert_eq!(v["points_in_walkable_area"], v["rows"], "{v}");
    assert!(v["action_rows"].as_u64().unwrap() > 100, "{v}");
    // JuPedSim numbers people; as a CSV their ids and targets read back as text with
    // pandas' defaults, and the targets still match the ids.
    // (Plain random keeps talking to people who have left; this one checks.)
    fit("fitted.csv", "random-vm");
    let out = py(&python, &[&tool("read_table.py"), &p("fitted.csv")]);
    println!("{out}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["targets_naming_people"].as_u64().unwrap() > 10, "{v}");
    // A crowd unlike the training (a corridor, no windows, pairs and walkers alone) is
    // as busy as the training, within 0.5-2×, and never acts at thin air.
    fit("graph.csv", "graph");
    let printed = |args: &[&str]| {
        let o = crowdfit(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        stdout(&o)
    };
    let rate = |file: &Path| -> f64 {
        let o = printed(&["inspect", &s(file)]);
        let line = o.lines().find(|l| l.contains("per agent-minute")).unwrap();
        line.rsplit('(')
            .next()
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let (train, fitted) = (rate(&dir.join("train.csv")), rate(&p("graph.csv")));
    assert!(
        (0.5..=2.0).contains(&(fitted / train)),
        "{fitted} actions per agent-minute in the corridor against {train} in training"
    );
    let o = printed(&[
        "eval",
        "--truth",
        &s(&p("graph.csv")),
        "--fitted",
        &s(&p("graph.csv")),
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&o).unwrap();
    let thin = v["files"][0]["thin_air_rate"].as_f64().unwrap();
    assert!(thin <= 0.01, "thin air {thin}");
    // Per directed action, adding up to the file's rate.
    let by = v["files"][0]["thin_air_by_action"].as_array().unwrap();
    let count = |k: &str| by.iter().map(|x| x[k].as_u64().unwrap()).sum::<u64>();
    let (directed, air) = (count("directed_frames"), count("thin_air_frames"));
    assert!(directed > 0, "{by:?}");
    assert!(
        (air as f64 / directed as f64 - thin).abs() < 1e-12,
        "{by:?}"
    );
}

/// `--source-fps` says what an obsmat file's frame numbers count.
#[test]
fn source_fps_sets_the_obsmat_clock() {
    let dir = scratch("formats-source-fps");
    let src = dir.join("obsmat.txt");
    // Frame step 6: inferred as 15 fps video (2.5 annotations per second).
    let rows: String = (0..10)
        .map(|k| format!("{} 1 {} 0 2 0 0 0\n", 780 + 6 * k, k as f64 * 0.5))
        .collect();
    std::fs::write(&src, rows).unwrap();
    let frames = |extra: &[&str]| {
        let out = dir.join("o.csv");
        let mut args = vec![
            "import",
            src.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = crowdfit(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        people(&std::fs::read_to_string(&out).unwrap())
            .keys()
            .map(|k| k.0)
            .collect::<Vec<_>>()
    };
    let inferred = frames(&[]);
    let given = frames(&["--source-fps", "25"]);
    // 780 / 15 fps = 52 s = frame 1300 at 25 fps; at 25 fps video it stays frame 780.
    assert_eq!(inferred.first(), Some(&1300), "{inferred:?}");
    assert_eq!(given.first(), Some(&780), "{given:?}");
    assert!(
        inferred.len() > given.len(),
        "a slower source spans more output frames"
    );
    let o = crowdfit(&[
        "import",
        src.to_str().unwrap(),
        "--out",
        "x.csv",
        "--source-fps",
        "0",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("--source-fps"));
}
