//! WASM binding of the Core (`brain::Core`): class `Core` for the core worker. JSON strings for
//! snapshots and settings, `Uint8Array` for bytes, and heat-map tiles as typed arrays so the
//! viewport only copies what changed. Nothing here decides anything.

use emss_engine::brain::exploration_tile_rgba;
use emss_engine::brain::{self, CoreConfig};
use emss_engine::controller::ControllerKind;
use emss_engine::maps::exploration::TILE_CELLS as EXPLORATION_TILE_CELLS;
use emss_engine::maps::heat::{HeatChannel, TILE_SIZE_CELLS};
use emss_engine::tracker::TrackerKind;
use wasm_bindgen::prelude::*;
use wasm_bindgen::Clamped;

fn js<E: std::fmt::Display>(e: E) -> JsError {
    JsError::new(&e.to_string())
}

// A plain JS object is built by hand (no js-sys): a wasm-bindgen struct with `Vec` getters would
// copy the whole pixel buffer on every property access, and callers index `rgba` in a loop.
#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_name = Object)]
    type PlainObject;
    #[wasm_bindgen(constructor, js_class = "Object")]
    fn new() -> PlainObject;
    #[wasm_bindgen(js_namespace = Reflect, js_name = set, catch)]
    fn reflect_set(target: &JsValue, key: &JsValue, value: &JsValue) -> Result<bool, JsValue>;
}

// The declarations of the two tile objects below, written into the generated emss_core.d.ts so that
// `heat_tiles_since` and `exploration_tiles_since` are typed there (not `any`).
#[wasm_bindgen(typescript_custom_section)]
const TILE_BATCH_TS: &'static str = r#"
/** Changed tiles of a map since a version: `count` tiles, tile `i` at tile column `cols[i]`, row
 * `rows[i]`, its `tile_cells`² RGBA pixels at `rgba[i·tile_cells²·4 ..]`, row-major. */
export interface TileBatch {
  readonly version: number;
  readonly cell_mm: number;
  readonly tile_cells: number;
  readonly count: number;
  readonly cols: Int32Array;
  readonly rows: Int32Array;
  readonly rgba: Uint8ClampedArray;
}
/** The robot map's tile batch, with the number of known (Open, Seen-free, Obstacle) cells. */
export interface ExplorationTileBatch extends TileBatch {
  readonly known_cells: number;
}
"#;

fn set(obj: &JsValue, key: &str, value: JsValue) {
    // Reflect.set on a fresh plain object cannot fail; nothing to recover if it did.
    let _ = reflect_set(obj, &JsValue::from_str(key), &value);
}

#[wasm_bindgen]
pub struct Core {
    inner: brain::Core,
}

// For the editors' bindings (wasm/tasks.rs, a second `impl Core` block in another module).
impl Core {
    pub(crate) fn brain(&self) -> &brain::Core {
        &self.inner
    }
    pub(crate) fn brain_mut(&mut self) -> &mut brain::Core {
        &mut self.inner
    }
}

#[wasm_bindgen]
impl Core {
    /// `settings_json`: `{ controller: "block"|"fluid"|"emss", tracker: "raw"|"arc", fullMode: bool,
    /// start_pose: {x_mm, y_mm, heading_deg} | null, settings: { "<config key>": value, … },
    /// heat_cell_mm: number, model: "create"|"create2" }`, every field optional; "" means all defaults.
    #[wasm_bindgen(constructor)]
    pub fn new(settings_json: &str) -> Result<Core, JsError> {
        let cfg: CoreConfig = if settings_json.trim().is_empty() {
            CoreConfig::default()
        } else {
            let v: serde_json::Value = serde_json::from_str(settings_json)
                .map_err(|e| js(format!("core settings are not valid JSON: {e}")))?;
            parse_config(v)?
        };
        Ok(Core {
            inner: brain::Core::new(cfg).map_err(js)?,
        })
    }

    pub fn startup_bytes(&mut self) -> Vec<u8> {
        self.inner.startup_bytes()
    }

    pub fn disconnected(&mut self) {
        self.inner.disconnected()
    }

