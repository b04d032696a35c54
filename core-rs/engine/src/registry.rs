//! Builds a task from its name and string parameters (the CLI's `--param key=value`, the Task
//! Editor's form), validating each against the task's parameter schema. The schema is exported as
//! JSON so the Task Editor generates its form (name, unit, default, range) from it.

use crate::discovery::bounce::DiscoveryTask;
use crate::tasks::time_limit::TimeLimited;
use crate::discovery::frontier::FrontierChoice;
use crate::discovery::frontier_task::{FrontierTask, FrontierTaskSettings};
use crate::discovery::height_map::Discovered;
use crate::discovery::spline_discovery::{SplineDiscoverySettings, SplineDiscoveryTask};
use crate::tasks::spline_navigation::SplineNavigationTask;
use crate::tasks::straight_path::StraightPathMoveTask;
use crate::tasks::test_move::{Pattern, TestMoveTask, PATTERN_NAMES};
use crate::tasks::weighted::WeightedTask;
use crate::mission::{DockTask, MissionTask};
use crate::tasks::{Task, TaskError};
use crate::config::{keys, Config, FloatKey};
use nalgebra::Vector2;
use serde::Serialize;

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ParamKind {
    Number { min: f64, max: f64 },
    Choice { choices: &'static [&'static str] },
    /// Navigation points `x_mm,y_mm;x_mm,y_mm;…` (the CLI's `--nav`, the viewport's Nav Points).
    Points { min_points: usize },
}

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize)]
pub struct ParamSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub kind: ParamKind,
    /// Default as text; "" = required (or, for numbers, "from the settings": see `default_setting`).
    pub default: &'static str,
    /// A setting whose current value is the default, when the default is not fixed.
    #[cfg_attr(feature = "ts", ts(type = "string | null"))]
    pub default_setting: Option<FloatKey>,
    pub description: &'static str,
}

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize)]
pub struct TaskSpec {
    pub name: &'static str,
    pub report_section: &'static str,
    pub description: &'static str,
    pub params: &'static [ParamSpec],
    /// The task expects to touch walls and handles its bumper itself (the bounce), for the Task
    /// Editor. The Core asks the task itself (`Task::handles_contacts`); a test keeps the two equal.
    pub handles_contacts: bool,
}

const SPEED: ParamKind = ParamKind::Number { min: 20.0, max: 500.0 };
const MAX_S: ParamKind = ParamKind::Number { min: 0.0, max: 1.0e6 };
const COORD: ParamKind = ParamKind::Number { min: -1.0e6, max: 1.0e6 };

