use std::path::Path;
use std::process::Output;

use crate::{crowdfit, fixture, scratch, stderr, stdout};

/// `crowdfit import INPUT --out OUT`.
fn import(input: &Path, out: &Path) -> Output {
    crowdfit(&[
        "import",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn import_csv_to_artifact_and_inspect_it() {
    let dir = scratch("import_inspect");
    let out = dir.join("scene.bin");
    let o = import(&fixture("tiny.csv"), &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 people, 2 POIs"), "{}", stderr(&o));
    let o = crowdfit(&["inspect", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("crowdfit scene artifact"), "{text}");
    assert!(text.contains("stage `import`"), "{text}");
    assert!(text.contains("talk_left"), "{text}");
    // CSV back out equals the fixture's canonical form.
    let csv = dir.join("back.csv");
    let o = import(&out, &csv);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = dir.join("again.csv");
    let o = import(&csv, &again);
    assert!(o.status.success());
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&again).unwrap());
}

#[test]
fn bad_input_exits_nonzero_with_file_and_line_and_keeps_output() {
    let dir = scratch("bad_input");
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "frame,id,kind,x,y,action\n0,a,person,1,2,\n1,a,person,nan,2,\n",
    )
    .unwrap();
    let out = dir.join("out.bin");
    std::fs::write(&out, b"precious").unwrap();
    let o = import(&bad, &out);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("bad.csv:3: column `x`: expected a finite number, found `nan`"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
}

#[test]
fn corrupt_artifact_is_reported_with_remake_command() {
    let dir = scratch("corrupt");
    let out = dir.join("scene.bin");
    let o = import(&fixture("tiny.csv"), &out);
    assert!(o.status.success());
    let mut bytes = std::fs::read(&out).unwrap();
    let n = bytes.len();
    bytes[n - 2] ^= 1;
    std::fs::write(&out, &bytes).unwrap();
    let o = crowdfit(&["inspect", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("checksum mismatch") && e.contains("crowdfit import"),
        "{e}"
    );
}
