//! The command line's map files: a floor plan from a map_server YAML (its image beside it, the
//! scale from its `resolution`) or from a PNG in the emulator's convention (the scale from
//! `--mm-per-px`), and the robot map written by the extension of `--map-out`.

use std::path::Path;

use emss_emulator::map_files::{export, floor_plan};
use emss_emulator::physical::PhysicalMap;
use emss_engine::maps::exploration::ExplorationMap;

/// The floor plan at `path`. A YAML brings its own scale: a `--mm-per-px` that disagrees with it is
/// refused rather than silently ignored; a PNG needs one. `cliff` (an RGBA colour) applies to PNGs.
pub fn load_floor_plan(path: &str, mm_per_px: Option<f64>, cliff: Option<[u8; 4]>) -> Result<PhysicalMap, String> {
    if floor_plan::is_yaml_name(path) {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read map {path:?}: {e}"))?;
        let meta = emss_emulator::map_files::MapMeta::parse(&text).map_err(|e| format!("map {path:?}: {e}"))?;
        let image = Path::new(path).parent().unwrap_or(Path::new(".")).join(&meta.image);
        let bytes = std::fs::read(&image)
            .map_err(|e| format!("map {path:?} names the image {:?}, which cannot be read ({}): {e}", meta.image, image.display()))?;
        let plan = floor_plan::from_meta_and_image(&meta, &bytes).map_err(|e| format!("map {path:?}: image {:?}: {e}", meta.image))?;
        if let Some(s) = mm_per_px {
            if (s - plan.mm_per_px).abs() > 1e-9 * plan.mm_per_px {
                return Err(format!(
                    "--mm-per-px {s} disagrees with the YAML's resolution {} m ({} mm/px); leave --mm-per-px out for a .yaml map",
                    meta.resolution_m, plan.mm_per_px
                ));
            }
        }
        if cliff.is_some() {
            return Err("--cliff applies to a PNG floor plan only; a map_server map has no drops".into());
        }
        return plan.physical_map().map_err(|e| format!("map {path:?}: {e}"));
    }
    let mm_per_px = mm_per_px.ok_or("--mm-per-px <n> is required for a PNG map (a .yaml map gives its own resolution)")?;
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read map {path:?}: {e}"))?;
    PhysicalMap::from_png_with_cliffs(&bytes, mm_per_px, cliff).map_err(|e| format!("map {path:?}: {e}"))
}

/// Refuses a `--map-out` whose extension names no map format, before a run spends its time.
pub fn check_map_out(path: &str) -> Result<(), String> {
    let ext = Path::new(path).extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "yaml" | "yml" | "pgm" | "png" => Ok(()),
        _ => Err(format!("--map-out {path:?}: the extension {ext:?} is not a map format; allowed .yaml (PGM + YAML pair), .pgm, .png")),
    }
}

/// Writes the robot map by `path`'s extension: `.yaml`/`.yml` → the YAML and a PGM of the same stem
/// beside it; `.pgm` → the PGM alone; `.png` → a greyscale PNG of the same shades. The files written.
pub fn write_robot_map(path: &str, map: &ExplorationMap) -> Result<Vec<String>, String> {
    let p = Path::new(path);
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let write = |file: &Path, bytes: &[u8]| std::fs::write(file, bytes).map_err(|e| format!("cannot write --map-out {:?}: {e}", file.display()));
    match ext.as_str() {
        "yaml" | "yml" => {
            let pgm_path = p.with_extension("pgm");
            let image = pgm_path.file_name().and_then(|n| n.to_str()).unwrap_or("map.pgm").to_string();
            let (pgm, yaml) = export::robot_map_pgm_yaml(map, &image);
            write(&pgm_path, &pgm)?;
            write(p, yaml.as_bytes())?;
            Ok(vec![path.to_string(), pgm_path.display().to_string()])
        }
        "pgm" => {
            let (pgm, _) = export::robot_map_pgm_yaml(map, "");
            write(p, &pgm)?;
            Ok(vec![path.to_string()])
        }
        "png" => {
            let png = export::robot_map_png(map).map_err(|e| format!("--map-out: cannot encode the map: {e}"))?;
            write(p, &png)?;
            Ok(vec![path.to_string()])
        }
        _ => Err(format!("--map-out {path:?}: the extension {ext:?} is not a map format; allowed .yaml (PGM + YAML pair), .pgm, .png")),
    }
}
