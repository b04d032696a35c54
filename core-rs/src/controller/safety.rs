//! Safety (report 5.3.3.3, Code 5-8), applied to whatever the active mode or task asked for, after
//! it, so nothing upstream can bypass it: collision (bump) and IR-obstacle emergency stops, a latched
//! emergency stop from the user or the watchdog, and the wheel limit.
//!
//! Deliberate differences from the report's code, each for a reason:
//! * The report compares the raw IR reading with a cutoff "value" and with a buffer in mm. Here the
//!   reading is first converted to mm (`ir_range::analog_to_mm`, table 7-2) and both limits are mm.
//! * The IR emergency stop fires only when the command has a forward component: the sensor looks
//!   straight ahead, and a robot stopped in front of a wall must still be able to turn or back away.
//! * A bump latches the stop on its rising edge. While the bumper stays pressed after the user
//!   released the stop, forward motion is blocked but turning and reversing are allowed, so the user
//!   can drive out of the corner (the report's reason for keeping manual modes).

use super::StopReason;
use crate::kinematics::WheelSpeeds;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SafetySettings {
    /// EMSSCONTROLLER_EMERGENCY_STOP_ENABLED: stop on collision and inside the IR buffer.
    pub emergency_stop_enabled: bool,
    /// EMSSCONTROLLER_SHARP_IR_SENSOR_CUTOFF_VALUE, as a distance: nearer readings are obstacles.
    pub ir_cutoff_mm: f64,
    /// EMSSCONTROLLER_SHARP_IR_SENSOR_EMERGENCYSTOP_BUFFER_MM.
    pub ir_emergency_buffer_mm: f64,
    /// Always stop when a wheel drops (the robot in Safe mode also does).
    pub stop_on_wheel_drop: bool,
    pub max_wheel_mm_s: f64,
}

/// What the sensors said this tick.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SafetyInput {
    pub bump_left: bool,
    pub bump_right: bool,
    pub wheel_drop: bool,
    /// IR range in mm, `None` when nothing is in range or the reading is off the table.
    pub ir_range_mm: Option<f64>,
}

/// What safety noticed, for the log and the maps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SafetyEvent {
    /// Rising edge of either bumper (the report's `signalCollision`).
    Collision { left: bool, right: bool },
    /// IR reading below the cutoff (the report's `signalObjectDetected`), every tick it holds.
    ObjectDetected { range_mm: f64 },
    /// A command was not finite; it was replaced by a stop.
    InvalidCommand,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Safety {
    latched: Option<StopReason>,
    bump_was_pressed: bool,
}

impl Safety {
    pub fn latched(&self) -> Option<&StopReason> {
        self.latched.as_ref()
    }

    /// Latches a stop; the first reason is kept until release. Returns true if newly latched.
    pub fn latch(&mut self, reason: StopReason) -> bool {
        if self.latched.is_some() {
            return false;
        }
        self.latched = Some(reason);
        true
    }

    /// Releases the latch. A bumper still pressed now does not re-latch (only a new press does).
    pub fn release(&mut self) -> Option<StopReason> {
        self.latched.take()
    }

    /// Filters `desired` and returns what may go to the wheels, plus newly latched reason if any.
    pub fn apply(
        &mut self,
        desired: WheelSpeeds,
        input: &SafetyInput,
        settings: &SafetySettings,
        events: &mut Vec<SafetyEvent>,
    ) -> (WheelSpeeds, Option<StopReason>) {
        let mut newly = None;
        let mut latch = |s: &mut Safety, r: StopReason| {
            if s.latch(r.clone()) {
                newly = Some(r);
            }
        };

        let mut w = desired;
        if !(w.left_mm_s.is_finite() && w.right_mm_s.is_finite()) {
            events.push(SafetyEvent::InvalidCommand);
            w = WheelSpeeds::default();
        }
        w.left_mm_s = w
            .left_mm_s
            .clamp(-settings.max_wheel_mm_s, settings.max_wheel_mm_s);
        w.right_mm_s = w
            .right_mm_s
            .clamp(-settings.max_wheel_mm_s, settings.max_wheel_mm_s);

        let pressed = input.bump_left || input.bump_right;
        if pressed && !self.bump_was_pressed {
            events.push(SafetyEvent::Collision {
                left: input.bump_left,
                right: input.bump_right,
            });
            if settings.emergency_stop_enabled {
                latch(
                    self,
                    StopReason::Collision {
                        left: input.bump_left,
                        right: input.bump_right,
                    },
                );
            }
        }
        self.bump_was_pressed = pressed;

        if input.wheel_drop && settings.stop_on_wheel_drop {
            latch(self, StopReason::WheelDrop);
        }

        let forward = w.left_mm_s + w.right_mm_s > 0.0;
        if let Some(range_mm) = input.ir_range_mm.filter(|r| r.is_finite()) {
            if range_mm < settings.ir_cutoff_mm {
                events.push(SafetyEvent::ObjectDetected { range_mm });
                if settings.emergency_stop_enabled
                    && range_mm < settings.ir_emergency_buffer_mm
                    && forward
                {
                    latch(self, StopReason::IrObstacle { range_mm });
                }
            }
        }

        if self.latched.is_some() {
            return (WheelSpeeds::default(), newly);
        }
        if pressed && forward && settings.emergency_stop_enabled {
            // Pressed bumper after a release: only turning in place or backing away.
            let mean = (w.left_mm_s + w.right_mm_s) / 2.0;
            w.left_mm_s -= mean;
            w.right_mm_s -= mean;
        }
        (w, newly)
    }
}