    /// Cancels any motion (a running task, the joystick, a block move) without latching an emergency
    /// stop: the link was lost, so the robot starts stopped when it comes back (the user's emergency
    /// stop, if any, is kept; the task list is kept).
    pub fn stop_motion(&mut self) {
        self.inner.tasks_mut().stop();
        self.inner.stop()
    }

    pub fn on_serial_bytes(&mut self, bytes: &[u8]) {
        self.inner.on_serial_bytes(bytes)
    }

    pub fn tick(&mut self, now_ms: f64) -> Vec<u8> {
        self.inner.tick(now_ms)
    }

    pub fn set_joystick(&mut self, x: f64, y: f64) -> Result<(), JsError> {
        self.inner.set_joystick(x, y).map_err(js)
    }

    /// Returns the stop bytes to write at once.
    pub fn emergency_stop(&mut self) -> Vec<u8> {
        self.inner.emergency_stop()
    }

    pub fn release_emergency_stop(&mut self) {
        self.inner.release_emergency_stop()
    }

    pub fn block_move(&mut self, distance_mm: f64, speed_mm_s: f64) -> Result<(), JsError> {
        self.inner.block_move(distance_mm, speed_mm_s).map_err(js)
    }

    pub fn block_turn(&mut self, angle_deg: f64, speed_deg_s: f64) -> Result<(), JsError> {
        self.inner.block_turn(angle_deg, speed_deg_s).map_err(js)
    }

    pub fn set_wall_clock_ms(&mut self, wall_ms: f64) {
        self.inner.set_wall_clock_ms(wall_ms)
    }

    /// `CoreSnapshot` as JSON (see docs/ARCHITECTURE.md); `log` holds entries since the last call.
    pub fn snapshot_json(&mut self) -> String {
        serde_json::to_string(&self.inner.snapshot())
            .unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
    }

    /// The robot map alone as one section of the maps blob (`Core::export_maps`'s EXPL section, no
    /// header or checksum): a recording's `/maps/exploration` every 30 s, without copying the heat map.
    pub fn exploration_section(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.inner.exploration().map().write_blob(&mut out);
        out
    }

    /// Every setting in force, `{ key: value }` (a recording's `/core/settings`).
    pub fn settings_json(&self) -> String {
        self.inner.config().to_json()
    }

    /// Imports `{ key: value }` settings, all or nothing; returns how many were set.
    pub fn import_settings_json(&mut self, json: &str) -> Result<u32, JsError> {
        self.inner
            .import_settings_json(json)
            .map(|n| n as u32)
            .map_err(js)
    }

    // ---- heat map ----

    /// Heat 0..=1 of a channel at a point.
    pub fn channel_value(&self, channel: &str, x_mm: f64, y_mm: f64) -> Result<f64, JsError> {
        Ok(self
            .inner
            .channel_value(HeatChannel::parse(channel).map_err(js)?, x_mm, y_mm))
    }

    /// Changed tiles since `version` (0 = all), as RGBA in the configured heat colours: a plain
    /// object `{ version, cell_mm, tile_cells, count, cols: Int32Array, rows: Int32Array,
    /// rgba: Uint8ClampedArray }`. Tile `i` is at tile column `cols[i]`, row `rows[i]` (it covers x
    /// from `cols[i]·tile_cells·cell_mm` mm, likewise y; negative in the odometry frame is possible);
    /// its pixels are `rgba[i·tile_cells²·4 .. (i+1)·tile_cells²·4]`, one per cell, row-major, ready
    /// for `putImageData`. Pass `version` to the next call.
    #[wasm_bindgen(unchecked_return_type = "TileBatch")]
    pub fn heat_tiles_since(&self, version: f64) -> JsValue {
        let heat = self.inner.heat();
        let (open, hit) = self.inner.heat_colors();
        let infos = heat.tiles_since(version.max(0.0) as u64);
        let mut cols = Vec::with_capacity(infos.len());
        let mut rows = Vec::with_capacity(infos.len());
        let mut rgba = Vec::with_capacity(infos.len() * TILE_SIZE_CELLS * TILE_SIZE_CELLS * 4);
        for t in infos {
            if let Some(px) = heat.tile_rgba(t.tx, t.ty, open, hit) {
                cols.push(t.tx);
                rows.push(t.ty);
                rgba.extend_from_slice(&px);
            }
        }
        tile_batch(heat.version(), heat.cell_mm(), TILE_SIZE_CELLS, cols, rows, rgba)
    }

