//! Bindings for the Task Editor, the Settings Editor and the viewport's Nav Point tool.
//!
//! Two halves: methods on the worker's `Core` (an extra `impl Core` block: the live task manager
//! and the running configuration), and free functions over a fresh `config::Config` so the page
//! can validate and persist settings, and preview a navigation curve, while no robot is connected.
//! Queuing tasks (`add_task`, `remove_task`, start/stop/clear) is h/control's, in wasm/core.rs.
//! The logic sits in plain functions returning `Result<_, String>` so it is tested natively; the
//! `#[wasm_bindgen]` wrappers only turn the message into a `JsError`.

use super::core::Core;
use emss_engine::config::{self, Config, Value};
use emss_engine::geometry::Pose;
use emss_engine::navigation::WheelSplines;
use emss_engine::registry;
use nalgebra::Vector2;
use serde::Serialize;
use wasm_bindgen::prelude::*;

fn js(e: String) -> JsError {
    JsError::new(&e)
}

fn points_text(name: &str, points: &[serde_json::Value]) -> Result<String, String> {
    let mut parts = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let xy = p
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
        let (x, y) = xy.ok_or_else(|| {
            format!(
                "task parameter {name}: point {} is {p}, expected [x_mm, y_mm]",
                i + 1
            )
        })?;
        parts.push(format!("{x},{y}"));
    }
    Ok(parts.join(";"))
}

/// A value's JSON text from its editor text, validated against the schema (the core's message).
pub fn parse_setting(key: &str, text: &str) -> Result<Value, String> {
    let spec = config::spec(key)
        .ok_or_else(|| config::ConfigError::UnknownKey { key: key.into() }.to_string())?;
    spec.parse(text).map_err(|e| e.to_string())
}

fn one_setting_json(key: &str, v: &Value) -> String {
    let mut m = serde_json::Map::new();
    m.insert(key.to_string(), serde_json::to_value(v).unwrap_or_default());
    serde_json::Value::Object(m).to_string()
}

/// The given keys' normalised values from `cfg`, as a `{ key: value }` JSON object.
fn subset_json(cfg: &Config, keys_in: impl IntoIterator<Item = String>) -> String {
    let mut m = serde_json::Map::new();
    for k in keys_in {
        if let Some(v) = cfg.get(&k) {
            m.insert(k, serde_json::to_value(v).unwrap_or_default());
        }
    }
    serde_json::Value::Object(m).to_string()
}

/// Validates a `{ key: value }` import all-or-nothing; returns the normalised subset.
pub fn validate_settings_json(json: &str) -> Result<String, String> {
    let mut cfg = Config::new();
    cfg.import_json(json).map_err(|e| e.to_string())?;
    let v: serde_json::Value = serde_json::from_str(json).map_err(|e| e.to_string())?;
    let keys_in = v
        .as_object()
        .map(|o| o.keys().cloned().collect::<Vec<_>>())
        .unwrap_or_default();
    Ok(subset_json(&cfg, keys_in))
}

/// Validates a report-style `KEY=VALUE` file all-or-nothing; returns the normalised `{ key: value }`
/// of the keys it named (report names translated to the schema's keys).
pub fn validate_key_values(text: &str) -> Result<String, String> {
    let mut cfg = Config::new();
    cfg.import_key_values(text).map_err(|e| e.to_string())?;
    // The import accepted every line, so each non-comment line names a known setting.
    let named = text
        .lines()
        .map(str::trim)
        .filter(|l| {
            !(l.is_empty() || l.starts_with('#') || l.starts_with(';') || l.starts_with('['))
        })
        .filter_map(|l| {
            l.split_once('=')
                .and_then(|(k, _)| config::spec_by_any_name(k))
                .map(|s| s.key.to_string())
        });
    Ok(subset_json(&cfg, named))
}

/// `nav_preview_json`'s answer: the curve and the two wheel curves as `[x_mm, y_mm]` samples (all empty,
/// and no top wheel speed, for no points).
#[derive(Serialize, Default)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct NavPreview {
    pub curve: Vec<[f64; 2]>,
    pub left: Vec<[f64; 2]>,
    pub right: Vec<[f64; 2]>,
    pub path_length_mm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(test, ts(optional))]
    pub max_wheel_speed_mm_s: Option<f64>,
}

