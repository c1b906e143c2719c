//! A bounded, seeded property run of every reader: mutated valid inputs (CSV, vsp,
//! obsmat, group files, and each artifact kind's decoder, with the checksum fixed so the
//! payload decoder is reached) give an error or a value, never a panic. A decoded graph
//! is then also fitted for a few frames. An allocation sized by a number in the input
//! would abort the test process, so it fails too. `docs/reliability.md` records the runs.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use crowdfit_pipeline::artifact::{self, Artifact, Body, HEADER_LEN};
use crowdfit_pipeline::cluster::{ClusterParams, ClustersBody, cluster_examples};
use crowdfit_pipeline::extract::{ExamplesBody, ExtractParams, extract};
use crowdfit_pipeline::maps::{MapParams, MapsBody, build_maps};
use crowdfit_pipeline::runtime::build::{GraphBody, GraphParams, build_graph};
use crowdfit_pipeline::runtime::{AgentInput, Fitter, FitterParams, Graph, Vec2};
use crowdfit_pipeline::sim::Rng;
use crowdfit_pipeline::sim::storefront::{StorefrontParams, generate};
use crowdfit_pipeline::traj::{
    CsvOptions, EthOptions, SceneBody, VspOptions, read_csv_str, read_eth_str, read_vsp_str,
    write_csv_string,
};

/// Iterations per target: 300 (with 12 targets, a few seconds in the test profile), or
/// `CROWDFIT_FUZZ_ITERATIONS` for a long run.
fn iterations() -> usize {
    std::env::var("CROWDFIT_FUZZ_ITERATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

/// Numbers that have broken readers before.
const NASTY: [&str; 10] = [
    "99999999999999999999",
    "1e300",
    "-9223372036854775808",
    "9223372036854775807",
    "NaN",
    "inf",
    "-0",
    "1000000000",
    "0.5",
    "",
];

/// One mutation of `seed`: byte flips, random bytes, cuts, repeats, a nasty number in
/// place of a token, or a truncation.
fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        if b.is_empty() {
            b.push(b'0');
        }
        let i = rng.below(b.len());
        match rng.below(7) {
            0 => b[i] ^= 1 << rng.below(8),
            1 => b[i] = rng.below(256) as u8,
            2 => {
                let j = (i + 1 + rng.below(64)).min(b.len());
                b.drain(i..j);
            }
            3 => {
                let j = (i + 1 + rng.below(64)).min(b.len());
                let piece = b[i..j].to_vec();
                b.splice(i..i, piece);
            }
            4 => {
                // Replace the token around i by a nasty number.
                let is_sep = |c: u8| matches!(c, b',' | b' ' | b'\n' | b'\r');
                let mut lo = i;
                while lo > 0 && !is_sep(b[lo - 1]) {
                    lo -= 1;
                }
                let mut hi = i;
                while hi < b.len() && !is_sep(b[hi]) {
                    hi += 1;
                }
                let n = NASTY[rng.below(NASTY.len())].as_bytes().to_vec();
                b.splice(lo..hi, n);
            }
            5 => b.truncate(i),
            _ => {
                let v = rng.below(256) as u8;
                b.insert(i, v);
            }
        }
    }
    b
}

/// Runs `read` on [`iterations`] mutations of `seed`; panics name the target and input.
fn run(name: &str, seed: &[u8], salt: u64, read: impl Fn(&[u8])) {
    let mut rng = Rng::new(0xC0FFEE ^ salt);
    for it in 0..iterations() {
        let input = mutate(&mut rng, seed);
        let r = catch_unwind(AssertUnwindSafe(|| read(&input)));
        assert!(
            r.is_ok(),
            "{name}: iteration {it} panicked on {:?}",
            String::from_utf8_lossy(&input[..input.len().min(400)])
        );
    }
}

