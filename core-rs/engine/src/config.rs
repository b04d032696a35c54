//! Core configuration (report 5.3.10): one typed schema for every setting the core reads.
//!
//! The report kept its constants in `emssCore.config` as untyped `KEY=VALUE` lines read through
//! `intSetting(key)`, `boolSetting(key)`… Here every setting has a schema entry (group, key, default,
//! unit, allowed range or choices, one-line description, the report's own name, and when a change
//! applies), every change is validated against it, and an invalid value never reaches the running
//! core. The same schema drives the Settings Editor, JSON export/import and the report-style
//! `KEY=VALUE` import.
//!
//! The rules (docs/ARCHITECTURE.md, "Settings"): every key is read by the component its group names
//! (`tests/settings_readers.rs` fails otherwise); reads are typed (`keys::*` are `FloatKey`,
//! `IntKey`, `BoolKey`, `ChoiceKey`, `ColorKey`, and `Config::f64` takes only a `FloatKey`…); each
//! key says whether a change applies `now` (the running core uses it without a reconnect) or at the
//! next `connect` (read only when the core is created).

use crate::odometry_error::CalibrationKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// A setting's value. `Choice` and `Color` values are stored as `Text`.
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
    /// A colour, `#rrggbb` (six hex digits; stored in lower case).
    Color,
    /// A pose `x_mm,y_mm,heading_deg` in the robot's frame, or empty for "not set".
    Pose,
}

/// When a changed setting takes effect in a running core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Applies {
    /// At once: read on every tick, task start or plan, or re-derived by
    /// `Core::import_settings_json`.
    Now,
    /// At the next connect: read only when the core is created (or by the page when it connects).
    Connect,
}

impl Applies {
    pub fn name(self) -> &'static str {
        match self {
            Applies::Now => "now",
            Applies::Connect => "connect",
        }
    }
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
    pub applies: Applies,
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
    #[error("setting {key}: value {value} is not a colour; expected the form #rrggbb (six hex digits, e.g. #00c000)")]
    BadColor { key: String, value: String },
    #[error("setting {key}: value {value} is not a pose; expected x_mm,y_mm,heading_deg (three finite numbers within ±1000000 mm, e.g. 500,1200,90) or empty for not set")]
    BadPose { key: String, value: String },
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
            Kind::Color => "#rrggbb".to_string(),
            Kind::Pose => "x_mm,y_mm,heading_deg (or empty: not set)".to_string(),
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
            (Kind::Color, Value::Text(t)) => match parse_rgb(t) {
                Some(_) => Ok(Value::Text(t.to_ascii_lowercase())),
                None => Err(ConfigError::BadColor { key: self.key.to_string(), value: format!("{t:?}") }),
            },
            (Kind::Color, _) => Err(wrong("a colour #rrggbb")),
            (Kind::Pose, Value::Text(t)) if t.trim().is_empty() => Ok(Value::Text(String::new())),
            (Kind::Pose, Value::Text(t)) => match parse_pose(t) {
                Some(p) => Ok(Value::Text(format!("{},{},{}", p.x_mm, p.y_mm, p.heading_deg))),
                None => Err(ConfigError::BadPose { key: self.key.to_string(), value: format!("{t:?}") }),
            },
            (Kind::Pose, _) => Err(wrong("a pose x_mm,y_mm,heading_deg")),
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
            Kind::Choice { .. } | Kind::Color | Kind::Pose => Value::Text(t.to_string()),
        };
        self.check(&v)
    }
}

/// "#rrggbb" (either case) → [r, g, b]; `None` for anything else.
pub fn parse_rgb(s: &str) -> Option<[u8; 3]> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// "x_mm,y_mm,heading_deg" (spaces allowed) → a pose; `None` unless three finite numbers, the
/// coordinates within ±1e6 mm (the start-pose range).
pub fn parse_pose(s: &str) -> Option<crate::geometry::Pose> {
    let parts: Vec<f64> = s.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().ok()?;
    let [x_mm, y_mm, heading_deg] = parts[..] else { return None };
    let ok = |v: f64, lim: f64| v.is_finite() && v.abs() <= lim;
    (ok(x_mm, 1.0e6) && ok(y_mm, 1.0e6) && ok(heading_deg, 1.0e6)).then_some(crate::geometry::Pose { x_mm, y_mm, heading_deg })
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Bool(b) => b.to_string(),
        Value::Int(i) => i.to_string(),
        Value::Float(f) => f.to_string(),
        Value::Text(t) => format!("{t:?}"),
    }
}

/// Typed setting keys: one type per kind, so reading a setting as the wrong kind is a compile error
/// (`config.f64(keys::TRACKER_KIND)` does not build). Only this module makes them, and each schema
/// row is built from its key (`FloatKey::range`, `BoolKey::flag`…), so a key's type and its schema
/// kind cannot disagree. Imports (JSON, `KEY=VALUE`) stay string-keyed and are validated against the
/// schema; `name()` is the string.
macro_rules! typed_keys {
    ($($(#[$m:meta])* $ty:ident),* $(,)?) => { $(
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub struct $ty(&'static str);
        impl $ty {
            pub const fn name(self) -> &'static str {
                self.0
            }
        }
        impl AsRef<str> for $ty {
            fn as_ref(&self) -> &str {
                self.0
            }
        }
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.0)
            }
        }
        impl From<$ty> for String {
            fn from(k: $ty) -> String {
                k.0.to_string()
            }
        }
        impl Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.0)
            }
        }
    )* };
}

typed_keys!(
    /// A number setting (`Kind::Float`), read with `Config::f64`.
    FloatKey,
    /// An integer setting (`Kind::Int`), read with `Config::i64`.
    IntKey,
    /// A switch (`Kind::Bool`), read with `Config::bool`.
    BoolKey,
    /// One of a fixed list of names (`Kind::Choice`), read with `Config::choice`.
    ChoiceKey,
    /// A colour `#rrggbb` (`Kind::Color`), read with `Config::color` as `[r, g, b]`.
    ColorKey,
    /// A pose or nothing (`Kind::Pose`), read with `Config::pose`.
    PoseKey,
);

/// A schema row's key, kind and default, made only from a typed key of the matching type.
#[derive(Debug, Clone, Copy)]
pub struct TypedSpec {
    key: &'static str,
    kind: Kind,
    default: DefaultValue,
}