    // ---- map export / import (the saved session keeps the maps) ----

    /// The heat map and the robot map as one versioned binary blob (engine `maps::blob` documents the
    /// layout), for the page to save; deterministic.
    pub fn export_maps(&self) -> Vec<u8> {
        self.inner.export_maps()
    }

    /// Replaces both maps with a blob from `export_maps`, all or nothing; a bad blob is an error naming
    /// what is wrong and leaves the maps as they were.
    pub fn import_maps(&mut self, blob: &[u8]) -> Result<(), JsError> {
        self.inner.import_maps(blob).map_err(js)
    }

    // ---- robot exploration map ----

    /// The Core's robot map, changed tiles since `version` (0 = all), like `heat_tiles_since`: a plain
    /// object `{ version, cell_mm, tile_cells, count, known_cells, cols: Int32Array, rows: Int32Array,
    /// rgba: Uint8ClampedArray }`, `tile_cells`² RGBA pixels per tile in order (Unknown transparent,
    /// Open green, Seen-free pale cyan, Obstacle dark red). Tile (c, r) starts at cell (c·tile_cells,
    /// r·tile_cells), cell (0, 0) spans [0, cell_mm) mm on both axes of the tracker's frame.
    #[wasm_bindgen(unchecked_return_type = "ExplorationTileBatch")]
    pub fn exploration_tiles_since(&self, version: f64) -> JsValue {
        let robot = self.inner.exploration();
        let map = robot.map();
        let tiles = map.changed_tiles_since(version.max(0.0) as u64);
        let mut cols = Vec::with_capacity(tiles.len());
        let mut rows = Vec::with_capacity(tiles.len());
        let mut rgba = Vec::with_capacity(
            tiles.len() * (EXPLORATION_TILE_CELLS * EXPLORATION_TILE_CELLS * 4) as usize,
        );
        for (tc, tr) in tiles {
            cols.push(tc);
            rows.push(tr);
            rgba.extend_from_slice(&exploration_tile_rgba(map, tc, tr));
        }
        let cells = EXPLORATION_TILE_CELLS as usize;
        let obj = tile_batch(map.version(), map.cell_mm(), cells, cols, rows, rgba);
        set(&obj, "known_cells", JsValue::from_f64(robot.known_cells() as f64));
        obj
    }

    // ---- task manager slot ----

    /// The Task Manager's list (`TaskInfo` rows) as JSON.
    pub fn tasks_json(&self) -> String {
        self.inner.tasks().list_json()
    }

    /// Queues a task: `params_json` is `{ "<param>": value, … }` (strings, numbers or booleans);
    /// a `nav` parameter may be `"x,y;x,y"` or `[[x_mm, y_mm], …]`. Returns the task id.
    pub fn add_task(&mut self, name: &str, params_json: &str) -> Result<f64, JsError> {
        let params = parse_task_params(params_json)?;
        self.inner
            .add_task(name, &params, &[])
            .map(|id| id as f64)
            .map_err(js)
    }

    pub fn remove_task(&mut self, id: f64) -> bool {
        id >= 0.0 && self.inner.tasks_mut().remove(id as u64)
    }

    pub fn start_tasks(&mut self) {
        self.inner.tasks_mut().start()
    }

    pub fn stop_tasks(&mut self) {
        self.inner.tasks_mut().stop()
    }

    pub fn clear_tasks(&mut self) {
        self.inner.tasks_mut().clear()
    }

    /// Sends the robot home now: a running mission turns home; otherwise a "dock" task is queued first
    /// and started. Fails, naming what is missing, when no Home Base is known (`home_base.pose`).
    pub fn dock_now(&mut self) -> Result<(), JsError> {
        self.inner.dock_now().map_err(js)
    }
}

