use std::path::Path;

use crowdfit_traj::{
    ActionSet, CsvOptions, Poi, Scene, Track, Vec2, read_csv_str, write_csv_string,
};

fn sample_scene() -> Scene {
    let mut s = Scene::new("sample", 25.0);
    s.actions = ActionSet::from_names(&["look_left", "talk_right"]);
    s.people.push(Track {
        id: "a".into(),
        start_frame: 3,
        positions: (0..6).map(|i| Vec2::new(0.05 * i as f64, 1.25)).collect(),
        tags: vec![0, 2, 2, 2, 0, 1],
        gaze_deg: None,
    });
    s.people.push(Track {
        id: "b,quoted".into(),
        start_frame: 4,
        positions: (0..3).map(|i| Vec2::new(-0.1 * i as f64, 0.8125)).collect(),
        tags: vec![1, 1, 0],
        gaze_deg: None,
    });
    s.pois.push(Poi {
        id: "window1".into(),
        pos: Vec2::new(1.5, -2.0),
    });
    s.canonicalize();
    s
}

#[test]
fn csv_round_trips_exactly() {
    let s = sample_scene();
    let text = write_csv_string(&s, None).unwrap();
    assert!(
        text.starts_with("frame,id,kind,x,y,action\n3,window1,poi,1.5,-2,\n3,a,person,0,1.25,\n"),
        "{text}"
    );
    let (back, report) = read_csv_str(Path::new("s.csv"), &text, CsvOptions::default()).unwrap();
    assert_eq!(back.people, s.people);
    assert_eq!(back.pois, s.pois);
    assert_eq!(back.actions, s.actions);
    assert_eq!(report.gaps_interpolated, 0);
    assert_eq!(write_csv_string(&back, None).unwrap(), text);
}

#[test]
fn extra_columns_and_row_order_do_not_matter() {
    let text = "action,x,note,y,kind,id,frame\ntalk_left,1,hello,2,person,p,1\n,1.5,,2,person,p,0\n,0,,0,poi,w,99\n";
    let (s, _) = read_csv_str(Path::new("x.csv"), text, CsvOptions::default()).unwrap();
    assert_eq!(s.people.len(), 1);
    assert_eq!(s.people[0].start_frame, 0);
    assert_eq!(s.people[0].tags, vec![0, 1]);
    assert_eq!(s.actions.name(1), "talk_left");
    assert_eq!(s.pois.len(), 1);
}

#[test]
fn short_gaps_interpolate_and_long_gaps_split() {
    let mut text = String::from("frame,id,kind,x,y,action\n");
    for f in [0, 1, 2, 6, 7, 60, 61] {
        text.push_str(&format!("{f},p,person,{},0,phone\n", f as f64 * 0.05));
    }
    let (s, rep) = read_csv_str(Path::new("g.csv"), &text, CsvOptions::default()).unwrap();
    assert_eq!(s.people.len(), 2);
    assert_eq!(s.people[0].len(), 8);
    assert!((s.people[0].positions[4].x - 0.2).abs() < 1e-12);
    assert_eq!(s.people[1].id, "p~2");
    assert_eq!(
        (
            rep.gaps_interpolated,
            rep.frames_interpolated,
            rep.tracks_split
        ),
        (1, 3, 1)
    );
}

fn err(text: &str) -> String {
    read_csv_str(Path::new("bad.csv"), text, CsvOptions::default())
        .unwrap_err()
        .to_string()
}

const H: &str = "frame,id,kind,x,y,action\n";

#[test]
fn malformed_row_names_file_and_line() {
    let e = err(&format!("{H}0,a,person,1,2,\n1,a,person\n"));
    assert_eq!(
        e,
        "bad.csv:3: expected at least 6 fields (frame,id,kind,x,y,action), found 3"
    );
}

#[test]
fn nan_and_infinite_numbers_are_refused() {
    assert_eq!(
        err(&format!("{H}0,a,person,NaN,2,\n")),
        "bad.csv:2: column `x`: expected a finite number, found `NaN`"
    );
    assert_eq!(
        err(&format!("{H}0,a,person,1,inf,\n")),
        "bad.csv:2: column `y`: expected a finite number, found `inf`"
    );
    assert_eq!(
        err(&format!("{H}0,a,person,1,two,\n")),
        "bad.csv:2: column `y`: expected a number, found `two`"
    );
    assert_eq!(
        err(&format!("{H}0.5,a,person,1,2,\n")),
        "bad.csv:2: column `frame`: expected an integer frame number within ±2^53, found `0.5`"
    );
}

/// Frames pass through f64 time: beyond 2^53 they would merge silently, so they are
/// refused; i64::MIN and i64::MAX for one id are refused too, not a panic.
#[test]
fn frames_beyond_two_to_the_53_are_refused() {
    assert_eq!(
        err(&format!(
            "{H}100000000000000001,a,person,0,0,\n100000000000000002,a,person,1,0,\n"
        )),
        "bad.csv:2: column `frame`: expected an integer frame number within ±2^53, found `100000000000000001`"
    );
    let e = err(&format!(
        "{H}{},a,person,0,0,\n{},a,person,1,0,\n",
        i64::MIN,
        i64::MAX
    ));
    assert!(e.contains("within ±2^53"), "{e}");
}