impl FloatKey {
    pub const fn range(self, min: f64, max: f64, default: f64) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Float { min, max }, default: DefaultValue::Float(default) }
    }
}
impl IntKey {
    pub const fn range(self, min: i64, max: i64, default: i64) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Int { min, max }, default: DefaultValue::Int(default) }
    }
}
impl BoolKey {
    pub const fn flag(self, default: bool) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Bool, default: DefaultValue::Bool(default) }
    }
}
impl ChoiceKey {
    pub const fn among(self, choices: &'static [&'static str], default: &'static str) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Choice { choices }, default: DefaultValue::Text(default) }
    }
}
impl ColorKey {
    pub const fn color(self, default: &'static str) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Color, default: DefaultValue::Text(default) }
    }
}
impl PoseKey {
    /// Not set by default.
    pub const fn unset(self) -> TypedSpec {
        TypedSpec { key: self.0, kind: Kind::Pose, default: DefaultValue::Text("") }
    }
}

/// Setting keys, as typed constants (a typo or a wrong-kind read is a compile error). Every key
/// here is read by the component its group names — the test `tests/settings_readers.rs` fails
/// when one has no reader outside this file.
pub mod keys {
    use super::{BoolKey, ChoiceKey, ColorKey, FloatKey, IntKey, PoseKey};

    pub const CONTROLLER_KIND: ChoiceKey = ChoiceKey("controller.kind");
    pub const CONTROLLER_WATCHDOG_MS: IntKey = IntKey("controller.watchdog_ms");
    pub const BLOCK_ANGLE_DEG: FloatKey = FloatKey("block_drive.angle_deg");
    pub const BLOCK_TURN_SPEED_DEG_S: FloatKey = FloatKey("block_drive.turn_speed_deg_s");
    pub const BLOCK_DISTANCE_MM: FloatKey = FloatKey("block_drive.distance_mm");
    pub const BLOCK_SPEED_MM_S: FloatKey = FloatKey("block_drive.speed_mm_s");
    pub const BLOCK_SLOW_START: ChoiceKey = ChoiceKey("block_drive.slow_start");
    pub const FLUID_SPEED_MM_S: FloatKey = FloatKey("fluid_drive.speed_mm_s");
    pub const FLUID_ACCELERATION_PER_S: FloatKey = FloatKey("fluid_drive.acceleration_per_s");
    pub const FLUID_DECELERATION_PER_S: FloatKey = FloatKey("fluid_drive.deceleration_per_s");
    pub const EMSS_MOVEMENT_ACCURACY_MM: FloatKey = FloatKey("emss_controller.movement_accuracy_mm");
    pub const EMSS_IR_CUTOFF_MM: FloatKey = FloatKey("emss_controller.ir_cutoff_mm");
    pub const EMSS_EMERGENCY_STOP_ENABLED: BoolKey = BoolKey("emss_controller.emergency_stop_enabled");
    pub const EMSS_IR_EMERGENCY_STOP_BUFFER_MM: FloatKey = FloatKey("emss_controller.ir_emergency_stop_buffer_mm");
    pub const EMULATOR_NOISE: BoolKey = BoolKey("emulator.noise");
    pub const EMULATOR_SEED: IntKey = IntKey("emulator.seed");
    pub const DISCOVERY_DETOUR_ANGLE_DEG: FloatKey = FloatKey("discovery.detour_angle_deg");
    pub const DISCOVERY_RANGE_MM: FloatKey = FloatKey("discovery.range_mm");
    pub const DISCOVERY_SPEED_MM_S: FloatKey = FloatKey("discovery.speed_mm_s");
    pub const DISCOVERY_TURN_SPEED_MM_S: FloatKey = FloatKey("discovery.turn_speed_mm_s");
    pub const DISCOVERY_BACKUP_MM: FloatKey = FloatKey("discovery.backup_mm");
    pub const SPLINE_DISCOVERY_DETOUR_ANGLE_DEG: FloatKey = FloatKey("spline_discovery.detour_angle_deg");
    pub const SPLINE_DISCOVERY_GRID_SIZE_MM: FloatKey = FloatKey("spline_discovery.exploration_grid_size_mm");
    pub const SPLINE_DISCOVERY_SWEEP_ANGLE_DEG: FloatKey = FloatKey("spline_discovery.sweep_angle_deg");
    pub const SPLINE_DISCOVERY_RANGE_MM: FloatKey = FloatKey("spline_discovery.range_mm");
    pub const SPLINE_DISCOVERY_REL_HEIGHT_MM: FloatKey = FloatKey("spline_discovery.relative_exploration_height_mm");
    pub const SPLINE_DISCOVERY_REL_WIDTH_MM: FloatKey = FloatKey("spline_discovery.relative_exploration_width_mm");
    pub const SPLINE_DISCOVERY_CUT_LEVEL: IntKey = IntKey("spline_discovery.terrain_cut_level");
    pub const SPLINE_DISCOVERY_MAX_HEIGHT: IntKey = IntKey("spline_discovery.terrain_max_height");
    pub const SPLINE_DISCOVERY_CUT_POINT_DISTANCE_MM: FloatKey = FloatKey("spline_discovery.cut_point_distance_mm");
    pub const SPLINE_DISCOVERY_SWEEP_PLANNER: ChoiceKey = ChoiceKey("spline_discovery.sweep_planner");
    pub const SPLINE_DISCOVERY_SWEEP_LANE_MM: FloatKey = FloatKey("spline_discovery.sweep_lane_mm");
    pub const SPLINE_DISCOVERY_SWEEP_WALL_MARGIN_MM: FloatKey = FloatKey("spline_discovery.sweep_wall_margin_mm");
    pub const SPLINE_NAV_INTERVAL_MS: IntKey = IntKey("spline_navigation.interval_ms");
    pub const SPLINE_NAV_RESET_WHEN_DONE: BoolKey = BoolKey("spline_navigation.reset_nav_points_when_done");
    pub const SPLINE_NAV_ALIGN: BoolKey = BoolKey("spline_navigation.align_robot_with_spline");
    pub const SPLINE_NAV_CRITICAL_AREA_MM: FloatKey = FloatKey("spline_navigation.critical_area_distance_mm");
    pub const SPLINE_NAV_ALIGN_SPEED_MM_S: FloatKey = FloatKey("spline_navigation.align_speed_mm_s");
    pub const SPLINE_NAV_REPLAN: BoolKey = BoolKey("spline_navigation.replan_around_obstacles");
    pub const TEST_MOVE_SPEED_MM_S: FloatKey = FloatKey("test_move.speed_mm_s");
    pub const TEST_MOVE_SIZE_MM: FloatKey = FloatKey("test_move.size_mm");
    pub const STRAIGHT_PATH_SPEED_MM_S: FloatKey = FloatKey("straight_path.speed_mm_s");
    pub const STRAIGHT_PATH_TURN_SPEED_MM_S: FloatKey = FloatKey("straight_path.turn_speed_mm_s");
    pub const STRAIGHT_PATH_ACCURACY_MM: FloatKey = FloatKey("straight_path.accuracy_mm");
    pub const WEIGHTED_MAX_SPEED_MM_S: FloatKey = FloatKey("weighted.max_speed_mm_s");
    pub const WEIGHTED_SENSOR_MAX_MM: FloatKey = FloatKey("weighted.sensor_max_mm");
    pub const WEIGHTED_ARRIVAL_RADIUS_MM: FloatKey = FloatKey("weighted.arrival_radius_mm");
    pub const HEAT_OPEN_AREA_COLOR: ColorKey = ColorKey("heat_map.open_area_color");
    pub const HEAT_COLLISION_AREA_COLOR: ColorKey = ColorKey("heat_map.collision_area_color");
    pub const HEAT_OPACITY_COLLISION: FloatKey = FloatKey("heat_map.register_opacity_collision");
    pub const HEAT_OPACITY_OBJECT: FloatKey = FloatKey("heat_map.register_opacity_object");
    pub const HEAT_OPACITY_OPEN_AREA: FloatKey = FloatKey("heat_map.register_opacity_open_area");
    pub const HEAT_SPOT_SIZE_MM: FloatKey = FloatKey("heat_map.spot_size_mm");
    pub const NAV_POINTS_KERNEL: ChoiceKey = ChoiceKey("navigation.nav_points_spline_kernel");
    pub const NAV_TARGET_SPEED_MM_S: FloatKey = FloatKey("navigation.target_speed_mm_s");
    pub const NAV_AUTO_START_POINTS: BoolKey = BoolKey("navigation.auto_add_starting_nav_points");
    pub const NAV_DYNAMIC_NODE_ADJUST: BoolKey = BoolKey("navigation.dynamic_spline_node_adjust");
    pub const NAV_CHORD_LENGTH: BoolKey = BoolKey("navigation.chord_length_parameter");
    pub const ROBOT_WHEEL_OFFSET_MM: FloatKey = FloatKey("robot.wheel_offset_mm");
    pub const ROBOT_RADIUS_MM: FloatKey = FloatKey("robot.radius_mm");
    pub const ROBOT_START_X_MM: FloatKey = FloatKey("robot.start_x_mm");
    pub const ROBOT_START_Y_MM: FloatKey = FloatKey("robot.start_y_mm");
    pub const ROBOT_START_HEADING_DEG: FloatKey = FloatKey("robot.start_heading_deg");
    pub const ROBOT_BUMPER_OFFSET_MM: FloatKey = FloatKey("robot.bumper_collision_offset_mm");
    pub const ROBOT_MAX_WHEEL_SPEED_MM_S: FloatKey = FloatKey("robot.max_wheel_speed_mm_s");
    pub const TRACKER_KIND: ChoiceKey = ChoiceKey("tracker.kind");
    pub const TRACKER_CALIBRATION: ChoiceKey = ChoiceKey("tracker.odometry_calibration");
    pub const TRACKER_LOCALISATION: ChoiceKey = ChoiceKey("tracker.localisation");
    pub const TRACKER_UNREAD_TURN: BoolKey = BoolKey("tracker.unread_turn");
    pub const GENERAL_GRID_SIZE_MM: FloatKey = FloatKey("general.grid_size_mm");
    pub const HOME_BASE_POSE: PoseKey = PoseKey("home_base.pose");
    pub const BATTERY_WARN_PERCENT: FloatKey = FloatKey("battery.warn_percent");
    pub const BATTERY_RESERVE_PERCENT: FloatKey = FloatKey("battery.reserve_percent");
    pub const BATTERY_RETURN_MARGIN: FloatKey = FloatKey("battery.return_margin");
    pub const BATTERY_RESUME_PERCENT: FloatKey = FloatKey("battery.resume_percent");
    pub const BATTERY_DEFAULT_MAH_PER_M: FloatKey = FloatKey("battery.default_consumption_mah_per_m");
    pub const DOCK_SPEED_MM_S: FloatKey = FloatKey("dock.approach_speed_mm_s");
    pub const DOCK_MAX_ATTEMPTS: IntKey = IntKey("dock.max_attempts");
    pub const MISSION_ANCHOR_EVERY_M: FloatKey = FloatKey("mission.anchor_every_m");
    pub const MISSION_ANCHOR_CHARGE_BELOW_PERCENT: FloatKey = FloatKey("mission.anchor_charge_below_percent");
}