/// Accepts the controller and tracker names case-insensitively ("Block Drive", "emss", "Raw").
/// The robots emss speaks to, for the page's Connect dialog: `[{ name, label, baud, stream_frame_bytes }]`
/// (the Core's stream frame length on that model, header and checksum included).
#[wasm_bindgen]
pub fn robot_models_json() -> String {
    let list: Vec<serde_json::Value> = emss_oi::Model::ALL
        .iter()
        .map(|&m| {
            serde_json::json!({
                "name": m.name(),
                "label": m.label(),
                "baud": m.baud(),
                "stream_frame_bytes": brain::Core::link_budget_for(m).bytes_per_frame,
            })
        })
        .collect();
    serde_json::Value::Array(list).to_string()
}

fn parse_config(mut v: serde_json::Value) -> Result<CoreConfig, JsError> {
    if let Some(obj) = v.as_object_mut() {
        if let Some(s) = obj
            .get("controller")
            .and_then(|c| c.as_str())
            .map(str::to_string)
        {
            let kind = ControllerKind::parse(&s).map_err(js)?;
            obj.insert("controller".into(), serde_json::to_value(kind).map_err(js)?);
        }
        if let Some(s) = obj
            .get("tracker")
            .and_then(|c| c.as_str())
            .map(str::to_string)
        {
            let kind = TrackerKind::parse(&s).map_err(js)?;
            obj.insert("tracker".into(), serde_json::to_value(kind).map_err(js)?);
        }
        if let Some(s) = obj.get("model").and_then(|c| c.as_str()).map(str::to_string) {
            let model = emss_oi::Model::parse(&s).map_err(js)?;
            obj.insert("model".into(), serde_json::to_value(model).map_err(js)?);
        }
    }
    serde_json::from_value(v).map_err(|e| js(format!("core settings: {e}")))
}

pub(crate) fn parse_task_params(json: &str) -> Result<Vec<(String, String)>, JsError> {
    if json.trim().is_empty() {
        return Ok(Vec::new());
    }
    let v: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| js(format!("task parameters are not valid JSON: {e}")))?;
    let obj = v
        .as_object()
        .ok_or_else(|| js("task parameters must be a JSON object { name: value }"))?;
    let mut out = Vec::with_capacity(obj.len());
    for (k, v) in obj {
        let text = match v {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Number(n) => n.to_string(),
            serde_json::Value::Bool(b) => b.to_string(),
            serde_json::Value::Array(points) => points
                .iter()
                .map(|p| {
                    match p.as_array().map(|xy| {
                        (
                            xy.first().and_then(|x| x.as_f64()),
                            xy.get(1).and_then(|y| y.as_f64()),
                        )
                    }) {
                        Some((Some(x), Some(y))) => Ok(format!("{x},{y}")),
                        _ => Err(js(format!(
                            "task parameter {k}: point {p} is not [x_mm, y_mm]"
                        ))),
                    }
                })
                .collect::<Result<Vec<_>, _>>()?
                .join(";"),
            other => return Err(js(format!(
                "task parameter {k}: value {other} is not a string, number, boolean or point list"
            ))),
        };
        out.push((k.clone(), text));
    }
    Ok(out)
}

/// The plain object both tile feeds (heat map, robot map) hand the page: `{ version, cell_mm,
/// tile_cells, count, cols: Int32Array, rows: Int32Array, rgba: Uint8ClampedArray }`.
fn tile_batch(
    version: u64,
    cell_mm: f64,
    tile_cells: usize,
    cols: Vec<i32>,
    rows: Vec<i32>,
    rgba: Vec<u8>,
) -> JsValue {
    let obj: JsValue = PlainObject::new().into();
    set(&obj, "version", JsValue::from_f64(version as f64));
    set(&obj, "cell_mm", JsValue::from_f64(cell_mm));
    set(&obj, "tile_cells", JsValue::from_f64(tile_cells as f64));
    set(&obj, "count", JsValue::from_f64(cols.len() as f64));
    set(&obj, "cols", JsValue::from(cols));
    set(&obj, "rows", JsValue::from(rows));
    set(&obj, "rgba", JsValue::from(Clamped(rgba)));
    obj
}
