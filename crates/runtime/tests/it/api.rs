//! The runtime's public face, listed as `cargo public-api` lists one
//! (`docs/runtime-api.txt`), so that a change to it shows in review: every item a user of
//! the crate can name, by the path they name it with, one sorted line each. Items of a
//! private module count only through a `pub use` of `lib.rs` or of the public `build`
//! module; the fields, variants and methods of a type count only when the type does.
//! Trait implementations show as `impl Trait for Type` (derived ones are not listed).
//! Regenerate with `CROWDFIT_BLESS=1 cargo test -p crowdfit_runtime --test it api`.
//!
//! It reads the sources with a small scanner rather than rustdoc's JSON, which needs a
//! nightly toolchain: strings, characters and comments are blanked, braces give the
//! nesting, and an item's header runs until its brackets close.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

const CRATE: &str = "crowdfit_runtime";

/// The code of a line, strings' contents, character literals and comments removed.
#[derive(Default)]
struct Lexer {
    in_block_comment: bool,
}

impl Lexer {
    fn code(&mut self, line: &str) -> String {
        let c: Vec<char> = line.chars().collect();
        let mut out = String::new();
        let mut k = 0;
        while k < c.len() {
            if self.in_block_comment {
                if c[k] == '*' && c.get(k + 1) == Some(&'/') {
                    self.in_block_comment = false;
                    k += 2;
                } else {
                    k += 1;
                }
                continue;
            }
            match c[k] {
                '/' if c.get(k + 1) == Some(&'/') => break,
                '/' if c.get(k + 1) == Some(&'*') => {
                    self.in_block_comment = true;
                    k += 2;
                }
                '"' => {
                    out.push_str("\"\"");
                    k += 1;
                    while k < c.len() && c[k] != '"' {
                        k += if c[k] == '\\' { 2 } else { 1 };
                    }
                    k += 1;
                }
                '\'' if c.get(k + 1) == Some(&'\\') => {
                    out.push_str("' '");
                    k += 3;
                    while k < c.len() && c[k] != '\'' {
                        k += 1;
                    }
                    k += 1;
                }
                '\'' if c.get(k + 2) == Some(&'\'') => {
                    out.push_str("' '");
                    k += 3;
                }
                ch => {
                    out.push(ch);
                    k += 1;
                }
            }
        }
        out
    }
}

/// A file-level item: its header and its members' headers (fields, variants, methods).
struct Item {
    header: String,
    members: Vec<String>,
}

/// Net count of `open` over `close` in `s`.
fn balance(s: &str, open: char, close: char) -> i64 {
    s.chars()
        .map(|c| i64::from(c == open) - i64::from(c == close))
        .sum()
}

/// `s` as one line: joined pieces tidied, the block or terminator after it cut.
fn tidy(s: &str) -> String {
    let s = s
        .replace("( ", "(")
        .replace(", )", ")")
        .replace(" )", ")")
        .replace(",)", ")");
    let s = match s.find('{') {
        Some(i) if !s.starts_with("pub use") && !s.starts_with("use") => s[..i].to_owned(),
        _ => s,
    };
    let s = s
        .replace("(mut ", "(")
        .replace(", mut ", ", ")
        .replace("#[from] ", "");
    let s = s.trim().trim_end_matches([';', ',']).trim_end();
    // A constant's value is not its interface.
    match s.find(" = ") {
        Some(i) if s.starts_with("pub const ") && !s.starts_with("pub const fn") => {
            s[..i].to_owned()
        }
        _ => s.to_owned(),
    }
}

/// True for the header of an item whose block holds members: a type, a trait, an impl.
fn is_container(h: &str) -> bool {
    let h = h.strip_prefix("pub ").unwrap_or(h);
    ["struct ", "enum ", "trait ", "impl"]
        .iter()
        .any(|k| h.starts_with(k))
}

/// The file-level items of `text`, with their depth-1 members.
fn items(text: &str) -> Vec<Item> {
    let mut out: Vec<Item> = Vec::new();
    let mut lex = Lexer::default();
    let mut depth: i64 = 0;
    let mut acc = String::new();
    let mut acc_depth = 0;
    // Brackets still open in an attribute that runs over several lines.
    let mut in_attr: i64 = 0;
    for line in text.lines() {
        let code = lex.code(line);
        let t = code.trim();
        if in_attr > 0 || (acc.is_empty() && (t.starts_with("#[") || t.starts_with("#!["))) {
            in_attr += balance(t, '[', ']');
            continue;
        }
        let header_line = !t.is_empty() && !t.starts_with('}');
        // Members are read inside types, traits and impls only, never in a body.
        let in_container = depth == 1 && out.last().is_some_and(|it| is_container(&it.header));
        if (acc.is_empty() && header_line && (depth == 0 || in_container)) || !acc.is_empty() {
            if acc.is_empty() {
                acc_depth = depth;
            }
            if !acc.is_empty() {
                acc.push(' ');
            }
            acc.push_str(t);
            let closed = balance(&acc, '(', ')') == 0 && balance(&acc, '[', ']') == 0;
            let is_use = acc.starts_with("pub use") || acc.starts_with("use ");
            let done = if is_use {
                acc.ends_with(';')
            } else {
                closed && (acc.contains('{') || acc.ends_with(';') || acc.ends_with(','))
            };
            if done {
                let h = tidy(&acc);
                if acc_depth == 0 {
                    out.push(Item {
                        header: h,
                        members: Vec::new(),
                    });
                } else if let Some(last) = out.last_mut() {
                    last.members.push(h);
                }
                acc.clear();
            }
        }
        depth += balance(&code, '{', '}');
    }
    out
}