use keys::*;
use Applies::{Connect, Now};

const KERNELS: &[&str] = &["natural", "clamped", "catmull-rom"];

const fn row(
    group: &'static str,
    t: TypedSpec,
    report_name: &'static str,
    unit: &'static str,
    applies: Applies,
    description: &'static str,
) -> SettingSpec {
    SettingSpec { group, key: t.key, report_name, unit, kind: t.kind, default: t.default, applies, description }
}

macro_rules! s {
    ($g:expr, $t:expr, $r:expr, $u:expr, $a:expr, $desc:expr) => {
        row($g, $t, $r, $u, $a, $desc)
    };
}

/// The schema, grouped as report 5.3.10 (plus settings the report did not have, with `report_name`
/// empty). Defaults: the report's where it gives one, otherwise chosen for the Create (speed limit
/// ±500 mm/s, 15 ms sensor stream, 258 mm wheel base). `applies` is what the Core really does:
/// `Now` keys are read on every tick, task start or plan, or re-derived by
/// `Core::import_settings_json`; `Connect` keys only when the core is created (the page connects).
pub static SCHEMA: &[SettingSpec] = &[
    s!("controller", CONTROLLER_KIND.among(&["emss", "fluid", "block"], "emss"), "", "", Connect, "Drive mode the core starts in: the Emss Controller (joystick, block moves and tasks), Fluid Drive (joystick) or Block Drive (steps)"),
    s!("controller", CONTROLLER_WATCHDOG_MS.range(50, 1000, 200), "", "ms", Now, "Stop the robot when no sensor frame or tick arrived for this long (at most 1 s: a longer watchdog lets a real Create drive blind)"),
    s!("block_drive", BLOCK_ANGLE_DEG.range(1.0, 360.0, 90.0), "BLOCKDRIVECONTROLLER_ANGLE", "deg", Now, "Angle of one block turn (the ⟲/⟳ buttons)"),
    s!("block_drive", BLOCK_TURN_SPEED_DEG_S.range(5.0, 180.0, 45.0), "", "deg/s", Now, "Turn rate of a block turn"),
    s!("block_drive", BLOCK_DISTANCE_MM.range(10.0, 10000.0, 500.0), "BLOCKDRIVECONTROLLER_DISTANCE", "mm", Now, "Distance of one block move (the ▲/▼ buttons)"),
    s!("block_drive", BLOCK_SPEED_MM_S.range(20.0, 500.0, 200.0), "BLOCKDRIVECONTROLLER_SPEED", "mm/s", Now, "Speed of a block move"),
    s!("block_drive", BLOCK_SLOW_START.among(&["off", "linear", "square"], "off"), "", "", Now, "Ramp the speed up linearly or squarely at the start of a block move"),
    s!("fluid_drive", FLUID_SPEED_MM_S.range(20.0, 500.0, 300.0), "FLUIDDRIVECONTROLLER_SPEED", "mm/s", Now, "Speed at full joystick deflection"),
    s!("fluid_drive", FLUID_ACCELERATION_PER_S.range(0.0, 50.0, 2.5), "", "yoke/s", Now, "How fast the joystick's command rises toward the stick (1 = full deflection in a second; 0 = at once)"),
    s!("fluid_drive", FLUID_DECELERATION_PER_S.range(0.0, 50.0, 5.0), "", "yoke/s", Now, "How fast the joystick's command falls back toward the stick (0 = at once)"),
    s!("emss_controller", EMSS_MOVEMENT_ACCURACY_MM.range(0.0, 500.0, 10.0), "EMSSCONTROLLER_MOVEMENT_ACCURACY", "mm", Now, "Tolerance within which a movement counts as done"),
    s!("emss_controller", EMSS_IR_CUTOFF_MM.range(100.0, 1500.0, 800.0), "EMSSCONTROLLER_SHARP_IR_SENSOR_CUTOFF_VALUE", "mm", Now, "Maximum distance the IR range finder reports"),
    s!("emss_controller", EMSS_EMERGENCY_STOP_ENABLED.flag(true), "EMSSCONTROLLER_EMERGENCY_STOP_ENABLED", "", Now, "Stop immediately on a bump or an IR obstacle inside the buffer"),
    s!("emss_controller", EMSS_IR_EMERGENCY_STOP_BUFFER_MM.range(0.0, 1000.0, 100.0), "EMSSCONTROLLER_SHARP_IR_SENSOR_EMERGENCYSTOP_BUFFER_MM", "mm", Now, "IR distance below which the emergency stop triggers"),
    s!("emulator", EMULATOR_NOISE.flag(false), "", "", Connect, "Add the odometry error of table 7-1 (and IR jitter) to the emulated Create's sensors"),
    s!("emulator", EMULATOR_SEED.range(0, u32::MAX as i64, 1), "", "", Connect, "Seed of the emulated Create's noise generator"),
    s!("discovery", DISCOVERY_DETOUR_ANGLE_DEG.range(5.0, 180.0, 45.0), "DISCOVERYTASK_DETOUR_ANGLE", "deg", Now, "Angle to turn when an obstacle is detected"),
    s!("discovery", DISCOVERY_RANGE_MM.range(50.0, 800.0, 300.0), "DISCOVERYTASK_RANGE_MM", "mm", Now, "Distance ahead within which an IR reading counts as an obstacle"),
    s!("discovery", DISCOVERY_SPEED_MM_S.range(20.0, 500.0, 200.0), "", "mm/s", Now, "Straight-ahead speed"),
    s!("discovery", DISCOVERY_TURN_SPEED_MM_S.range(20.0, 500.0, 100.0), "", "mm/s", Now, "Wheel speed while turning away"),
    s!("discovery", DISCOVERY_BACKUP_MM.range(0.0, 500.0, 50.0), "", "mm", Now, "Distance to back off after a bump before turning"),
    s!("spline_discovery", SPLINE_DISCOVERY_DETOUR_ANGLE_DEG.range(5.0, 180.0, 90.0), "SPLINEDISCOVERYTASK_DETOUR_ANGLE", "deg", Now, "Angle to turn when an obstacle is detected (90: turn to run along the wall)"),
    s!("spline_discovery", SPLINE_DISCOVERY_GRID_SIZE_MM.range(20.0, 1000.0, 100.0), "SPLINEDISCOVERYTASK_EXPLORATION_MAP_GRID_SIZE", "mm", Now, "Cell size of the exploration map (a change starts the robot's map over)"),
    s!("spline_discovery", SPLINE_DISCOVERY_SWEEP_ANGLE_DEG.range(0.0, 180.0, 30.0), "SPLINEDISCOVERYTASK_SWEEP_ANGLE", "deg", Now, "Angle to scan for obstacles"),
    s!("spline_discovery", SPLINE_DISCOVERY_RANGE_MM.range(50.0, 800.0, 300.0), "SPLINEDISCOVERYTASK_RANGE_MM", "mm", Now, "Distance ahead scanned for obstacles"),
    s!("spline_discovery", SPLINE_DISCOVERY_REL_HEIGHT_MM.range(500.0, 50000.0, 16000.0), "SPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_HEIGHT_MM", "mm", Now, "Height of the local exploration map centred on the robot (16 m: a whole flat, so the plan is not blind beyond a small room)"),
    s!("spline_discovery", SPLINE_DISCOVERY_REL_WIDTH_MM.range(500.0, 50000.0, 16000.0), "SPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_WIDTH_MM", "mm", Now, "Width of the local exploration map centred on the robot (16 m: a whole flat, so the plan is not blind beyond a small room)"),
    s!("spline_discovery", SPLINE_DISCOVERY_CUT_LEVEL.range(1, 10000, 3), "SPLINEDISCOVERYTASK_TERRAIN_CUT_LEVEL", "steps", Now, "Height of the terrain cut points, in flood steps (cells) from the known area; lowered when it gives too few points"),
    s!("spline_discovery", SPLINE_DISCOVERY_MAX_HEIGHT.range(1, 10000, 60), "SPLINEDISCOVERYTASK_TERRAIN_MAP_MAX_HEIGHT", "steps", Now, "Maximum height of the terrain points, in flood steps (cells); the flood caps here"),
    s!("spline_discovery", SPLINE_DISCOVERY_CUT_POINT_DISTANCE_MM.range(10.0, 5000.0, 300.0), "SPLINEDISCOVERYTASK_TERRAIN_CUT_POINT_DISTANCE_MM", "mm", Now, "Minimum distance between two terrain cut points"),
    s!("spline_discovery", SPLINE_DISCOVERY_SWEEP_PLANNER.among(&["coverage", "cut_level"], "coverage"), "", "", Now, "How the sweep phase (mode map_then_sweep) plans once the room is mapped: coverage: walls first, then boustrophedon lanes, then back for what was missed (engine/src/coverage); cut_level: the height map's cut level on swept cells only"),
    s!("spline_discovery", SPLINE_DISCOVERY_SWEEP_LANE_MM.range(100.0, 330.0, 300.0), "", "mm", Now, "Spacing of the coverage sweep's lanes (at most the robot's 330 mm width; less overlaps the lanes)"),
    s!("spline_discovery", SPLINE_DISCOVERY_SWEEP_WALL_MARGIN_MM.range(0.0, 200.0, 20.0), "", "mm", Now, "How far the coverage sweep keeps the robot's edge from the centre of a wall's map cell (less sweeps closer and bumps more)"),
    s!("spline_navigation", SPLINE_NAV_INTERVAL_MS.range(15, 1000, 15), "SPLINENAVIGATIONTASK_INTERVAL", "ms", Now, "Interval between commands (ticks of the wheel splines)"),
    s!("spline_navigation", SPLINE_NAV_RESET_WHEN_DONE.flag(true), "SPLINENAVIGATIONTASK_RESET_NAV_POINTS_WHEN_DONE", "", Now, "Delete the navigation points when done (else keep the tick offset)"),
    s!("spline_navigation", SPLINE_NAV_ALIGN.flag(true), "SPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE", "", Now, "Turn the robot onto the spline's starting direction before traversal"),
    s!("spline_navigation", SPLINE_NAV_CRITICAL_AREA_MM.range(50.0, 800.0, 500.0), "SPLINENAVIGATIONTASK_CRITICAL_AREA_DISTANCE_MM", "mm", Now, "IR distance at which an obstacle on the curve triggers a re-plan"),
    s!("spline_navigation", SPLINE_NAV_ALIGN_SPEED_MM_S.range(20.0, 500.0, 100.0), "SPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE_SPEED", "mm/s", Now, "Wheel speed of the alignment turn"),
    s!("spline_navigation", SPLINE_NAV_REPLAN.flag(true), "", "", Now, "Re-plan the curve around an obstacle seen on it"),
    s!("test_move", TEST_MOVE_SPEED_MM_S.range(20.0, 500.0, 200.0), "", "mm/s", Now, "Default test-move speed"),
    s!("test_move", TEST_MOVE_SIZE_MM.range(10.0, 10000.0, 1000.0), "", "mm", Now, "Default test-move size (side, diameter or length)"),
    s!("straight_path", STRAIGHT_PATH_SPEED_MM_S.range(20.0, 500.0, 200.0), "", "mm/s", Now, "Driving speed"),
    s!("straight_path", STRAIGHT_PATH_TURN_SPEED_MM_S.range(20.0, 500.0, 100.0), "", "mm/s", Now, "Wheel speed of the turn toward the target"),
    s!("straight_path", STRAIGHT_PATH_ACCURACY_MM.range(1.0, 200.0, 5.0), "", "mm", Now, "Distance to the target at which the move is done"),
    s!("weighted", WEIGHTED_MAX_SPEED_MM_S.range(20.0, 500.0, 250.0), "", "mm/s", Now, "v_max of the last weight (report 4.5.2)"),
    s!("weighted", WEIGHTED_SENSOR_MAX_MM.range(100.0, 1500.0, 800.0), "", "mm", Now, "s_max sensor of the collision weight (report 4.5.2)"),
    s!("weighted", WEIGHTED_ARRIVAL_RADIUS_MM.range(5.0, 1000.0, 60.0), "", "mm", Now, "Distance at which a navigation point counts as reached"),
    s!("heat_map", HEAT_OPEN_AREA_COLOR.color("#00c000"), "HEATMAP_OPENAREA_COLOR", "", Now, "Colour of the open-area heat"),
    s!("heat_map", HEAT_COLLISION_AREA_COLOR.color("#e00000"), "HEATMAP_COLLISIONAREA_COLOR", "", Now, "Colour of the collision-area heat"),
    s!("heat_map", HEAT_OPACITY_COLLISION.range(0.0, 100.0, 40.0), "REGISTERHEAT_OPACITY_COLLISION", "%", Now, "Opacity of a collision-area object"),
    s!("heat_map", HEAT_OPACITY_OBJECT.range(0.0, 100.0, 30.0), "REGISTERHEAT_OPACITY_OBJECT", "%", Now, "Opacity of an object"),
    s!("heat_map", HEAT_OPACITY_OPEN_AREA.range(0.0, 100.0, 10.0), "REGISTERHEAT_OPACITY_OPENAREA", "%", Now, "Opacity of an open-area object"),
    s!("heat_map", HEAT_SPOT_SIZE_MM.range(1.0, 2000.0, 100.0), "HEAT_SPOT_SIZE_MM", "mm", Now, "Size of a collision or open-area heat spot"),
    s!("navigation", NAV_POINTS_KERNEL.among(KERNELS, "natural"), "NAVIGATION_NAVPOINTS_SPLINE_KERNEL", "", Now, "Spline kernel of the navigation-point curve"),
    s!("navigation", NAV_TARGET_SPEED_MM_S.range(20.0, 500.0, 200.0), "NAVIGATION_TARGET_SPEED_MMPS", "mm/s", Now, "Target speed used by the spline calculation"),
    s!("navigation", NAV_AUTO_START_POINTS.flag(true), "NAVIGATION_AUTOMATICALLY_ADD_STARTING_NAV_POINTS", "", Now, "Add start points automatically for a smoother spline start"),
    s!("navigation", NAV_DYNAMIC_NODE_ADJUST.flag(true), "NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST", "", Now, "Adjust to the robot's tracked pose while traversing the spline"),
    s!("navigation", NAV_CHORD_LENGTH.flag(true), "", "", Now, "Parametrise the navigation curve by chord length (else by point index)"),
    s!("robot", ROBOT_WHEEL_OFFSET_MM.range(50.0, 300.0, 129.0), "ROBOT_WHEEL_OFFSET_MM", "mm", Now, "Distance between a wheel and the robot's centre"),
    s!("robot", ROBOT_RADIUS_MM.range(50.0, 500.0, 165.0), "ROBOT_SIZE_MM", "mm", Now, "Radius of the robot"),
    s!("robot", ROBOT_START_X_MM.range(-1.0e6, 1.0e6, 0.0), "ROBOT_STARTING_POSITION_X_MM", "mm", Connect, "Start point of the robot in the map (x), when the page gives none"),
    s!("robot", ROBOT_START_Y_MM.range(-1.0e6, 1.0e6, 0.0), "ROBOT_STARTING_POSITION_Y_MM", "mm", Connect, "Start point of the robot in the map (y), when the page gives none"),
    s!("robot", ROBOT_START_HEADING_DEG.range(-180.0, 180.0, 0.0), "", "deg", Connect, "Start heading of the robot, when the page gives none"),
    s!("robot", ROBOT_BUMPER_OFFSET_MM.range(0.0, 500.0, 165.0), "ROBOT BUMPER_COLLISION_OFFSET_MM", "mm", Now, "Distance from the bumper to the robot's centre"),
    s!("robot", ROBOT_MAX_WHEEL_SPEED_MM_S.range(20.0, 500.0, 500.0), "", "mm/s", Now, "Wheel speed limit (the OI allows ±500 mm/s)"),
    s!("tracker", TRACKER_KIND.among(&["raw", "arc"], "arc"), "", "", Connect, "Movement tracker: the report's raw update or the exact arc"),
    s!("tracker", TRACKER_CALIBRATION.among(&CalibrationKind::NAMES, "auto"), "", "", Now, "Undo the encoders' speed-dependent under-reporting measured in table 7-1 (auto: unless the emulator's encoders are exact), or take readings as they are"),
    s!("tracker", TRACKER_LOCALISATION.among(&["none", "wall-heading", "walls", "walls-filter", "scan-match", "particles"], "walls"), "", "", Now, "Correct the tracked pose from the walls the IR range finder sweeps: weigh a cloud of 256 pose hypotheses, moved with the odometry's measured drift, by how well each IR reading and bump fits the obstacles mapped at least 3 m of driving before, plus the right-angle heading prior (particles); match the last metres of IR hits and head-on bumps against everything seen before, in rooms of any shape, plus the right-angle heading prior where walls meet at right angles (scan-match); or, where most walls meet at right angles, the heading (wall-heading), the heading and the position from walls seen again (walls), the same with the heading prior a Kalman filter over heading error and wall grid, weighing each wall by its fit and the drift since the last (walls-filter); or trust odometry alone (none)"),
    s!("tracker", TRACKER_UNREAD_TURN.flag(false), "", "", Now, "Add to the tracked heading the half degree the Create has most likely turned but not yet reported (its angle packet is whole degrees, the fraction carried to the next read); robots with encoder counts report no such lag"),
    s!("general", GENERAL_GRID_SIZE_MM.range(10.0, 10000.0, 500.0), "GRID_SIZE_MM", "mm", Now, "Grid size (the core's grid map and the viewport's Grid layer)"),
    s!("home_base", HOME_BASE_POSE.unset(), "", "mm,mm,deg", Now, "Where the Home Base stands in the robot's frame: its emitter, x_mm,y_mm,heading_deg with the beams pointing along the heading (empty: learnt when the robot starts on the contacts)"),
    s!("battery", BATTERY_WARN_PERCENT.range(0.0, 100.0, 25.0), "", "%", Now, "Warn in the Interface when the charge falls below this"),
    s!("battery", BATTERY_RESERVE_PERCENT.range(0.0, 90.0, 10.0), "", "%", Now, "Charge kept in hand on top of the estimated trip home: a mission turns home when the charge left would fall below the trip plus this"),
    s!("battery", BATTERY_RETURN_MARGIN.range(1.0, 10.0, 1.5), "", "×", Now, "Safety factor on the estimated energy of the trip home (path on the robot's map × measured consumption per metre)"),
    s!("battery", BATTERY_RESUME_PERCENT.range(10.0, 100.0, 95.0), "", "%", Now, "Charge at which a mission leaves the Home Base and resumes its work"),
    s!("battery", BATTERY_DEFAULT_MAH_PER_M.range(0.1, 20.0, 1.5), "", "mAh/m", Now, "Consumption per metre driven assumed until the Core has measured its own (a Create draws about 1 A at 200 mm/s: 1.4 mAh/m)"),
    s!("dock", DOCK_SPEED_MM_S.range(20.0, 200.0, 80.0), "", "mm/s", Now, "Speed of the final approach onto the Home Base's contacts, homing on its beams"),
    s!("mission", MISSION_ANCHOR_EVERY_M.range(0.0, 100_000.0, 60.0), "", "m", Now, "A mission docks to re-anchor its pose after driving this far since the last dock (odometry drifts; 0 = only when the battery says so)"),
    s!("mission", MISSION_ANCHOR_CHARGE_BELOW_PERCENT.range(0.0, 100.0, 50.0), "", "%", Now, "On a dock made to re-anchor, charge (to battery.resume_percent) only when below this; otherwise leave at once"),
    s!("dock", DOCK_MAX_ATTEMPTS.range(1, 20, 5), "", "", Now, "Approaches onto the base (each after backing off from a bump or a miss) before the Dock task fails with its reason"),
];

