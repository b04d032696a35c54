//! The engine's modules form layers (see `src/lib.rs`): a module may name only itself and the modules
//! listed before it. Rust does not forbid cycles between the modules of one crate, so this test does:
//! it reads every source file (tests included) and fails naming the file and the reference that
//! points up a layer.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// Bottom to top. A new top-level module must be placed here, or this test fails.
const LAYERS: &[&str] = &[
    "geometry", "spline", "kinematics", "ir_range", "light_bumper", "wall_sensor", "encoders", "odometry_error",
    "navigation", "config",
    "maps", "coverage", "tracker", "localisation", "controller", "motion", "power",
    "sensing",
    "tasks",
    "discovery",
    "mission",
    "registry",
    "brain",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("readable src dir") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file belongs to: `src/tasks/weighted.rs` → `tasks`, `src/tracker.rs` → `tracker`.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib").then_some(name)
}

/// Every `crate::name` in the text, comments stripped.
fn crate_references(text: &str) -> BTreeSet<String> {
    let mut refs = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if !name.is_empty() {
                refs.insert(name);
            } else if let Some(group) = after.strip_prefix('{') {
                // `crate::{a::X, b}`: the first name of each item in the group.
                for item in group.split('}').next().unwrap_or("").split(',') {
                    let n: String = item.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    if !n.is_empty() {
                        refs.insert(n);
                    }
                }
            }
            rest = after;
        }
    }
    refs
}

#[test]
fn every_module_names_only_itself_and_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut violations = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else { continue };
        let Some(own) = rank(&module) else {
            violations.push(format!("{}: module `{module}` is not in LAYERS", file.display()));
            continue;
        };
        let text = fs::read_to_string(file).expect("readable source");
        for r in crate_references(&text) {
            match rank(&r) {
                Some(other) if other > own => violations.push(format!(
                    "{}: `{module}` (layer {own}) names `crate::{r}` (layer {other}), which sits above it",
                    file.display()
                )),
                None => violations.push(format!("{}: names `crate::{r}`, which is not in LAYERS", file.display())),
                _ => {}
            }
        }
    }
    assert!(violations.is_empty(), "layering broken:\n{}", violations.join("\n"));
}

#[test]
fn the_reference_scanner_sees_a_reference_up_the_layers() {
    // The check above must be able to fail: a text naming a higher layer is seen.
    let refs = crate_references("use crate::brain::Core; // crate::registry in a comment is not code\nuse crate::{tasks::Task, maps};");
    assert_eq!(refs.into_iter().collect::<Vec<_>>(), vec!["brain", "maps", "tasks"]);
}
