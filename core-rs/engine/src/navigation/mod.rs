//! Navigation with wheel splines (report 4.5.1, 5.3.5, settings 5.3.10.8 and 5.3.10.14).
//!
//! [`NavigationPath`] holds the way points and the navigation curve through them, with an arc-length
//! table. [`WheelSplines`] turns that curve into one left/right wheel speed pair per controller tick.
//!
//! Differences from the report, and why:
//! - Wheel nodes are placed by *arc length* along the navigation curve, not by the chord between way
//!   points (the report's footnote 18 admits the chord is imprecise): one tick moves the robot's
//!   centre by `speed · interval` along the curve, whatever the way points' spacing.
//! - The wheel speeds of a tick are those of the constant-curvature arc from one node to the next:
//!   left = (Δs − b·Δθ)/Δt, right = (Δs + b·Δθ)/Δt (Δθ counter-clockwise on screen, b the wheel
//!   offset). The report takes |L′|, |R′| of splines fitted through the wheel nodes instead; that is
//!   the same to first order, but a norm cannot go negative, so an inner wheel that must reverse on a
//!   turn tighter than b came out wrong. The wheel curves here are the exact offset curves
//!   c(s) ± b·left(θ(s)), so no spline has to be fitted through the wheel nodes at all.
//! - A curvature-aware speed profile: where driving at the target speed would need a wheel faster than
//!   the limit (±500 mm/s on the Create), the tick's centre distance is shortened until the faster
//!   wheel is at the limit; a cusp the wheels cannot follow at all becomes turning on the spot.

mod path;
mod wheels;

pub use path::NavigationPath;
pub use wheels::{WheelNode, WheelSplines, WheelStep};

use serde::{Deserialize, Serialize};

use crate::geometry::Pose;
use crate::kinematics::WheelSpeeds;
use crate::spline::{CurveKernel, SplineError};

/// The Create's wheel speed limit, mm/s (OI Drive Direct range).
pub const CREATE_MAX_WHEEL_SPEED_MM_S: f64 = 500.0;
/// Half the Create's wheel base (about 258 mm).
pub const CREATE_WHEEL_OFFSET_MM: f64 = 129.0;
/// Allowed controller intervals, ms: shorter than the sensor stream's 15 ms is pointless, and a
/// robot left unattended for more than 10 s between commands is not navigating.
pub const INTERVAL_RANGE_MS: (f64, f64) = (1.0, 10_000.0);
/// A plan longer than this many ticks is refused rather than filling memory.
pub const MAX_TICKS: usize = 500_000;

/// What the task should command this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelSpeedStep {
    Speeds(WheelSpeeds),
    Finished,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavError {
    #[error("navigation needs at least 2 way points, it has {count}")]
    TooFewPoints { count: usize },
    #[error("setting {name} = {value} is outside its allowed range {range}")]
    BadSetting { name: &'static str, value: f64, range: &'static str },
    #[error("automatic start points need the robot's start pose (settings.start_pose)")]
    MissingStartPose,
    #[error("the path needs {ticks} ticks, more than the {max} allowed: raise the speed or the interval")]
    TooManyTicks { ticks: usize, max: usize },
    #[error("navigation curve: {0}")]
    Spline(#[from] SplineError),
}

/// Kernel of the navigation curve (NAVIGATION_NAVPOINTS_SPLINE_KERNEL). `Clamped` starts along the
/// start pose's heading when one is given, otherwise along the first chord; it ends along the last.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum NavKernel {
    #[default]
    Natural,
    Clamped,
    CatmullRom,
}

impl NavKernel {
    pub fn from_name(name: &str) -> Result<NavKernel, SplineError> {
        Ok(match CurveKernel::from_name(name)? {
            CurveKernel::Natural => NavKernel::Natural,
            CurveKernel::Clamped { .. } => NavKernel::Clamped,
            CurveKernel::CatmullRom => NavKernel::CatmullRom,
        })
    }

    pub(crate) fn curve_kernel(self, start_heading_deg: Option<f64>) -> CurveKernel {
        match self {
            NavKernel::Natural => CurveKernel::Natural,
            NavKernel::Clamped => CurveKernel::Clamped { start_heading_deg, end_heading_deg: None },
            NavKernel::CatmullRom => CurveKernel::CatmullRom,
        }
    }
}