/// The report's names (5.3.10) of settings this core does not have, because nothing here would read
/// them: the per-component command intervals (the Core ticks with the 15 ms sensor stream), the
/// emulator's own step and speed, the screen scale and map extent (the viewport's camera and the
/// floor plan decide them), the Terrain Lab's brush, the physical map (chosen on the page), and the
/// wheel-spline kernel (the wheel curves are offsets of the navigation curve, not splines of their
/// own). A report-style `KEY=VALUE` file naming them still imports: those lines are skipped.
pub static RETIRED_REPORT_NAMES: &[&str] = &[
    "CONTROLLER_STOP_REQUEST_INTERVAL",
    "BLOCKDRIVECONTROLLER_INTERVAL",
    "FLUIDDRIVECONTROLLER_INTERVAL",
    "EMSSCONTROLLER_INTERVAL",
    "EMSSCONTROLLER_SPEED",
    "EMSSCONTROLLER_WAIT_FOR_EVENT_INTERVAL_DELAY",
    "EMULATEDEMSSCONTROLLER_INTERVAL",
    "EMULATEDEMSSCONTROLLER_SPEED",
    "EMULATEDEMSSCONTROLLER_CALCULATE_ANGLE_BASED_ON_ROTATIONAL_SPEED",
    "DISCOVERYTASK_INTERVAL",
    "DISCOVERYTASK_SWEEP_ANGLE",
    "SPLINEDISCOVERYTASK_INTERVAL",
    "SPLINEDISCOVERYTASK_TERRAIN_UNKNOWN_HEIGHT",
    "TESTMOVETASK_INTERVAL",
    "STRAIGHTPATHMOVETASK_INTERVAL",
    "TASKMANAGER_INTERVAL",
    "HEATMAP_HEAT_OPACITY",
    "HEATMAP_HEAT_SIZE",
    "PHYSICALMAP_FILENAME",
    "PHYSICALMAP_SCALE",
    "NAVIGATION_INTERVAL",
    "NAVIGATION_WHEEL_SPLINE_KERNEL",
    "NAVIGATION_DYNAMIC_INTERVAL_ENABLED",
    "NAVIGATION_DYNAMIC_INTERVAL_FLEXIBILITY_MS",
    "MOVEMENT_SCALE",
    "MAP_HEIGHT_MM",
    "MAP_WIDTH_MM",
    "TERRAINMAP_RAISE_LOWER_INCREMENT",
    "TERRAINMAP_RAISE_LOWER_SIZE",
];

