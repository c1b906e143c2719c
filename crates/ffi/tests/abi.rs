//! The C ABI: the committed header is what cbindgen makes of the source, the C example
//! builds with gcc and runs against a graph made here, and bad calls return statuses.

use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crowdfit_artifact::{Artifact, Provenance};
use crowdfit_cluster::{ClusterParams, cluster_examples};
use crowdfit_extract::{ExtractParams, extract};
use crowdfit_ffi::*;
use crowdfit_maps::{MapParams, build_maps};
use crowdfit_runtime::build::{GraphBody, GraphParams, build_graph};
use crowdfit_sim::storefront::{StorefrontParams, generate};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A graph trained on 4 minutes of the store-front scene, written once.
fn graph_path() -> &'static Path {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| {
        let g = generate(
            &StorefrontParams {
                seconds: 240.0,
                ..StorefrontParams::default()
            },
            1,
        );
        let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
        let maps = build_maps(&ex, &MapParams::default()).unwrap();
        let c = cluster_examples(&ex, &maps, &ClusterParams::defaults(ex.params.samples()));
        let graph = build_graph(&ex, maps, c, GraphParams::default()).unwrap();
        let bytes = crowdfit_artifact::encode(&Artifact {
            provenance: Provenance::new("graph"),
            body: GraphBody { graph },
        })
        .unwrap();
        let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ffi-graph.bin");
        std::fs::write(&p, bytes).unwrap();
        p
    })
}

#[test]
fn header_is_current() {
    let dir = crate_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut made = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen")
        .write(&mut made);
    let path = dir.join("include/crowdfit.h");
    if std::env::var_os("CROWDFIT_BLESS").is_some() {
        std::fs::write(&path, &made).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == made,
        "{} is not what cbindgen makes of src/lib.rs; regenerate it with \
         CROWDFIT_BLESS=1 cargo test -p crowdfit_ffi --test abi header",
        path.display()
    );
}

/// The table of shared conventions (docs/runtime.md, "One face") is the same in the
/// runtime's doc, the C header and the Python package's doc.
#[test]
fn the_three_faces_state_one_table() {
    let root = crate_dir().join("../..");
    let between = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        let start = text
            .find("<!-- one-face:begin -->")
            .expect("the begin marker");
        let end = text.find("<!-- one-face:end -->").expect("the end marker");
        let rows: Vec<String> = text[start..end]
            .lines()
            .filter(|l| l.starts_with('|'))
            .map(str::to_owned)
            .collect();
        rows
    };
    let runtime = between(&root.join("docs/runtime.md"));
    assert!(runtime.len() > 10, "{runtime:?}");
    assert_eq!(between(&root.join("docs/python.md")), runtime);
    let header = std::fs::read_to_string(crate_dir().join("include/crowdfit.h")).unwrap();
    let rows: Vec<String> = header
        .lines()
        .filter_map(|l| l.strip_prefix(" * |"))
        .map(|l| format!("|{l}"))
        .collect();
    assert_eq!(
        rows, runtime,
        "the C header's table (the doc of CF_ABI_VERSION)"
    );
}

