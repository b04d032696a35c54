//! Settings that tell the truth: every key in the schema has a reader. For each `keys::` constant
//! (read from `config.rs`'s own source), this finds a use of the constant outside `config.rs` in the
//! Rust sources of the workspace (engine, emulator, sim, wasm; test code does not count), or of the
//! key's string in the web app's sources (`web/src`, the page reads some keys from the core's
//! settings). A key nothing reads fails the test, with the list of such keys: wire it to its
//! component, or delete it from the schema.

use std::fs;
use std::path::{Path, PathBuf};

use emss_engine::config::{key_constants, Config};

fn repo_root() -> PathBuf {
    // core-rs/engine → the repository root.
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository root")
}

fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            // Tests, benches and generated bindings are not readers.
            if !matches!(name, "tests" | "benches" | "generated" | "target" | "node_modules") {
                files(&p, exts, out);
            }
        } else if exts.iter().any(|x| name.ends_with(x)) {
            out.push(p);
        }
    }
}

/// A Rust file's code without its tests: `tests.rs` files are skipped by the caller, and an inline
/// `#[cfg(test)]` module is cut off (they sit at the end of a file in this code base).
fn without_tests(src: &str) -> &str {
    match src.find("#[cfg(test)]") {
        Some(i) => &src[..i],
        None => src,
    }
}

/// `name` as a whole word (not part of a longer constant such as `NAME_MM`).
fn has_word(hay: &str, name: &str) -> bool {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    hay.match_indices(name).any(|(i, _)| {
        let before = hay[..i].chars().next_back();
        let after = hay[i + name.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

/// `(file, code)` for every reader candidate: Rust without tests, TypeScript as is.
fn sources() -> (Vec<(PathBuf, String)>, Vec<(PathBuf, String)>) {
    let root = repo_root();
    let mut rs = Vec::new();
    for krate in ["engine", "emulator", "sim", "wasm", "oi"] {
        files(&root.join("core-rs").join(krate).join("src"), &[".rs"], &mut rs);
    }
    let rust = rs
        .into_iter()
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name != "tests.rs" && !p.ends_with("engine/src/config.rs")
        })
        .map(|p| {
            let src = fs::read_to_string(&p).unwrap_or_default();
            let code = without_tests(&src).to_string();
            (p, code)
        })
        .collect();
    let mut ts = Vec::new();
    files(&root.join("web/src"), &[".ts"], &mut ts);
    let web = ts.into_iter().map(|p| {
        let src = fs::read_to_string(&p).unwrap_or_default();
        (p, src)
    }).collect();
    (rust, web)
}

fn unread_keys() -> Vec<String> {
    let config_rs = fs::read_to_string(repo_root().join("core-rs/engine/src/config.rs")).expect("config.rs");
    let consts = key_constants(&config_rs);
    assert_eq!(consts.len(), Config::schema().len(), "one keys:: constant per schema row");
    let (rust, web) = sources();
    assert!(rust.len() > 20 && !web.is_empty(), "the sources were found ({} Rust, {} TypeScript files)", rust.len(), web.len());
    consts
        .into_iter()
        .filter(|(name, _, key)| {
            let in_rust = rust.iter().any(|(_, code)| has_word(code, name));
            let quoted = [format!("'{key}'"), format!("\"{key}\""), format!("`{key}`")];
            let in_web = web.iter().any(|(_, code)| quoted.iter().any(|q| code.contains(q.as_str())));
            !in_rust && !in_web
        })
        .map(|(name, _, key)| format!("{key} (keys::{name})"))
        .collect()
}

#[test]
fn every_schema_key_has_a_reader() {
    let unread = unread_keys();
    assert!(
        unread.is_empty(),
        "{} setting(s) in the schema are read by nothing (outside config.rs and tests): {}.\n\
         Wire each to the component it names, or delete it from config::SCHEMA.",
        unread.len(),
        unread.join(", ")
    );
}

#[test]
fn the_word_match_is_whole_words_only() {
    assert!(has_word("c.f64(keys::ROBOT_RADIUS_MM)", "ROBOT_RADIUS_MM"));
    assert!(!has_word("keys::ROBOT_RADIUS_MM_X", "ROBOT_RADIUS_MM"));
    assert!(!has_word("XROBOT_RADIUS_MM", "ROBOT_RADIUS_MM"));
    assert_eq!(without_tests("a\n#[cfg(test)]\nmod tests { b }"), "a\n");
}