pub static TASKS: &[TaskSpec] = &[
    TaskSpec {
        name: "test-move",
        report_section: "5.3.7.2",
        description: "Diagnostic test movements",
        handles_contacts: false,
        params: &[
            ParamSpec { name: "pattern", unit: "", kind: ParamKind::Choice { choices: PATTERN_NAMES }, default: "square", default_setting: None, description: "Which test movement" },
            ParamSpec { name: "size_mm", unit: "mm", kind: ParamKind::Number { min: 10.0, max: 10000.0 }, default: "", default_setting: Some(keys::TEST_MOVE_SIZE_MM), description: "Side (square, triangle), length (straight) or diameter (circles)" },
            ParamSpec { name: "speed_mm_s", unit: "mm/s", kind: SPEED, default: "", default_setting: Some(keys::TEST_MOVE_SPEED_MM_S), description: "Driving speed (wheel speed when turning)" },
        ],
    },
    TaskSpec {
        name: "straight-path",
        report_section: "5.3.7.3",
        description: "Turn toward a point and drive straight to it",
        handles_contacts: false,
        params: &[
            ParamSpec { name: "x_mm", unit: "mm", kind: COORD, default: "", default_setting: None, description: "Target x in the floor frame" },
            ParamSpec { name: "y_mm", unit: "mm", kind: COORD, default: "", default_setting: None, description: "Target y in the floor frame (down)" },
            ParamSpec { name: "speed_mm_s", unit: "mm/s", kind: SPEED, default: "", default_setting: Some(keys::STRAIGHT_PATH_SPEED_MM_S), description: "Driving speed" },
        ],
    },
    TaskSpec {
        name: "spline-navigation",
        report_section: "5.3.7.4",
        description: "Follow the wheel splines through the navigation points",
        handles_contacts: false,
        params: &[
            ParamSpec { name: "nav", unit: "mm", kind: ParamKind::Points { min_points: 1 }, default: "", default_setting: None, description: "Navigation points x,y;x,y;…" },
            ParamSpec { name: "speed_mm_s", unit: "mm/s", kind: SPEED, default: "", default_setting: Some(keys::NAV_TARGET_SPEED_MM_S), description: "Target speed along the curve" },
        ],
    },
    TaskSpec {
        name: "discovery",
        report_section: "5.3.7.5",
        description: "Bounce: straight until an obstacle, turn away by the detour angle, go on",
        handles_contacts: true,
        params: &[ParamSpec { name: "max_s", unit: "s", kind: MAX_S, default: "0", default_setting: None, description: "Stop after this long (0 = until stopped)" }],
    },
    TaskSpec {
        name: "spline-discovery",
        report_section: "5.3.7.6",
        description: "Explore by driving splines along the cut level of the height map, re-planning as the robot's map grows",
        handles_contacts: true,
        params: &[
            ParamSpec { name: "max_s", unit: "s", kind: MAX_S, default: "0", default_setting: None, description: "Stop after this long (0 = until explored)" },
            ParamSpec { name: "mode", unit: "", kind: ParamKind::Choice { choices: &["sweep", "map_then_sweep", "map"] }, default: "sweep", default_setting: None, description: "sweep: sweep the floor as it is found (coverage lanes, frontiers when they run out, the height map for what is left), done when it is swept; map_then_sweep: map first, then sweep the floor it has only seen; map: done when the room is known (seen or swept), the report's discovery" },
            ParamSpec { name: "stall_s", unit: "s", kind: ParamKind::Number { min: 5.0, max: 86_400.0 }, default: "60", default_setting: None, description: "Escape (back along the trail, then 45 s following a wall with the wall sensor) when the map gains nothing for this long; give up after three escapes in a row that gain nothing" },
            ParamSpec { name: "stall", unit: "", kind: ParamKind::Choice { choices: &["scaled", "fixed"] }, default: "scaled", default_setting: None, description: "scaled: stall_s plus the drive time of the longest plan since the map last grew; fixed: stall_s alone" },
        ],
    },
    TaskSpec {
        name: "frontier",
        report_section: "baseline (Yamauchi 1997)",
        description: "Drive the A* path to the nearest (or best) reachable frontier of the robot's map, repeat",
        handles_contacts: true,
        params: &[
            ParamSpec { name: "max_s", unit: "s", kind: MAX_S, default: "0", default_setting: None, description: "Stop after this long (0 = until no frontier is reachable)" },
            ParamSpec { name: "choice", unit: "", kind: ParamKind::Choice { choices: &["nearest", "best"] }, default: "nearest", default_setting: None, description: "nearest: shortest path first; best: size / (path + 1 m)" },
            ParamSpec { name: "speed_mm_s", unit: "mm/s", kind: SPEED, default: "", default_setting: Some(keys::NAV_TARGET_SPEED_MM_S), description: "Driving speed" },
        ],
    },
    TaskSpec {
        name: "dock",
        report_section: "3.5 (issue 11)",
        description: "Go home onto the Home Base: the way back on the robot's map, then home on its beams; re-anchors the tracked pose on the contacts",
        handles_contacts: true,
        params: &[],
    },
    TaskSpec {
        name: "mission",
        report_section: "glossary, 3.5 (issue 11)",
        description: "Explore, go home when the battery says so, charge, carry on; dock and charge when done",
        handles_contacts: true,
        params: &[
            ParamSpec { name: "explore", unit: "", kind: ParamKind::Choice { choices: &["spline-discovery", "frontier"] }, default: "spline-discovery", default_setting: None, description: "The exploration task the mission runs" },
            ParamSpec { name: "passes", unit: "", kind: ParamKind::Number { min: 0.0, max: 1000.0 }, default: "1", default_setting: None, description: "Exploration passes, each a fresh run after charging (0 = until stopped)" },
            ParamSpec { name: "max_s", unit: "s", kind: MAX_S, default: "0", default_setting: None, description: "Stop the mission after this long (0 = until done)" },
        ],
    },
    TaskSpec {
        name: "weighted",
        report_section: "4.5.2",
        description: "Steer through the navigation points with the system of weights",
        handles_contacts: false,
        params: &[
            ParamSpec { name: "nav", unit: "mm", kind: ParamKind::Points { min_points: 1 }, default: "", default_setting: None, description: "Navigation points x,y;x,y;…" },
        ],
    },
];

pub fn task_spec(name: &str) -> Option<&'static TaskSpec> {
    TASKS.iter().find(|t| t.name == name)
}

pub fn specs_json() -> String {
    serde_json::to_string(TASKS).unwrap_or_else(|_| "[]".into())
}

fn known_tasks() -> String {
    TASKS.iter().map(|t| t.name).collect::<Vec<_>>().join(", ")
}

