//! From an annotation tool's export to tracks in metres (docs/own-video.md): CVAT video
//! XML and MOTChallenge text through a homography, and the errors that change nothing.

use std::path::PathBuf;

use crate::{crowdfit, run_ok, scratch, stderr};

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/pixels")
        .join(name)
        .display()
        .to_string()
}

/// The real data in `../shared/data`, or `None` with the reason printed.
fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("CROWDFIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    if dir.join("README.md").exists() {
        Some(dir)
    } else {
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "skipped: real data not found at {} (set CROWDFIT_DATA)",
            dir.display()
        );
        None
    }
}

/// (frame, id, x, y, action) of a CSV's person rows.
fn rows(csv: &str) -> Vec<(i64, String, f64, f64, String)> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[2] == "person")
        .map(|f| {
            (
                f[0].parse().unwrap(),
                f[1].to_owned(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap(),
                f[5].to_owned(),
            )
        })
        .collect()
}

#[test]
fn a_cvat_export_and_mot_text_reach_the_ground_through_the_homography() {
    let d = scratch("pixels-import");
    let csv = d.join("cvat.csv").display().to_string();
    let err = run_ok(&[
        "import",
        &fixture("concourse.xml"),
        "--homography",
        &fixture("H.txt"),
        "--fps",
        "25",
        "--actions",
        &fixture("actions.txt"),
        "--out",
        &csv,
    ]);
    assert!(err.contains("3 people"), "the car is skipped: {err}");
    assert!(
        err.contains("action instances: look_left 1, phone 1, talk_left 1"),
        "{err}"
    );
    let cvat = rows(&csv);
    // H: x = 0.02·col, y = 15 − 0.03·row; person 0's foot starts at (col 100, row 400).
    let first = cvat.iter().find(|r| r.0 == 0 && r.1 == "p0").unwrap();
    assert!(
        (first.2 - 2.0).abs() < 1e-9 && (first.3 - 3.0).abs() < 1e-9,
        "{first:?}"
    );
    // Between keyframes 0 and 25 the box moves linearly: frame 10 is 40% of the way.
    let mid = cvat.iter().find(|r| r.0 == 10 && r.1 == "p0").unwrap();
    assert!((mid.2 - (2.0 + 0.4 * 1.5)).abs() < 1e-9, "{mid:?}");
    // Person 0 phones from keyframe 50 to keyframe 99; person 2 leaves at frame 60.
    assert!(
        cvat.iter()
            .filter(|r| r.1 == "p0")
            .all(|r| (r.4 == "phone") == (50..99).contains(&r.0))
    );
    assert_eq!(
        cvat.iter().filter(|r| r.1 == "p2").map(|r| r.0).max(),
        Some(59)
    );
    // The same people as MOTChallenge ground truth (frames from 1, the car class 3).
    let mot = d.join("mot.csv").display().to_string();
    let err = run_ok(&[
        "import",
        &fixture("gt.txt"),
        "--homography",
        &fixture("H.txt"),
        "--fps",
        "25",
        "--out",
        &mot,
    ]);
    assert!(
        err.contains("MOTChallenge") && err.contains("100 not a person"),
        "{err}"
    );
    let mot = rows(&mot);
    for (f, id, x, y, _) in &cvat {
        let n: usize = id[1..].parse().unwrap();
        let m = mot
            .iter()
            .find(|r| r.0 == f + 1 && r.1 == format!("p{}", n + 1))
            .unwrap_or_else(|| panic!("frame {f} of {id} in the MOT import"));
        // gt.txt rounds boxes to 0.01 px: 10⁻⁴ m under this homography.
        assert!(
            (m.2 - x).abs() < 1e-3 && (m.3 - y).abs() < 1e-3,
            "{m:?} against {x}, {y}"
        );
    }
}

