use crate::{crowdfit, scratch, stderr, stdout};

/// simulate → extract → maps → render on a short store-front scene, and the make-style
/// freshness of the stages.
#[test]
fn extract_maps_render_and_freshness() {
    let dir = scratch("stages");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_owned();
    let o = crowdfit(&[
        "simulate",
        "storefront",
        "--seconds",
        "120",
        "--seed",
        "2",
        "--out",
        &p("train.csv"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = crowdfit(&["extract", &p("train.csv"), "--out", &p("examples.bin")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("examples from 1 scene(s)"), "{text}");
    assert!(text.contains("talk_left"), "{text}");
    // Nothing changed: up to date, output untouched.
    let before = std::fs::metadata(p("examples.bin"))
        .unwrap()
        .modified()
        .unwrap();
    let o = crowdfit(&["extract", &p("train.csv"), "--out", &p("examples.bin")]);
    assert!(stderr(&o).contains("up to date"), "{}", stderr(&o));
    assert_eq!(
        before,
        std::fs::metadata(p("examples.bin"))
            .unwrap()
            .modified()
            .unwrap()
    );
    // A parameter changed: recomputed.
    let o = crowdfit(&[
        "extract",
        &p("train.csv"),
        "--delta-frames",
        "20",
        "--out",
        &p("examples.bin"),
    ]);
    assert!(stderr(&o).contains("wrote"), "{}", stderr(&o));
    let o = crowdfit(&["maps", &p("examples.bin"), "--out", &p("maps.bin")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("with a validity region"), "{text}");
    let o = crowdfit(&["inspect", &p("maps.bin")]);
    assert!(stdout(&o).contains("stage `maps`"), "{}", stdout(&o));
    let o = crowdfit(&["render", "maps", &p("maps.bin"), "--out", &p("img")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = std::fs::read(dir.join("img/map_talk_left_person.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // A maps artifact given where examples are expected: a clear error.
    let o = crowdfit(&["maps", &p("maps.bin"), "--out", &p("maps2.bin")]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("not a crowdfit examples artifact"),
        "{}",
        stderr(&o)
    );
}
