//! WASM bindings of the map files (`emss_emulator::map_files`): the robot map and the heat map out of
//! a maps blob (`Core.export_maps`) as map_server PGM + YAML and PNG, and a floor plan out of a
//! map_server YAML and its image. Free functions: the page calls them, not the core worker.

use wasm_bindgen::prelude::*;

use emss_emulator::map_files::{export, floor_plan};
use emss_engine::maps::read_blob;

fn js<E: std::fmt::Display>(e: E) -> JsError {
    JsError::new(&e.to_string())
}

fn exploration(blob: &[u8]) -> Result<emss_engine::maps::exploration::ExplorationMap, JsError> {
    read_blob(blob).map(|(_, e)| e).map_err(js)
}

/// The robot map of `blob` as a binary PGM (0 occupied, 254 free, 205 unknown).
#[wasm_bindgen]
pub fn robot_map_pgm(blob: &[u8]) -> Result<Vec<u8>, JsError> {
    Ok(export::robot_map_pgm_yaml(&exploration(blob)?, "").0)
}

/// The map_server YAML for the robot map of `blob` stored as `image_name` (a .pgm or .png).
#[wasm_bindgen]
pub fn robot_map_yaml(blob: &[u8], image_name: &str) -> Result<String, JsError> {
    Ok(export::robot_map_yaml(&exploration(blob)?, image_name))
}

/// The robot map of `blob` as a greyscale PNG of the same shades as the PGM.
#[wasm_bindgen]
pub fn robot_map_png(blob: &[u8]) -> Result<Vec<u8>, JsError> {
    export::robot_map_png(&exploration(blob)?).map_err(js)
}

fn rgb(hex: &str) -> Result<[u8; 3], JsError> {
    let h = hex.strip_prefix('#').unwrap_or(hex);
    let ok = h.len() == 6 && h.chars().all(|c| c.is_ascii_hexdigit());
    let v = if ok { u32::from_str_radix(h, 16).ok() } else { None };
    let v = v.ok_or_else(|| JsError::new(&format!("colour {hex:?} is not #rrggbb")))?;
    Ok([(v >> 16) as u8, (v >> 8) as u8, v as u8])
}

/// The heat map of `blob` as an RGBA PNG, open heat in `open_hex`, collisions in `collision_hex`.
#[wasm_bindgen]
pub fn heat_map_png(blob: &[u8], open_hex: &str, collision_hex: &str) -> Result<Vec<u8>, JsError> {
    let (heat, _) = read_blob(blob).map_err(js)?;
    export::heat_map_png(&heat, rgb(open_hex)?, rgb(collision_hex)?).map(|(png, _)| png).map_err(js)
}

/// A floor plan read from a map_server YAML and the files given with it: `names[i]` is the file whose
/// bytes are `bytes[offsets[i] .. offsets[i + 1]]` (`offsets` has one entry more than `names`).
#[wasm_bindgen]
pub struct FloorPlan {
    inner: floor_plan::FloorPlan,
}

#[wasm_bindgen]
impl FloorPlan {
    #[wasm_bindgen(getter)]
    pub fn width_px(&self) -> u32 {
        self.inner.width_px
    }
    #[wasm_bindgen(getter)]
    pub fn height_px(&self) -> u32 {
        self.inner.height_px
    }
    #[wasm_bindgen(getter)]
    pub fn mm_per_px(&self) -> f64 {
        self.inner.mm_per_px
    }
    /// RGBA in the emulator's convention: alpha 255 = wall (occupied or unknown), 0 = floor. A copy.
    pub fn rgba(&self) -> Vec<u8> {
        self.inner.rgba.clone()
    }
    /// The floor plan as an RGBA PNG in the emulator's convention (what the saved session keeps).
    pub fn png(&self) -> Result<Vec<u8>, JsError> {
        emss_emulator::physical::encode_png_rgba(self.inner.width_px, self.inner.height_px, &self.inner.rgba).map_err(js)
    }
    /// The YAML's origin [x m, y m, yaw rad] of the lower-left pixel (y up).
    pub fn origin(&self) -> Vec<f64> {
        self.inner.grid.origin.to_vec()
    }
}

#[wasm_bindgen]
pub fn floor_plan_from_files(yaml_text: &str, names: Vec<String>, bytes: &[u8], offsets: &[u32]) -> Result<FloorPlan, JsError> {
    if offsets.len() != names.len() + 1 || offsets.windows(2).any(|w| w[0] > w[1]) || offsets.last().is_some_and(|&e| e as usize > bytes.len()) {
        return Err(JsError::new("floor_plan_from_files: offsets must rise from 0 to the byte count, one more than names"));
    }
    let files: Vec<(&str, &[u8])> =
        names.iter().enumerate().map(|(i, n)| (n.as_str(), &bytes[offsets[i] as usize..offsets[i + 1] as usize])).collect();
    floor_plan::from_files(yaml_text, &files).map(|inner| FloorPlan { inner }).map_err(js)
}