#[test]
fn bad_pixel_input_is_an_error_that_writes_nothing() {
    let d = scratch("pixels-errors");
    let out = d.join("out.csv");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let singular = write("singular.txt", "1 2 3\n2 4 6\n0 0 1\n");
    let flipped = write(
        "flipped.xml",
        "<annotations><version>1.1</version>\n<track id=\"4\" label=\"person\">\n\
         <box frame=\"0\" keyframe=\"1\" outside=\"0\" xtl=\"50\" ytl=\"10\" xbr=\"40\" ybr=\"90\"></box>\n\
         </track></annotations>\n",
    );
    let partial_map = write("map.txt", "attribute action none none\n");
    // The fixture's camera moved under the ground, still looking down: away from it.
    let krtd = std::fs::read_to_string(fixture("concourse.krtd")).unwrap();
    let below = write(
        "below.krtd",
        &krtd.replace(
            "-0 0.196152422707 11.6602540378",
            "0 -10.1961524227 5.66025403784",
        ),
    );
    // A KPF activity whose actor has no box.
    std::fs::copy(fixture("concourse.geom.yml"), d.join("v.geom.yml")).unwrap();
    write(
        "v.activities.yml",
        "- { act: { act2: { person_talks_to_person: 1.0 }, id2: 0, timespan: [{ tsr0: [0, 5] }], \
         actors: [{ id1: 1, timespan: [{ tsr0: [0, 5] }] }, { id1: 42, timespan: [{ tsr0: [0, 5] }] }] } }\n",
    );
    let kpf = d.join("v.geom.yml").display().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![fixture("concourse.xml")],
            "give the camera's image-to-ground homography",
        ),
        (
            vec![
                fixture("concourse.xml"),
                "--homography".into(),
                singular.clone(),
            ],
            "not invertible",
        ),
        (
            vec![flipped, "--homography".into(), fixture("H.txt")],
            "flipped.xml:3",
        ),
        (
            vec![
                fixture("concourse.xml"),
                "--homography".into(),
                fixture("H.txt"),
                "--actions".into(),
                partial_map,
            ],
            "which the action map does not list",
        ),
        (
            vec![
                fixture("gt.txt"),
                "--homography".into(),
                fixture("concourse.xml"),
            ],
            "H.txt",
        ),
        (
            vec![fixture("concourse.geom.yml"), "--camera".into(), below],
            "puts the ground behind the camera",
        ),
        (
            vec![kpf.clone(), "--camera".into(), fixture("concourse.krtd")],
            "v.activities.yml:1: activity `person_talks_to_person` names actor 42, which has no geometry",
        ),
        (
            vec![
                kpf,
                "--camera".into(),
                fixture("concourse.krtd"),
                "--homography".into(),
                fixture("H.txt"),
            ],
            "cannot be used with",
        ),
    ];
    for (args, want) in cases {
        let mut all = vec!["import".to_owned()];
        all.extend(args);
        all.extend(["--fps", "25", "--out"].map(str::to_owned));
        all.push(out.display().to_string());
        let refs: Vec<&str> = all.iter().map(String::as_str).collect();
        let o = crowdfit(&refs);
        assert!(!o.status.success(), "{refs:?} succeeded");
        let e = stderr(&o);
        assert!(
            e.contains(want) || (want == "H.txt" && e.contains("number 1 of the homography")),
            "{refs:?}: {e}"
        );
        assert!(!e.contains("panicked"), "{e}");
        assert!(!out.exists(), "{refs:?} wrote {}", out.display());
    }
}

/// OpenTraj's `students03/obsmat.txt`: (frame, id, x, y) in metres.
fn students03_metres(data: &std::path::Path) -> Vec<(i64, i64, f64, f64)> {
    std::fs::read_to_string(data.join("ucy/opentraj/students03/obsmat.txt"))
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
            (f[0] as i64, f[1] as i64, f[2], f[4])
        })
        .collect()
}

