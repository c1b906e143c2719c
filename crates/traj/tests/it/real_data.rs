//! The real data sets in `../shared/data`: skipped, with a printed reason, when absent.

use std::path::PathBuf;

use crowdfit_traj::{
    EthOptions, ImportReport, Scene, VspOptions, attach_groups, read_eth, read_groups, read_vsp,
};

fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("CROWDFIT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    if dir.join("README.md").exists() {
        Some(dir)
    } else {
        // Straight to the stderr stream, not through eprintln!, which the test harness
        // captures: the reason shows in a plain `cargo test` run.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "skipped: real data not found at {} (set CROWDFIT_DATA)",
            dir.display()
        );
        None
    }
}

/// Median of per-frame speeds over frames faster than `floor` m/s. The data README
/// quotes control-point-to-control-point speeds for UCY (sparse points, so standing spells
/// weigh little: compare walking frames, floor 0.3) and per-row speeds for ETH (every
/// 0.4 s: compare all frames, floor -1).
fn median_speed(s: &Scene, floor: f64) -> f64 {
    let mut v: Vec<f64> = s.frame_speeds().filter(|&v| v > floor).collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn base_ids(s: &Scene) -> usize {
    let mut ids: Vec<&str> = s
        .people
        .iter()
        .map(|t| t.id.split('~').next().unwrap_or(""))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.len()
}

#[test]
fn ucy_files_import_with_expected_counts_and_speeds() {
    let Some(dir) = data_dir() else { return };
    // (file, splines, median control-point speed quoted in the data README or None)
    let cases = [
        ("crowds_zara01.vsp", 148, Some(1.16)),
        ("crowds_zara02.vsp", 204, Some(1.15)),
        ("crowds_zara03.vsp", 137, Some(1.18)),
        ("students001.vsp", 415, Some(0.67)),
        ("students003.vsp", 434, Some(0.80)),
        ("uni_examples.vsp", 118, None),
    ];
    for (file, splines, speed) in cases {
        let (s, rep) = read_vsp(&dir.join("ucy").join(file), VspOptions::default()).unwrap();
        assert_eq!(s.people.len(), splines, "{file}");
        assert!(
            s.people
                .iter()
                .all(|t| t.gaze_deg.as_ref().is_some_and(|g| g.len() == t.len()))
        );
        assert!(
            s.people
                .iter()
                .flat_map(|t| t.gaze_deg.iter().flatten())
                .all(|g| (-180.0..=180.0).contains(g))
        );
        if file == "students003.vsp" {
            assert!(rep.lines_skipped > 40, "obstacle section skipped: {rep}");
        } else {
            assert_eq!(rep.lines_skipped, 0, "{file}");
        }
        let m = median_speed(&s, 0.3);
        println!("{file}: {} people, median speed {m:.3} m/s", s.people.len());
        if let Some(expected) = speed {
            assert!(
                (m - expected).abs() / expected < 0.08,
                "{file}: median speed {m} vs {expected}"
            );
        }
    }
}

#[test]
fn ucy_groups_attach() {
    let Some(dir) = data_dir() else { return };
    let (mut s, mut rep) =
        read_vsp(&dir.join("ucy/crowds_zara01.vsp"), VspOptions::default()).unwrap();
    let g = read_groups(&dir.join("ucy/yamaguchi/data_zara01/groups.txt")).unwrap();
    attach_groups(&mut s, &g, &mut rep);
    assert_eq!(s.groups.len(), 45);
    assert_eq!(rep.unknown_group_ids, 0);
    let (mut s, mut rep) =
        read_vsp(&dir.join("ucy/students003.vsp"), VspOptions::default()).unwrap();
    let g = read_groups(&dir.join("ucy/yamaguchi/data_students03/groups.txt")).unwrap();
    attach_groups(&mut s, &g, &mut rep);
    // ids 468 and 473 name no spline (the file has 434).
    assert_eq!(rep.unknown_group_ids, 2);
}

#[test]
fn eth_sequences_import_with_expected_counts_and_speeds() {
    let Some(dir) = data_dir() else { return };
    for (seq, ids, speed) in [("seq_eth", 360, 1.47), ("seq_hotel", 390, 1.28)] {
        let path = dir.join("eth").join(seq).join("obsmat.txt");
        let (mut s, mut rep): (Scene, ImportReport) =
            read_eth(&path, EthOptions::default()).unwrap();
        assert_eq!(s.name, seq);
        assert_eq!(base_ids(&s), ids, "{seq}");
        let m = median_speed(&s, -1.0);
        println!(
            "{seq}: {} ids, {} tracks, median speed {m:.3} m/s; {rep}",
            base_ids(&s),
            s.people.len()
        );
        assert!(
            (m - speed).abs() / speed < 0.05,
            "{seq}: median speed {m} vs {speed}"
        );
        let g = read_groups(&dir.join("eth").join(seq).join("groups.txt")).unwrap();
        attach_groups(&mut s, &g, &mut rep);
        assert!(!s.groups.is_empty());
    }
}
