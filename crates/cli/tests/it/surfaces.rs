//! Issue 38's probe of the wave-three surfaces, one test per kind of defect: every output
//! against every input and every other output, special files written into rather than
//! replaced, the generators' bounds, and the small messages. Each case failed before its
//! fix (docs/reliability.md, "The wave-three surfaces").

use std::path::{Path, PathBuf};

use crate::{crowdfit, scratch, stderr};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/graphs")
        .join(name)
}

/// Copies the committed store-front tracks and today's tiny graph into `dir`.
fn inputs(dir: &Path) -> (String, String) {
    let train = dir.join("train.csv");
    let graph = dir.join("graph.bin");
    std::fs::copy(fixture("train.csv"), &train).unwrap();
    std::fs::copy(fixture("tiny-v10.bin"), &graph).unwrap();
    (
        train.to_str().unwrap().to_owned(),
        graph.to_str().unwrap().to_owned(),
    )
}

/// Runs `args`, which must fail naming `needle`, and leaves `kept` as they were.
fn refused(args: &[&str], needle: &str, kept: &[&str]) {
    let before: Vec<Vec<u8>> = kept.iter().map(|p| std::fs::read(p).unwrap()).collect();
    let o = crowdfit(args);
    let e = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded: {e}");
    assert!(e.contains(needle), "{args:?}: {e}");
    for (p, b) in kept.iter().zip(&before) {
        assert!(std::fs::read(p).unwrap() == *b, "{args:?} changed {p}");
    }
}