fn decode_run<T: Body>(name: &str, seed: &[u8], salt: u64, then: impl Fn(Artifact<T>)) {
    // Mutations of the payload only, so the header (and so the decoder) is reached.
    let mut rng = Rng::new(0xFEED ^ salt);
    for it in 0..iterations() {
        let bytes = artifact::with_header::<T>(&mutate(&mut rng, &seed[HEADER_LEN..]));
        let r = catch_unwind(AssertUnwindSafe(|| {
            if let Ok(a) = artifact::decode::<T>(Path::new("fuzz.bin"), &bytes, 1 << 26) {
                then(a);
            }
        }));
        assert!(r.is_ok(), "{name}: iteration {it} panicked");
    }
}

#[test]
fn readers_give_errors_not_panics_on_mutated_inputs() {
    let g = generate(
        &StorefrontParams {
            seconds: 20.0,
            ..StorefrontParams::default()
        },
        4,
    );
    // A short CSV: the first rows of the scene.
    let csv = write_csv_string(&g.scene, Some(&g.targets)).unwrap();
    let csv: String = csv.lines().take(120).map(|l| format!("{l}\n")).collect();
    run("csv", csv.as_bytes(), 1, |b| {
        let text = String::from_utf8_lossy(b);
        if let Ok((s, _)) = read_csv_str(Path::new("f.csv"), &text, CsvOptions::default()) {
            let _ = crowdfit_pipeline::traj::read_targets_str(Path::new("f.csv"), &text, &s);
        }
    });
    let vsp = "2 - the number of splines\r\n3 - Num of control points\r\n\
               10.0 -20.0 0 87.4 - (2D point, m_id)\r\n5.0 -21.0 25 90.0 - (2D point, m_id)\r\n\
               0.0 -22.0 55 84.4 - (2D point, m_id)\r\n2 - Num of control points\r\n\
               -3.0 4.0 10 0.0 - (2D point, m_id)\r\n-1.0 4.5 40 -10.0 - (2D point, m_id)\r\n";
    run("vsp", vsp.as_bytes(), 2, |b| {
        let _ = read_vsp_str(
            Path::new("f.vsp"),
            &String::from_utf8_lossy(b),
            VspOptions::default(),
        );
    });
    let obsmat = "780 1 8.46 0 3.59 1.57 0 -0.37\n786 1 9.09 0 3.44 1.57 0 -0.37\n\
                  792 1 9.72 0 3.29 1.57 0 -0.37\n786 2 1.0 0 1.0 1.0 0 0\n792 2 1.4 0 1.0 1.0 0 0\n";
    run("obsmat", obsmat.as_bytes(), 3, |b| {
        let _ = read_eth_str(
            Path::new("obsmat.txt"),
            &String::from_utf8_lossy(b),
            EthOptions::default(),
        );
    });
    // TrajNet++ ndjson and Vadere footsteps, as crowdfit and Vadere write them.
    let ndjson = crowdfit_pipeline::traj::write_trajnet_string(&g.scene, Some(&g.targets));
    let ndjson: String = ndjson.lines().take(80).map(|l| format!("{l}\n")).collect();
    run("ndjson", ndjson.as_bytes(), 5, |b| {
        let _ = crowdfit_pipeline::traj::read_trajnet_str(
            Path::new("f.ndjson"),
            &String::from_utf8_lossy(b),
            crowdfit_pipeline::traj::TrajnetOptions::default(),
        );
    });
    let postvis = "pedestrianId simTime endTime-PID1 startX-PID1 startY-PID1 endX-PID1 endY-PID1 targetId-PID2\n\
                   1 0.0 0.5 1.0 2.0 1.6 2.0 4\n2 0.3 0.8 1.0 3.5 1.5 3.5 4\n1 0.5 1.0 1.6 2.0 2.2 2.0 4\n";
    run("vadere", postvis.as_bytes(), 6, |b| {
        let _ = crowdfit_pipeline::traj::read_vadere_str(
            Path::new("postvis.traj"),
            &String::from_utf8_lossy(b),
            crowdfit_pipeline::traj::VadereOptions::default(),
        );
    });
    // A JuPedSim file crowdfit wrote, its bytes mutated (SQLite checks its own pages).
    let dir = std::env::temp_dir().join(format!("crowdfit-sqlite-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let db = dir.join("seed.sqlite");
    let mut small = g.scene.clone();
    small.people.truncate(3);
    crowdfit_pipeline::traj::write_jupedsim(&db, &small, None).unwrap();
    let seed = std::fs::read(&db).unwrap();
    run("sqlite", &seed, 7, |b| {
        let f = dir.join("m.sqlite");
        if std::fs::write(&f, b).is_ok() {
            let _ = crowdfit_pipeline::traj::read_jupedsim(
                &f,
                crowdfit_pipeline::traj::JupedsimOptions::default(),
            );
        }
    });
    run("groups", b"1 2\n3 4 5\n", 4, |b| {
        let dir = std::env::temp_dir().join(format!("crowdfit-groups-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let f = dir.join("groups.txt");
        if std::fs::write(&f, b).is_ok() {
            let _ = crowdfit_pipeline::traj::read_groups(&f);
        }
    });

    // Every artifact kind, from the same short scene.
    let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
    let maps = build_maps(&ex, &MapParams::default()).unwrap();
    let clusters = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
    let graph = build_graph(&ex, maps.clone(), clusters.clone(), GraphParams::default()).unwrap();
    let enc = |b: &dyn Fn() -> Vec<u8>| b();
    let p = || artifact::Provenance::new("fuzz");
    let scene_bytes = enc(&|| {
        artifact::encode(&Artifact {
            provenance: p(),
            body: SceneBody {
                scene: g.scene.clone(),
                report: Default::default(),
            },
        })
        .unwrap()
    });
    decode_run::<SceneBody>("scene artifact", &scene_bytes, 5, |_| {});
    let ex_bytes = artifact::encode(&Artifact {
        provenance: p(),
        body: ex.clone(),
    })
    .unwrap();
    decode_run::<ExamplesBody>("examples artifact", &ex_bytes, 6, |_| {});
    let maps_bytes = artifact::encode(&Artifact {
        provenance: p(),
        body: MapsBody { maps: maps.clone() },
    })
    .unwrap();
    decode_run::<MapsBody>("maps artifact", &maps_bytes, 7, |_| {});
    let cl_bytes = artifact::encode(&Artifact {
        provenance: p(),
        body: clusters,
    })
    .unwrap();
    decode_run::<ClustersBody>("clusters artifact", &cl_bytes, 8, |_| {});
    let graph_bytes = artifact::encode(&Artifact {
        provenance: p(),
        body: GraphBody { graph },
    })
    .unwrap();
    // A graph that decodes is also loaded (with its consistency check) and fitted.
    decode_run::<GraphBody>("graph artifact", &graph_bytes, 9, |a| {
        let Ok(bytes) = artifact::encode(&a) else {
            return;
        };
        load_and_fit(&bytes, 60);
    });
}

/// Loads graph bytes (with the consistency check) and, if they load, fits three walkers
/// for `frames` frames: whatever the bytes, an error or a value, never a panic.
fn load_and_fit(bytes: &[u8], frames: i64) {
    let Ok(graph) = Graph::from_bytes(bytes) else {
        return;
    };
    let Ok(mut fitter) = Fitter::new(graph, FitterParams::default()) else {
        return;
    };
    for f in 0..frames {
        let agents: Vec<AgentInput> = (0..3)
            .map(|i| AgentInput {
                id: i,
                pos: Vec2::new(0.05 * f as f64, 0.8 * i as f64),
                heading: None,
            })
            .collect();
        let _ = fitter.step(f, &agents, &[]);
    }
}

/// The migration path (issue 38, item 1): the payloads of the committed graphs of schemas
/// 8 and 9, mutated, behind a header of their own version with the checksum made valid,
/// so the old layout's decoder, the migration and the consistency check are all reached.
/// A graph that loads is fitted for 30 frames.
#[test]
fn migrated_graphs_give_errors_not_panics_on_mutated_payloads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/graphs");
    for (version, salt) in [(8u32, 21u64), (9, 22)] {
        let seed = std::fs::read(dir.join(format!("tiny-v{version}.bin"))).unwrap();
        let mut rng = Rng::new(0xD1CE ^ salt);
        for it in 0..iterations() {
            let mut bytes =
                artifact::with_header::<GraphBody>(&mutate(&mut rng, &seed[HEADER_LEN..]));
            bytes[8..12].copy_from_slice(&version.to_le_bytes());
            let r = catch_unwind(AssertUnwindSafe(|| load_and_fit(&bytes, 30)));
            assert!(r.is_ok(), "graph schema {version}: iteration {it} panicked");
        }
    }
}

/// The pixel readers (CVAT XML, MOTChallenge, KPF's three files) and the camera files
/// (homography, KRTD) on mutations of the fixtures: an error or a scene, never a panic.
#[test]
fn pixel_readers_give_errors_not_panics_on_mutated_inputs() {
    use crowdfit_pipeline::traj::{
        ActionMap, Ground, Homography, PixelOptions, PixelOrder, parse_krtd, read_cvat_str,
        read_kpf_str, read_mot_str,
    };
    let fixture = |name: &str| {
        std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../fixtures/pixels")
                .join(name),
        )
        .unwrap()
    };
    let h: Ground = Homography::new(
        [0.0, 0.02, 0.0, -0.03, 0.0, 15.0, 0.0, 0.0, 1.0],
        PixelOrder::RowCol,
    )
    .unwrap()
    .into();
    let camera: Ground = parse_krtd(Path::new("c.krtd"), &fixture("concourse.krtd"))
        .unwrap()
        .into();
    let o = PixelOptions {
        source_fps: 10.0,
        fps: 10.0,
        max_gap_s: 1.0,
        smooth_s: 0.4,
        join: true,
    };
    let map = ActionMap::parse(Path::new("m.txt"), &fixture("actions.txt")).unwrap();
    run("cvat", fixture("concourse.xml").as_bytes(), 11, |b| {
        let text = String::from_utf8_lossy(b);
        let _ = read_cvat_str(Path::new("a.xml"), &text, Some(&map), &h, o);
        let _ = read_cvat_str(Path::new("a.xml"), &text, None, &h, o);
    });
    let gt: String = fixture("gt.txt")
        .lines()
        .take(60)
        .map(|l| format!("{l}\n"))
        .collect();
    run("mot", gt.as_bytes(), 12, |b| {
        let _ = read_mot_str(Path::new("gt.txt"), &String::from_utf8_lossy(b), &camera, o);
    });
    let geom: String = fixture("concourse.geom.yml")
        .lines()
        .filter(|l| l.contains("ts0: 1,") || l.contains("ts0: 2,") || l.contains("meta"))
        .map(|l| format!("{l}\n"))
        .collect();
    let (types, acts) = (
        fixture("concourse.types.yml"),
        fixture("concourse.activities.yml"),
    );
    let kpf = |g: &str, t: &str, a: &str| {
        let _ = read_kpf_str(
            (Path::new("v.geom.yml"), g),
            Some((Path::new("v.types.yml"), t)),
            Some((Path::new("v.activities.yml"), a)),
            None,
            &camera,
            o,
        );
    };
    run("kpf geometry", geom.as_bytes(), 13, |b| {
        kpf(&String::from_utf8_lossy(b), &types, &acts)
    });
    run("kpf types", types.as_bytes(), 14, |b| {
        kpf(&geom, &String::from_utf8_lossy(b), &acts)
    });
    run("kpf activities", acts.as_bytes(), 15, |b| {
        kpf(&geom, &types, &String::from_utf8_lossy(b))
    });
    run("krtd", fixture("concourse.krtd").as_bytes(), 16, |b| {
        if let Ok(c) = parse_krtd(Path::new("c.krtd"), &String::from_utf8_lossy(b)) {
            let g: Ground = c.into();
            let _ = read_mot_str(Path::new("gt.txt"), &gt, &g, o);
        }
    });
}