/// The identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// `s` without a leading generic parameter list.
fn skip_generics(s: &str) -> &str {
    let s = s.trim_start();
    if !s.starts_with('<') {
        return s;
    }
    let mut d = 0;
    for (i, c) in s.char_indices() {
        match c {
            '<' => d += 1,
            '>' => {
                d -= 1;
                if d == 0 {
                    return s[i + 1..].trim_start();
                }
            }
            _ => {}
        }
    }
    s
}

/// (kind, name, the rest of the header after the name) of a `pub` item header.
fn pub_item(h: &str) -> Option<(&'static str, &str, &str)> {
    let rest = h.strip_prefix("pub ")?;
    let rest = rest.strip_prefix("unsafe ").unwrap_or(rest);
    for kind in [
        "struct", "enum", "trait", "fn", "const fn", "const", "static", "type",
    ] {
        if let Some(r) = rest.strip_prefix(kind).and_then(|r| r.strip_prefix(' ')) {
            let name = ident(r);
            let kind = if kind == "const fn" { "fn" } else { kind };
            return Some((kind, name, &r[name.len()..]));
        }
    }
    None
}

/// The names a `use` header brings in: (source path, name as used).
fn use_names(h: &str) -> Vec<(String, String)> {
    let body = h
        .trim_start_matches("pub use ")
        .trim_end_matches(';')
        .trim();
    let (prefix, list) = match body.find("::{") {
        Some(i) => (&body[..i], body[i + 3..].trim_end_matches('}')),
        None => match body.rfind("::") {
            Some(i) => (&body[..i], &body[i + 2..]),
            None => ("", body),
        },
    };
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|n| match n.split_once(" as ") {
            Some((from, to)) => (format!("{prefix}::{}", from.trim()), to.trim().to_owned()),
            None => (format!("{prefix}::{n}"), n.to_owned()),
        })
        .collect()
}

fn listing() -> String {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    // Module name -> its items (unit tests at the end of a file are not the face).
    let modules: BTreeMap<String, Vec<Item>> = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let body = text.split("#[cfg(test)]").next().unwrap_or("").to_owned();
            let name = f.file_stem().unwrap().to_string_lossy().into_owned();
            (name, items(&body))
        })
        .collect();
    let mut lines: BTreeSet<String> = BTreeSet::new();
    // The public modules, and (module, name) -> the public path of a re-exported item.
    let public_mods: BTreeSet<String> = modules["lib"]
        .iter()
        .filter_map(|it| it.header.strip_prefix("pub mod "))
        .map(str::to_owned)
        .collect();
    let mut reexport: BTreeMap<(String, String), String> = BTreeMap::new();
    for (m, its) in &modules {
        let at = if m == "lib" {
            CRATE.to_owned()
        } else {
            format!("{CRATE}::{m}")
        };
        for it in its {
            if let Some(name) = it.header.strip_prefix("pub mod ") {
                lines.insert(format!("pub mod {CRATE}::{name}"));
            }
        }
        if m != "lib" && !public_mods.contains(m) {
            continue;
        }
        for it in its.iter().filter(|it| it.header.starts_with("pub use ")) {
            for (from, name) in use_names(&it.header) {
                let from = from.trim_start_matches("crate::").to_owned();
                let (module, item) = from.rsplit_once("::").unwrap();
                if module.starts_with("crowdfit_") {
                    lines.insert(format!("pub use {at}::{name} = {from}"));
                } else {
                    reexport.insert(
                        (module.to_owned(), item.to_owned()),
                        format!("{at}::{name}"),
                    );
                }
            }
        }
    }
    // Every public type's path, by name (type names are unique in the crate).
    let path_of = |m: &str, name: &str| -> Option<String> {
        if public_mods.contains(m) {
            return Some(format!("{CRATE}::{m}::{name}"));
        }
        reexport.get(&(m.to_owned(), name.to_owned())).cloned()
    };
    let mut types: BTreeMap<String, String> = BTreeMap::new();
    for (m, its) in &modules {
        for it in its {
            if let Some((kind, name, _)) = pub_item(&it.header)
                && matches!(kind, "struct" | "enum" | "trait" | "type")
                && let Some(p) = path_of(m, name)
            {
                types.insert(name.to_owned(), p);
            }
        }
    }
    for (m, its) in &modules {
        for it in its {
            if let Some((kind, name, rest)) = pub_item(&it.header) {
                let Some(p) = path_of(m, name) else { continue };
                lines.insert(format!("pub {kind} {p}{rest}"));
                for mem in &it.members {
                    match kind {
                        "struct" => {
                            if let Some(f) = mem.strip_prefix("pub ") {
                                lines.insert(format!("pub {p}::{f}"));
                            }
                        }
                        "enum" if mem.starts_with(|c: char| c.is_ascii_uppercase()) => {
                            lines.insert(format!("{p}::{mem}"));
                        }
                        "trait" => {
                            if let Some(f) = mem.strip_prefix("fn ") {
                                lines.insert(format!("fn {p}::{f}"));
                            }
                        }
                        _ => {}
                    }
                }
            } else if let Some(rest) = it.header.strip_prefix("impl") {
                let rest = skip_generics(rest);
                let (tr, ty) = match rest.split_once(" for ") {
                    Some((tr, ty)) => (Some(tr), ty),
                    None => (None, rest),
                };
                let ty = ty.trim_start_matches("crate::");
                let Some(p) = types.get(ident(ty)) else {
                    continue;
                };
                if let Some(tr) = tr {
                    let tr = tr.trim_start_matches("crate::");
                    let tr = types.get(ident(tr)).map_or(tr, String::as_str);
                    lines.insert(format!("impl {tr} for {p}"));
                    continue;
                }
                for mem in &it.members {
                    if let Some((kind, name, rest)) = pub_item(mem) {
                        lines.insert(format!("pub {kind} {p}::{name}{rest}"));
                    }
                }
            }
        }
    }
    let mut out =
        format!("# {CRATE}: the public API, one item per line (crates/runtime/tests/it/api.rs)\n");
    for l in lines {
        out.push_str(&l);
        out.push('\n');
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
        "the runtime's public API changed; review the change and regenerate {} \
         with CROWDFIT_BLESS=1 cargo test -p crowdfit_runtime --test it api",
        path.display()
    );
}