/// Parses `x_mm,y_mm;x_mm,y_mm;…` (spaces allowed, a trailing `;` ignored).
pub fn parse_points(text: &str) -> Result<Vec<Vector2<f64>>, TaskError> {
    let mut out = Vec::new();
    for (i, part) in text.split(';').map(str::trim).filter(|p| !p.is_empty()).enumerate() {
        let bad = || TaskError::BadParameter {
            name: "nav".into(),
            value: format!("point {} {part:?}", i + 1),
            allowed: "x_mm,y_mm with finite numbers".into(),
        };
        let (x, y) = part.split_once(',').ok_or_else(bad)?;
        let x: f64 = x.trim().parse().map_err(|_| bad())?;
        let y: f64 = y.trim().parse().map_err(|_| bad())?;
        if !(x.is_finite() && y.is_finite()) {
            return Err(bad());
        }
        out.push(Vector2::new(x, y));
    }
    Ok(out)
}

/// Validated parameter values of one task.
struct Params<'a> {
    spec: &'static TaskSpec,
    given: &'a [(String, String)],
    settings: &'a Config,
}

impl Params<'_> {
    fn raw(&self, name: &str) -> Option<&str> {
        self.given.iter().rev().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    fn param(&self, name: &str) -> &'static ParamSpec {
        // Only called with names from the task's own spec.
        self.spec.params.iter().find(|p| p.name == name).unwrap_or(&self.spec.params[0])
    }

    fn number(&self, name: &str) -> Result<Option<f64>, TaskError> {
        let p = self.param(name);
        let text = match self.raw(name) {
            Some(t) => t.to_string(),
            None if !p.default.is_empty() => p.default.to_string(),
            None => match p.default_setting {
                Some(key) => return Ok(Some(self.settings.f64(key))),
                None => return Ok(None),
            },
        };
        let ParamKind::Number { min, max } = p.kind else { return Ok(None) };
        let allowed = format!("[{min}, {max}] {}", p.unit).trim_end().to_string();
        let v: f64 = text.trim().parse().map_err(|_| TaskError::BadParameter { name: name.into(), value: format!("{text:?}"), allowed: allowed.clone() })?;
        if !(v.is_finite() && v >= min && v <= max) {
            return Err(TaskError::BadParameter { name: name.into(), value: text, allowed });
        }
        Ok(Some(v))
    }

    fn required(&self, name: &str) -> Result<f64, TaskError> {
        self.number(name)?.ok_or_else(|| TaskError::BadParameter {
            name: name.into(),
            value: "missing".into(),
            allowed: "a number (required)".into(),
        })
    }

    fn choice(&self, name: &str) -> Result<String, TaskError> {
        let p = self.param(name);
        let v = self.raw(name).unwrap_or(p.default).trim().to_string();
        if let ParamKind::Choice { choices } = p.kind {
            if !choices.contains(&v.as_str()) {
                return Err(TaskError::BadParameter { name: name.into(), value: format!("{v:?}"), allowed: choices.join(" | ") });
            }
        }
        Ok(v)
    }

    fn points(&self, name: &str, extra: &[Vector2<f64>]) -> Result<Vec<Vector2<f64>>, TaskError> {
        let p = self.param(name);
        let mut pts = match self.raw(name) {
            Some(t) => parse_points(t)?,
            None => Vec::new(),
        };
        pts.extend_from_slice(extra);
        let min = match p.kind {
            ParamKind::Points { min_points } => min_points,
            _ => 0,
        };
        if pts.len() < min {
            return Err(TaskError::BadParameter {
                name: name.into(),
                value: format!("{} points", pts.len()),
                allowed: format!("at least {min} navigation point(s) (--nav x_mm,y_mm;…)"),
            });
        }
        Ok(pts)
    }
}