/// students03's pixel obsmat (Pellegrini's st3 frame), each sample as a box of no size
/// with its foot at (u, v), imported with `ground` (the camera's flags) into `d`, against
/// OpenTraj's `students03/obsmat.txt`: (samples compared, median error, max error), m.
fn students03_through(
    data: &std::path::Path,
    d: &std::path::Path,
    ground: &[&str],
) -> (usize, f64, f64) {
    let px = std::fs::read_to_string(data.join("ucy/st3_dataset/obsmat_px.txt")).unwrap();
    let mut mot = String::new();
    for l in px.lines() {
        let f: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
        mot.push_str(&format!("{},{},{},{},0,0,1\n", f[0], f[1], f[2], f[4]));
    }
    let mot_path = d.join("st3.mot.txt");
    std::fs::write(&mot_path, mot).unwrap();
    let csv = d.join("st3.csv").display().to_string();
    let mot_path = mot_path.display().to_string();
    let mut args = vec!["import", &mot_path, "--format", "mot", "--fps", "25"];
    args.extend(ground);
    // Every sample as it is: no smoothing, no joining (students03's ids are people).
    args.extend([
        "--max-gap-frames",
        "10",
        "--smooth",
        "0",
        "--no-join",
        "--out",
        &csv,
    ]);
    run_ok(&args);
    let got: std::collections::HashMap<(i64, String), (f64, f64)> = rows(&csv)
        .into_iter()
        .map(|r| ((r.0, r.1), (r.2, r.3)))
        .collect();
    let mut errors = Vec::new();
    for (f, id, mx, my) in students03_metres(data) {
        if let Some(&(x, y)) = got.get(&(f, format!("p{id}"))) {
            errors.push((x - mx).hypot(y - my));
        }
    }
    errors.sort_by(f64::total_cmp);
    (
        errors.len(),
        errors[errors.len() / 2],
        errors[errors.len() - 1],
    )
}

/// The metric error of the pixel path against metres published beside the pixels:
/// students03's pixels through its `H_iw.txt` (docs/formats.md, "Pixels").
#[test]
fn students03_pixels_land_where_the_published_metres_are() {
    let Some(data) = data_dir() else { return };
    let d = scratch("pixels-st3");
    let h = data.join("ucy/st3_dataset/H_iw.txt").display().to_string();
    let (n, median, max) =
        students03_through(&data, &d, &["--homography", &h, "--pixel-order", "col-row"]);
    println!("students03: {n} samples compared, error median {median:.2e} m, max {max:.2e} m");
    assert!(n > 20_000, "{n}");
    assert!(max < 1e-3, "max error {max} m");
}

/// A real CVAT export (JAAD's, CVAT for video 1.1): every track is read, with its
/// `action` attribute as tags (JAAD's values are `standing` and `walking`).
#[test]
fn a_real_cvat_export_from_jaad_is_read() {
    let Some(data) = data_dir() else { return };
    let d = scratch("pixels-jaad");
    let h = d.join("H.txt");
    // A dashcam has no ground plane: any invertible map tests the reading.
    std::fs::write(&h, "0.01 0 0\n0 0.01 0\n0 0 1\n").unwrap();
    let csv = d.join("jaad.csv").display().to_string();
    let err = run_ok(&[
        "import",
        &data
            .join("jaad/annotations/video_0053.xml")
            .display()
            .to_string(),
        "--homography",
        &h.display().to_string(),
        "--fps",
        "30",
        "--out",
        &csv,
    ]);
    assert!(err.contains("CVAT video XML export"), "{err}");
    assert!(err.contains("walking") || err.contains("standing"), "{err}");
    assert!(!rows(&csv).is_empty());
}