/// Items 2-5: `fit --explain`, `render viewer`, `simulate example-based --examples`,
/// `import --pois/--groups`, the stages and a CSV's group file beside it each wrote over
/// an input or another output and exited 0.
#[test]
fn no_output_is_an_input_or_another_output() {
    let dir = scratch("surfaces-outputs");
    let (train, graph) = inputs(&dir);
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let fit = |extra: &[&str]| {
        let mut v = vec!["fit", "--graph", &graph, "--input", &train];
        v.extend_from_slice(extra);
        v.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let out = p("fit.csv");
    std::fs::write(&out, "kept").unwrap();
    for (args, needle) in [
        (
            fit(&["--out", &p("f1.csv"), "--explain", &train]),
            "is the input",
        ),
        (
            fit(&["--out", &p("f2.csv"), "--explain", &graph]),
            "is the input",
        ),
        (
            fit(&["--out", &out, "--explain", &out]),
            "give --explain a file of its own",
        ),
        (fit(&["--out", "-", "--explain", "-"]), "both go to stdout"),
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, needle, &[&train, &graph, &out]);
    }
    refused(
        &["render", "viewer", &train, "--out", &train],
        "is the input",
        &[&train],
    );
    refused(
        &[
            "render", "viewer", &train, "--graph", &graph, "--out", &graph,
        ],
        "is the input",
        &[&graph],
    );
    refused(
        &[
            "simulate",
            "example-based",
            "--examples",
            &train,
            "--seconds",
            "5",
            "--out",
            &train,
        ],
        "is the input",
        &[&train],
    );
    let pois = p("pois.csv");
    std::fs::write(&pois, "id,x,y\nw1,3,4\n").unwrap();
    refused(
        &["import", &train, "--pois", &pois, "--out", &pois],
        "is the input",
        &[&pois],
    );
    let groups = p("groups.txt");
    std::fs::write(&groups, "p1 p2\n").unwrap();
    refused(
        &["import", &train, "--groups", &groups, "--out", &groups],
        "is the input",
        &[&groups],
    );
    // A CSV output writes its groups beside it: that file is an output too.
    let side = p("tagged.groups.txt");
    std::fs::write(&side, "p1 p2\n").unwrap();
    refused(
        &[
            "import",
            &train,
            "--groups",
            &side,
            "--out",
            &p("tagged.csv"),
        ],
        "is the input",
        &[&side],
    );
    // The stages one by one.
    refused(
        &["extract", &train, "--out", &train],
        "is the input",
        &[&train],
    );
    // By another name: a link to the input.
    #[cfg(unix)]
    {
        let link = p("link.html");
        std::os::unix::fs::symlink(&graph, &link).unwrap();
        refused(
            &[
                "render", "viewer", &train, "--graph", &graph, "--out", &link,
            ],
            "is the input",
            &[&graph],
        );
    }
    // Two outputs to different files, and to /dev/null twice, are fine.
    let o = crowdfit(
        &fit(&[
            "--out",
            "/dev/null",
            "--out-format",
            "csv",
            "--explain",
            "/dev/null",
        ])
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Item 6: an `--out` that was a FIFO, a device or a link to `/proc/self/fd/1` became a
/// regular file; a reader waiting on the FIFO was never served.
#[cfg(unix)]
#[test]
fn special_outputs_are_written_into_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("surfaces-special");
    let (train, graph) = inputs(&dir);
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    // A FIFO with a reader: upgrade's artifact and import's CSV reach it.
    let fifo = p("pipe");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        for args in [
            vec!["upgrade", &graph, "--out", &fifo],
            vec!["import", &train, "--out", &fifo, "--out-format", "csv"],
            vec!["import", &train, "--out", &fifo, "--out-format", "sqlite"],
        ] {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(fifo).unwrap())
            };
            let o = crowdfit(&args);
            assert!(o.status.success(), "{args:?}: {}", stderr(&o));
            let got = reader.join().unwrap();
            assert!(
                got.len() > 1000,
                "{args:?}: the reader got {} bytes",
                got.len()
            );
            let t = std::fs::symlink_metadata(&fifo).unwrap().file_type();
            assert!(t.is_fifo(), "{args:?}: the FIFO is still one");
        }
        // What the FIFO's reader got of the graph is the graph.
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        assert!(
            crowdfit(&["upgrade", &graph, "--out", &fifo])
                .status
                .success()
        );
        assert_eq!(reader.join().unwrap(), std::fs::read(&graph).unwrap());
    } else {
        println!("no mkfifo: the FIFO case is skipped");
    }
    // A device (as root, replacing /dev/null would break the machine).
    let o = crowdfit(&["upgrade", &graph, "--out", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = std::fs::metadata("/dev/null").unwrap().file_type();
    assert!(t.is_char_device(), "/dev/null is still a device");
    // A link to the process's stdout: the bytes come out on stdout.
    let link = p("stdout.csv");
    std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
    let o = crowdfit(&["-q", "import", &train, "--out", &link]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).starts_with("frame,id,kind,x,y"),
        "the CSV went to stdout"
    );
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

/// Item 7: `simulate` had no bound on `--seconds` or `--fps` (`corridor --seconds 1e9`
/// aborted at 4 GB; storefront and orca ran on, growing); `orca --agents 1000000000` gave
/// 609 people silently.
#[test]
fn simulate_is_bounded_and_says_when_the_world_is_full() {
    let dir = scratch("surfaces-simulate");
    let out = dir.join("s.csv");
    let out = out.to_str().unwrap();
    for (kind, flag, value, needle) in [
        ("corridor", "--seconds", "1e9", "at most 86400"),
        ("storefront", "--seconds", "1e9", "at most 86400"),
        ("orca", "--seconds", "1e9", "at most 86400"),
        ("corridor", "--fps", "1e6", "at most 1000"),
        ("orca", "--agents", "1000000000", "at most 1000000"),
    ] {
        let o = crowdfit(&["simulate", kind, flag, value, "--out", out]);
        assert!(!o.status.success(), "{kind} {flag} {value}");
        assert!(
            stderr(&o).contains(needle),
            "{kind} {flag} {value}: {}",
            stderr(&o)
        );
        assert!(!Path::new(out).exists());
    }
    // Within each bound, but too many agent-frames together.
    let o = crowdfit(&[
        "simulate",
        "rules",
        "--agents",
        "100000",
        "--seconds",
        "86400",
        "--out",
        out,
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("agent-frames"), "{}", stderr(&o));
    // A world too small for the count: the run says how many it holds.
    let o = crowdfit(&[
        "simulate",
        "orca",
        "--agents",
        "2000",
        "--seconds",
        "1",
        "--length-m",
        "20",
        "--width-m",
        "4",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: --agents 2000") && e.contains("holds"),
        "{e}"
    );
}

/// Items 15-17: `inspect` on a graph the runtime migrates said "remake it with
/// preprocess"; `upgrade --out -` wrote a file named `-`; `man --out FILE` said "File
/// exists" without the path.
#[test]
fn the_small_messages_say_what_to_do() {
    let dir = scratch("surfaces-small");
    let o = crowdfit(&["inspect", fixture("tiny-v8.bin").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("crowdfit upgrade") && text.contains("schema 8"),
        "{text}"
    );
    let o = crowdfit(&["inspect", fixture("tiny-v7.bin").to_str().unwrap()]);
    assert!(
        stderr(&o).contains("reads versions 8, 9 and 10"),
        "{}",
        stderr(&o)
    );
    let o = crowdfit(&[
        "upgrade",
        fixture("tiny-v9.bin").to_str().unwrap(),
        "--out",
        "-",
    ]);
    assert!(!o.status.success() && stderr(&o).contains("not a stream"));
    assert!(!Path::new("-").exists());
    let file = dir.join("man.txt");
    std::fs::write(&file, "x").unwrap();
    let o = crowdfit(&["man", "--out", file.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("man.txt") && stderr(&o).contains("folder"),
        "{}",
        stderr(&o)
    );
}