/// Builds a task. `params` are `(name, value)` pairs; `nav` are navigation points given separately
/// (the CLI's `--nav`, the viewport's points), appended after any `nav` parameter.
pub fn build(name: &str, params: &[(String, String)], nav: &[Vector2<f64>], settings: &Config) -> Result<Box<dyn Task>, TaskError> {
    let spec = task_spec(name).ok_or_else(|| TaskError::UnknownTask { name: name.into(), known: known_tasks() })?;
    for (k, _) in params {
        if !spec.params.iter().any(|p| p.name == k) {
            return Err(TaskError::UnknownParameter {
                task: name.into(),
                name: k.clone(),
                known: spec.params.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
            });
        }
    }
    let takes_nav = spec.params.iter().any(|p| matches!(p.kind, ParamKind::Points { .. }));
    if !takes_nav && !nav.is_empty() {
        return Err(TaskError::UnknownParameter { task: name.into(), name: "nav".into(), known: spec.params.iter().map(|p| p.name).collect::<Vec<_>>().join(", ") });
    }
    let p = Params { spec, given: params, settings };
    Ok(match name {
        "test-move" => {
            let pattern = Pattern::parse(&p.choice("pattern")?)?;
            let size = p.required("size_mm")?;
            let speed = p.required("speed_mm_s")?;
            Box::new(TestMoveTask::new(pattern, size, speed))
        }
        "straight-path" => Box::new(StraightPathMoveTask::new(p.required("x_mm")?, p.required("y_mm")?, p.number("speed_mm_s")?)),
        "spline-navigation" => Box::new(SplineNavigationTask::new(p.points("nav", nav)?, p.number("speed_mm_s")?)?),
        "discovery" => {
            let max_s = p.required("max_s")?;
            Box::new(DiscoveryTask::new(if max_s > 0.0 { Some(max_s) } else { None }))
        }
        "spline-discovery" => {
            let mut s = SplineDiscoverySettings::from_config(settings);
            let mode = p.choice("mode")?;
            s.plan.discovered = if mode == "sweep" { Discovered::OpenOnly } else { Discovered::OpenOrSeen };
            s.then_sweep = mode == "map_then_sweep";
            s.stall_s = p.required("stall_s")?;
            s.stall_scales_with_drive = p.choice("stall")? == "scaled";
            Box::new(TimeLimited::new(Box::new(SplineDiscoveryTask::new(s)?), p.required("max_s")?))
        }
        "frontier" => {
            let mut s = FrontierTaskSettings::from_config(settings);
            s.frontier.choice = if p.choice("choice")? == "best" { FrontierChoice::Best } else { FrontierChoice::Nearest };
            s.speed_mm_s = p.required("speed_mm_s")?;
            Box::new(TimeLimited::new(Box::new(FrontierTask::new(s)?), p.required("max_s")?))
        }
        "weighted" => Box::new(WeightedTask::new(p.points("nav", nav)?)?),
        "dock" => Box::new(DockTask::new()),
        "mission" => {
            let explore = p.choice("explore")?;
            let passes = p.required("passes")?;
            if passes.fract() != 0.0 {
                return Err(TaskError::BadParameter { name: "passes".into(), value: passes.to_string(), allowed: "a whole number 0–1000".into() });
            }
            let config = settings.clone();
            // Each pass is a fresh exploration built as the registry builds it, with its defaults.
            let make: crate::mission::ExploreFactory = Box::new(move || build(&explore, &[], &[], &config));
            Box::new(TimeLimited::new(Box::new(MissionTask::new(make, passes as u32)?), p.required("max_s")?))
        }
        other => return Err(TaskError::UnknownTask { name: other.into(), known: known_tasks() }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kv(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn builds_every_task_with_its_defaults_or_required_params() {
        let cfg = Config::new();
        let nav = [Vector2::new(1000.0, 0.0)];
        assert_eq!(build("test-move", &[], &[], &cfg).unwrap().name(), "test-move");
        assert_eq!(build("straight-path", &kv(&[("x_mm", "100"), ("y_mm", "-50")]), &[], &cfg).unwrap().name(), "straight-path");
        assert_eq!(build("spline-navigation", &[], &nav, &cfg).unwrap().name(), "spline-navigation");
        assert_eq!(build("spline-navigation", &kv(&[("nav", "10,20; 30,40")]), &[], &cfg).unwrap().name(), "spline-navigation");
        assert_eq!(build("discovery", &[], &[], &cfg).unwrap().name(), "discovery");
        assert_eq!(build("weighted", &[], &nav, &cfg).unwrap().name(), "weighted");
        for name in ["spline-discovery", "frontier"] {
            let t = build(name, &[], &[], &cfg).unwrap();
            assert_eq!(t.name(), name);
            assert!(t.exploration_map().is_some(), "{name} keeps the robot's map");
        }
        let t = build("spline-discovery", &kv(&[("mode", "sweep"), ("max_s", "30"), ("stall_s", "20")]), &[], &cfg).unwrap();
        assert_eq!(t.name(), "spline-discovery");
        assert!(build("frontier", &kv(&[("choice", "best"), ("speed_mm_s", "300")]), &[], &cfg).is_ok());
    }

    #[test]
    fn exploration_params_are_checked() {
        let cfg = Config::new();
        let e = |r: Result<Box<dyn Task>, TaskError>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let m = e(build("spline-discovery", &kv(&[("mode", "paint")]), &[], &cfg));
        assert!(m.contains("paint") && m.contains("sweep | map_then_sweep | map"), "{m}");
        let m = e(build("spline-discovery", &kv(&[("max_s", "-1")]), &[], &cfg));
        assert!(m.contains("-1") && m.contains("[0, 1000000] s"), "{m}");
        let m = e(build("frontier", &kv(&[("choice", "random")]), &[], &cfg));
        assert!(m.contains("nearest | best"), "{m}");
        assert!(build("frontier", &[], &[Vector2::new(1.0, 1.0)], &cfg).is_err(), "frontier takes no navigation points");
    }

    #[test]
    fn the_spec_flag_matches_what_each_task_tells_the_core() {
        let cfg = Config::new();
        let nav = [Vector2::new(1000.0, 0.0)];
        let params = kv(&[("x_mm", "100"), ("y_mm", "-50")]);
        for spec in TASKS {
            let p: &[(String, String)] = if spec.name == "straight-path" { &params } else { &[] };
            let n: &[Vector2<f64>] = if matches!(spec.name, "spline-navigation" | "weighted") { &nav } else { &[] };
            let task = build(spec.name, p, n, &cfg).unwrap();
            assert_eq!(task.handles_contacts(), spec.handles_contacts, "{}", spec.name);
        }
        assert!(task_spec("discovery").is_some_and(|t| t.handles_contacts));
        assert!(task_spec("straight-path").is_some_and(|t| !t.handles_contacts));
    }

    #[test]
    fn errors_name_the_value_and_the_allowed_range() {
        let cfg = Config::new();
        let e = |r: Result<Box<dyn Task>, TaskError>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let m = e(build("dance", &[], &[], &cfg));
        assert!(m.contains("dance") && m.contains("spline-navigation"), "{m}");
        let m = e(build("test-move", &kv(&[("colour", "red")]), &[], &cfg));
        assert!(m.contains("colour") && m.contains("size_mm"), "{m}");
        let m = e(build("test-move", &kv(&[("speed_mm_s", "900")]), &[], &cfg));
        assert!(m.contains("900") && m.contains("[20, 500] mm/s"), "{m}");
        let m = e(build("test-move", &kv(&[("pattern", "zigzag")]), &[], &cfg));
        assert!(m.contains("zigzag") && m.contains("square"), "{m}");
        let m = e(build("straight-path", &kv(&[("x_mm", "1")]), &[], &cfg));
        assert!(m.contains("y_mm") && m.contains("missing"), "{m}");
        let m = e(build("straight-path", &kv(&[("x_mm", "abc"), ("y_mm", "1")]), &[], &cfg));
        assert!(m.contains("abc"), "{m}");
        assert!(build("spline-navigation", &[], &[], &cfg).is_err());
        assert!(build("discovery", &[], &[Vector2::new(1.0, 1.0)], &cfg).is_err());
        assert!(parse_points("1,2;3").is_err());
        assert!(parse_points("1,2;nan,3").is_err());
        assert_eq!(parse_points("1,2; 3.5 , -4 ;").unwrap(), vec![Vector2::new(1.0, 2.0), Vector2::new(3.5, -4.0)]);
    }

    #[test]
    fn a_mission_takes_its_exploration_and_whole_passes() {
        let cfg = Config::new();
        let e = |r: Result<Box<dyn Task>, TaskError>| r.err().map(|e| e.to_string()).unwrap_or_default();
        let t = build("mission", &kv(&[("explore", "frontier"), ("passes", "0")]), &[], &cfg).unwrap();
        assert_eq!(t.name(), "mission");
        assert!(t.handles_contacts() && t.expects_dock());
        let m = e(build("mission", &kv(&[("passes", "1.5")]), &[], &cfg));
        assert!(m.contains("passes") && m.contains("1.5"), "{m}");
        let m = e(build("mission", &kv(&[("explore", "bounce")]), &[], &cfg));
        assert!(m.contains("bounce"), "{m}");
        assert!(build("dock", &[], &[], &cfg).unwrap().expects_dock());
    }

    #[test]
    fn specs_json_lists_every_task_with_params() {
        let v: serde_json::Value = serde_json::from_str(&specs_json()).unwrap();
        let names: Vec<&str> = v.as_array().unwrap().iter().filter_map(|t| t["name"].as_str()).collect();
        assert_eq!(names, ["test-move", "straight-path", "spline-navigation", "discovery", "spline-discovery", "frontier", "dock", "mission", "weighted"]);
        assert_eq!(v[0]["params"][1]["unit"], "mm");
        assert_eq!(v[0]["params"][2]["kind"]["max"], 500.0);
    }
}
