//! WASM bindings of the map files (`emss_emulator::map_files`): the robot map and the heat map out of
//! a maps blob (`Core.export_maps`) as map_server PGM + YAML and as pixels, and a floor plan out of a
//! map_server YAML (parsed by the page, checked here) and its image (a PGM, or PNG pixels the page
//! decoded). No PNG codec and no YAML parser here: the page has both (fast-png, js-yaml), and the
//! module stays within its size budget. Free functions: the page calls them, not the core worker.

use wasm_bindgen::prelude::*;

use emss_emulator::map_files::{export, floor_plan, MapMeta, OccupancyGrid};
use emss_engine::maps::read_blob;

fn js<E: std::fmt::Display>(e: E) -> JsError {
    JsError::new(&e.to_string())
}

fn exploration(blob: &[u8]) -> Result<emss_engine::maps::exploration::ExplorationMap, JsError> {
    read_blob(blob).map(|(_, e)| e).map_err(js)
}

/// An image as 8-bit pixels, `channels` a pixel, row-major from the top-left.
#[wasm_bindgen]
pub struct Pixels {
    width_px: u32,
    height_px: u32,
    channels: u8,
    data: Vec<u8>,
}

#[wasm_bindgen]
impl Pixels {
    #[wasm_bindgen(getter)]
    pub fn width_px(&self) -> u32 {
        self.width_px
    }
    #[wasm_bindgen(getter)]
    pub fn height_px(&self) -> u32 {
        self.height_px
    }
    #[wasm_bindgen(getter)]
    pub fn channels(&self) -> u8 {
        self.channels
    }
    /// The pixel bytes (a copy).
    pub fn data(&self) -> Vec<u8> {
        self.data.clone()
    }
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

/// The robot map of `blob` as greyscale pixels of the PGM's shades (for a greyscale PNG).
#[wasm_bindgen]
pub fn robot_map_grey(blob: &[u8]) -> Result<Pixels, JsError> {
    let g = OccupancyGrid::from_exploration(&exploration(blob)?);
    Ok(Pixels { width_px: g.width_px, height_px: g.height_px, channels: 1, data: g.shades() })
}

fn rgb(hex: &str) -> Result<[u8; 3], JsError> {
    let h = hex.strip_prefix('#').unwrap_or(hex);
    let ok = h.len() == 6 && h.chars().all(|c| c.is_ascii_hexdigit());
    let v = if ok { u32::from_str_radix(h, 16).ok() } else { None };
    let v = v.ok_or_else(|| JsError::new(&format!("colour {hex:?} is not #rrggbb")))?;
    Ok([(v >> 16) as u8, (v >> 8) as u8, v as u8])
}

/// The heat map of `blob` as RGBA pixels, open heat in `open_hex`, collisions in `collision_hex`.
#[wasm_bindgen]
pub fn heat_map_rgba(blob: &[u8], open_hex: &str, collision_hex: &str) -> Result<Pixels, JsError> {
    let (heat, _) = read_blob(blob).map_err(js)?;
    let (w, h, rgba, _) = export::heat_map_rgba(&heat, rgb(open_hex)?, rgb(collision_hex)?).map_err(js)?;
    Ok(Pixels { width_px: w, height_px: h, channels: 4, data: rgba })
}

fn meta(meta_json: &str) -> Result<MapMeta, JsError> {
    let v: serde_json::Value = serde_json::from_str(meta_json).map_err(|e| js(format!("the map YAML cannot be read: {e}")))?;
    MapMeta::from_json(&v).map_err(js)
}

/// The image a map_server YAML (given as the JSON of its document) names, once every field checks.
#[wasm_bindgen]
pub fn map_yaml_image(meta_json: &str) -> Result<String, JsError> {
    Ok(meta(meta_json)?.image)
}

/// A floor plan read as map_server reads it, in the emulator's convention.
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
    /// The YAML's origin [x m, y m, yaw rad] of the lower-left pixel (y up).
    pub fn origin(&self) -> Vec<f64> {
        self.inner.grid.origin.to_vec()
    }
}

/// The floor plan of a map_server YAML (its document as JSON) and its PGM image's bytes.
#[wasm_bindgen]
pub fn floor_plan_from_pgm(meta_json: &str, pgm: &[u8]) -> Result<FloorPlan, JsError> {
    floor_plan::from_meta_and_pgm(&meta(meta_json)?, pgm).map(|inner| FloorPlan { inner }).map_err(js)
}

/// The floor plan of a map_server YAML (its document as JSON) and its PNG image decoded by the page
/// into 8-bit pixels of `channels` (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA).
#[wasm_bindgen]
pub fn floor_plan_from_pixels(meta_json: &str, width_px: u32, height_px: u32, channels: u8, data: &[u8]) -> Result<FloorPlan, JsError> {
    floor_plan::from_meta_and_pixels(&meta(meta_json)?, width_px, height_px, channels, data).map(|inner| FloorPlan { inner }).map_err(js)
}
