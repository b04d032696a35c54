//! What the robot senses, as one picture: the tracked pose, the bumpers, the IR range, the wall sensor,
//! the wheel drops, the latched stop and the joystick, with the settings in force. The Core builds it
//! each tick; tasks, the exploration tasks and the robot map all read it, and none of them reads
//! anything else about the robot. [`senses`] turns the picture into the robot's own map.

pub mod senses;

pub use senses::Senses;

use crate::config::Config;
use crate::geometry::Pose;
use crate::maps::exploration::ExplorationMap;
use crate::power::BatteryView;
use emss_oi::{HomeBaseCodes, Model, OiMode};

/// What a task sees each tick. Built by the Core; construct with [`TaskContext::new`] and set the
/// fields you have, so fields added later do not break callers.
#[derive(Debug, Clone, Copy)]
pub struct TaskContext<'a> {
    pub now_ms: f64,
    /// Time since the previous task tick.
    pub dt_ms: f64,
    /// The movement tracker's pose (odometry), not the truth: what the robot steers by.
    pub pose: Pose,
    /// The turn the robot has most likely made but not yet reported (the angle packet's carried
    /// fraction, `MovementTracker::unread_turn_deg`), deg: what the sensors saw is placed with the pose
    /// turned by this ([`sensing_pose`](Self::sensing_pose)).
    pub unread_turn_deg: f64,
    pub bump_left: bool,
    pub bump_right: bool,
    /// Distance of the obstacle ahead from the bumper, `None` when nothing is within range: the IR
    /// range finder's on the Create, the light bumper's forward sensors' on the Create 2.
    pub ir_range_mm: Option<f64>,
    /// The Create 2's light bumper: each of its six sensors' gap from the bumper (left to right, at
    /// `light_bumper::SENSOR_ANGLES_DEG`), `None` for nothing within reach. `None` on a robot without.
    pub light_bumper_mm: Option<[Option<f64>; 6]>,
    pub wheel_drop: bool,
    /// The wall sensor (packet 8): a wall close on the robot's right.
    pub wall: bool,
    /// A latched emergency stop is engaged (the user's, the watchdog's, a wheel drop, or a bump /
    /// IR-buffer stop under a task that does not handle contacts); the controller already forces
    /// zero speed and the Task Manager interrupts the running task.
    pub emergency_stop: bool,
    /// Joystick yoke (x = left/right, y = forward/back), each in [-1, 1], when the joystick is active.
    pub joystick: Option<(f64, f64)>,
    /// Packet 17 as the robot's omnidirectional IR receiver has it (255 on a Create: nothing received).
    pub ir_byte: u8,
    /// The Create 2's left and right dock receivers (52, 53), when streamed.
    pub ir_bytes_side: Option<(u8, u8)>,
    /// The model's Home Base codes, to decode the IR bytes with.
    pub home_base_codes: HomeBaseCodes,
    /// The OI mode the robot last reported (packet 35), `None` before it did.
    pub oi_mode: Option<OiMode>,
    /// The battery packets, once they arrived (packet 34's Home Base bit included).
    pub battery: Option<BatteryView>,
    /// Where the Home Base's emitter stands in the robot's frame (beams along the heading): the
    /// `home_base.pose` setting, or where the robot learnt it by starting on the contacts.
    pub home_base: Option<Pose>,
    /// The Core's own robot map (fed every frame whatever drives), for tasks that plan on it.
    pub robot_map: Option<&'a ExplorationMap>,
    pub settings: &'a Config,
}

impl<'a> TaskContext<'a> {
    pub fn new(settings: &'a Config) -> Self {
        TaskContext {
            now_ms: 0.0,
            dt_ms: 0.0,
            pose: Pose::default(),
            unread_turn_deg: 0.0,
            bump_left: false,
            bump_right: false,
            ir_range_mm: None,
            light_bumper_mm: None,
            wheel_drop: false,
            wall: false,
            emergency_stop: false,
            joystick: None,
            ir_byte: 255,
            ir_bytes_side: None,
            home_base_codes: Model::Create.spec().home_base,
            oi_mode: None,
            battery: None,
            home_base: None,
            robot_map: None,
            settings,
        }
    }

    /// The pose to place what the sensors see with: the tracked pose and the turn not yet reported.
    pub fn sensing_pose(&self) -> Pose {
        let lag = if self.unread_turn_deg.is_finite() { self.unread_turn_deg } else { 0.0 };
        Pose { heading_deg: self.pose.heading_deg + lag, ..self.pose }
    }

    pub fn bumped(&self) -> bool {
        self.bump_left || self.bump_right
    }

    /// Packet 34 says the robot sits on the Home Base's charging contacts.
    pub fn on_home_base(&self) -> bool {
        self.battery.is_some_and(|b| b.on_home_base)
    }
}

