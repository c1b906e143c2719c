use crate::{crowdfit, scratch, stderr};

#[test]
fn simulate_is_byte_identical_per_seed() {
    let dir = scratch("simulate");
    for kind in ["storefront", "flock", "rules", "orca"] {
        let run = |seed: &str, name: &str| {
            let out = dir.join(name);
            let o = crowdfit(&[
                "simulate",
                kind,
                "--seed",
                seed,
                "--seconds",
                "30",
                "--out",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            std::fs::read(out).unwrap()
        };
        let a = run("4", &format!("{kind}-a.csv"));
        let b = run("4", &format!("{kind}-b.csv"));
        let c = run("5", &format!("{kind}-c.csv"));
        assert_eq!(a, b, "{kind}");
        assert_ne!(a, c, "{kind}");
    }
}

#[test]
fn simulate_rejects_unknown_rule() {
    let dir = scratch("simulate_bad");
    let out = dir.join("x.csv");
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--rate",
        "dance=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("unknown behaviour rule `dance`"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

/// A world that cannot be simulated is refused, naming the flag; one too small for the
/// count holds as many as fit instead of retrying for ever.
#[test]
fn simulate_refuses_bad_worlds_and_fills_small_ones() {
    let dir = scratch("simulate_world");
    let out = dir.join("x.csv");
    let o_ = out.to_str().unwrap();
    for kind in ["rules", "orca"] {
        for (flag, v) in [
            ("--length-m", "1e300"),
            ("--length-m", "0"),
            ("--width-m", "NaN"),
            ("--width-m", "0.5"),
            ("--window-x", "inf"),
        ] {
            let o = crowdfit(&["simulate", kind, flag, v, "--out", o_]);
            assert!(!o.status.success(), "{kind} {flag} {v}");
            let err = stderr(&o);
            assert!(err.contains(flag) && !err.contains("panicked"), "{err}");
            assert!(!out.exists());
        }
        let o = crowdfit(&[
            "simulate",
            kind,
            "--agents",
            "5000",
            "--length-m",
            "10",
            "--seconds",
            "0.2",
            "--out",
            o_,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let people = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("0,"))
            .count();
        // 40 m² at 0.8 m apart holds about a hundred, not 5,000.
        assert!((20..200).contains(&people), "{kind}: {people}");
        std::fs::remove_file(&out).unwrap();
    }
}
