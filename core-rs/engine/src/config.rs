//! Core configuration (report 5.3.10): one typed schema for every setting the core reads.
//!
//! The report kept its constants in `emssCore.config` as untyped `KEY=VALUE` lines read through
//! `intSetting(key)`, `boolSetting(key)`… Here every setting has a schema entry (group, key, default,
//! unit, allowed range or choices, one-line description, and the report's own name), every change is
//! validated against it, and an invalid value never reaches the running core. The same schema drives
//! the Settings Editor, JSON export/import and the report-style `KEY=VALUE` import.

use crate::odometry_error::CalibrationKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// A setting's value. `Choice` values are stored as `Text`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(String),
}

/// What a setting may hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Kind {
    Bool,
    Int { min: i64, max: i64 },
    Float { min: f64, max: f64 },
    Choice { choices: &'static [&'static str] },
    Text { max_len: usize },
}

/// One schema entry.
#[derive(Debug, Clone, Serialize)]
pub struct SettingSpec {
    pub group: &'static str,
    pub key: &'static str,
    /// The report's name for it (5.3.10), or "" for settings the report did not have.
    pub report_name: &'static str,
    pub unit: &'static str,
    pub kind: Kind,
    pub default: DefaultValue,
    pub description: &'static str,
}

/// A default, kept `const`-constructible so the schema is one static table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum DefaultValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(&'static str),
}

