//! Hostile inputs to the sparse readers: each gets a clear error, never a panic or an
//! allocation driven by a number in the file.

use std::path::Path;

use crowdfit_traj::{EthOptions, VspOptions, read_eth_str, read_vsp_str};

fn vsp(text: &str) -> String {
    read_vsp_str(Path::new("h.vsp"), text, VspOptions::default())
        .unwrap_err()
        .to_string()
}

fn eth(text: &str) -> String {
    read_eth_str(Path::new("obsmat.txt"), text, EthOptions::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn vsp_frames_must_be_whole_and_within_range() {
    let e = vsp("1\n2\n0 0 0 0\n1 1 1e30 0\n");
    assert!(e.contains("h.vsp:4") && e.contains("within ±2^53"), "{e}");
    let e = vsp("1\n2\n0 0 0 0\n1 1 10.5 0\n");
    assert!(e.contains("h.vsp:4") && e.contains("whole frame"), "{e}");
}

#[test]
fn a_vsp_spline_spanning_a_billion_frames_is_refused() {
    let e = vsp("1\n2\n0 0 0 0\n1 1 1000000000 0\n");
    assert!(e.contains("spans") && e.contains("frames per track"), "{e}");
}

#[test]
fn a_huge_control_point_count_is_an_early_end_not_an_allocation() {
    let e = vsp("1\n1000000000\n0 0 0 0\n");
    assert!(
        e.contains("ends before its 1000000000 control points"),
        "{e}"
    );
}

#[test]
fn obsmat_frames_must_be_whole_and_within_range() {
    let row = |f: &str| format!("{f} 1 0 0 0 0 0 0\n");
    let e = eth(&format!("{}{}", row("0"), row("1e300")));
    assert!(
        e.contains("obsmat.txt:2") && e.contains("within ±2^53"),
        "{e}"
    );
}

#[test]
fn a_few_far_rows_do_not_set_the_source_rate() {
    // Steps of 10 frames (25 fps video, 2.5 Hz annotation), and one row far away.
    let mut text = String::new();
    for (id, f) in [
        (1, 1),
        (2, 1_000_000_000),
        (2, 1_000_000_010),
        (3, 0),
        (3, 10),
    ] {
        text.push_str(&format!("{f} {id} {f}e-9 0 0 0 0 0\n"));
    }
    let (s, _) = read_eth_str(Path::new("obsmat.txt"), &text, EthOptions::default()).unwrap();
    let t = s.people.iter().find(|t| t.id == "3").unwrap();
    assert_eq!(
        t.len(),
        11,
        "10 source frames at 25 fps are 10 output frames"
    );
}

#[test]
fn an_obsmat_duplicate_row_names_its_id() {
    let e = eth("5 7 0 0 0 0 0 0\n5 7 1 0 1 0 0 0\n");
    assert!(e.contains("id `7`"), "{e}");
}

#[test]
fn an_early_end_names_the_last_line() {
    let e = vsp("2\n1\n0 0 0 0\n");
    assert_eq!(e, "h.vsp:3: file ends after 1 of 2 splines");
}

#[test]
fn text_that_is_not_utf8_names_its_line() {
    let dir = std::env::temp_dir().join(format!("crowdfit-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.csv");
    std::fs::write(
        &f,
        b"frame,id,kind,x,y,action\n0,a,person,0,0,\n1,\xff,person,0,0,\n",
    )
    .unwrap();
    let e = crowdfit_traj::read_csv(&f, Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.csv:3:") && e.contains("utf-8"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
