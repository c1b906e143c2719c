use crate::{crowdfit, scratch, stderr, stdout};

/// preprocess → fit: make-style freshness, thread-count and row-order invariance.
#[test]
fn preprocess_is_make_style_and_fit_is_deterministic() {
    let dir = scratch("pipeline");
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
    let o = crowdfit(&[
        "simulate",
        "rules",
        "--seconds",
        "40",
        "--seed",
        "4",
        "--out",
        &p("crowd.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("action graph:"), "{}", stdout(&o));
    // Nothing changed: nothing recomputed, and it says so.
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    let e = stderr(&o);
    assert!(
        e.contains("everything up to date, nothing recomputed"),
        "{e}"
    );
    assert!(!e.contains("wrote"), "{e}");
    // One parameter of the maps stage changed: extract is kept, maps and later rerun.
    let o = crowdfit(&[
        "preprocess",
        &p("train.csv"),
        "--out",
        &p("g"),
        "--validity-threshold",
        "0.85",
    ]);
    let e = stderr(&o);
    assert!(
        e.contains("extract: ") && e.contains("examples.bin is up to date"),
        "{e}"
    );
    assert!(
        e.contains("maps: wrote") && e.contains("cluster: wrote") && e.contains("graph: wrote"),
        "{e}"
    );
    let graph = p("g/graph.bin");
    let fit = |input: &str, out: &str, threads: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_crowdfit"))
            .args([
                "fit", "--graph", &graph, "--input", input, "--out", out, "--seed", "9",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(out).unwrap()
    };
    // An unknown action in --weight: a clear error, nothing written.
    let o = crowdfit(&[
        "fit",
        "--graph",
        &graph,
        "--input",
        &p("crowd.csv"),
        "--out",
        &p("bad.csv"),
        "--weight",
        "dance=2",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("unknown action `dance`"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("bad.csv").exists());
    let one = fit(&p("crowd.csv"), &p("fit1.csv"), "1");
    let two = fit(&p("crowd.csv"), &p("fit2.csv"), "2");
    assert_eq!(one, two, "thread count changed the output");
    // Shuffle the input's rows (header first), deterministically.
    let text = std::fs::read_to_string(p("crowd.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let header = lines.remove(0);
    let n = lines.len();
    let mut shuffled: Vec<&str> = (0..n).map(|i| lines[(i * 7919) % n]).collect();
    shuffled.dedup();
    assert_eq!(shuffled.len(), n, "7919 is coprime with the row count");
    let body = format!("{header}\n{}\n", shuffled.join("\n"));
    std::fs::write(p("shuffled.csv"), body).unwrap();
    let three = fit(&p("shuffled.csv"), &p("fit3.csv"), "2");
    assert_eq!(one, three, "row order changed the output");
    let out = String::from_utf8(one).unwrap();
    assert!(out.starts_with("frame,id,kind,x,y,action,target"));
    // The fitted file evaluates against itself with zero distance.
    let o = crowdfit(&[
        "eval",
        "--truth",
        &p("fit1.csv"),
        "--fitted",
        &p("fit2.csv"),
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // One table with one header: every fit2 row scores 0 against its copy.
    let text = stdout(&o);
    assert_eq!(text.matches("file,action").count(), 1, "{text}");
    let fit2: Vec<&str> = text.lines().filter(|l| l.starts_with("fit2,")).collect();
    assert!(!fit2.is_empty(), "{text}");
    // TV, length error, instance ratio and context TV of a copy; its thin air is the
    // fitted file's own, the same on every row.
    let cells = |l: &str| l.split(',').map(str::to_owned).collect::<Vec<_>>();
    let thin = cells(fit2[0])[7].clone();
    assert!(thin.parse::<f64>().is_ok(), "{text}");
    assert!(
        fit2.iter().all(|l| {
            let c = cells(l);
            c[5] == "0.000000"
                && c[6] == "0.000000"
                && c[7] == thin
                && c[8] == "1.000000"
                && c[9] == "0.000000"
        }),
        "{text}"
    );
    // The truth's rows have no scores against itself.
    let truth: Vec<&str> = text.lines().filter(|l| l.starts_with("truth,")).collect();
    assert!(
        !truth.is_empty()
            && truth
                .iter()
                .all(|l| cells(l)[5..10].iter().all(String::is_empty)),
        "{text}"
    );
}

#[test]
fn fit_rejects_a_file_that_is_not_a_graph() {
    let dir = scratch("fit_bad");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    std::fs::write(p("g.bin"), b"not an artifact at all, too short?").unwrap();
    let o = crowdfit(&[
        "fit",
        "--graph",
        &p("g.bin"),
        "--input",
        &p("x.csv"),
        "--out",
        &p("o.csv"),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("not a crowdfit graph artifact"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("o.csv").exists());
}

/// The main job on a short scene: everything it promises is written.
#[test]
fn demo_writes_report_plots_and_artifacts() {
    let dir = scratch("demo");
    let o = crowdfit(&[
        "demo",
        "--out",
        dir.to_str().unwrap(),
        "--seconds",
        "120",
        "--crowd-seconds",
        "20",
        "--data",
        "/nonexistent",
        "--grid",
        "tiny",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("TV distance") && text.contains("report:"),
        "{text}"
    );
    // The real-data crowds are left out, and it says so.
    assert!(
        stderr(&o).contains("/nonexistent/ucy/crowds_zara01.vsp is not there"),
        "{}",
        stderr(&o)
    );
    for f in [
        "report.md",
        "plot_frequency.png",
        "plot_length.png",
        "plot_wnone.png",
        "graph/graph.bin",
        "fit-test-graph.csv",
        "fit-test-tuned.csv",
        "tuned/graph.bin",
        "tuned/tune.md",
        "tuned/tune.png",
        "maps/map_talk_left_person.png",
        "viewer.html",
        "fit-test-graph.explain.jsonl",
        "corridor/graph.bin",
        "orca-open-loop.csv",
        "orca-closed-loop.csv",
        "viewer-closed-loop.html",
        "plot_closed_loop.png",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let html = std::fs::read_to_string(dir.join("viewer.html")).unwrap();
    for label in [
        "\"action graph\"",
        "\"truth\"",
        "\"random\"",
        "\"validity\"",
        "\"explain\"",
    ] {
        assert!(html.contains(label), "viewer.html lacks {label}");
    }
    // Phoners walk on in the open loop and slow down in the closed one.
    let phone = |label: &str| -> f64 {
        let line = text.lines().find(|l| l.trim_start().starts_with(label));
        let line = line.unwrap_or_else(|| panic!("no {label} line in {text}"));
        let x = line
            .split("phone x")
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next();
        x.unwrap().parse().unwrap()
    };
    let (open, closed) = (phone("ORCA, open loop"), phone("ORCA, closed loop"));
    assert!(
        open > 0.9 && closed < 0.75,
        "open x{open}, closed x{closed}"
    );
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        report.contains("## The closed loop") && report.contains("| ORCA, closed loop |"),
        "{report}"
    );
    assert!(
        report.contains("## Table 1") && report.contains("## Table 2") && report.contains("flock"),
        "{report}"
    );
    assert!(
        report.contains("## Tuning by cross-validation")
            && report.contains("**chosen**")
            && report.contains("| tuned |"),
        "{report}"
    );
}

/// `crowdfit bench scale --quick` runs end to end: every row has its ORCA ratio, the
/// exhaustive reference agrees with the fast query, and a missing number is empty.
#[test]
fn bench_scale_quick_runs() {
    let dir = scratch("bench_scale");
    let csv = dir.join("scale.csv");
    let o = crowdfit(&["bench", "scale", "--quick", "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("| graph 5k, 40 agents |")
            && text.contains("1000 agents, large area")
            && text.contains("`crowdfit fit`, 40 at once"),
        "{text}"
    );
    let table = std::fs::read_to_string(&csv).unwrap();
    let mut lines = table.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            // Names are quoted and hold commas: split after the closing quote.
            let end = l[1..].find('"').unwrap() + 2;
            let mut v = vec![l[1..end - 1].to_owned()];
            v.extend(l[end + 1..].split(',').map(str::to_owned));
            v
        })
        .collect();
    assert_eq!(rows.len(), 4, "{table}");
    for r in &rows {
        assert_eq!(r.len(), head.len(), "{r:?}");
        assert_eq!(r[col("reps")], "3");
        let ratio: f64 = r[col("fit_per_orca")].parse().unwrap();
        let (lo, hi): (f64, f64) = (
            r[col("fit_per_orca_min")].parse().unwrap(),
            r[col("fit_per_orca_max")].parse().unwrap(),
        );
        assert!(ratio > 0.0 && lo <= ratio && ratio <= hi, "{r:?}");
        let same = &r[col("exhaustive_same_tags")];
        assert!(same.is_empty() || same == "true", "{r:?}");
    }
    let file = rows
        .iter()
        .find(|r| r[0].starts_with("`crowdfit fit`"))
        .unwrap();
    assert_eq!(
        file[col("decisions_per_s")],
        "",
        "not counted through `fit`"
    );
    assert_eq!(
        file[col("random_vm_per_orca")],
        "",
        "no baseline through `fit`"
    );
    for r in rows.iter().filter(|r| !r[0].starts_with("`crowdfit fit`")) {
        let rest: f64 = r[col("random_vm_per_orca")].parse().unwrap();
        assert!(rest > 0.0 && rest.is_finite(), "{r:?}");
    }
    assert!(
        rows.iter()
            .filter(|r| r[col("exhaustive_same_tags")] == "true")
            .count()
            >= 2,
        "{table}"
    );
}

/// (instances per minute, mean length in seconds) of a fitted CSV at `fps`.
fn per_second_stats(csv: &str, fps: f64) -> (f64, f64) {
    let mut rows: std::collections::BTreeMap<String, Vec<(i64, String)>> = Default::default();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (cf, ci, ck, ca) = (col("frame"), col("id"), col("kind"), col("action"));
    let (mut f0, mut f1) = (i64::MAX, i64::MIN);
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        if v[ck] != "person" {
            continue;
        }
        let f: i64 = v[cf].parse().unwrap();
        (f0, f1) = (f0.min(f), f1.max(f));
        rows.entry(v[ci].to_owned())
            .or_default()
            .push((f, v[ca].to_owned()));
    }
    let (mut instances, mut frames) = (0u64, 0u64);
    for list in rows.values_mut() {
        list.sort();
        let mut last = "";
        for (_, a) in list.iter() {
            if !a.is_empty() {
                frames += 1;
                if a != last {
                    instances += 1;
                }
            }
            last = a;
        }
    }
    let minutes = (f1 - f0 + 1) as f64 / fps / 60.0;
    (
        instances as f64 / minutes,
        frames as f64 / fps / instances as f64,
    )
}

/// `fit --fps`: the same paths recorded at 50 fps fit like the 25 fps original, in
/// seconds; read at the wrong rate they do not.
#[test]
fn fit_at_another_frame_rate_keeps_the_statistics_in_seconds() {
    let dir = scratch("fit-fps");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let sim = |kind: &str, secs: &str, seed: &str, out: &str| {
        let o = crowdfit(&[
            "simulate",
            kind,
            "--seconds",
            secs,
            "--seed",
            seed,
            "--out",
            &p(out),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    sim("storefront", "150", "3", "train.csv");
    sim("storefront", "600", "5", "crowd.csv");
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The crowd at 50 fps: every row, and one halfway to the next frame of its person.
    let text = std::fs::read_to_string(p("crowd.csv")).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap();
    let mut by_id: std::collections::BTreeMap<String, Vec<Vec<String>>> = Default::default();
    for l in lines {
        let v: Vec<String> = l.split(',').map(str::to_owned).collect();
        by_id.entry(v[1].clone()).or_default().push(v);
    }
    let mut out = format!("{head}\n");
    for rows in by_id.values_mut() {
        rows.sort_by_key(|v| v[0].parse::<i64>().unwrap());
        for (i, v) in rows.iter().enumerate() {
            let f: i64 = v[0].parse().unwrap();
            let mut w = v.clone();
            w[0] = (2 * f).to_string();
            out.push_str(&w.join(","));
            out.push('\n');
            if v[2] == "person"
                && let Some(n) = rows.get(i + 1)
                && n[0].parse::<i64>().unwrap() == f + 1
            {
                let mid =
                    |k: usize| (v[k].parse::<f64>().unwrap() + n[k].parse::<f64>().unwrap()) / 2.0;
                w[0] = (2 * f + 1).to_string();
                w[3] = mid(3).to_string();
                w[4] = mid(4).to_string();
                out.push_str(&w.join(","));
                out.push('\n');
            }
        }
    }
    std::fs::write(p("crowd50.csv"), out).unwrap();
    let fit = |input: &str, out: &str, fps: Option<&str>| {
        let mut args = vec![
            "fit",
            "--graph",
            "g/graph.bin",
            "--input",
            input,
            "--out",
            out,
        ];
        if let Some(f) = fps {
            args.extend(["--fps", f]);
        }
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_crowdfit"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(dir.join(out)).unwrap()
    };
    let at25 = per_second_stats(&fit("crowd.csv", "f25.csv", None), 25.0);
    let at50 = per_second_stats(&fit("crowd50.csv", "f50.csv", Some("50")), 50.0);
    let wrong = per_second_stats(&fit("crowd50.csv", "fwrong.csv", None), 50.0);
    println!("25 fps {at25:?}; 50 fps with --fps 50 {at50:?}; read as 25 fps {wrong:?}");
    assert!((at50.0 / at25.0 - 1.0).abs() < 0.05, "{at25:?} {at50:?}");
    assert!((at50.1 / at25.1 - 1.0).abs() < 0.05, "{at25:?} {at50:?}");
    assert!((wrong.1 / at25.1 - 1.0).abs() > 0.2, "{at25:?} {wrong:?}");
    // A rate that is not one.
    let o = crowdfit(&[
        "fit",
        "--graph",
        &p("g/graph.bin"),
        "--input",
        &p("crowd.csv"),
        "--out",
        &p("x.csv"),
        "--fps",
        "0",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("--fps"),
        "{}",
        stderr(&o)
    );
}

/// `fit --explain`: one JSON line per decision, naming the input's people and the
/// training videos' examples; the tags are those of a fit without it.
#[test]
fn fit_explain_writes_one_json_line_per_decision() {
    let dir = scratch("fit-explain");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    for (kind, secs, seed, out) in [
        ("storefront", "150", "3", "train.csv"),
        ("storefront", "60", "6", "crowd.csv"),
    ] {
        let o = crowdfit(&[
            "simulate",
            kind,
            "--seconds",
            secs,
            "--seed",
            seed,
            "--out",
            &p(out),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = crowdfit(&["preprocess", &p("train.csv"), "--out", &p("g")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fit = |out: &str, explain: Option<&str>| {
        let mut args = vec![
            "fit".to_owned(),
            "--graph".into(),
            p("g/graph.bin"),
            "--input".into(),
            p("crowd.csv"),
            "--out".into(),
            p(out),
        ];
        if let Some(e) = explain {
            args.extend(["--explain".into(), p(e)]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = crowdfit(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        (std::fs::read(p(out)).unwrap(), stderr(&o))
    };
    let (plain, _) = fit("plain.csv", None);
    let (told, msg) = fit("told.csv", Some("why.jsonl"));
    assert_eq!(plain, told, "explaining changes no tag");
    assert!(msg.contains("explained"), "{msg}");
    let crowd = std::fs::read_to_string(p("crowd.csv")).unwrap();
    let people: std::collections::BTreeSet<&str> = crowd
        .lines()
        .skip(1)
        .filter(|l| l.contains(",person,"))
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    let text = std::fs::read_to_string(p("why.jsonl")).unwrap();
    let mut decisions = 0;
    let mut cited = 0;
    let mut schedules = 0;
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        decisions += 1;
        assert!(people.contains(v["agent"].as_str().unwrap()), "{line}");
        let cands = v["candidates"].as_array().unwrap();
        let total: f64 = cands
            .iter()
            .map(|c| c["probability"].as_f64().unwrap())
            .sum();
        assert!((total - 1.0).abs() < 1e-9, "{line}");
        let chosen = v["chosen"].as_str().unwrap();
        if v["kind"] == "schedule" {
            // An evaluation on events schedules the next change, due at or after now.
            assert_eq!(v["chosen"], v["from"], "{line}");
            let frame = v["frame"].as_i64().unwrap();
            assert!(
                v["due_frame"].is_null() || v["due_frame"].as_i64() >= Some(frame),
                "{line}"
            );
            schedules += 1;
        } else {
            assert_eq!(v["kind"], "draw", "{line}");
            assert!(v["due_frame"].is_null(), "{line}");
            assert!(
                cands
                    .iter()
                    .any(|c| c["action"] == chosen && c["probability"].as_f64() > Some(0.0)),
                "{line}"
            );
        }
        for c in cands {
            for e in c["evidence"].as_array().unwrap() {
                assert_eq!(e["source"], "train");
                cited += 1;
            }
        }
    }
    assert!(decisions > 100 && cited > decisions, "{decisions} {cited}");
    assert!(
        schedules > 0 && schedules < decisions,
        "{schedules} of {decisions}"
    );
}