/// Is `name` (a `KEY=VALUE` line's key) one of the report's settings this core retired?
pub fn is_retired_report_name(name: &str) -> bool {
    let upper = name.trim().to_ascii_uppercase();
    let trimmed = upper.trim_end_matches('_');
    RETIRED_REPORT_NAMES.contains(&trimmed)
}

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

    /// The stored value by its string key (for export and imports; components read typed, below).
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.values.get(key)
    }

    // Typed reads. Every typed key is in the schema with its own kind (the schema rows are built
    // from the keys, and `every_key_constant_has_a_schema_row_of_its_kind` checks the constants), and
    // every stored value passed `SettingSpec::check`, so the fallbacks below are never taken.

    /// A number setting.
    pub fn f64(&self, key: FloatKey) -> f64 {
        match self.values.get(key.0) {
            Some(Value::Float(f)) => *f,
            _ => 0.0,
        }
    }

    /// An integer setting.
    pub fn i64(&self, key: IntKey) -> i64 {
        match self.values.get(key.0) {
            Some(Value::Int(i)) => *i,
            _ => 0,
        }
    }

    /// A switch.
    pub fn bool(&self, key: BoolKey) -> bool {
        matches!(self.values.get(key.0), Some(Value::Bool(true)))
    }

    /// A choice: one of the names its schema row lists.
    pub fn choice(&self, key: ChoiceKey) -> &str {
        match self.values.get(key.0) {
            Some(Value::Text(t)) => t,
            _ => "",
        }
    }

    /// A pose setting, `None` when not set.
    pub fn pose(&self, key: PoseKey) -> Option<crate::geometry::Pose> {
        match self.values.get(key.0) {
            Some(Value::Text(t)) => parse_pose(t),
            _ => None,
        }
    }

    /// A colour as `[r, g, b]`.
    pub fn color(&self, key: ColorKey) -> [u8; 3] {
        match self.values.get(key.0) {
            Some(Value::Text(t)) => parse_rgb(t).unwrap_or_default(),
            _ => [0, 0, 0],
        }
    }

    /// Sets one value after validating it; on error nothing changes.
    pub fn set(&mut self, key: impl AsRef<str>, value: Value) -> Result<(), ConfigError> {
        let key = key.as_ref();
        let spec = spec(key).ok_or_else(|| ConfigError::UnknownKey { key: key.to_string() })?;
        let v = spec.check(&value)?;
        self.values.insert(spec.key, v);
        Ok(())
    }

    /// Sets one value from its text form (editor text field).
    pub fn set_text(&mut self, key: impl AsRef<str>, text: &str) -> Result<(), ConfigError> {
        let key = key.as_ref();
        let spec = spec(key).ok_or_else(|| ConfigError::UnknownKey { key: key.to_string() })?;
        let v = spec.parse(text)?;
        self.values.insert(spec.key, v);
        Ok(())
    }

    pub fn reset(&mut self, key: impl AsRef<str>) -> Result<(), ConfigError> {
        let key = key.as_ref();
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
    /// keys); blank lines, `#`/`;` comments, `[section]` headers and the report's settings this core
    /// retired (`RETIRED_REPORT_NAMES`) are skipped. All-or-nothing.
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
            if spec_by_any_name(name).is_none() && is_retired_report_name(name) {
                continue;
            }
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

/// The `keys` constants as written in `config.rs`'s source: `(CONST_NAME, KeyType, "key")` per
/// `pub const NAME: FloatKey = FloatKey("group.key");` line. For the tests that check every key has a
/// schema row of its kind and a reader (`tests/settings_readers.rs`).
#[doc(hidden)]
pub fn key_constants(config_rs_source: &str) -> Vec<(String, String, String)> {
    config_rs_source
        .lines()
        .filter_map(|l| {
            let rest = l.trim().strip_prefix("pub const ")?;
            let (name, rest) = rest.split_once(": ")?;
            let (ty, rest) = rest.split_once(" = ")?;
            if !ty.ends_with("Key") {
                return None;
            }
            let key = rest.strip_prefix(ty)?.strip_prefix("(\"")?.strip_suffix("\");")?;
            Some((name.to_string(), ty.to_string(), key.to_string()))
        })
        .collect()
}

/// The schema as a markdown table (for docs/ARCHITECTURE.md and the report's-name cross-reference).
pub fn docs_markdown() -> String {
    let mut out = String::from("| group | key | report name | unit | default | allowed | applies | description |\n|---|---|---|---|---|---|---|---|\n");
    for s in SCHEMA {
        let default = match s.default.to_value() {
            Value::Text(t) => t,
            v => value_text(&v),
        };
        let report = if s.report_name.is_empty() { "(new)" } else { s.report_name };
        out.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} | {} | {} |\n",
            s.group, s.key, report, s.unit, default, s.allowed().replace('|', "\\|"), s.applies.name(), s.description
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
        // The report's groups that still have a setting something reads (task_manager and
        // physical_map had none: the Core ticks the task manager; the page picks the floor plan).
        let groups = [
            "controller", "block_drive", "fluid_drive", "emss_controller", "emulator", "discovery",
            "spline_discovery", "spline_navigation", "test_move", "straight_path",
            "heat_map", "navigation", "robot", "general",
        ];
        for g in groups {
            assert!(SCHEMA.iter().any(|s| s.group == g), "{g}");
        }
        // Every setting the report lists in 5.3.10 has a home (spot checks across groups).
        // Every setting the report lists in 5.3.10 has a home, or is retired on purpose.
        for name in ["BLOCKDRIVECONTROLLER_DISTANCE", "NAVIGATION_DYNAMIC_SPLINE_NODE_ADJUST",
            "SPLINEDISCOVERYTASK_TERRAIN_CUT_POINT_DISTANCE_MM", "ROBOT BUMPER_COLLISION_OFFSET_MM",
            "GRID_SIZE_MM", "REGISTERHEAT_OPACITY_OPENAREA"] {
            assert!(SCHEMA.iter().any(|s| s.report_name == name), "{name}");
        }
        for name in RETIRED_REPORT_NAMES {
            assert!(spec_by_any_name(name).is_none(), "{name} is retired but still in the schema");
        }
        // The report's own defaults where it gives them.
        let c = Config::new();
        assert_eq!(c.i64(SPLINE_DISCOVERY_CUT_LEVEL), 3);
        assert_eq!(c.i64(SPLINE_DISCOVERY_MAX_HEIGHT), 60);
    }

    /// Every constant in `keys` has a schema row, and the row's kind is the constant's type (the
    /// typed reads' fallbacks are then dead code). The constants are read from this file's source,
    /// as `tests/settings_readers.rs` does.
    #[test]
    fn every_key_constant_has_a_schema_row_of_its_kind() {
        let consts = key_constants(include_str!("config.rs"));
        assert_eq!(consts.len(), SCHEMA.len(), "one constant per schema row");
        for (name, ty, key) in consts {
            let s = spec(&key).unwrap_or_else(|| panic!("{name} = {key:?} has no schema row"));
            let ok = matches!(
                (ty.as_str(), s.kind),
                ("FloatKey", Kind::Float { .. })
                    | ("IntKey", Kind::Int { .. })
                    | ("BoolKey", Kind::Bool)
                    | ("ChoiceKey", Kind::Choice { .. })
                    | ("ColorKey", Kind::Color)
                    | ("PoseKey", Kind::Pose)
            );
            assert!(ok, "{name}: {ty} but the schema says {:?}", s.kind);
        }
    }

    #[test]
    fn colours_are_validated_and_a_bad_one_is_refused_naming_value_and_form() {
        let mut c = Config::new();
        c.set(HEAT_OPEN_AREA_COLOR, Value::Text("#12AbEf".into())).unwrap();
        assert_eq!(c.color(HEAT_OPEN_AREA_COLOR), [0x12, 0xab, 0xef]);
        assert_eq!(c.get(HEAT_OPEN_AREA_COLOR.name()), Some(&Value::Text("#12abef".into())));
        for bad in ["red", "#12345", "#1234567", "12abef", "#12abeg", ""] {
            let e = c.set(HEAT_COLLISION_AREA_COLOR, Value::Text(bad.into())).unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")) && e.contains("#rrggbb") && e.contains(HEAT_COLLISION_AREA_COLOR.name()), "{e}");
        }
        assert!(c.set(HEAT_COLLISION_AREA_COLOR, Value::Int(3)).is_err());
        assert_eq!(c.color(HEAT_COLLISION_AREA_COLOR), [0xe0, 0, 0]);
        let before = c.clone();
        let e = c.import_json(r##"{"heat_map.open_area_color": "#000000", "heat_map.collision_area_color": "blue"}"##).unwrap_err();
        assert!(e.to_string().contains("\"blue\""), "{e}");
        assert!(c.import_key_values("HEATMAP_COLLISIONAREA_COLOR=#zz0000\n").is_err());
        assert_eq!(c, before);
        c.import_key_values("HEATMAP_COLLISIONAREA_COLOR=#0000FF\n").unwrap();
        assert_eq!(c.color(HEAT_COLLISION_AREA_COLOR), [0, 0, 255]);
    }

    #[test]
    fn every_setting_says_when_it_applies_and_the_schema_json_carries_it() {
        let v: serde_json::Value = serde_json::from_str(&Config::new().schema_json()).unwrap();
        for row in v.as_array().unwrap() {
            assert!(matches!(row["applies"].as_str(), Some("now" | "connect")), "{row}");
        }
        let applies = |k: &str| spec(k).unwrap().applies;
        assert_eq!(applies(TRACKER_KIND.name()), Applies::Connect);
        assert_eq!(applies(EMULATOR_SEED.name()), Applies::Connect);
        assert_eq!(applies(CONTROLLER_WATCHDOG_MS.name()), Applies::Now);
        let colour = v.as_array().unwrap().iter().find(|r| r["key"] == HEAT_OPEN_AREA_COLOR.name()).unwrap();
        assert_eq!(colour["kind"]["type"], "color");
    }

    #[test]
    fn out_of_range_is_refused_with_key_value_and_range() {
        let mut c = Config::new();
        let err = c.set(NAV_TARGET_SPEED_MM_S, Value::Float(900.0)).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(NAV_TARGET_SPEED_MM_S.name()) && msg.contains("900") && msg.contains("[20, 500] mm/s"), "{msg}");
        assert_eq!(c.f64(NAV_TARGET_SPEED_MM_S), 200.0);
        let err = c.set(NAV_POINTS_KERNEL, Value::Text("cubic".into())).unwrap_err();
        assert!(err.to_string().contains("natural | clamped | catmull-rom"));
        assert!(c.set(SPLINE_NAV_ALIGN, Value::Int(1)).is_err());
        assert!(c.set("no.such.key", Value::Bool(true)).is_err());
        assert!(c.set(NAV_TARGET_SPEED_MM_S, Value::Float(f64::NAN)).is_err());
        c.set(NAV_TARGET_SPEED_MM_S, Value::Int(300)).unwrap();
        assert_eq!(c.f64(NAV_TARGET_SPEED_MM_S), 300.0);
    }

    #[test]
    fn the_watchdog_is_capped_at_one_second_and_the_error_names_value_and_range() {
        let mut c = Config::new();
        let err = c.set(CONTROLLER_WATCHDOG_MS, Value::Int(5000)).unwrap_err().to_string();
        assert!(err.contains(CONTROLLER_WATCHDOG_MS.name()) && err.contains("5000") && err.contains("[50, 1000] ms"), "{err}");
        assert_eq!(c.i64(CONTROLLER_WATCHDOG_MS), 200);
        assert!(c.import_json(r#"{"controller.watchdog_ms": 1001}"#).is_err());
        c.set(CONTROLLER_WATCHDOG_MS, Value::Int(1000)).unwrap();
        assert_eq!(c.i64(CONTROLLER_WATCHDOG_MS), 1000);
    }

    #[test]
    fn json_export_import_round_trips() {
        let mut a = Config::new();
        a.set(NAV_TARGET_SPEED_MM_S, Value::Float(123.5)).unwrap();
        a.set(SPLINE_NAV_ALIGN, Value::Bool(false)).unwrap();
        a.set(NAV_POINTS_KERNEL, Value::Text("catmull-rom".into())).unwrap();
        a.set(HEAT_OPEN_AREA_COLOR, Value::Text("#123456".into())).unwrap();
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
        // SPLINEDISCOVERYTASK_INTERVAL and NAVIGATION_WHEEL_SPLINE_KERNEL are retired: skipped.
        let text = "[emss]\n# comment\nSPLINEDISCOVERYTASK_INTERVAL=200\nSPLINENAVIGATIONTASK_ALIGN_ROBOT_WITH_SPLINE_=false\nNAVIGATION_WHEEL_SPLINE_KERNEL=clamped\nNAVIGATION_NAVPOINTS_SPLINE_KERNEL=clamped\nROBOT_BUMPER_COLLISION_OFFSET_MM=170\n";
        assert_eq!(c.import_key_values(text).unwrap(), 3);
        assert!(!c.bool(SPLINE_NAV_ALIGN));
        assert_eq!(c.choice(NAV_POINTS_KERNEL), "clamped");
        assert_eq!(c.f64(ROBOT_BUMPER_OFFSET_MM), 170.0);
    }

    #[test]
    fn schema_json_lists_every_setting() {
        let v: serde_json::Value = serde_json::from_str(&Config::new().schema_json()).unwrap();
        assert_eq!(v.as_array().map(|a| a.len()), Some(SCHEMA.len()));
        assert_eq!(v[0]["key"], CONTROLLER_KIND.name());
        assert!(v[0]["allowed"].as_str().is_some());
    }
}