impl DefaultValue {
    pub fn to_value(self) -> Value {
        match self {
            DefaultValue::Bool(b) => Value::Bool(b),
            DefaultValue::Int(i) => Value::Int(i),
            DefaultValue::Float(f) => Value::Float(f),
            DefaultValue::Text(t) => Value::Text(t.to_string()),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    #[error("unknown setting {key:?} (not in the core's configuration schema)")]
    UnknownKey { key: String },
    #[error("setting {key}: value {value} is outside the allowed range {allowed}")]
    OutOfRange { key: String, value: String, allowed: String },
    #[error("setting {key}: value {value} has the wrong type, expected {expected}")]
    WrongType { key: String, value: String, expected: String },
    #[error("import failed, nothing was changed: {reason}")]
    Import { reason: String },
}

impl SettingSpec {
    /// The allowed range/choices as text, for messages and the editor.
    pub fn allowed(&self) -> String {
        match self.kind {
            Kind::Bool => "true | false".to_string(),
            Kind::Int { min, max } => format!("[{min}, {max}] {}", self.unit).trim_end().to_string(),
            Kind::Float { min, max } => format!("[{min}, {max}] {}", self.unit).trim_end().to_string(),
            Kind::Choice { choices } => choices.join(" | "),
            Kind::Text { max_len } => format!("text of at most {max_len} characters"),
        }
    }

    /// Validates (and normalises: an integer given for a float setting becomes a float) a value.
    pub fn check(&self, value: &Value) -> Result<Value, ConfigError> {
        let wrong = |expected: &str| ConfigError::WrongType {
            key: self.key.to_string(),
            value: value_text(value),
            expected: expected.to_string(),
        };
        let out_of_range = || ConfigError::OutOfRange {
            key: self.key.to_string(),
            value: value_text(value),
            allowed: self.allowed(),
        };
        match (self.kind, value) {
            (Kind::Bool, Value::Bool(b)) => Ok(Value::Bool(*b)),
            (Kind::Bool, _) => Err(wrong("true or false")),
            (Kind::Int { min, max }, Value::Int(i)) => {
                if *i >= min && *i <= max {
                    Ok(Value::Int(*i))
                } else {
                    Err(out_of_range())
                }
            }
            // A whole float (e.g. 100.0 from JSON) is accepted for an integer setting.
            (Kind::Int { .. }, Value::Float(f)) if f.fract() == 0.0 && f.abs() < 9.0e15 => {
                self.check(&Value::Int(*f as i64))
            }
            (Kind::Int { .. }, _) => Err(wrong("an integer")),
            (Kind::Float { min, max }, Value::Float(f)) => {
                if f.is_finite() && *f >= min && *f <= max {
                    Ok(Value::Float(*f))
                } else {
                    Err(out_of_range())
                }
            }
            (Kind::Float { .. }, Value::Int(i)) => self.check(&Value::Float(*i as f64)),
            (Kind::Float { .. }, _) => Err(wrong("a number")),
            (Kind::Choice { choices }, Value::Text(t)) => {
                if choices.contains(&t.as_str()) {
                    Ok(Value::Text(t.clone()))
                } else {
                    Err(out_of_range())
                }
            }
            (Kind::Choice { .. }, _) => Err(wrong("one of the listed choices")),
            (Kind::Text { max_len }, Value::Text(t)) => {
                if t.chars().count() <= max_len {
                    Ok(Value::Text(t.clone()))
                } else {
                    Err(out_of_range())
                }
            }
            (Kind::Text { .. }, _) => Err(wrong("text")),
        }
    }

    /// Parses the text form used by `KEY=VALUE` files and the editor's text field.
    pub fn parse(&self, text: &str) -> Result<Value, ConfigError> {
        let t = text.trim();
        let wrong = |expected: &str| ConfigError::WrongType {
            key: self.key.to_string(),
            value: format!("{t:?}"),
            expected: expected.to_string(),
        };
        let v = match self.kind {
            Kind::Bool => match t.to_ascii_lowercase().as_str() {
                "true" | "1" | "yes" | "on" => Value::Bool(true),
                "false" | "0" | "no" | "off" => Value::Bool(false),
                _ => return Err(wrong("true or false")),
            },
            Kind::Int { .. } => match t.parse::<i64>() {
                Ok(i) => Value::Int(i),
                Err(_) => match t.parse::<f64>() {
                    Ok(f) if f.fract() == 0.0 => Value::Float(f),
                    _ => return Err(wrong("an integer")),
                },
            },
            Kind::Float { .. } => match t.parse::<f64>() {
                Ok(f) => Value::Float(f),
                Err(_) => return Err(wrong("a number")),
            },
            Kind::Choice { .. } | Kind::Text { .. } => Value::Text(t.to_string()),
        };
        self.check(&v)
    }
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Bool(b) => b.to_string(),
        Value::Int(i) => i.to_string(),
        Value::Float(f) => f.to_string(),
        Value::Text(t) => format!("{t:?}"),
    }
}

/// Setting keys the core reads, as constants so a typo is a compile error (and a test checks every
/// constant is in the schema).
pub mod keys {
    pub const CONTROLLER_STOP_REQUEST_INTERVAL_MS: &str = "controller.stop_request_interval_ms";
    pub const CONTROLLER_WATCHDOG_MS: &str = "controller.watchdog_ms";
    pub const BLOCK_ANGLE_DEG: &str = "block_drive.angle_deg";
    pub const BLOCK_DISTANCE_MM: &str = "block_drive.distance_mm";
    pub const BLOCK_INTERVAL_MS: &str = "block_drive.interval_ms";
    pub const BLOCK_SPEED_MM_S: &str = "block_drive.speed_mm_s";
    pub const BLOCK_SLOW_START: &str = "block_drive.slow_start";
    pub const FLUID_INTERVAL_MS: &str = "fluid_drive.interval_ms";
    pub const FLUID_SPEED_MM_S: &str = "fluid_drive.speed_mm_s";
    pub const EMSS_INTERVAL_MS: &str = "emss_controller.interval_ms";
    pub const EMSS_MOVEMENT_ACCURACY_MM: &str = "emss_controller.movement_accuracy_mm";
    pub const EMSS_IR_CUTOFF_MM: &str = "emss_controller.ir_cutoff_mm";
    pub const EMSS_SPEED_MM_S: &str = "emss_controller.speed_mm_s";
    pub const EMSS_EMERGENCY_STOP_ENABLED: &str = "emss_controller.emergency_stop_enabled";
    pub const EMSS_IR_EMERGENCY_STOP_BUFFER_MM: &str = "emss_controller.ir_emergency_stop_buffer_mm";
    pub const EMSS_WAIT_FOR_EVENT_DELAY_MS: &str = "emss_controller.wait_for_event_delay_ms";
    pub const EMULATOR_INTERVAL_MS: &str = "emulator.interval_ms";
    pub const EMULATOR_SPEED_MM_S: &str = "emulator.speed_mm_s";
    pub const EMULATOR_ANGLE_FROM_ROTATIONAL_SPEED: &str = "emulator.angle_from_rotational_speed";
    pub const EMULATOR_NOISE: &str = "emulator.noise";
    pub const EMULATOR_SEED: &str = "emulator.seed";
    pub const DISCOVERY_INTERVAL_MS: &str = "discovery.interval_ms";
    pub const DISCOVERY_DETOUR_ANGLE_DEG: &str = "discovery.detour_angle_deg";
    pub const DISCOVERY_RANGE_MM: &str = "discovery.range_mm";
    pub const DISCOVERY_SWEEP_ANGLE_DEG: &str = "discovery.sweep_angle_deg";
    pub const DISCOVERY_SPEED_MM_S: &str = "discovery.speed_mm_s";
    pub const DISCOVERY_TURN_SPEED_MM_S: &str = "discovery.turn_speed_mm_s";
    pub const DISCOVERY_BACKUP_MM: &str = "discovery.backup_mm";
    pub const SPLINE_DISCOVERY_INTERVAL_MS: &str = "spline_discovery.interval_ms";
    pub const SPLINE_DISCOVERY_DETOUR_ANGLE_DEG: &str = "spline_discovery.detour_angle_deg";
    pub const SPLINE_DISCOVERY_GRID_SIZE_MM: &str = "spline_discovery.exploration_grid_size_mm";
    pub const SPLINE_DISCOVERY_SWEEP_ANGLE_DEG: &str = "spline_discovery.sweep_angle_deg";
    pub const SPLINE_DISCOVERY_RANGE_MM: &str = "spline_discovery.range_mm";
    pub const SPLINE_DISCOVERY_REL_HEIGHT_MM: &str = "spline_discovery.relative_exploration_height_mm";
    pub const SPLINE_DISCOVERY_REL_WIDTH_MM: &str = "spline_discovery.relative_exploration_width_mm";
    pub const SPLINE_DISCOVERY_CUT_LEVEL: &str = "spline_discovery.terrain_cut_level";
    pub const SPLINE_DISCOVERY_MAX_HEIGHT: &str = "spline_discovery.terrain_max_height";
    pub const SPLINE_DISCOVERY_UNKNOWN_HEIGHT: &str = "spline_discovery.terrain_unknown_height";
    pub const SPLINE_DISCOVERY_CUT_POINT_DISTANCE_MM: &str = "spline_discovery.cut_point_distance_mm";
    pub const SPLINE_NAV_INTERVAL_MS: &str = "spline_navigation.interval_ms";
    pub const SPLINE_NAV_RESET_WHEN_DONE: &str = "spline_navigation.reset_nav_points_when_done";
    pub const SPLINE_NAV_ALIGN: &str = "spline_navigation.align_robot_with_spline";
    pub const SPLINE_NAV_CRITICAL_AREA_MM: &str = "spline_navigation.critical_area_distance_mm";
    pub const SPLINE_NAV_ALIGN_SPEED_MM_S: &str = "spline_navigation.align_speed_mm_s";
    pub const SPLINE_NAV_REPLAN: &str = "spline_navigation.replan_around_obstacles";
    pub const TEST_MOVE_INTERVAL_MS: &str = "test_move.interval_ms";
    pub const TEST_MOVE_SPEED_MM_S: &str = "test_move.speed_mm_s";
    pub const TEST_MOVE_SIZE_MM: &str = "test_move.size_mm";
    pub const STRAIGHT_PATH_INTERVAL_MS: &str = "straight_path.interval_ms";
    pub const STRAIGHT_PATH_SPEED_MM_S: &str = "straight_path.speed_mm_s";
    pub const STRAIGHT_PATH_TURN_SPEED_MM_S: &str = "straight_path.turn_speed_mm_s";
    pub const STRAIGHT_PATH_ACCURACY_MM: &str = "straight_path.accuracy_mm";
    pub const WEIGHTED_MAX_SPEED_MM_S: &str = "weighted.max_speed_mm_s";
    pub const WEIGHTED_SENSOR_MAX_MM: &str = "weighted.sensor_max_mm";
    pub const WEIGHTED_ARRIVAL_RADIUS_MM: &str = "weighted.arrival_radius_mm";
    pub const TASK_MANAGER_INTERVAL_MS: &str = "task_manager.interval_ms";
    pub const HEAT_OPEN_AREA_COLOR: &str = "heat_map.open_area_color";
    pub const HEAT_COLLISION_AREA_COLOR: &str = "heat_map.collision_area_color";
    pub const HEAT_OPACITY_PERCENT: &str = "heat_map.heat_opacity_percent";
    pub const HEAT_SIZE_MM: &str = "heat_map.heat_size_mm";
    pub const HEAT_OPACITY_COLLISION: &str = "heat_map.register_opacity_collision";
    pub const HEAT_OPACITY_OBJECT: &str = "heat_map.register_opacity_object";
    pub const HEAT_OPACITY_OPEN_AREA: &str = "heat_map.register_opacity_open_area";
    pub const HEAT_SPOT_SIZE_MM: &str = "heat_map.spot_size_mm";
    pub const PHYSICAL_MAP_FILE: &str = "physical_map.file";
    pub const PHYSICAL_MAP_MM_PER_PX: &str = "physical_map.mm_per_px";
    pub const NAV_INTERVAL_MS: &str = "navigation.interval_ms";
    pub const NAV_WHEEL_KERNEL: &str = "navigation.wheel_spline_kernel";
    pub const NAV_POINTS_KERNEL: &str = "navigation.nav_points_spline_kernel";
    pub const NAV_TARGET_SPEED_MM_S: &str = "navigation.target_speed_mm_s";
    pub const NAV_DYNAMIC_INTERVAL: &str = "navigation.dynamic_interval_enabled";
    pub const NAV_DYNAMIC_INTERVAL_FLEX_MS: &str = "navigation.dynamic_interval_flexibility_ms";
    pub const NAV_AUTO_START_POINTS: &str = "navigation.auto_add_starting_nav_points";
    pub const NAV_DYNAMIC_NODE_ADJUST: &str = "navigation.dynamic_spline_node_adjust";
    pub const NAV_CHORD_LENGTH: &str = "navigation.chord_length_parameter";
    pub const ROBOT_WHEEL_OFFSET_MM: &str = "robot.wheel_offset_mm";
    pub const ROBOT_RADIUS_MM: &str = "robot.radius_mm";
    pub const ROBOT_START_X_MM: &str = "robot.start_x_mm";
    pub const ROBOT_START_Y_MM: &str = "robot.start_y_mm";
    pub const ROBOT_START_HEADING_DEG: &str = "robot.start_heading_deg";
    pub const ROBOT_BUMPER_OFFSET_MM: &str = "robot.bumper_collision_offset_mm";
    pub const ROBOT_MAX_WHEEL_SPEED_MM_S: &str = "robot.max_wheel_speed_mm_s";
    pub const TRACKER_KIND: &str = "tracker.kind";
    pub const TRACKER_CALIBRATION: &str = "tracker.odometry_calibration";
    pub const GENERAL_MOVEMENT_SCALE: &str = "general.movement_scale";
    pub const GENERAL_GRID_SIZE_MM: &str = "general.grid_size_mm";
    pub const GENERAL_MAP_HEIGHT_MM: &str = "general.map_height_mm";
    pub const GENERAL_MAP_WIDTH_MM: &str = "general.map_width_mm";
    pub const GENERAL_TERRAIN_RAISE_INCREMENT: &str = "general.terrain_raise_lower_increment";
    pub const GENERAL_TERRAIN_RAISE_SIZE: &str = "general.terrain_raise_lower_size";
}

use keys::*;
use DefaultValue as D;

const fn int(min: i64, max: i64) -> Kind {
    Kind::Int { min, max }
}
const fn float(min: f64, max: f64) -> Kind {
    Kind::Float { min, max }
}
const KERNELS: &[&str] = &["natural", "clamped", "catmull-rom"];

macro_rules! s {
    ($g:expr, $k:expr, $r:expr, $u:expr, $kind:expr, $d:expr, $desc:expr) => {
        SettingSpec { group: $g, key: $k, report_name: $r, unit: $u, kind: $kind, default: $d, description: $desc }
    };
}

/// The schema, grouped as report 5.3.10 (plus a few settings the report did not have, with
/// `report_name` empty). Defaults: the report's where it gives one, otherwise chosen for the Create
/// (speed limit ±500 mm/s, 15 ms sensor stream, 258 mm wheel base).
pub static SCHEMA: &[SettingSpec] = &[
    s!("controller", CONTROLLER_STOP_REQUEST_INTERVAL_MS, "CONTROLLER_STOP_REQUEST_INTERVAL", "ms", int(0, 5000), D::Int(100), "How long the controller waits after a stop is requested"),
    s!("controller", CONTROLLER_WATCHDOG_MS, "", "ms", int(50, 10000), D::Int(200), "Stop the robot when no sensor frame or tick arrived for this long"),
    s!("block_drive", BLOCK_ANGLE_DEG, "BLOCKDRIVECONTROLLER_ANGLE", "deg", float(-3600.0, 3600.0), D::Float(90.0), "Default angle to turn"),
    s!("block_drive", BLOCK_DISTANCE_MM, "BLOCKDRIVECONTROLLER_DISTANCE", "mm", float(-100000.0, 100000.0), D::Float(1000.0), "Default distance to move"),
    s!("block_drive", BLOCK_INTERVAL_MS, "BLOCKDRIVECONTROLLER_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("block_drive", BLOCK_SPEED_MM_S, "BLOCKDRIVECONTROLLER_SPEED", "mm/s", float(20.0, 500.0), D::Float(200.0), "Default speed"),
    s!("block_drive", BLOCK_SLOW_START, "", "", Kind::Choice { choices: &["off", "linear", "square"] }, D::Text("off"), "Ramp the speed up linearly or squarely at the start of a block move"),
    s!("fluid_drive", FLUID_INTERVAL_MS, "FLUIDDRIVECONTROLLER_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("fluid_drive", FLUID_SPEED_MM_S, "FLUIDDRIVECONTROLLER_SPEED", "mm/s", float(20.0, 500.0), D::Float(300.0), "Speed at full joystick deflection"),
    s!("emss_controller", EMSS_INTERVAL_MS, "EMSSCONTROLLER_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("emss_controller", EMSS_MOVEMENT_ACCURACY_MM, "EMSSCONTROLLER_MOVEMENT_ACCURACY", "mm", float(0.0, 500.0), D::Float(10.0), "Tolerance within which a movement counts as done"),
    s!("emss_controller", EMSS_IR_CUTOFF_MM, "EMSSCONTROLLER_SHARP_IR_SENSOR_CUTOFF_VALUE", "mm", float(100.0, 1500.0), D::Float(800.0), "Maximum distance the IR range finder reports"),
    s!("emss_controller", EMSS_SPEED_MM_S, "EMSSCONTROLLER_SPEED", "mm/s", float(20.0, 500.0), D::Float(200.0), "Movement speed"),
    s!("emss_controller", EMSS_EMERGENCY_STOP_ENABLED, "EMSSCONTROLLER_EMERGENCY_STOP_ENABLED", "", Kind::Bool, D::Bool(true), "Stop immediately on a bump or an IR obstacle inside the buffer"),
    s!("emss_controller", EMSS_IR_EMERGENCY_STOP_BUFFER_MM, "EMSSCONTROLLER_SHARP_IR_SENSOR_EMERGENCYSTOP_BUFFER_MM", "mm", float(0.0, 1000.0), D::Float(100.0), "IR distance below which the emergency stop triggers"),
    s!("emss_controller", EMSS_WAIT_FOR_EVENT_DELAY_MS, "EMSSCONTROLLER_WAIT_FOR_EVENT_INTERVAL_DELAY", "ms", int(0, 10000), D::Int(15), "Time the controller waits for an event"),
    s!("emulator", EMULATOR_INTERVAL_MS, "EMULATEDEMSSCONTROLLER_INTERVAL", "ms", int(1, 1000), D::Int(15), "Emulator step (the Create streams a frame every 15 ms)"),
    s!("emulator", EMULATOR_SPEED_MM_S, "EMULATEDEMSSCONTROLLER_SPEED", "mm/s", float(20.0, 500.0), D::Float(200.0), "Default speed"),
    s!("emulator", EMULATOR_ANGLE_FROM_ROTATIONAL_SPEED, "EMULATEDEMSSCONTROLLER_CALCULATE_ANGLE_BASED_ON_ROTATIONAL_SPEED", "", Kind::Bool, D::Bool(false), "Emulate the angle packet from the rotational speed (the report's getAngle() variant)"),
    s!("emulator", EMULATOR_NOISE, "", "", Kind::Bool, D::Bool(true), "Add the odometry error of table 7-1 to the emulated sensors"),
    s!("emulator", EMULATOR_SEED, "", "", int(0, u32::MAX as i64), D::Int(1), "Seed of the emulator's noise generator"),
    s!("discovery", DISCOVERY_INTERVAL_MS, "DISCOVERYTASK_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("discovery", DISCOVERY_DETOUR_ANGLE_DEG, "DISCOVERYTASK_DETOUR_ANGLE", "deg", float(5.0, 180.0), D::Float(45.0), "Angle to turn when an obstacle is detected"),
    s!("discovery", DISCOVERY_RANGE_MM, "DISCOVERYTASK_RANGE_MM", "mm", float(50.0, 800.0), D::Float(300.0), "Distance ahead within which an IR reading counts as an obstacle"),
    s!("discovery", DISCOVERY_SWEEP_ANGLE_DEG, "DISCOVERYTASK_SWEEP_ANGLE", "deg", float(0.0, 180.0), D::Float(30.0), "Angle to scan for obstacles"),
    s!("discovery", DISCOVERY_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(200.0), "Straight-ahead speed"),
    s!("discovery", DISCOVERY_TURN_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(100.0), "Wheel speed while turning away"),
    s!("discovery", DISCOVERY_BACKUP_MM, "", "mm", float(0.0, 500.0), D::Float(50.0), "Distance to back off after a bump before turning"),
    s!("spline_discovery", SPLINE_DISCOVERY_INTERVAL_MS, "SPLINEDISCOVERYTASK_INTERVAL", "ms", int(15, 1000), D::Int(100), "Interval between commands"),
    s!("spline_discovery", SPLINE_DISCOVERY_DETOUR_ANGLE_DEG, "SPLINEDISCOVERYTASK_DETOUR_ANGLE", "deg", float(5.0, 180.0), D::Float(90.0), "Angle to turn when an obstacle is detected (90: turn to run along the wall)"),
    s!("spline_discovery", SPLINE_DISCOVERY_GRID_SIZE_MM, "SPLINEDISCOVERYTASK_EXPLORATION_MAP_GRID_SIZE", "mm", float(20.0, 1000.0), D::Float(100.0), "Cell size of the exploration map"),
    s!("spline_discovery", SPLINE_DISCOVERY_SWEEP_ANGLE_DEG, "SPLINEDISCOVERYTASK_SWEEP_ANGLE", "deg", float(0.0, 180.0), D::Float(30.0), "Angle to scan for obstacles"),
    s!("spline_discovery", SPLINE_DISCOVERY_RANGE_MM, "SPLINEDISCOVERYTASK_RANGE_MM", "mm", float(50.0, 800.0), D::Float(300.0), "Distance ahead scanned for obstacles"),
    s!("spline_discovery", SPLINE_DISCOVERY_REL_HEIGHT_MM, "SPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_HEIGHT_MM", "mm", float(500.0, 50000.0), D::Float(16000.0), "Height of the local exploration map centred on the robot (16 m: a whole flat, so the plan is not blind beyond a small room)"),
    s!("spline_discovery", SPLINE_DISCOVERY_REL_WIDTH_MM, "SPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_WIDTH_MM", "mm", float(500.0, 50000.0), D::Float(16000.0), "Width of the local exploration map centred on the robot (16 m: a whole flat, so the plan is not blind beyond a small room)"),
    s!("spline_discovery", SPLINE_DISCOVERY_CUT_LEVEL, "SPLINEDISCOVERYTASK_TERRAIN_CUT_LEVEL", "steps", int(1, 10000), D::Int(3), "Height of the terrain cut points, in flood steps (cells) from the known area; lowered when it gives too few points"),
    s!("spline_discovery", SPLINE_DISCOVERY_MAX_HEIGHT, "SPLINEDISCOVERYTASK_TERRAIN_MAP_MAX_HEIGHT", "steps", int(1, 10000), D::Int(60), "Maximum height of the terrain points, in flood steps (cells); the flood caps here"),
    s!("spline_discovery", SPLINE_DISCOVERY_UNKNOWN_HEIGHT, "SPLINEDISCOVERYTASK_TERRAIN_UNKNOWN_HEIGHT", "", float(0.0, 1000.0), D::Float(0.0), "Height given to unknown cells"),
    s!("spline_discovery", SPLINE_DISCOVERY_CUT_POINT_DISTANCE_MM, "SPLINEDISCOVERYTASK_TERRAIN_CUT_POINT_DISTANCE_MM", "mm", float(10.0, 5000.0), D::Float(300.0), "Minimum distance between two terrain cut points"),
    s!("spline_navigation", SPLINE_NAV_INTERVAL_MS, "SPLINENAVIGATIONTASK_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands (ticks of the wheel splines)"),
    s!("spline_navigation", SPLINE_NAV_RESET_WHEN_DONE, "SPLINENAVIGATIONTASK_RESET_NAV_POINTS_WHEN_DONE", "", Kind::Bool, D::Bool(true), "Delete the navigation points when done (else keep the tick offset)"),
    s!("spline_navigation", SPLINE_NAV_ALIGN, "SPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE", "", Kind::Bool, D::Bool(true), "Turn the robot onto the spline's starting direction before traversal"),
    s!("spline_navigation", SPLINE_NAV_CRITICAL_AREA_MM, "SPLINENAVIGATIONTASK_CRITICAL_AREA_DISTANCE_MM", "mm", float(50.0, 800.0), D::Float(500.0), "IR distance at which an obstacle on the curve triggers a re-plan"),
    s!("spline_navigation", SPLINE_NAV_ALIGN_SPEED_MM_S, "SPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE_SPEED", "mm/s", float(20.0, 500.0), D::Float(100.0), "Wheel speed of the alignment turn"),
    s!("spline_navigation", SPLINE_NAV_REPLAN, "", "", Kind::Bool, D::Bool(true), "Re-plan the curve around an obstacle seen on it"),
    s!("test_move", TEST_MOVE_INTERVAL_MS, "TESTMOVETASK_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("test_move", TEST_MOVE_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(200.0), "Default test-move speed"),
    s!("test_move", TEST_MOVE_SIZE_MM, "", "mm", float(10.0, 10000.0), D::Float(1000.0), "Default test-move size (side, diameter or length)"),
    s!("straight_path", STRAIGHT_PATH_INTERVAL_MS, "STRAIGHTPATHMOVETASK_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between commands"),
    s!("straight_path", STRAIGHT_PATH_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(200.0), "Driving speed"),
    s!("straight_path", STRAIGHT_PATH_TURN_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(100.0), "Wheel speed of the turn toward the target"),
    s!("straight_path", STRAIGHT_PATH_ACCURACY_MM, "", "mm", float(1.0, 200.0), D::Float(5.0), "Distance to the target at which the move is done"),
    s!("weighted", WEIGHTED_MAX_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(250.0), "v_max of the last weight (report 4.5.2)"),
    s!("weighted", WEIGHTED_SENSOR_MAX_MM, "", "mm", float(100.0, 1500.0), D::Float(800.0), "s_max sensor of the collision weight (report 4.5.2)"),
    s!("weighted", WEIGHTED_ARRIVAL_RADIUS_MM, "", "mm", float(5.0, 1000.0), D::Float(60.0), "Distance at which a navigation point counts as reached"),
    s!("task_manager", TASK_MANAGER_INTERVAL_MS, "TASKMANAGER_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval between task ticks"),
    s!("heat_map", HEAT_OPEN_AREA_COLOR, "HEATMAP_OPENAREA_COLOR", "", Kind::Text { max_len: 32 }, D::Text("#00c000"), "Colour of an open-area heat object"),
    s!("heat_map", HEAT_COLLISION_AREA_COLOR, "HEATMAP_COLLISIONAREA_COLOR", "", Kind::Text { max_len: 32 }, D::Text("#e00000"), "Colour of a collision-area heat object"),
    s!("heat_map", HEAT_OPACITY_PERCENT, "HEATMAP_HEAT_OPACITY", "%", float(0.0, 100.0), D::Float(20.0), "Opacity of a heat object"),
    s!("heat_map", HEAT_SIZE_MM, "HEATMAP_HEAT_SIZE", "mm", float(1.0, 2000.0), D::Float(100.0), "Size of a heat object"),
    s!("heat_map", HEAT_OPACITY_COLLISION, "REGISTERHEAT_OPACITY_COLLISION", "%", float(0.0, 100.0), D::Float(40.0), "Opacity of a collision-area object"),
    s!("heat_map", HEAT_OPACITY_OBJECT, "REGISTERHEAT_OPACITY_OBJECT", "%", float(0.0, 100.0), D::Float(30.0), "Opacity of an object"),
    s!("heat_map", HEAT_OPACITY_OPEN_AREA, "REGISTERHEAT_OPACITY_OPENAREA", "%", float(0.0, 100.0), D::Float(10.0), "Opacity of an open-area object"),
    s!("heat_map", HEAT_SPOT_SIZE_MM, "HEAT_SPOT_SIZE_MM", "mm", float(1.0, 2000.0), D::Float(100.0), "Size of a collision or open-area heat spot"),
    s!("physical_map", PHYSICAL_MAP_FILE, "PHYSICALMAP_FILENAME", "", Kind::Text { max_len: 512 }, D::Text("maps/turtlebot3_world.png"), "Path of the physical map image"),
    s!("physical_map", PHYSICAL_MAP_MM_PER_PX, "PHYSICALMAP_SCALE", "mm/px", float(0.1, 1000.0), D::Float(10.0), "Scale of the physical map image"),
    s!("navigation", NAV_INTERVAL_MS, "NAVIGATION_INTERVAL", "ms", int(15, 1000), D::Int(15), "Interval of the wheel-speed ticks"),
    s!("navigation", NAV_WHEEL_KERNEL, "NAVIGATION_WHEEL_SPLINE_KERNEL", "", Kind::Choice { choices: KERNELS }, D::Text("natural"), "Spline kernel of the wheel splines"),
    s!("navigation", NAV_POINTS_KERNEL, "NAVIGATION_NAVPOINTS_SPLINE_KERNEL", "", Kind::Choice { choices: KERNELS }, D::Text("natural"), "Spline kernel of the navigation-point curve"),
    s!("navigation", NAV_TARGET_SPEED_MM_S, "NAVIGATION_TARGET_SPEED_MMPS", "mm/s", float(20.0, 500.0), D::Float(200.0), "Target speed used by the spline calculation"),
    s!("navigation", NAV_DYNAMIC_INTERVAL, "NAVIGATION_DYNAMIC_INTERVAL_ENABLED", "", Kind::Bool, D::Bool(false), "Allow a dynamic interval when querying the wheel speed"),
    s!("navigation", NAV_DYNAMIC_INTERVAL_FLEX_MS, "NAVIGATION_DYNAMIC_INTERVAL_FLEXIBILITY_MS", "ms", int(0, 1000), D::Int(20), "Interval deviation that makes the dynamic mode rebuild the wheel splines"),
    s!("navigation", NAV_AUTO_START_POINTS, "NAVIGATION_AUTOMATICALLY_ADD_STARTING_NAV_POINTS", "", Kind::Bool, D::Bool(true), "Add start points automatically for a smoother spline start"),
    s!("navigation", NAV_DYNAMIC_NODE_ADJUST, "NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST", "", Kind::Bool, D::Bool(true), "Adjust to the robot's tracked pose while traversing the spline"),
    s!("navigation", NAV_CHORD_LENGTH, "", "", Kind::Bool, D::Bool(true), "Parametrise the navigation curve by chord length (else by point index)"),
    s!("robot", ROBOT_WHEEL_OFFSET_MM, "ROBOT_WHEEL_OFFSET_MM", "mm", float(50.0, 300.0), D::Float(129.0), "Distance between a wheel and the robot's centre"),
    s!("robot", ROBOT_RADIUS_MM, "ROBOT_SIZE_MM", "mm", float(50.0, 500.0), D::Float(165.0), "Radius of the robot"),
    s!("robot", ROBOT_START_X_MM, "ROBOT_STARTING_POSITION_X_MM", "mm", float(-1.0e6, 1.0e6), D::Float(0.0), "Start point of the robot in the map (x)"),
    s!("robot", ROBOT_START_Y_MM, "ROBOT_STARTING_POSITION_Y_MM", "mm", float(-1.0e6, 1.0e6), D::Float(0.0), "Start point of the robot in the map (y)"),
    s!("robot", ROBOT_START_HEADING_DEG, "", "deg", float(-180.0, 180.0), D::Float(0.0), "Start heading of the robot"),
    s!("robot", ROBOT_BUMPER_OFFSET_MM, "ROBOT BUMPER_COLLISION_OFFSET_MM", "mm", float(0.0, 500.0), D::Float(165.0), "Distance from the bumper to the robot's centre"),
    s!("robot", ROBOT_MAX_WHEEL_SPEED_MM_S, "", "mm/s", float(20.0, 500.0), D::Float(500.0), "Wheel speed limit (the OI allows ±500 mm/s)"),
    s!("tracker", TRACKER_KIND, "", "", Kind::Choice { choices: &["raw", "arc"] }, D::Text("arc"), "Movement tracker: the report's raw update or the exact arc"),
    s!("tracker", TRACKER_CALIBRATION, "", "", Kind::Choice { choices: &CalibrationKind::NAMES }, D::Text("auto"), "Undo the encoders' speed-dependent under-reporting measured in table 7-1 (auto: unless the emulator's encoders are exact), or take readings as they are"),
    s!("general", GENERAL_MOVEMENT_SCALE, "MOVEMENT_SCALE", "px/mm", float(0.001, 100.0), D::Float(0.1), "Scale between the robot's movement in mm and the drawing on screen"),
    s!("general", GENERAL_GRID_SIZE_MM, "GRID_SIZE_MM", "mm", float(10.0, 10000.0), D::Float(1000.0), "Grid size"),
    s!("general", GENERAL_MAP_HEIGHT_MM, "MAP_HEIGHT_MM", "mm", float(1000.0, 1.0e6), D::Float(20000.0), "Height of the whole map"),
    s!("general", GENERAL_MAP_WIDTH_MM, "MAP_WIDTH_MM", "mm", float(1000.0, 1.0e6), D::Float(20000.0), "Width of the whole map"),
    s!("general", GENERAL_TERRAIN_RAISE_INCREMENT, "TERRAINMAP_RAISE_LOWER_INCREMENT", "", float(0.001, 10.0), D::Float(0.1), "Amount to raise or lower the terrain map by"),
    s!("general", GENERAL_TERRAIN_RAISE_SIZE, "TERRAINMAP_RAISE_LOWER_SIZE", "px", int(1, 1000), D::Int(40), "Surface size raised or lowered on the terrain map"),
];

pub fn spec(key: &str) -> Option<&'static SettingSpec> {
    SCHEMA.iter().find(|s| s.key == key)
}

/// Finds a spec by the report's name (with or without a trailing `_`, case-insensitive) or by key.
pub fn spec_by_any_name(name: &str) -> Option<&'static SettingSpec> {
    let n = name.trim();
    spec(n).or_else(|| {
        let upper = n.to_ascii_uppercase();
        let trimmed = upper.trim_end_matches('_');
        SCHEMA
            .iter()
            .find(|s| !s.report_name.is_empty() && (s.report_name == trimmed || s.report_name.replace(' ', "_") == trimmed))
    })
}

/// The running configuration: one validated value per schema key.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    values: BTreeMap<&'static str, Value>,
}

impl Default for Config {
    fn default() -> Self {
        Config { values: SCHEMA.iter().map(|s| (s.key, s.default.to_value())).collect() }
    }
}

impl Config {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn schema() -> &'static [SettingSpec] {
        SCHEMA
    }

    pub fn get(&self, key: &str) -> Option<&Value> {
        self.values.get(key)
    }

    /// Number setting (float or int) by key; 0.0 for a key not in the schema (a programming error
    /// caught by the test that checks every `keys::` constant).
    pub fn f64(&self, key: &str) -> f64 {
        match self.values.get(key) {
            Some(Value::Float(f)) => *f,
            Some(Value::Int(i)) => *i as f64,
            _ => 0.0,
        }
    }

    pub fn i64(&self, key: &str) -> i64 {
        match self.values.get(key) {
            Some(Value::Int(i)) => *i,
            Some(Value::Float(f)) => *f as i64,
            _ => 0,
        }
    }

    pub fn bool(&self, key: &str) -> bool {
        matches!(self.values.get(key), Some(Value::Bool(true)))
    }

    pub fn text(&self, key: &str) -> &str {
        match self.values.get(key) {
            Some(Value::Text(t)) => t,
            _ => "",
        }
    }

    /// Sets one value after validating it; on error nothing changes.
    pub fn set(&mut self, key: &str, value: Value) -> Result<(), ConfigError> {
        let spec = spec(key).ok_or_else(|| ConfigError::UnknownKey { key: key.to_string() })?;
        let v = spec.check(&value)?;
        self.values.insert(spec.key, v);
        Ok(())
    }

    /// Sets one value from its text form (editor text field).
    pub fn set_text(&mut self, key: &str, text: &str) -> Result<(), ConfigError> {
        let spec = spec(key).ok_or_else(|| ConfigError::UnknownKey { key: key.to_string() })?;
        let v = spec.parse(text)?;
        self.values.insert(spec.key, v);
        Ok(())
    }

    pub fn reset(&mut self, key: &str) -> Result<(), ConfigError> {
        let spec = spec(key).ok_or_else(|| ConfigError::UnknownKey { key: key.to_string() })?;
        self.values.insert(spec.key, spec.default.to_value());
        Ok(())
    }

    pub fn reset_all(&mut self) {
        *self = Config::default();
    }

    /// Flat JSON object `{ key: value, … }` of every setting.
    pub fn to_json(&self) -> String {
        let map: serde_json::Map<String, serde_json::Value> = self
            .values
            .iter()
            .map(|(k, v)| (k.to_string(), serde_json::to_value(v).unwrap_or(serde_json::Value::Null)))
            .collect();
        serde_json::Value::Object(map).to_string()
    }

    /// The schema as JSON (for the Settings Editor), with each setting's current value.
    pub fn schema_json(&self) -> String {
        let rows: Vec<serde_json::Value> = SCHEMA
            .iter()
            .map(|s| {
                let mut row = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
                if let serde_json::Value::Object(m) = &mut row {
                    m.insert("value".into(), serde_json::to_value(self.values.get(s.key)).unwrap_or_default());
                    m.insert("allowed".into(), serde_json::Value::String(s.allowed()));
                }
                row
            })
            .collect();
        serde_json::Value::Array(rows).to_string()
    }

    /// Imports a JSON object of `{ key: value }` (a subset is fine). All-or-nothing: on any error
    /// the configuration is unchanged and the error says which key and why.
    pub fn import_json(&mut self, json: &str) -> Result<usize, ConfigError> {
        let parsed: serde_json::Value = serde_json::from_str(json)
            .map_err(|e| ConfigError::Import { reason: format!("not valid JSON: {e}") })?;
        let obj = parsed
            .as_object()
            .ok_or_else(|| ConfigError::Import { reason: "expected a JSON object of key: value".into() })?;
        let mut next = self.clone();
        for (k, v) in obj {
            let value = match v {
                serde_json::Value::Bool(b) => Value::Bool(*b),
                serde_json::Value::Number(n) => match n.as_i64() {
                    Some(i) => Value::Int(i),
                    None => Value::Float(n.as_f64().unwrap_or(f64::NAN)),
                },
                serde_json::Value::String(s) => Value::Text(s.clone()),
                other => {
                    return Err(ConfigError::Import {
                        reason: format!("setting {k}: value {other} is not a boolean, number or string"),
                    })
                }
            };
            next.set(k, value).map_err(|e| ConfigError::Import { reason: e.to_string() })?;
        }
        let n = obj.len();
        *self = next;
        Ok(n)
    }

    /// Imports a report-style config file: `KEY=VALUE` lines using the report's names (or the new
    /// keys); blank lines, `#`/`;` comments and `[section]` headers are skipped. All-or-nothing.
    pub fn import_key_values(&mut self, text: &str) -> Result<usize, ConfigError> {
        let mut next = self.clone();
        let mut n = 0;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with(';') || line.starts_with('[') {
                continue;
            }
            let (name, value) = line.split_once('=').ok_or_else(|| ConfigError::Import {
                reason: format!("line {}: {line:?} is not KEY=VALUE", i + 1),
            })?;
            let spec = spec_by_any_name(name).ok_or_else(|| ConfigError::Import {
                reason: format!("line {}: unknown setting {:?}", i + 1, name.trim()),
            })?;
            let v = spec
                .parse(value)
                .map_err(|e| ConfigError::Import { reason: format!("line {}: {e}", i + 1) })?;
            next.values.insert(spec.key, v);
            n += 1;
        }
        *self = next;
        Ok(n)
    }

    /// Export in the report's `KEY=VALUE` style (report names where there is one).
    pub fn export_key_values(&self) -> String {
        let mut out = String::new();
        for s in SCHEMA {
            let name = if s.report_name.is_empty() { s.key } else { s.report_name };
            let v = match self.values.get(s.key) {
                Some(Value::Text(t)) => t.clone(),
                Some(v) => value_text(v),
                None => continue,
            };
            out.push_str(&format!("{}={}\n", name.replace(' ', "_"), v));
        }
        out
    }
}

/// The schema as a markdown table (for docs/ARCHITECTURE.md and the report's-name cross-reference).
pub fn docs_markdown() -> String {
    let mut out = String::from("| group | key | report name | unit | default | allowed | description |\n|---|---|---|---|---|---|---|\n");
    for s in SCHEMA {
        let default = match s.default.to_value() {
            Value::Text(t) => t,
            v => value_text(&v),
        };
        let report = if s.report_name.is_empty() { "(new)" } else { s.report_name };
        out.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} | {} |\n",
            s.group, s.key, report, s.unit, default, s.allowed().replace('|', "\\|"), s.description
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn docs_table_has_a_row_per_setting() {
        let md = docs_markdown();
        assert_eq!(md.lines().count(), SCHEMA.len() + 2);
        if std::env::var("EMSS_PRINT_CONFIG_DOCS").is_ok() {
            println!("{md}");
        }
    }

    #[test]
    fn every_default_is_inside_its_own_range() {
        for s in SCHEMA {
            assert_eq!(s.check(&s.default.to_value()), Ok(s.default.to_value()), "{}", s.key);
        }
    }

    #[test]
    fn keys_are_unique_and_report_names_unique() {
        for (i, a) in SCHEMA.iter().enumerate() {
            for b in &SCHEMA[i + 1..] {
                assert_ne!(a.key, b.key);
                if !a.report_name.is_empty() {
                    assert_ne!(a.report_name, b.report_name);
                }
            }
        }
    }

    #[test]
    fn every_report_group_is_present() {
        let groups = [
            "controller", "block_drive", "fluid_drive", "emss_controller", "emulator", "discovery",
            "spline_discovery", "spline_navigation", "test_move", "straight_path", "task_manager",
            "heat_map", "physical_map", "navigation", "robot", "general",
        ];
        for g in groups {
            assert!(SCHEMA.iter().any(|s| s.group == g), "{g}");
        }
        // Every setting the report lists in 5.3.10 has a home (spot checks across groups).
        for name in ["CONTROLLER_STOP_REQUEST_INTERVAL", "NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST",
            "SPLINEDISCOVERYTASK_TERRAIN_CUT_POINT_DISTANCE_MM", "ROBOT BUMPER_COLLISION_OFFSET_MM",
            "TERRAINMAP_RAISE_LOWER_SIZE", "REGISTERHEAT_OPACITY_OPENAREA"] {
            assert!(SCHEMA.iter().any(|s| s.report_name == name), "{name}");
        }
        // The report's own defaults where it gives them.
        let c = Config::new();
        assert_eq!(c.i64(SPLINE_DISCOVERY_INTERVAL_MS), 100);
        assert_eq!(c.f64(GENERAL_TERRAIN_RAISE_INCREMENT), 0.1);
        assert_eq!(c.i64(GENERAL_TERRAIN_RAISE_SIZE), 40);
    }

    #[test]
    fn out_of_range_is_refused_with_key_value_and_range() {
        let mut c = Config::new();
        let err = c.set(NAV_TARGET_SPEED_MM_S, Value::Float(900.0)).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(NAV_TARGET_SPEED_MM_S) && msg.contains("900") && msg.contains("[20, 500] mm/s"), "{msg}");
        assert_eq!(c.f64(NAV_TARGET_SPEED_MM_S), 200.0);
        let err = c.set(NAV_WHEEL_KERNEL, Value::Text("cubic".into())).unwrap_err();
        assert!(err.to_string().contains("natural | clamped | catmull-rom"));
        assert!(c.set(SPLINE_NAV_ALIGN, Value::Int(1)).is_err());
        assert!(c.set("no.such.key", Value::Bool(true)).is_err());
        assert!(c.set(NAV_TARGET_SPEED_MM_S, Value::Float(f64::NAN)).is_err());
        c.set(NAV_TARGET_SPEED_MM_S, Value::Int(300)).unwrap();
        assert_eq!(c.f64(NAV_TARGET_SPEED_MM_S), 300.0);
    }