/// Two rows a billion frames apart are two one-frame tracks: the reader's memory follows
/// the rows, not the span.
#[test]
fn a_sparse_span_costs_nothing() {
    let text = format!("{H}0,p1,person,0,0,\n1000000000,p1,person,1,0,\n");
    let (s, rep) = read_csv_str(Path::new("g.csv"), &text, CsvOptions::default()).unwrap();
    assert_eq!(s.people.len(), 2);
    assert_eq!(s.people.iter().map(|t| t.len()).sum::<usize>(), 2);
    assert_eq!(rep.tracks_split, 1);
}

#[test]
fn unknown_kind_is_refused() {
    assert_eq!(
        err(&format!("{H}0,a,person,1,2,\n0,c,car,1,2,\n")),
        "bad.csv:3: unknown kind `car` (expected `person` or `poi`)"
    );
}

#[test]
fn duplicate_id_frame_is_refused() {
    assert_eq!(
        err(&format!(
            "{H}0,a,person,1,2,\n1,a,person,1,2,\n0,a,person,1,3,\n"
        )),
        "bad.csv:4: duplicate row for id `a` at frame 0 (first at line 2)"
    );
}

#[test]
fn poi_with_several_positions_is_refused() {
    assert_eq!(
        err(&format!("{H}0,w,poi,1,2,\n5,w,poi,1,2,\n9,w,poi,1,2.5,\n")),
        "bad.csv:4: POI `w` has several positions (first at line 2); a POI has one row"
    );
    assert_eq!(
        err(&format!("{H}0,w,poi,1,2,\n5,w,person,1,2,\n")),
        "bad.csv:3: id `w` is a person here but a POI at line 2"
    );
}

#[test]
fn empty_file_and_missing_column_are_refused() {
    assert_eq!(
        err(""),
        "bad.csv: empty file: expected a header `frame,id,kind,x,y,action` and rows"
    );
    assert_eq!(
        err(H),
        "bad.csv: empty file: expected at least one row after the header"
    );
    assert_eq!(
        err("frame,id,x,y,action\n0,a,1,2,\n"),
        "bad.csv:1: header has no `kind` column (expected frame,id,kind,x,y,action, found `frame,id,x,y,action`)"
    );
}

#[test]
fn targets_follow_their_tracks_across_a_split_and_interpolated_frames_have_none() {
    // b has a 40-frame gap (longer than 25): its later piece is `b~2`.
    let text = "frame,id,kind,x,y,action,target\n\
                0,a,person,0,0,talk_left,b\n1,a,person,0.05,0,talk_left,b\n\
                0,b,person,0,1,,\n1,b,person,0.05,1,look_left,w1\n\
                41,b,person,2,1,look_left,w1\n42,b,person,2.05,1,,\n\
                0,w1,poi,3,3,,\n";
    let path = std::path::Path::new("t.csv");
    let (scene, _) = crowdfit_traj::read_csv_str(path, text, Default::default()).unwrap();
    let t = crowdfit_traj::read_targets_str(path, text, &scene)
        .unwrap()
        .unwrap();
    let of = |id: &str| &t[scene.people.iter().position(|p| p.id == id).unwrap()];
    assert_eq!(of("a"), &vec![Some("b".to_owned()); 2]);
    assert_eq!(of("b"), &vec![None, Some("w1".to_owned())]);
    assert_eq!(of("b~2"), &vec![Some("w1".to_owned()), None]);
    // No target column: no targets.
    let plain = "frame,id,kind,x,y,action\n0,a,person,0,0,\n1,a,person,0.1,0,\n";
    let (s2, _) = crowdfit_traj::read_csv_str(path, plain, Default::default()).unwrap();
    assert!(
        crowdfit_traj::read_targets_str(path, plain, &s2)
            .unwrap()
            .is_none()
    );
}

#[test]
fn the_group_column_round_trips_and_a_person_in_two_groups_is_refused() {
    let mut s = sample_scene();
    s.people.push(Track {
        id: "c".into(),
        start_frame: 3,
        positions: vec![Vec2::new(0.0, 2.0); 4],
        tags: vec![0; 4],
        gaze_deg: None,
    });
    s.groups = vec![vec!["a".into(), "c".into()]];
    s.canonicalize();
    let text = write_csv_string(&s, None).unwrap();
    assert!(
        text.starts_with("frame,id,kind,x,y,action,group\n"),
        "{text}"
    );
    let (back, _) = read_csv_str(Path::new("g.csv"), &text, CsvOptions::default()).unwrap();
    assert_eq!(back.groups, s.groups);
    assert_eq!(write_csv_string(&back, None).unwrap(), text);
    // The same person named in two groups: an error naming both lines.
    let bad = "frame,id,kind,x,y,action,group\n0,a,person,0,0,,g1\n1,a,person,0.1,0,,g2\n";
    let e = read_csv_str(Path::new("bad.csv"), bad, CsvOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.csv") && e.contains('3') && e.contains("line 2"),
        "{e}"
    );
}
