//! The TypeScript declarations of the JSON the bindings return, generated from the Rust structs by
//! ts-rs and committed under `web/src/core/rust-types/` (one file per type, imports between them).
//!
//! `declarations_are_fresh` regenerates them into a temporary folder and fails, naming the files,
//! when the committed ones differ; `EMSS_WRITE_TS=1 cargo test -p emss-wasm ts_types` rewrites them.
//! Large integers (`u64` counters and ids) are declared `number`: they travel as JSON numbers.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use emss_engine::brain::CoreSnapshot;
use emss_engine::registry::TaskSpec;
use emss_engine::tasks::TaskInfo;
use ts_rs::{Config, TS};

fn committed_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web/src/core/rust-types")
}

/// Every root type; ts-rs follows their fields to the rest (Pose, WheelSpeeds, LogEntry, …).
fn export_all(dir: &Path) {
    let cfg = Config::new().with_large_int("number").with_out_dir(dir);
    CoreSnapshot::export_all(&cfg).expect("CoreSnapshot");
    TaskInfo::export_all(&cfg).expect("TaskInfo");
    TaskSpec::export_all(&cfg).expect("TaskSpec");
    crate::spline_lab::LabResult::export_all(&cfg).expect("SplineLabResult");
    crate::terrain_lab::LabResult::export_all(&cfg).expect("TerrainLabResult");
    crate::tasks::NavPreview::export_all(&cfg).expect("NavPreview");
}

fn read_dir(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    if let Ok(entries) = fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.ends_with(".ts") {
                out.insert(name, fs::read_to_string(e.path()).unwrap_or_default());
            }
        }
    }
    out
}

#[test]
fn declarations_are_fresh() {
    let tmp = std::env::temp_dir().join(format!("emss-ts-types-{}", std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    export_all(&tmp);
    let fresh = read_dir(&tmp);
    let _ = fs::remove_dir_all(&tmp);
    let dir = committed_dir();
    if std::env::var_os("EMSS_WRITE_TS").is_some() {
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        for (name, text) in &fresh {
            fs::write(dir.join(name), text).unwrap();
        }
        return;
    }
    let committed = read_dir(&dir);
    let stale: Vec<&String> = fresh
        .iter()
        .filter(|(n, t)| committed.get(*n) != Some(t))
        .map(|(n, _)| n)
        .chain(committed.keys().filter(|n| !fresh.contains_key(*n)))
        .collect();
    assert!(
        stale.is_empty(),
        "web/src/core/rust-types/ is stale ({stale:?} differ from the Rust types): \
         run `EMSS_WRITE_TS=1 cargo test --manifest-path core-rs/Cargo.toml -p emss-wasm ts_types` and commit the result"
    );
}
