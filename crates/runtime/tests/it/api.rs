//! The runtime's public face, listed (`docs/runtime-api.txt`), so that a change to it
//! shows in review: every `pub` declaration of the crate's sources (items, fields,
//! re-exports; `pub(crate)` left out), file by file, one line each. It lists a little more
//! than `cargo public-api` would (a `pub` item of a private module that is not
//! re-exported), and never less. Regenerate with
//! `CROWDFIT_BLESS=1 cargo test -p crowdfit_runtime --test it api`.

use std::path::PathBuf;

fn listing() -> String {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    let mut out = String::from(
        "# crowdfit_runtime: every `pub` declaration (crates/runtime/tests/it/api.rs)\n",
    );
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        // Unit tests at the end of a file are not the crate's face.
        let body = text.split("#[cfg(test)]").next().unwrap_or("");
        let mut lines: Vec<String> = Vec::new();
        let mut in_use = false;
        for line in body.lines() {
            let t = line.trim();
            if in_use {
                lines.last_mut().unwrap().push_str(&format!(" {t}"));
                in_use = !t.ends_with(';');
                continue;
            }
            if t.starts_with("pub ") && !t.starts_with("pub(") {
                let t = t.trim_end_matches('{').trim_end();
                lines.push(t.to_owned());
                in_use = t.starts_with("pub use") && !t.ends_with(';');
            }
        }
        if !lines.is_empty() {
            out.push_str(&format!(
                "\n## {}\n",
                f.file_name().unwrap().to_string_lossy()
            ));
            for l in lines {
                out.push_str(&l);
                out.push('\n');
            }
        }
    }
    out
}

#[test]
fn the_public_api_is_the_one_listed_in_docs() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/runtime-api.txt");
    let made = listing();
    if std::env::var_os("CROWDFIT_BLESS").is_some() {
        std::fs::write(&path, &made).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == made,
        "the runtime's public declarations changed; review the change and regenerate {} \
         with CROWDFIT_BLESS=1 cargo test -p crowdfit_runtime --test it api",
        path.display()
    );
    assert!(made.contains("pub fn snapshot(&self) -> Vec<u8>"));
}
