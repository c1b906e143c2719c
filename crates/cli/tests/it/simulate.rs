use crate::{crowdfit, scratch, stderr};

#[test]
fn simulate_is_byte_identical_per_seed() {
    let dir = scratch("simulate");
    for kind in ["storefront", "flock", "rules"] {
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