/// The store-front scene as a CVAT annotator would export it: each person a track of
/// keyframes every 5 frames, boxes 1.7 m tall in the fixture's camera (x = 0.02·col,
/// y = 15 − 0.03·row, so col = 50·x and row = (15 − y)/0.03), the action as the `action`
/// attribute, and `outside` when the person leaves.
fn cvat_of(csv: &str) -> String {
    let mut by: std::collections::BTreeMap<String, Vec<(i64, f64, f64, String)>> =
        Default::default();
    for (f, id, x, y, a) in rows(csv) {
        by.entry(id).or_default().push((f, x, y, a));
    }
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<annotations>\n  <version>1.1</version>\n",
    );
    for (k, (_, pts)) in by.iter().enumerate() {
        s.push_str(&format!(
            "  <track id=\"{k}\" label=\"person\" source=\"manual\">\n"
        ));
        let last = pts.len() - 1;
        for (i, (f, x, y, a)) in pts.iter().enumerate() {
            let changes = i > 0 && pts[i - 1].3 != *a;
            if !(i % 5 == 0 || i == last || changes) {
                continue;
            }
            let (col, row) = (50.0 * x, (15.0 - y) / 0.03);
            let a = if a.is_empty() { "none" } else { a };
            s.push_str(&format!(
                "    <box frame=\"{f}\" keyframe=\"1\" outside=\"0\" occluded=\"0\" xtl=\"{:.3}\" \
                 ytl=\"{:.3}\" xbr=\"{:.3}\" ybr=\"{row:.3}\" z_order=\"0\">\n      \
                 <attribute name=\"action\">{a}</attribute>\n    </box>\n",
                col - 10.0,
                row - 57.0,
                col + 10.0,
            ));
        }
        let (f, x, y, _) = &pts[last];
        s.push_str(&format!(
            "    <box frame=\"{}\" keyframe=\"1\" outside=\"1\" occluded=\"0\" xtl=\"{:.3}\" \
             ytl=\"0\" xbr=\"{:.3}\" ybr=\"{:.3}\" z_order=\"0\"></box>\n  </track>\n",
            f + 1,
            50.0 * x - 10.0,
            50.0 * x + 10.0,
            (15.0 - y) / 0.03
        ));
    }
    s.push_str("</annotations>\n");
    s
}

/// docs/own-video.md's walk-through, command for command, on a CVAT export made from the
/// built-in store-front scene: import with the homography, preprocess, fit a simulated
/// crowd, play it in the viewer.
#[test]
fn the_own_video_walk_through_runs_from_a_cvat_export_to_the_viewer() {
    let d = scratch("pixels-walk-through");
    let s = |p: &str| d.join(p).display().to_string();
    run_ok(&[
        "simulate",
        "storefront",
        "--seconds",
        "120",
        "--seed",
        "5",
        "--out",
        &s("truth.csv"),
    ]);
    std::fs::write(d.join("annotations.xml"), cvat_of(&s("truth.csv"))).unwrap();
    std::fs::copy(fixture("H.txt"), d.join("H.txt")).unwrap();
    let import = run_ok(&[
        "import",
        &s("annotations.xml"),
        "--homography",
        &s("H.txt"),
        "--fps",
        "25",
        "--out",
        &s("tracks.csv"),
    ]);
    assert!(!import.contains("warning"), "{import}");
    // Keyframes every 5 frames bring the people back within centimetres.
    let truth = rows(&s("truth.csv"));
    let back: std::collections::HashMap<(i64, String), (f64, f64, String)> = rows(&s("tracks.csv"))
        .into_iter()
        .map(|r| ((r.0, r.1), (r.2, r.3, r.4)))
        .collect();
    let ids: std::collections::BTreeSet<&String> = truth.iter().map(|r| &r.1).collect();
    let name: std::collections::HashMap<&String, String> = ids
        .iter()
        .enumerate()
        .map(|(k, id)| (*id, format!("p{k}")))
        .collect();
    let (mut worst, mut same_action) = (0.0f64, 0usize);
    for (f, id, x, y, a) in &truth {
        let (bx, by, ba) = &back[&(*f, name[id].clone())];
        worst = worst.max((bx - x).hypot(by - y));
        same_action += usize::from(ba == a);
    }
    assert!(worst < 0.1, "{worst} m");
    assert!(
        same_action as f64 > 0.99 * truth.len() as f64,
        "{same_action} of {}",
        truth.len()
    );
    run_ok(&["preprocess", &s("tracks.csv"), "--out", &s("graph")]);
    run_ok(&[
        "simulate",
        "orca",
        "--seconds",
        "60",
        "--out",
        &s("crowd.csv"),
    ]);
    let g = s("graph/graph.bin");
    run_ok(&[
        "fit",
        "--graph",
        &g,
        "--input",
        &s("crowd.csv"),
        "--out",
        &s("fitted.csv"),
    ]);
    assert!(
        rows(&s("fitted.csv"))
            .iter()
            .any(|r| !r.4.is_empty() && r.4 != "none")
    );
    run_ok(&[
        "render",
        "viewer",
        &s("fitted.csv"),
        "--graph",
        &g,
        "--out",
        &s("viewer.html"),
    ]);
    assert!(std::fs::metadata(d.join("viewer.html")).unwrap().len() > 10_000);
}