/// The navigation curve the Spline Navigation task would plan from `start` through `points`, with
/// the settings `overrides` (the same mapping of settings as the task's own).
pub fn nav_preview(
    points: &[Vector2<f64>],
    start: Option<Pose>,
    cfg: &Config,
) -> Result<String, String> {
    if points.is_empty() {
        return serde_json::to_string(&NavPreview::default()).map_err(|e| e.to_string());
    }
    let settings = emss_engine::tasks::spline_navigation::navigation_settings(cfg, None, start);
    let ws = WheelSplines::build(points, settings).map_err(|e| format!("navigation curve: {e}"))?;
    let xy = |v: Vec<Vector2<f64>>| v.into_iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let preview = NavPreview {
        curve: xy(ws.curve_samples(24)),
        left: xy(ws.left_curve_samples(20.0)),
        right: xy(ws.right_curve_samples(20.0)),
        path_length_mm: ws.path_length_mm(),
        max_wheel_speed_mm_s: Some(ws.max_wheel_speed_mm_s()),
    };
    serde_json::to_string(&preview).map_err(|e| e.to_string())
}

fn parse_points_json(points_json: &str) -> Result<Vec<Vector2<f64>>, String> {
    let v: serde_json::Value = serde_json::from_str(points_json)
        .map_err(|e| format!("nav points are not valid JSON: {e}"))?;
    let arr = v
        .as_array()
        .ok_or("nav points must be an array of [x_mm, y_mm]")?;
    let text = points_text("nav", arr)?;
    registry::parse_points(&text).map_err(|e| e.to_string())
}

fn parse_pose_json(pose_json: &str) -> Result<Option<Pose>, String> {
    if pose_json.trim().is_empty() || pose_json.trim() == "null" {
        return Ok(None);
    }
    let p: Pose =
        serde_json::from_str(pose_json).map_err(|e| format!("start pose {pose_json}: {e}"))?;
    if !(p.x_mm.is_finite() && p.y_mm.is_finite() && p.heading_deg.is_finite()) {
        return Err(format!("start pose {pose_json} is not finite"));
    }
    Ok(Some(p))
}

// ---- free functions: the page's side, no robot needed ------------------------------------------

/// Every task with its parameter schema (name, unit, kind with range/choices, default).
#[wasm_bindgen]
pub fn task_specs_json() -> String {
    registry::specs_json()
}

/// The settings schema with each default as `value` and the allowed range as text.
#[wasm_bindgen]
pub fn settings_schema_json() -> String {
    Config::new().schema_json()
}

/// One setting from the editor's text: the normalised value as JSON, or the core's message.
#[wasm_bindgen]
pub fn settings_parse_value(key: &str, text: &str) -> Result<String, JsError> {
    let v = parse_setting(key, text).map_err(js)?;
    Ok(serde_json::to_string(&v).unwrap_or_default())
}

/// Validates a JSON import (all-or-nothing); returns the normalised `{ key: value }`.
#[wasm_bindgen]
pub fn settings_validate_json(json: &str) -> Result<String, JsError> {
    validate_settings_json(json).map_err(js)
}

/// Validates a report-style `KEY=VALUE` import (all-or-nothing); returns `{ key: value }`.
#[wasm_bindgen]
pub fn settings_validate_key_values(text: &str) -> Result<String, JsError> {
    validate_key_values(text).map_err(js)
}

/// `KEY=VALUE` export of `{ key: value }` overrides on top of the defaults.
#[wasm_bindgen]
pub fn settings_export_key_values(json: &str) -> Result<String, JsError> {
    let mut cfg = Config::new();
    cfg.import_json(json).map_err(|e| js(e.to_string()))?;
    Ok(cfg.export_key_values())
}

/// The navigation curve preview: `points_json` `[[x_mm, y_mm], …]`, `pose_json` the robot's tracked
/// pose or "null", `settings_json` the user's `{ key: value }` overrides.
#[wasm_bindgen]
pub fn nav_preview_json(
    points_json: &str,
    pose_json: &str,
    settings_json: &str,
) -> Result<String, JsError> {
    let points = parse_points_json(points_json).map_err(js)?;
    let start = parse_pose_json(pose_json).map_err(js)?;
    let mut cfg = Config::new();
    if !settings_json.trim().is_empty() {
        cfg.import_json(settings_json)
            .map_err(|e| js(e.to_string()))?;
    }
    nav_preview(&points, start, &cfg).map_err(js)
}

// ---- the worker's Core: live task manager and configuration -------------------------------------

#[wasm_bindgen]
impl Core {
    // add_task, remove_task, start/stop/clear_tasks and tasks_json are in wasm/core.rs (h/control).

    /// Moves a task to `index` in the queue (0 = first).
    pub fn move_task(&mut self, id: f64, index: u32) -> bool {
        self.brain_mut()
            .tasks_mut()
            .move_to(id.max(0.0) as u64, index as usize)
    }

    /// Whether the manager is on (the next Waiting task starts by itself).
    pub fn tasks_active(&self) -> bool {
        self.brain().tasks().is_active()
    }