/// The static library, built by cargo into this test run's target folder (`cargo test`
/// builds only the rlib, so the test asks for the library's other kinds itself).
fn static_lib() -> PathBuf {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let target = tmp.parent().expect("target dir");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let mut cmd = Command::new(cargo);
    cmd.args([
        "build",
        "--quiet",
        "-p",
        "crowdfit_ffi",
        "--lib",
        "--target-dir",
    ])
    .arg(target);
    if !cfg!(debug_assertions) {
        cmd.arg("--release");
    }
    let o = cmd.output().expect("run cargo");
    assert!(
        o.status.success(),
        "cargo build -p crowdfit_ffi: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    target.join(profile).join("libcrowdfit_ffi.a")
}

#[test]
fn the_c_example_builds_with_gcc_and_runs() {
    if Command::new("gcc").arg("--version").output().is_err() {
        println!("skipped: gcc is not installed (.ci/run requires it)");
        return;
    }
    let lib = static_lib();
    let exe = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("game_loop_c");
    let dir = crate_dir();
    let o = Command::new("gcc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(dir.join("include"))
        .arg(dir.join("examples/game_loop.c"))
        .arg(&lib)
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "gcc: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = Command::new(&exe).arg(graph_path()).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    println!("{out}");
    assert!(out.contains(" starts ") && out.contains(" ends "), "{out}");
    assert!(out.contains("saved and restored the crowd"), "{out}");
    assert!(out.contains("agent 3 off screen") && out.contains("agent 3 back on screen"));
    assert!(out.contains("bad detail: status 6"), "{out}");
    assert!(
        out.contains("NaN position: status 4: bad step input: agent 1"),
        "{out}"
    );
    assert!(
        out.contains("unknown action: status 5: unknown action `dance`"),
        "{out}"
    );
    assert!(out.trim_end().ends_with("ok"), "{out}");
}

fn last_error() -> String {
    // SAFETY: cf_last_error returns a valid NUL-terminated string of this thread.
    unsafe { CStr::from_ptr(cf_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn load() -> *mut CfGraph {
    let path = CString::new(graph_path().to_str().unwrap()).unwrap();
    let mut g = std::ptr::null_mut();
    // SAFETY: a valid C string and out pointer.
    let status = unsafe { cf_graph_load(path.as_ptr(), &mut g) };
    assert_eq!(status, CfStatus::Ok);
    g
}

#[test]
fn bad_calls_return_a_status_and_a_message() {
    let mut g = std::ptr::null_mut();
    let missing = CString::new("/no/such/graph.bin").unwrap();
    // SAFETY: valid pointers throughout; null handles are part of what is tested.
    unsafe {
        assert_eq!(cf_graph_load(missing.as_ptr(), &mut g), CfStatus::Io);
        // The path and the OS's reason.
        assert!(
            last_error().contains("/no/such/graph.bin") && last_error().contains("os error"),
            "{}",
            last_error()
        );
        // A null out is refused before anything is built (it leaked what was).
        let real = CString::new(graph_path().to_str().unwrap()).unwrap();
        assert_eq!(
            cf_graph_load(real.as_ptr(), std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        assert_eq!(
            cf_graph_load(missing.as_ptr(), std::ptr::null_mut()),
            CfStatus::NullArgument,
            "checked before the file is opened"
        );
        let junk = [7u8; 100];
        assert_eq!(
            cf_graph_from_bytes(junk.as_ptr(), junk.len(), std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        // A device or huge file is refused at its header, never read whole.
        let zero = CString::new("/dev/zero").unwrap();
        if std::path::Path::new("/dev/zero").exists() {
            assert_eq!(cf_graph_load(zero.as_ptr(), &mut g), CfStatus::BadGraph);
            assert!(last_error().contains("magic"), "{}", last_error());
        }
        assert_eq!(
            cf_graph_load(std::ptr::null(), &mut g),
            CfStatus::NullArgument
        );
        let junk = [7u8; 100];
        assert_eq!(
            cf_graph_from_bytes(junk.as_ptr(), junk.len(), &mut g),
            CfStatus::BadGraph
        );
        assert!(!last_error().is_empty());
        assert!(g.is_null(), "nothing made on failure");
        let graph = load();
        assert!(cf_graph_fps(graph) > 0.0);
        let n = cf_graph_action_count(graph);
        assert!(n > 2);
        assert_eq!(
            CStr::from_ptr(cf_graph_action_name(graph, 0)).to_str(),
            Ok("none")
        );
        assert!(cf_graph_action_name(graph, n as u16).is_null());
        let mut id = 0;
        let phone = CString::new("phone").unwrap();
        assert_eq!(
            cf_graph_action_id(graph, phone.as_ptr(), &mut id),
            CfStatus::Ok
        );
        assert_eq!(
            CStr::from_ptr(cf_graph_action_name(graph, id)).to_str(),
            Ok("phone")
        );
        assert_eq!(
            cf_fitter_new(graph, std::ptr::null(), std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        // Walking is asked of the graph, per action: the measurement and the gait.
        let mut w = std::mem::zeroed::<CfWalking>();
        assert_eq!(cf_graph_walking(graph, 0, &mut w), CfStatus::Ok);
        assert_eq!(
            (w.speed_ratio, w.stop_chance, w.walk_factor),
            (1.0, 0.0, 1.0),
            "idling"
        );
        assert_eq!(cf_graph_walking(graph, id, &mut w), CfStatus::Ok);
        assert!(w.frames > 0 && w.speed_ratio < 1.0, "{w:?}");
        assert!((0.0..=1.0).contains(&w.stop_chance), "{w:?}");
        assert_eq!(
            cf_graph_walking(graph, id, std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        // Every game setting is in CfParams; an unknown method or query is refused.
        let d = cf_params_default();
        assert_eq!(
            (
                d.method,
                d.kernel_query,
                d.max_catch_up_s,
                d.infer_companions
            ),
            (CF_METHOD_GRAPH, CF_KERNEL_QUERY_DEFAULT, 2.0, 1)
        );
        let mut f = std::ptr::null_mut();
        for bad in [
            CfParams { method: 4, ..d },
            CfParams {
                kernel_query: 3,
                ..d
            },
            CfParams {
                max_catch_up_s: 0.0,
                ..d
            },
        ] {
            assert_eq!(cf_fitter_new(graph, &bad, &mut f), CfStatus::BadParameter);
            assert!(f.is_null());
        }
        let random = CfParams {
            method: CF_METHOD_RANDOM,
            kernel_query: CF_KERNEL_QUERY_EXACT,
            infer_companions: 0,
            ..d
        };
        assert_eq!(cf_fitter_new(graph, &random, &mut f), CfStatus::Ok);
        cf_fitter_free(f);
        let mut f = std::ptr::null_mut();
        assert_eq!(cf_fitter_new(graph, std::ptr::null(), &mut f), CfStatus::Ok);
        // The fitter outlives the graph handle.
        cf_graph_free(graph);
        let a = |id: u64, x: f64| CfAgent {
            id,
            x,
            y: 0.0,
            heading_x: 0.0,
            heading_y: 0.0,
            has_heading: 0,
        };
        let ok = [a(1, 0.0), a(2, 1.0)];
        assert_eq!(
            cf_fitter_step(f, 0, ok.as_ptr(), 2, std::ptr::null(), 0),
            CfStatus::Ok
        );
        let mut len = 0;
        let tags = cf_fitter_tags(f, &mut len);
        assert_eq!(len, 2);
        assert_eq!((*tags).agent, 1);
        assert_eq!(
            cf_fitter_step(f, 0, ok.as_ptr(), 2, std::ptr::null(), 0),
            CfStatus::BadInput
        );
        assert!(
            last_error().contains("frame 0 does not come after"),
            "{}",
            last_error()
        );
        let dup = [a(1, 0.0), a(1, 1.0)];
        assert_eq!(
            cf_fitter_step(f, 1, dup.as_ptr(), 2, std::ptr::null(), 0),
            CfStatus::BadInput
        );
        assert!(last_error().contains("appears twice"), "{}", last_error());
        assert_eq!(
            cf_fitter_step(f, 1, std::ptr::null(), 2, std::ptr::null(), 0),
            CfStatus::NullArgument
        );
        assert_eq!(
            cf_fitter_advance(f, f64::NAN, ok.as_ptr(), 2, std::ptr::null(), 0),
            CfStatus::BadInput
        );
        // The refused calls left the tags of the last good one.
        let mut len2 = 0;
        cf_fitter_tags(f, &mut len2);
        assert_eq!(len2, 2);
        assert_eq!(cf_fitter_set_none_weight(f, -1.0), CfStatus::BadParameter);
        assert_eq!(
            cf_fitter_set_agent_weight(f, 99, id, 3.0),
            CfStatus::Ok,
            "kept for an agent not seen yet"
        );
        let mut tag = CfTag {
            agent: 0,
            action: 9,
            target_kind: 9,
            target: 9,
        };
        assert_eq!(cf_fitter_tag(f, 5, &mut tag), CfStatus::UnknownAgent);
        assert_eq!(cf_fitter_tag(f, 2, &mut tag), CfStatus::Ok);
        assert_eq!(
            (tag.agent, tag.action, tag.target_kind),
            (2, 0, CF_TARGET_NONE)
        );
        assert_eq!(
            cf_fitter_set_agent_weight(f, 99, n as u16, 3.0),
            CfStatus::UnknownAction,
            "an id past the graph's actions"
        );
        assert!(last_error().contains(&format!("#{n}")), "{}", last_error());
        let mut v = f64::NAN;
        assert_eq!(cf_fitter_speed_factor(f, 2, &mut v), CfStatus::Ok);
        assert_eq!(v, 1.0, "idling walks at its own speed");
        assert_eq!(cf_fitter_speed_factor(f, 5, &mut v), CfStatus::UnknownAgent);
        assert_eq!(
            cf_fitter_speed_factor(f, 2, std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        cf_fitter_free(f);
        cf_fitter_free(std::ptr::null_mut());
        cf_graph_free(std::ptr::null_mut());
    }
}

/// 1,000 frames of a crowd through the C ABI, every frame's tags and events as text;
/// with `at`, the fitter is snapshotted after that frame, freed, and restored.
fn abi_run(g: *mut CfGraph, at: Option<i64>) -> String {
    let crowd = generate(
        &StorefrontParams {
            seconds: 40.0,
            arrivals_per_s: 0.8,
            ..StorefrontParams::default()
        },
        9,
    );
    let mut out = String::new();
    let mut f = std::ptr::null_mut();
    // SAFETY: live handles and valid buffers throughout.
    unsafe {
        assert_eq!(cf_fitter_new(g, std::ptr::null(), &mut f), CfStatus::Ok);
        // The host knows every other group (agent ids are track indices + 1); the
        // others' companions are inferred. A restore keeps both.
        let index: std::collections::HashMap<&str, u64> = crowd
            .scene
            .people
            .iter()
            .enumerate()
            .map(|(i, t)| (t.id.as_str(), i as u64 + 1))
            .collect();
        for (g, members) in crowd.scene.groups.iter().enumerate().step_by(2) {
            for m in members {
                assert_eq!(
                    cf_fitter_set_group(f, index[m.as_str()], g as u64),
                    CfStatus::Ok
                );
            }
        }
        assert_eq!(cf_fitter_set_group(f, 1, CF_NO_GROUP), CfStatus::Ok);
        for frame in 0..1000i64 {
            let agents: Vec<CfAgent> = crowd
                .scene
                .people
                .iter()
                .enumerate()
                .filter_map(|(i, t)| {
                    t.index_of(frame).map(|k| CfAgent {
                        id: i as u64 + 1,
                        x: t.positions[k].x,
                        y: t.positions[k].y,
                        heading_x: 0.0,
                        heading_y: 0.0,
                        has_heading: 0,
                    })
                })
                .collect();
            // Levels of detail as a host sets them: every fourth agent off for a while,
            // every fourth reduced to a look every 0.5 s.
            for a in &agents {
                let (level, every) = match a.id % 4 {
                    0 if (200..600).contains(&frame) => (CF_DETAIL_OFF, 0.0),
                    1 => (CF_DETAIL_REDUCED, 0.5),
                    _ => (CF_DETAIL_FULL, 0.0),
                };
                assert_eq!(cf_fitter_set_detail(f, a.id, level, every), CfStatus::Ok);
            }
            let st = cf_fitter_step(f, frame, agents.as_ptr(), agents.len(), std::ptr::null(), 0);
            assert_eq!(st, CfStatus::Ok, "{}", last_error());
            let (mut nt, mut ne) = (0, 0);
            let tags = cf_fitter_tags(f, &mut nt);
            let events = cf_fitter_events(f, &mut ne);
            let tags = if nt == 0 {
                &[][..]
            } else {
                std::slice::from_raw_parts(tags, nt)
            };
            let events = if ne == 0 {
                &[][..]
            } else {
                std::slice::from_raw_parts(events, ne)
            };
            // Each agent's speed factor too: a restore keeps each instance's
            // stand-or-walk draw.
            let speeds: Vec<f64> = tags
                .iter()
                .map(|t| {
                    let mut v = f64::NAN;
                    assert_eq!(cf_fitter_speed_factor(f, t.agent, &mut v), CfStatus::Ok);
                    v
                })
                .collect();
            out.push_str(&format!("{frame} {tags:?} {events:?} {speeds:?}\n"));
            if at == Some(frame) {
                // (Copied: `tags` points into the fitter freed below.)
                let before = format!("{tags:?}");
                let count = tags.len();
                let (mut buf, mut len) = (std::ptr::null_mut(), 0);
                assert_eq!(cf_fitter_snapshot(f, &mut buf, &mut len), CfStatus::Ok);
                cf_fitter_free(f);
                let mut r = std::ptr::null_mut();
                let st = cf_fitter_restore(g, buf, len, &mut r);
                assert_eq!(st, CfStatus::Ok, "{}", last_error());
                cf_bytes_free(buf, len);
                // The restored fitter's tags are there before its first call (issue 38,
                // item 14: they were empty).
                let mut n = 0;
                let t = cf_fitter_tags(r, &mut n);
                assert!(n > 0 && n == count, "{n} tags after the restore");
                assert_eq!(format!("{:?}", std::slice::from_raw_parts(t, n)), before);
                f = r;
            }
        }
        cf_fitter_free(f);
    }
    out
}

#[test]
fn a_fitter_saved_and_restored_through_the_abi_runs_on_unchanged() {
    let g = load();
    let plain = abi_run(g, None);
    let restored = abi_run(g, Some(500));
    assert!(plain.contains("CfEvent"), "the run has events");
    assert!(
        plain == restored,
        "tags or events changed across the snapshot"
    );
    // SAFETY: live handles and valid buffers; the bad calls are what is tested.
    unsafe {
        let mut f = std::ptr::null_mut();
        assert_eq!(cf_fitter_new(g, std::ptr::null(), &mut f), CfStatus::Ok);
        let (mut buf, mut len) = (std::ptr::null_mut(), 0);
        assert_eq!(
            cf_fitter_snapshot(f, &mut buf, std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        assert_eq!(
            cf_fitter_snapshot(std::ptr::null(), &mut buf, &mut len),
            CfStatus::NullArgument
        );
        assert_eq!(cf_fitter_snapshot(f, &mut buf, &mut len), CfStatus::Ok);
        let mut r = std::ptr::null_mut();
        let junk = [1u8; 64];
        assert_eq!(
            cf_fitter_restore(g, junk.as_ptr(), junk.len(), &mut r),
            CfStatus::BadSnapshot
        );
        assert!(last_error().contains("snapshot"), "{}", last_error());
        assert_eq!(
            cf_fitter_restore(g, buf, len, std::ptr::null_mut()),
            CfStatus::NullArgument
        );
        assert_eq!(cf_fitter_restore(g, buf, len, &mut r), CfStatus::Ok);
        cf_bytes_free(buf, len);
        cf_bytes_free(std::ptr::null_mut(), 0);
        cf_fitter_free(r);
        cf_fitter_free(f);
        cf_graph_free(g);
    }
}
