//! Scenes with hostile names (pieces that broke a writer or the viewer page before): the
//! SQLite writer and the viewer page keep them whole. A bounded, seeded run, as the
//! pipeline's property run (`docs/reliability.md`).

use crowdfit_pipeline::runtime::Vec2;
use crowdfit_pipeline::sim::Rng;

/// Scenes per run: 60, or fewer when `CROWDFIT_FUZZ_ITERATIONS` asks for fewer.
fn iterations() -> usize {
    std::env::var("CROWDFIT_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map_or(60, |n: usize| n.min(60))
}

/// Pieces of names that broke a writer or the viewer page before.
const HOSTILE: [&str; 12] = [
    "<!--",
    "<script>",
    "</script>",
    "__DATA__",
    "__TITLE__",
    "\u{2028}",
    "__proto__",
    "constructor",
    "toString",
    "&amp;",
    "\"'\\",
    "é≠",
];

/// A random name of hostile pieces and letters.
fn hostile_name(rng: &mut Rng) -> String {
    let mut s = String::new();
    for _ in 0..1 + rng.below(4) {
        if rng.below(3) == 0 {
            s.push(char::from(b'a' + rng.below(26) as u8));
        } else {
            s.push_str(HOSTILE[rng.below(HOSTILE.len())]);
        }
    }
    s
}

/// Scenes of people and POIs with hostile names: the SQLite writer writes each and reads
/// it back with the same names and positions, and the viewer page's embedded data holds
/// no `<`, parses back to those names, and leaves the page's placeholders alone.
#[test]
fn hostile_names_round_trip_through_sqlite_and_the_viewer_page() {
    use crowdfit_lab::viewer::{Panel, viewer_html};
    use crowdfit_pipeline::traj::{JupedsimOptions, Poi, Scene, Track};
    let dir = std::env::temp_dir().join(format!("crowdfit-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng::new(0xBAD_5EED);
    for it in 0..iterations() {
        let mut s = Scene::new("h", 25.0);
        let mut names = std::collections::BTreeSet::new();
        while names.len() < 2 + rng.below(3) {
            names.insert(hostile_name(&mut rng));
        }
        let names: Vec<String> = names.into_iter().collect();
        for (k, id) in names.iter().enumerate().skip(1) {
            s.people.push(Track {
                id: id.clone(),
                start_frame: rng.below(3) as i64,
                positions: (0..30)
                    .map(|f| Vec2::new(0.05 * f as f64, 2.0 * k as f64))
                    .collect(),
                tags: vec![0; 30],
                gaze_deg: None,
            });
        }
        s.pois.push(Poi {
            id: names[0].clone(),
            pos: Vec2::new(3.0, 1.0),
        });
        s.canonicalize();
        let db = dir.join(format!("h{it}.sqlite"));
        crowdfit_pipeline::traj::write_jupedsim(&db, &s, None).unwrap();
        let (back, _) = crowdfit_pipeline::traj::read_jupedsim(&db, JupedsimOptions::default())
            .unwrap_or_else(|e| panic!("iteration {it}: {e}"));
        let ids = |x: &Scene| x.people.iter().map(|t| t.id.clone()).collect::<Vec<_>>();
        assert_eq!(ids(&back), ids(&s), "iteration {it}");
        assert_eq!(back.pois, s.pois, "iteration {it}");
        let title = hostile_name(&mut rng);
        let page = viewer_html(
            &title,
            &[Panel {
                label: hostile_name(&mut rng),
                name: "h.csv".into(),
                scene: &s,
                targets: None,
            }],
            None,
            None,
        )
        .unwrap();
        let open = "<script id=\"data\" type=\"application/json\">";
        let start = page.find(open).expect("the data element") + open.len();
        let len = page[start..].find("</script>").expect("closed");
        let data = &page[start..start + len];
        assert!(!data.contains('<'), "iteration {it}: {data}");
        let v: serde_json::Value = serde_json::from_str(data).unwrap();
        let tracks: Vec<&str> = v["tracks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["id"].as_str().unwrap())
            .collect();
        assert_eq!(tracks, ids(&s), "iteration {it}");
        // The title element holds the title, escaped, and nothing else.
        let t0 = page.find("<title>").unwrap() + "<title>".len();
        let t1 = t0 + page[t0..].find("</title>").unwrap();
        let shown = page[t0..t1]
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&amp;", "&");
        assert_eq!(shown, title, "iteration {it}");
        let _ = std::fs::remove_file(&db);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