/// Navigation settings (report 5.3.10.14 NAVIGATION_*, ROBOT_WHEEL_OFFSET_MM).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NavigationSettings {
    /// NAVIGATION_TARGET_SPEED_MMPS: speed of the robot's centre along the curve, (0, 500].
    pub target_speed_mm_s: f64,
    /// NAVIGATION_INTERVAL: the controller tick the wheel nodes are spaced for, [1, 10000] ms.
    pub interval_ms: f64,
    /// ROBOT_WHEEL_OFFSET_MM: distance from the centre to each wheel, (0, 1000].
    pub wheel_offset_mm: f64,
    /// Speed limit of each wheel, (0, 500]; the speed profile keeps both wheels within ± this.
    pub max_wheel_speed_mm_s: f64,
    /// NAVIGATION_NAVPOINTS_SPLINE_KERNEL.
    pub kernel: NavKernel,
    /// Chord-length (non-uniform) curve parameters instead of 0, 1, 2, … (ignored by Catmull-Rom,
    /// which is always centripetal).
    pub chord_length: bool,
    /// NAVIGATION_DYNAMIC_INTERVAL_ENABLED: accept other intervals, re-planning past the flexibility.
    /// Off: a call with another interval than `interval_ms` returns Finished, as in the report.
    pub dynamic_interval: bool,
    /// NAVIGATION_DYNAMIC_INTERVAL_FLEXIBILITY_MS, ≥ 0.
    pub interval_flexibility_ms: f64,
    /// NAVIGATION_AUTOMATICALLY_ADD_STARTING_NAV_POINTS: put the robot's position and a point a
    /// little ahead along its heading before the way points, so the curve starts where the robot
    /// stands and the way it faces. Needs `start_pose`.
    pub auto_start_points: bool,
    /// The robot's pose when the path is built (tracked frame); used by the automatic start points
    /// and by the clamped kernel's start heading.
    pub start_pose: Option<Pose>,
    /// Ticks already driven: `wheel_speed(tick)` answers for node `tick_offset + tick`.
    pub tick_offset: u32,
}

impl Default for NavigationSettings {
    fn default() -> Self {
        NavigationSettings {
            target_speed_mm_s: 200.0,
            interval_ms: 100.0,
            wheel_offset_mm: CREATE_WHEEL_OFFSET_MM,
            max_wheel_speed_mm_s: CREATE_MAX_WHEEL_SPEED_MM_S,
            kernel: NavKernel::Natural,
            chord_length: true,
            dynamic_interval: false,
            interval_flexibility_ms: 20.0,
            auto_start_points: false,
            start_pose: None,
            tick_offset: 0,
        }
    }
}

fn check(name: &'static str, value: f64, ok: bool, range: &'static str) -> Result<(), NavError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(NavError::BadSetting { name, value, range })
    }
}

impl NavigationSettings {
    pub fn validate(&self) -> Result<(), NavError> {
        let s = self;
        check("target_speed_mm_s", s.target_speed_mm_s, s.target_speed_mm_s > 0.0 && s.target_speed_mm_s <= 500.0, "(0, 500]")?;
        let (lo, hi) = INTERVAL_RANGE_MS;
        check("interval_ms", s.interval_ms, s.interval_ms >= lo && s.interval_ms <= hi, "[1, 10000]")?;
        check("wheel_offset_mm", s.wheel_offset_mm, s.wheel_offset_mm > 0.0 && s.wheel_offset_mm <= 1000.0, "(0, 1000]")?;
        check(
            "max_wheel_speed_mm_s",
            s.max_wheel_speed_mm_s,
            s.max_wheel_speed_mm_s > 0.0 && s.max_wheel_speed_mm_s <= CREATE_MAX_WHEEL_SPEED_MM_S,
            "(0, 500]",
        )?;
        check("interval_flexibility_ms", s.interval_flexibility_ms, s.interval_flexibility_ms >= 0.0, "[0, ∞)")?;
        if let Some(p) = s.start_pose {
            for (name, v) in [("start_pose.x_mm", p.x_mm), ("start_pose.y_mm", p.y_mm), ("start_pose.heading_deg", p.heading_deg)] {
                check(name, v, true, "finite numbers")?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
