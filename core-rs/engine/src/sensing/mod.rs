//! What the robot senses, as one picture: the tracked pose, the bumpers, the IR range, the wheel drops,
//! the latched stop and the joystick, with the settings in force. The Core builds it each tick; tasks,
//! the exploration tasks and the robot map all read it, and none of them reads anything else about
//! the robot. [`senses`] turns the picture into the robot's own map.

pub mod senses;

pub use senses::Senses;

use crate::config::Config;
use crate::geometry::Pose;

/// What a task sees each tick. Built by the Core; construct with [`TaskContext::new`] and set the
/// fields you have, so fields added later do not break callers.
#[derive(Debug, Clone, Copy)]
pub struct TaskContext<'a> {
    pub now_ms: f64,
    /// Time since the previous task tick.
    pub dt_ms: f64,
    /// The movement tracker's pose (odometry), not the truth.
    pub pose: Pose,
    pub bump_left: bool,
    pub bump_right: bool,
    /// IR range finder distance ahead, `None` when nothing is within range.
    pub ir_range_mm: Option<f64>,
    pub wheel_drop: bool,
    /// A latched emergency stop is engaged (the user's, the watchdog's, a wheel drop, or a bump /
    /// IR-buffer stop under a task that does not handle contacts); the controller already forces
    /// zero speed and the Task Manager interrupts the running task.
    pub emergency_stop: bool,
    /// Joystick yoke (x = left/right, y = forward/back), each in [-1, 1], when the joystick is active.
    pub joystick: Option<(f64, f64)>,
    pub settings: &'a Config,
}

impl<'a> TaskContext<'a> {
    pub fn new(settings: &'a Config) -> Self {
        TaskContext {
            now_ms: 0.0,
            dt_ms: 0.0,
            pose: Pose::default(),
            bump_left: false,
            bump_right: false,
            ir_range_mm: None,
            wheel_drop: false,
            emergency_stop: false,
            joystick: None,
            settings,
        }
    }

    pub fn bumped(&self) -> bool {
        self.bump_left || self.bump_right
    }
}

