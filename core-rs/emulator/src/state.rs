//! What the UI and tests can read about the emulated robot.

use serde::{Deserialize, Serialize};

use super::EmulatedCreate;
use emss_engine::geometry::Pose;
use emss_engine::kinematics::WheelSpeeds;
use emss_oi::{self as oi, OiMode};

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Leds {
    pub play: bool,
    pub advance: bool,
    pub power_color: u8,
    pub power_intensity: u8,
}

/// Everything readable about the emulated robot, for the UI and tests (`state_json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmulatorState {
    pub time_ms: f64,
    pub mode: OiMode,
    pub pose: Pose,
    pub wheels: WheelSpeeds,
    pub requested_wheels: WheelSpeeds,
    pub bump_left: bool,
    pub bump_right: bool,
    pub wheel_drop_left: bool,
    pub wheel_drop_right: bool,
    pub wheel_drop_caster: bool,
    pub fallen: bool,
    pub cliffs: [bool; 4],
    pub wall: bool,
    pub stalled: bool,
    pub ir_byte: u8,
    pub ir_analog: u16,
    pub ir_distance_mm: Option<f64>,
    pub battery_charge_mah: f64,
    pub battery_capacity_mah: f64,
    pub battery_voltage_mv: f64,
    pub battery_current_ma: f64,
    pub battery_temperature_c: f64,
    pub charging_state: oi::ChargingState,
    pub docked: bool,
    pub home_base_available: bool,
    pub internal_charger_available: bool,
    pub leds: Leds,
    pub song_playing: Option<u8>,
    pub songs_defined: Vec<u8>,
    pub stream_packets: Vec<u8>,
    pub stream_paused: bool,
    /// Whether the requested stream fits one 15 ms slot at the model's baud (57600 / 115200; the robot
    /// corrupts it if not).
    pub stream_fits_link: bool,
    pub waiting: bool,
    /// Commands received (or from the script) and not yet run: behind a Wait, or a looping script.
    pub queued_commands: usize,
    pub script_len: usize,
    pub low_side_drivers: u8,
    pub pwm_low_side_drivers: [u8; 3],
    pub digital_outputs: u8,
    pub last_sent_ir: Option<u8>,
    pub baud_code: Option<u8>,
    /// The running demo's name ("cover", "cover and dock", "spot"); None once it has ended.
    pub demo: Option<String>,
    pub collisions: u32,
    pub path_mm: f64,
    pub frames_sent: u64,
    pub decode_errors: u32,
    pub ignored_commands: u32,
    pub dropped_commands: u32,
    /// Bytes of a command received only in part (the rest is still expected).
    pub pending_command_bytes: usize,
    pub unread_distance_mm: f64,
    pub unread_angle_deg: f64,
}

impl EmulatedCreate {
    pub fn state(&self) -> EmulatorState {
        let (unread_d, unread_a) = self.odometry.pending();
        EmulatorState {
            time_ms: self.time_ms(),
            mode: self.mode,
            pose: self.pose,
            wheels: self.wheels,
            requested_wheels: self.requested,
            bump_left: self.bump_left,
            bump_right: self.bump_right,
            wheel_drop_left: self.lifted.0 || self.terrain_drop.0,
            wheel_drop_right: self.lifted.1 || self.terrain_drop.1,
            wheel_drop_caster: self.lifted.2 || self.terrain_drop.2,
            fallen: self.fallen,
            cliffs: self.cliffs,
            wall: self.wall,
            stalled: self.stalled,
            ir_byte: self.ir_byte,
            ir_analog: self.ir_analog,
            ir_distance_mm: self.ir_distance_mm,
            battery_charge_mah: self.battery.charge_mah,
            battery_capacity_mah: self.battery.capacity_mah,
            battery_voltage_mv: self.battery.voltage_mv(),
            battery_current_ma: self.battery.current_ma,
            battery_temperature_c: self.battery.temperature_c,
            charging_state: self.battery.state,
            docked: self.docked(),
            home_base_available: self.docked(),
            internal_charger_available: self.internal_charger,
            leds: self.leds,
            song_playing: self.song.map(|(n, _)| n),
            songs_defined: (0..16u8).filter(|&i| self.songs[i as usize].is_some()).collect(),
            stream_packets: self.stream.iter().map(|p| p.id()).collect(),
            stream_paused: self.stream_paused,
            stream_fits_link: oi::link_budget_for(self.config.model, &self.stream).fits,
            waiting: self.wait.is_some(),
            queued_commands: self.queue.len(),
            script_len: self.script.len(),
            low_side_drivers: self.low_side_drivers,
            pwm_low_side_drivers: self.pwm_low_side,
            digital_outputs: self.digital_outputs,
            last_sent_ir: self.last_sent_ir,
            baud_code: self.baud_code,
            demo: self.demo.as_ref().map(|d| d.kind().name().to_string()),
            collisions: self.collisions,
            path_mm: self.path_mm,
            frames_sent: self.frames_sent,
            decode_errors: self.decode_errors,
            ignored_commands: self.ignored_commands,
            dropped_commands: self.dropped_commands,
            pending_command_bytes: self.decoder.pending_len(),
            unread_distance_mm: unread_d,
            unread_angle_deg: unread_a,
        }
    }
}
