//! The workspace's crate graph is the architecture (docs/ARCHITECTURE.md). These checks read the
//! manifests and sources, so a dependency that breaks a rule fails `cargo test`, not a review.

use std::fs;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The names under `[dependencies]` (not dev-dependencies) of a member's Cargo.toml.
fn dependencies(member: &str) -> Vec<String> {
    let text = fs::read_to_string(workspace().join(member).join("Cargo.toml")).expect("member manifest");
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if in_deps {
            if let Some((name, _)) = line.split_once('=') {
                let name = name.trim().trim_end_matches(".workspace").to_string();
                if !name.is_empty() && !name.starts_with('#') {
                    out.push(name);
                }
            }
        }
    }
    out
}

#[test]
fn each_crate_depends_only_on_the_crates_below_it() {
    // member → the emss crates it may use
    let allowed: &[(&str, &[&str])] = &[
        ("oi", &[]),
        ("engine", &["emss-oi"]),
        ("emulator", &["emss-oi", "emss-engine"]),
        ("sim", &["emss-oi", "emss-engine", "emss-emulator"]),
        ("wasm", &["emss-oi", "emss-engine", "emss-emulator", "emss-sim"]),
    ];
    for (member, may) in allowed {
        for dep in dependencies(member).iter().filter(|d| d.starts_with("emss-")) {
            assert!(may.contains(&dep.as_str()), "{member} depends on {dep}, which is not below it");
        }
    }
}

#[test]
fn only_the_bindings_crate_knows_javascript() {
    for member in ["oi", "engine", "emulator", "sim"] {
        assert!(
            !dependencies(member).iter().any(|d| d.contains("wasm-bindgen") || d == "js-sys" || d == "web-sys"),
            "{member} depends on a JavaScript binding crate"
        );
        let mut stack = vec![workspace().join(member).join("src")];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir).expect("src dir") {
                let path = entry.expect("entry").path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    let text = fs::read_to_string(&path).expect("source");
                    assert!(!text.contains("#[wasm_bindgen"), "{} has #[wasm_bindgen]", path.display());
                }
            }
        }
    }
}

#[test]
fn the_manifest_reader_sees_dependencies() {
    // The checks above must be able to fail: the engine's own manifest names emss-oi.
    assert!(dependencies("engine").contains(&"emss-oi".to_string()));
    assert!(dependencies("wasm").contains(&"wasm-bindgen".to_string()));
}