    /// Sets one setting from its text form; the running core re-derives its components' tuning.
    /// Returns the normalised value as JSON; on error nothing changes and the message says why.
    pub fn set_setting(&mut self, key: &str, text: &str) -> Result<String, JsError> {
        let v = parse_setting(key, text).map_err(js)?;
        self.brain_mut()
            .import_settings_json(&one_setting_json(key, &v))
            .map_err(|e| js(e.to_string()))?;
        Ok(serde_json::to_string(&v).unwrap_or_default())
    }

    /// Back to the schema's defaults (every key), applied to the running core.
    pub fn reset_all_settings(&mut self) -> Result<(), JsError> {
        let defaults = Config::new().to_json();
        self.brain_mut()
            .import_settings_json(&defaults)
            .map(|_| ())
            .map_err(|e| js(e.to_string()))
    }

}

#[cfg(test)]
mod tests {
    use super::*;
    use emss_engine::config::keys;

    #[test]
    fn setting_text_is_validated_with_the_core_message() {
        let key = keys::FLUID_SPEED_MM_S.name();
        let spec = config::spec(key).unwrap();
        let config::Kind::Float { max, .. } = spec.kind else {
            panic!("{key} is a float setting")
        };
        let over = format!("{}", max + 1.0);
        let e = parse_setting(key, &over).unwrap_err();
        assert!(
            e.contains(key) && e.contains(&over) && e.contains(&spec.allowed()),
            "{e}"
        );
        assert!(parse_setting("no.such_key", "1")
            .unwrap_err()
            .contains("no.such_key"));
        assert_eq!(parse_setting(key, "250").unwrap(), Value::Float(250.0));
    }

    #[test]
    fn json_import_is_all_or_nothing_and_normalised() {
        let ok =
            validate_settings_json(&format!(r#"{{"{}": 300}}"#, keys::FLUID_SPEED_MM_S)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&ok).unwrap();
        assert_eq!(v[keys::FLUID_SPEED_MM_S.name()], 300.0);
        assert_eq!(v.as_object().unwrap().len(), 1);
        let bad = format!(
            r#"{{"{}": 300, "{}": -5}}"#,
            keys::FLUID_SPEED_MM_S,
            keys::CONTROLLER_WATCHDOG_MS
        );
        let e = validate_settings_json(&bad).unwrap_err();
        assert!(
            e.contains("nothing was changed") && e.contains(keys::CONTROLLER_WATCHDOG_MS.name()),
            "{e}"
        );
        assert!(validate_settings_json("not json")
            .unwrap_err()
            .contains("not valid JSON"));
    }

    #[test]
    fn key_value_import_translates_report_names_and_refuses_a_bad_line() {
        let spec = config::Config::schema()
            .iter()
            .find(|s| !s.report_name.is_empty() && matches!(s.kind, config::Kind::Bool))
            .unwrap();
        let text = format!(
            "# a report config\n[section]\n{}=true\n",
            spec.report_name.replace(' ', "_")
        );
        let v: serde_json::Value =
            serde_json::from_str(&validate_key_values(&text).unwrap()).unwrap();
        assert_eq!(v[spec.key], true, "{v}");
        let e = validate_key_values(&format!("{text}garbage line\n")).unwrap_err();
        assert!(e.contains("line 4") && e.contains("KEY=VALUE"), "{e}");
    }

    #[test]
    fn nav_preview_passes_through_every_point_and_ends_at_the_last() {
        let pts = vec![
            Vector2::new(1000.0, 0.0),
            Vector2::new(2000.0, 1000.0),
            Vector2::new(3000.0, 0.0),
        ];
        let start = Pose {
            x_mm: 0.0,
            y_mm: 0.0,
            heading_deg: 0.0,
        };
        let v: serde_json::Value =
            serde_json::from_str(&nav_preview(&pts, Some(start), &Config::new()).unwrap()).unwrap();
        let curve: Vec<[f64; 2]> = serde_json::from_value(v["curve"].clone()).unwrap();
        let near = |p: &Vector2<f64>| {
            curve
                .iter()
                .map(|c| ((c[0] - p.x).powi(2) + (c[1] - p.y).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min)
        };
        for p in &pts {
            assert!(near(p) < 1.0, "curve misses {p:?} by {} mm", near(p));
        }
        let last = curve.last().unwrap();
        assert!((last[0] - 3000.0).abs() < 1e-6 && last[1].abs() < 1e-6);
        // At least as long as the straight chords 0 → 1000 → (2000,1000) → 3000.
        let chords = 1000.0 + 2.0 * (2.0f64).sqrt() * 1000.0;
        assert!(v["path_length_mm"].as_f64().unwrap() >= chords - 1.0);
        assert!(nav_preview(&[], None, &Config::new())
            .unwrap()
            .contains("\"curve\":[]"));
        assert!(parse_points_json("[[1,2],[3]]")
            .unwrap_err()
            .contains("point 2"));
    }
}