#[test]
fn the_listing_has_the_face_and_nothing_private() {
    let made = listing();
    for want in [
        "pub fn crowdfit_runtime::Fitter::snapshot(&self) -> Vec<u8>",
        "pub struct crowdfit_runtime::Walking",
        "pub crowdfit_runtime::Walking::stop_chance: f64",
        "pub fn crowdfit_runtime::Graph::walking(&self, action: ActionId) -> Walking",
        "pub struct crowdfit_runtime::build::SceneFeed<'a>",
        "pub struct crowdfit_runtime::build::GraphBody",
        "pub trait crowdfit_runtime::build::GraphParts",
        "impl crowdfit_runtime::build::GraphParts for crowdfit_runtime::Graph",
        "pub use crowdfit_runtime::Vec2 = crowdfit_traj::Vec2",
        "crowdfit_runtime::Method::Graph",
        "pub const crowdfit_runtime::MAX_CATCH_UP_S: f64",
    ] {
        assert!(made.lines().any(|l| l == want), "{want} missing:\n{made}");
    }
    // Crate-private types and their members, and a private module's unexported items.
    for gone in [
        "Agent",
        "Snapshot",
        "Policy",
        "AgentState",
        "Outcome",
        "Scratch",
        "Gait",
    ] {
        let path = format!("crowdfit_runtime::{gone}");
        let named = |l: &str| {
            l.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .any(|w| w == path || w.starts_with(&format!("{path}::")))
        };
        assert!(!made.lines().any(named), "{gone} is not public:\n{made}");
    }
    assert!(!made.contains("pub(crate)"), "{made}");
}

#[test]
fn the_scanner_reads_multi_line_headers_and_skips_strings_and_bodies() {
    let text = r#"
/// A doc comment with a brace {
pub struct S {
    /// field doc
    pub a: u8,
    b: u8,
}
impl S {
    pub fn long(
        &mut self,
        x: u8,
    ) -> Result<(), ()> {
        let s = "}}}{";
        let c = '{';
        if x > 0 { pub_looking_call(); }
        Ok(())
    }
    fn private(&self) {}
}
pub use a::{
    B,
    C as D,
};
"#;
    let its = items(text);
    let heads: Vec<&str> = its.iter().map(|i| i.header.as_str()).collect();
    assert_eq!(
        heads,
        ["pub struct S", "impl S", "pub use a::{ B, C as D, }"]
    );
    assert_eq!(its[0].members, ["pub a: u8", "b: u8"]);
    assert_eq!(
        its[1].members,
        [
            "pub fn long(&mut self, x: u8) -> Result<(), ()>",
            "fn private(&self)"
        ]
    );
    assert_eq!(
        use_names(&its[2].header),
        [
            ("a::B".to_owned(), "B".to_owned()),
            ("a::C".to_owned(), "D".to_owned())
        ]
    );
}