/// (frame, id) → (x, y) of fixtures/pixels/concourse.truth.csv, the metres the KPF
/// fixture was drawn from (tools/make-kpf-fixture.py), with id 13 (the fragment of 3) as 3.
fn kpf_truth() -> std::collections::HashMap<(i64, String), (f64, f64)> {
    rows(&fixture("concourse.truth.csv"))
        .into_iter()
        .map(|(f, id, x, y, _)| {
            let id = if id == "13" { "3".to_owned() } else { id };
            ((f, format!("p{id}")), (x, y))
        })
        .collect()
}

/// A KPF annotation (geometry, types, activities) through its KRTD camera model: people
/// land where they walked, the car is dropped, the fragment the annotator split off is
/// joined back, activities become tags over each actor's span, and the boxes imply people
/// of the fixture's 1.75 m. A wrong camera says so by the heights.
#[test]
fn a_kpf_annotation_reaches_the_ground_through_its_camera_model() {
    let d = scratch("pixels-kpf");
    let csv = d.join("kpf.csv").display().to_string();
    let import = |extra: &[&str], out: &str| {
        let (a, c) = (
            fixture("concourse.activities.yml"),
            fixture("concourse.krtd"),
        );
        // Any of the three files names the annotation.
        let mut args = vec!["import", &a, "--camera", &c, "--out", out];
        args.extend(extra);
        if !extra.contains(&"--fps") {
            args.extend(["--fps", "10"]);
        }
        run_ok(&args)
    };
    let err = import(&["--smooth", "0"], &csv);
    assert!(
        err.contains("KPF annotation") && err.contains("4 people"),
        "{err}"
    );
    assert!(
        err.contains("100 not a person") || err.contains("30 not a person"),
        "{err}"
    );
    assert!(
        err.contains("fragments joined: 1 (p13 into p3)")
            || err.contains("fragments joined: 1 (13 into 3)"),
        "{err}"
    );
    assert!(err.contains("box heights: median 1.7"), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let truth = kpf_truth();
    let got = rows(&csv);
    let mut worst = 0.0f64;
    for (f, id, x, y, _) in &got {
        if let Some((tx, ty)) = truth.get(&(*f, id.clone())) {
            worst = worst.max((x - tx).hypot(y - ty));
        }
    }
    // The boxes' g0 has two decimals: a millimetre or so on the ground.
    println!("KPF fixture through its camera: worst error {worst:.1e} m");
    assert!(worst < 0.01, "worst {worst} m");
    assert_eq!(got.len(), truth.len() + 8, "the 0.8 s gap of 3 bridged");
    // Actor 1 talks over its own span, frames 20..=70.
    assert!(
        got.iter()
            .filter(|r| r.1 == "p1")
            .all(|r| (r.4 == "person_talks_to_person") == (20..=70).contains(&r.0))
    );
    assert!(
        got.iter()
            .any(|r| r.1 == "p3" && r.4 == "person_texts_on_phone" && r.0 > 40)
    );
    // Known by its content under another name (geometry alone: no types, no tags).
    let plain = d.join("boxes.txt");
    std::fs::copy(fixture("concourse.geom.yml"), &plain).unwrap();
    let e = run_ok(&[
        "import",
        &plain.display().to_string(),
        "--camera",
        &fixture("concourse.krtd"),
        "--fps",
        "10",
        "--out",
        &d.join("plain.csv").display().to_string(),
    ]);
    assert!(
        e.contains("KPF annotation") && e.contains("5 people"),
        "the car too: {e}"
    );
    // Nor is an output one of the annotation's other files.
    let o = crowdfit(&[
        "import",
        &fixture("concourse.geom.yml"),
        "--camera",
        &fixture("concourse.krtd"),
        "--fps",
        "10",
        "--format",
        "kpf",
        "--out",
        &fixture("concourse.types.yml"),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("is the input"),
        "{}",
        stderr(&o)
    );
    // At half the video's rate: every other frame, in the same places.
    let half = d.join("half.csv").display().to_string();
    import(
        &["--smooth", "0", "--source-fps", "10", "--fps", "5"],
        &half,
    );
    let half = rows(&half);
    assert_eq!(half.iter().filter(|r| r.1 == "p1").count(), 50);
    for (f, id, x, y, _) in &half {
        if let Some((tx, ty)) = truth.get(&(2 * f, id.clone())) {
            assert!((x - tx).hypot(y - ty) < 0.01, "frame {f} of {id}");
        }
    }
    // Fragments kept apart, and smoothing on by default.
    let apart = d.join("apart.csv").display().to_string();
    let err = import(&["--no-join"], &apart);
    assert!(
        err.contains("5 people") && err.contains("fragments joined: 0"),
        "{err}"
    );
    // A camera with half the focal length sees people twice as tall as they are.
    let wrong = d.join("wrong.krtd");
    let krtd = std::fs::read_to_string(fixture("concourse.krtd")).unwrap();
    std::fs::write(
        &wrong,
        krtd.replacen("1000 0 640\n0 1000 360", "500 0 640\n0 500 360", 1),
    )
    .unwrap();
    let o = crowdfit(&[
        "import",
        &fixture("concourse.geom.yml"),
        "--camera",
        &wrong.display().to_string(),
        "--fps",
        "10",
        "--out",
        &d.join("w.csv").display().to_string(),
    ]);
    let e = stderr(&o);
    assert!(
        o.status.success() && e.contains("warning: the boxes imply people"),
        "{e}"
    );
}

/// `preprocess` reads a CVAT export (and KPF) as `import` does, make-style: the same
/// homography again recomputes nothing; another one reimports. `fit` reads MOTChallenge.
#[test]
fn preprocess_and_fit_read_pixel_annotations_directly() {
    let d = scratch("pixels-preprocess");
    let s = |p: &str| d.join(p).display().to_string();
    let pre = |h: &str| {
        run_ok(&[
            "preprocess",
            &fixture("concourse.xml"),
            &fixture("concourse.geom.yml"),
            "--homography",
            h,
            "--actions",
            &fixture("actions.txt"),
            "--fps",
            "25",
            "--out",
            &s("graph"),
        ])
    };
    // A pixel input without a camera is refused (the run below gives both inputs one
    // camera, the homography: one camera per run).
    let o = crowdfit(&[
        "preprocess",
        &fixture("concourse.geom.yml"),
        "--fps",
        "10",
        "--out",
        &s("none"),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("--camera"),
        "{}",
        stderr(&o)
    );
    let err = pre(&fixture("H.txt"));
    assert!(
        std::path::Path::new(&s("graph/graph.bin")).exists(),
        "{err}"
    );
    let again = pre(&fixture("H.txt"));
    assert!(again.contains("nothing recomputed"), "{again}");
    let h2 = d.join("H2.txt");
    std::fs::write(&h2, "0 0.021 0\n-0.03 0 15\n0 0 1\n").unwrap();
    let other = pre(&h2.display().to_string());
    assert!(!other.contains("nothing recomputed"), "{other}");
    run_ok(&[
        "fit",
        "--graph",
        &s("graph/graph.bin"),
        "--input",
        &fixture("gt.txt"),
        "--homography",
        &fixture("H.txt"),
        "--fps",
        "25",
        "--out",
        &s("fitted.csv"),
    ]);
    let fitted = rows(&s("fitted.csv"));
    assert_eq!(
        fitted
            .iter()
            .map(|r| &r.1)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        3,
        "the MOT file's three people"
    );
}

/// The camera path on real data: students03's pixels through a KRTD camera made from its
/// `H_iw.txt` (the principal point at the image centre, the focal lengths that make R a
/// rotation), against OpenTraj's metres, as the homography does (docs/formats.md).
#[test]
fn students03_pixels_through_a_camera_model_land_where_the_published_metres_are() {
    let Some(data) = data_dir() else { return };
    let d = scratch("pixels-st3-camera");
    let text = std::fs::read_to_string(data.join("ucy/st3_dataset/H_iw.txt")).unwrap();
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    let krtd = d.join("st3.krtd");
    std::fs::write(&krtd, krtd_of_homography(&v, (360.0, 288.0))).unwrap();
    let krtd = krtd.display().to_string();
    let (n, median, max) = students03_through(&data, &d, &["--camera", &krtd]);
    println!(
        "students03 through a camera: {n} samples compared, error median {median:.2e} m, max {max:.2e} m"
    );
    assert!(n > 20_000, "{n}");
    assert!(max < 1e-3, "max error {max} m");
}

/// A KRTD camera equivalent to the image-to-ground homography `h` (row-major, `[col, row,
/// 1]` to metres) with the principal point `pp`: `H⁻¹ ∝ K·[r1 r2 t]`, fx and fy chosen so
/// that r1 and r2 are orthonormal, r3 = r1 × r2, the camera above the ground.
fn krtd_of_homography(h: &[f64], pp: (f64, f64)) -> String {
    let m = |i: usize, j: usize| h[3 * i + j];
    // The inverse by cofactors (scale does not matter).
    let cof = |i: usize, j: usize| {
        let r: Vec<usize> = (0..3).filter(|&k| k != i).collect();
        let c: Vec<usize> = (0..3).filter(|&k| k != j).collect();
        let s = if (i + j).is_multiple_of(2) { 1.0 } else { -1.0 };
        s * (m(r[0], c[0]) * m(r[1], c[1]) - m(r[0], c[1]) * m(r[1], c[0]))
    };
    let inv = |i: usize, j: usize| cof(j, i);
    // Columns a (X), b (Y), c (1) of H⁻¹: pixel = H⁻¹·[X, Y, 1].
    let col = |j: usize| [inv(0, j), inv(1, j), inv(2, j)];
    let (a, b, c) = (col(0), col(1), col(2));
    // K⁻¹ columns up to fx, fy: p = x − cx·z, q = y − cy·z.
    let pq = |v: [f64; 3]| (v[0] - pp.0 * v[2], v[1] - pp.1 * v[2], v[2]);
    let (pa, qa, za) = pq(a);
    let (pb, qb, zb) = pq(b);
    // u = 1/fx², w = 1/fy²: a·b = 0 and |a| = |b| after K⁻¹.
    let (e11, e12, e13) = (pa * pb, qa * qb, -za * zb);
    let (e21, e22, e23) = (pa * pa - pb * pb, qa * qa - qb * qb, -(za * za - zb * zb));
    let det = e11 * e22 - e12 * e21;
    let u = (e13 * e22 - e12 * e23) / det;
    let w = (e11 * e23 - e13 * e21) / det;
    assert!(u > 0.0 && w > 0.0, "no real focal lengths: {u} {w}");
    let (fx, fy) = (1.0 / u.sqrt(), 1.0 / w.sqrt());
    let kinv = |v: [f64; 3]| {
        let (p, q, z) = pq(v);
        [p / fx, q / fy, z]
    };
    let (r1, r2, t) = (kinv(a), kinv(b), kinv(c));
    let norm = (r1.iter().map(|x| x * x).sum::<f64>()).sqrt();
    // The sign that puts the world's origin in front of the camera (t_z > 0).
    let s = if t[2] > 0.0 { 1.0 / norm } else { -1.0 / norm };
    let (r1, r2, t) = (r1.map(|x| x * s), r2.map(|x| x * s), t.map(|x| x * s));
    let r3 = [
        r1[1] * r2[2] - r1[2] * r2[1],
        r1[2] * r2[0] - r1[0] * r2[2],
        r1[0] * r2[1] - r1[1] * r2[0],
    ];
    // R's columns are r1, r2, r3.
    let mut out = format!("{fx} 0 {}\n0 {fy} {}\n0 0 1\n\n", pp.0, pp.1);
    for i in 0..3 {
        out.push_str(&format!("{} {} {}\n", r1[i], r2[i], r3[i]));
    }
    out.push_str(&format!("\n{} {} {}\n\n0 0 0 0\n", t[0], t[1], t[2]));
    out
}

/// Fragment joining measured on real walking: students03's tracks (human ids, one a
/// person), half of them cut by dropping one or two samples (a gap of 0.8 or 1.2 s) and the
/// later piece given a new id, as a tool that lost the person would. Joining must bring
/// back the cuts within the gap limit (1 s) and never join two of students03's people
/// (docs/formats.md, "Fragments").
#[test]
fn fragments_cut_from_students03_are_joined_back_and_people_kept_apart() {
    let Some(data) = data_dir() else { return };
    let d = scratch("pixels-st3-fragments");
    let px = std::fs::read_to_string(data.join("ucy/st3_dataset/obsmat_px.txt")).unwrap();
    let mut tracks: std::collections::BTreeMap<i64, Vec<(i64, f64, f64)>> = Default::default();
    for l in px.lines() {
        let f: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
        tracks
            .entry(f[1] as i64)
            .or_default()
            .push((f[0] as i64, f[2], f[4]));
    }
    // The same draws as tools' experiments: a 64-bit LCG, its top 53 bits.
    let mut seed: u64 = 12345;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut mot, mut cut, mut joinable) = (String::new(), Vec::new(), 0);
    let line = |id: i64, s: &(i64, f64, f64)| format!("{},{id},{},{},0,0,1\n", s.0, s.1, s.2);
    for (id, s) in tracks.iter_mut() {
        s.sort_by_key(|x| x.0);
        if s.len() >= 12 && rnd() < 0.5 {
            let i = (3.0 + rnd() * (s.len() - 8) as f64) as usize;
            let g = 1 + (rnd() * 2.0) as usize;
            cut.push(*id);
            joinable += usize::from(s[i + g].0 - s[i - 1].0 <= 25);
            for x in &s[..i] {
                mot.push_str(&line(*id, x));
            }
            for x in &s[i + g..] {
                mot.push_str(&line(id + 10_000, x));
            }
        } else {
            for x in s.iter() {
                mot.push_str(&line(*id, x));
            }
        }
    }
    let mot_path = d.join("cut.mot.txt");
    std::fs::write(&mot_path, mot).unwrap();
    let csv = d.join("joined.csv").display().to_string();
    run_ok(&[
        "import",
        &mot_path.display().to_string(),
        "--format",
        "mot",
        "--homography",
        &data.join("ucy/st3_dataset/H_iw.txt").display().to_string(),
        "--pixel-order",
        "col-row",
        "--fps",
        "25",
        "--smooth",
        "0",
        "--out",
        &csv,
    ]);
    // Each output row at a sample frame is one of students03's people, by its metres.
    let mut at: std::collections::HashMap<i64, Vec<(i64, f64, f64)>> = Default::default();
    for (f, id, x, y) in students03_metres(&data) {
        at.entry(f).or_default().push((id, x, y));
    }
    let mut people_of: std::collections::BTreeMap<String, std::collections::BTreeSet<i64>> =
        Default::default();
    let mut tracks_of: std::collections::BTreeMap<i64, std::collections::BTreeSet<String>> =
        Default::default();
    for (f, id, x, y, _) in rows(&csv) {
        let Some(near) = at
            .get(&f)
            .and_then(|v| v.iter().find(|p| (p.1 - x).hypot(p.2 - y) < 1e-4))
        else {
            continue;
        };
        people_of.entry(id.clone()).or_default().insert(near.0);
        tracks_of.entry(near.0).or_default().insert(id);
    }
    let false_joins: usize = people_of.values().map(|p| p.len() - 1).sum();
    let rejoined = cut
        .iter()
        .filter(|k| tracks_of.get(k).is_some_and(|t| t.len() == 1))
        .count();
    println!(
        "students03 fragments: {} cuts, {joinable} within the 1 s gap limit, {rejoined} \
         joined back, {false_joins} joins of two people",
        cut.len()
    );
    assert!(
        rejoined as f64 >= 0.9 * joinable as f64,
        "{rejoined} of {joinable}"
    );
    assert_eq!(false_joins, 0);
}
