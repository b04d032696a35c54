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
//! * A running task that handles contacts itself (the bounce, the exploration tasks) is not stopped
//!   for good by a bump or the IR buffer: latching would hold it until a person releases the stop,
//!   which defeats a task whose job is to touch walls. Safety still has the last word in the same
//!   tick: on a new press, a command with a forward component is replaced by zero, and while the
//!   bumper stays pressed or the IR reading is inside the buffer, forward motion is stripped (the
//!   same filter a user gets after a release), so the task can only back off or turn away. The
//!   user's stop, the watchdog, a wheel drop and a cliff latch whatever the task says.
//! * A cliff (packets 9–12) latches in every OI mode, Full included, where the Create's own reflex is
//!   off; after a release only backing away or turning is allowed while the edge is still seen.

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
    /// Cliff sensors (packets 9–12): left, front left, front right, right.
    pub cliffs: [bool; 4],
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
    /// A bump would have latched a stop, but the running task handles contacts: the motors were
    /// held back from the obstacle this tick and the task steers away. Once per new press.
    BumpLeftToTask { left: bool, right: bool },
    /// The same for the IR emergency-stop buffer, once per entry into it.
    IrBufferLeftToTask { range_mm: f64 },
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Safety {
    latched: Option<StopReason>,
    bump_was_pressed: bool,
    cliff_was_seen: bool,
    /// The IR buffer held a handling task's forward motion back on the previous tick.
    ir_was_blocking: bool,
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
    /// `task_handles_contacts`: a running task drives and reacts to bumps and the IR buffer itself,
    /// so those do not latch (see the module notes); everything else is the same.
    pub fn apply(
        &mut self,
        desired: WheelSpeeds,
        input: &SafetyInput,
        settings: &SafetySettings,
        task_handles_contacts: bool,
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
        let new_press = pressed && !self.bump_was_pressed;
        let enabled = settings.emergency_stop_enabled;
        if new_press {
            events.push(SafetyEvent::Collision {
                left: input.bump_left,
                right: input.bump_right,
            });
            let (left, right) = (input.bump_left, input.bump_right);
            if enabled && task_handles_contacts {
                events.push(SafetyEvent::BumpLeftToTask { left, right });
            } else if enabled {
                latch(self, StopReason::Collision { left, right });
            }
        }
        self.bump_was_pressed = pressed;

        if input.wheel_drop && settings.stop_on_wheel_drop {
            latch(self, StopReason::WheelDrop);
        }

        // A cliff latches in every OI mode and under every task: in Full mode the Create's own
        // reflex is off, and a drop is the one fault a bump cannot warn of. Latched on the edge, so
        // after a release the robot may back away from the edge (forward stays blocked below).
        let cliff = input.cliffs.iter().any(|c| *c);
        if cliff && !self.cliff_was_seen {
            let [left, front_left, front_right, right] = input.cliffs;
            latch(self, StopReason::Cliff { left, front_left, front_right, right });
        }
        self.cliff_was_seen = cliff;

        let forward = w.left_mm_s + w.right_mm_s > 0.0;
        let mut ir_blocking = false;
        if let Some(range_mm) = input.ir_range_mm.filter(|r| r.is_finite()) {
            if range_mm < settings.ir_cutoff_mm {
                events.push(SafetyEvent::ObjectDetected { range_mm });
                if enabled && range_mm < settings.ir_emergency_buffer_mm && forward {
                    if task_handles_contacts {
                        ir_blocking = true;
                        if !self.ir_was_blocking {
                            events.push(SafetyEvent::IrBufferLeftToTask { range_mm });
                        }
                    } else {
                        latch(self, StopReason::IrObstacle { range_mm });
                    }
                }
            }
        }
        self.ir_was_blocking = ir_blocking;

        if self.latched.is_some() {
            return (WheelSpeeds::default(), newly);
        }
        if cliff && forward {
            // Over an edge after a release: only backing away or turning.
            let mean = (w.left_mm_s + w.right_mm_s) / 2.0;
            w.left_mm_s -= mean;
            w.right_mm_s -= mean;
            return (w, newly);
        }
        if enabled && forward {
            if new_press && task_handles_contacts {
                // The task asked for these speeds before it could react to the press: none of
                // them go out; from the next tick on it may back off or turn.
                return (WheelSpeeds::default(), newly);
            }
            if pressed || ir_blocking {
                // Pressed bumper (after a release, or under a handling task) or inside the IR
                // buffer under a handling task: only turning in place or backing away.
                let mean = (w.left_mm_s + w.right_mm_s) / 2.0;
                w.left_mm_s -= mean;
                w.right_mm_s -= mean;
            }
        }
        (w, newly)
    }
}