    #[test]
    fn json_export_import_round_trips() {
        let mut a = Config::new();
        a.set(NAV_TARGET_SPEED_MM_S, Value::Float(123.5)).unwrap();
        a.set(SPLINE_NAV_ALIGN, Value::Bool(false)).unwrap();
        a.set(NAV_WHEEL_KERNEL, Value::Text("catmull-rom".into())).unwrap();
        a.set(EMULATOR_SEED, Value::Int(42)).unwrap();
        a.set(ROBOT_START_X_MM, Value::Float(1000.0)).unwrap();
        let json = a.to_json();
        let mut b = Config::new();
        assert_eq!(b.import_json(&json).unwrap(), SCHEMA.len());
        assert_eq!(a, b);
        let mut c = Config::new();
        c.import_key_values(&a.export_key_values()).unwrap();
        assert_eq!(a, c);
    }

    #[test]
    fn corrupt_import_changes_nothing() {
        let mut c = Config::new();
        c.set(NAV_TARGET_SPEED_MM_S, Value::Float(150.0)).unwrap();
        let before = c.clone();
        // One good key followed by a bad one: the good one must not be applied either.
        let bad = format!(r#"{{"{SPLINE_NAV_ALIGN}": false, "{NAV_TARGET_SPEED_MM_S}": 9999}}"#);
        let e = c.import_json(&bad).unwrap_err().to_string();
        assert!(e.contains("nothing was changed") && e.contains("9999"), "{e}");
        assert!(c.import_json("{not json").is_err());
        assert!(c.import_json("[1,2]").is_err());
        let e = c.import_key_values("SPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE=false\nGARBAGE LINE\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        assert!(c.import_key_values("NAVIGATION_TARGET_SPEED_MMPS=fast").is_err());
        assert!(c.import_key_values("NOT_A_SETTING=1").is_err());
        assert_eq!(c, before);
    }

    #[test]
    fn report_style_file_imports() {
        let mut c = Config::new();
        let text = "[emss]\n# comment\nSPLINEDISCOVERYTASK_INTERVAL=200\nSPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE_=false\nNAVIGATION_WHEEL_SPLINE_KERNEL=clamped\nROBOT_BUMPER_COLLISION_OFFSET_MM=170\n";
        assert_eq!(c.import_key_values(text).unwrap(), 4);
        assert_eq!(c.i64(SPLINE_DISCOVERY_INTERVAL_MS), 200);
        assert!(!c.bool(SPLINE_NAV_ALIGN));
        assert_eq!(c.text(NAV_WHEEL_KERNEL), "clamped");
        assert_eq!(c.f64(ROBOT_BUMPER_OFFSET_MM), 170.0);
    }

    #[test]
    fn schema_json_lists_every_setting() {
        let v: serde_json::Value = serde_json::from_str(&Config::new().schema_json()).unwrap();
        assert_eq!(v.as_array().map(|a| a.len()), Some(SCHEMA.len()));
        assert_eq!(v[0]["key"], CONTROLLER_STOP_REQUEST_INTERVAL_MS);
        assert!(v[0]["allowed"].as_str().is_some());
    }
}
