//! Sensor packets of both models — 7–42 and groups 0–6 on the Create, 7–58 and groups 0–6, 100, 101,
//! 106, 107 on the Create 2 — ids, sizes, signedness, and one typed [`SensorFrame`] holding every
//! packet's value in the spec's units. Multi-byte values are big-endian. Packets 7–42 have the same
//! sizes on both models, so sizes and group layouts are one table; which ids a model has is its
//! `ModelSpec` (model.rs), checked by [`Model::packet`].

use super::model::Model;
use super::OiError;
use serde::{Deserialize, Serialize};

/// A sensor packet id as the OI numbers it: 0–6 (and the Create 2's 100, 101, 106, 107) are groups,
/// 7–58 single packets. Always a packet of some model once built, so sizes and encodings never fail
/// on an id; [`PacketId::new`] gives the original Create's, [`Model::packet`] any model's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub struct PacketId(u8);

impl PacketId {
    pub const GROUP_0: PacketId = PacketId(0);
    pub const GROUP_1: PacketId = PacketId(1);
    pub const GROUP_2: PacketId = PacketId(2);
    pub const GROUP_3: PacketId = PacketId(3);
    pub const GROUP_4: PacketId = PacketId(4);
    pub const GROUP_5: PacketId = PacketId(5);
    pub const GROUP_6: PacketId = PacketId(6);
    pub const BUMPS_WHEEL_DROPS: PacketId = PacketId(7);
    pub const WALL: PacketId = PacketId(8);
    pub const CLIFF_LEFT: PacketId = PacketId(9);
    pub const CLIFF_FRONT_LEFT: PacketId = PacketId(10);
    pub const CLIFF_FRONT_RIGHT: PacketId = PacketId(11);
    pub const CLIFF_RIGHT: PacketId = PacketId(12);
    pub const VIRTUAL_WALL: PacketId = PacketId(13);
    pub const OVERCURRENTS: PacketId = PacketId(14);
    pub const UNUSED_15: PacketId = PacketId(15);
    pub const UNUSED_16: PacketId = PacketId(16);
    pub const IR_BYTE: PacketId = PacketId(17);
    pub const BUTTONS: PacketId = PacketId(18);
    pub const DISTANCE: PacketId = PacketId(19);
    pub const ANGLE: PacketId = PacketId(20);
    pub const CHARGING_STATE: PacketId = PacketId(21);
    pub const VOLTAGE: PacketId = PacketId(22);
    pub const CURRENT: PacketId = PacketId(23);
    pub const BATTERY_TEMPERATURE: PacketId = PacketId(24);
    pub const BATTERY_CHARGE: PacketId = PacketId(25);
    pub const BATTERY_CAPACITY: PacketId = PacketId(26);
    pub const WALL_SIGNAL: PacketId = PacketId(27);
    pub const CLIFF_LEFT_SIGNAL: PacketId = PacketId(28);
    pub const CLIFF_FRONT_LEFT_SIGNAL: PacketId = PacketId(29);
    pub const CLIFF_FRONT_RIGHT_SIGNAL: PacketId = PacketId(30);
    pub const CLIFF_RIGHT_SIGNAL: PacketId = PacketId(31);
    pub const CARGO_BAY_DIGITAL_INPUTS: PacketId = PacketId(32);
    pub const CARGO_BAY_ANALOG: PacketId = PacketId(33);
    pub const CHARGING_SOURCES: PacketId = PacketId(34);
    pub const OI_MODE: PacketId = PacketId(35);
    pub const SONG_NUMBER: PacketId = PacketId(36);
    pub const SONG_PLAYING: PacketId = PacketId(37);
    pub const STREAM_PACKET_COUNT: PacketId = PacketId(38);
    pub const REQUESTED_VELOCITY: PacketId = PacketId(39);
    pub const REQUESTED_RADIUS: PacketId = PacketId(40);
    pub const REQUESTED_RIGHT_VELOCITY: PacketId = PacketId(41);
    pub const REQUESTED_LEFT_VELOCITY: PacketId = PacketId(42);
    // Create 2
    pub const GROUP_100: PacketId = PacketId(100);
    pub const GROUP_101: PacketId = PacketId(101);
    pub const GROUP_106: PacketId = PacketId(106);
    pub const GROUP_107: PacketId = PacketId(107);
    pub const LEFT_ENCODER_COUNTS: PacketId = PacketId(43);
    pub const RIGHT_ENCODER_COUNTS: PacketId = PacketId(44);
    pub const LIGHT_BUMPER: PacketId = PacketId(45);
    pub const LIGHT_BUMP_LEFT_SIGNAL: PacketId = PacketId(46);
    pub const LIGHT_BUMP_FRONT_LEFT_SIGNAL: PacketId = PacketId(47);
    pub const LIGHT_BUMP_CENTER_LEFT_SIGNAL: PacketId = PacketId(48);
    pub const LIGHT_BUMP_CENTER_RIGHT_SIGNAL: PacketId = PacketId(49);
    pub const LIGHT_BUMP_FRONT_RIGHT_SIGNAL: PacketId = PacketId(50);
    pub const LIGHT_BUMP_RIGHT_SIGNAL: PacketId = PacketId(51);
    pub const IR_BYTE_LEFT: PacketId = PacketId(52);
    pub const IR_BYTE_RIGHT: PacketId = PacketId(53);
    pub const LEFT_MOTOR_CURRENT: PacketId = PacketId(54);
    pub const RIGHT_MOTOR_CURRENT: PacketId = PacketId(55);
    pub const MAIN_BRUSH_CURRENT: PacketId = PacketId(56);
    pub const SIDE_BRUSH_CURRENT: PacketId = PacketId(57);
    pub const STASIS: PacketId = PacketId(58);

    /// Highest packet id of the original Create.
    pub const MAX: u8 = 42;

    /// A packet (or group) of the original Create.
    pub fn new(id: u8) -> Result<PacketId, OiError> {
        Model::Create.packet(id)
    }

    pub fn id(self) -> u8 {
        self.0
    }

    pub fn is_group(self) -> bool {
        self.0 <= 6 || self.0 >= 100
    }

    /// Bytes this packet (or group) occupies in a reply or stream frame.
    pub fn data_len(self) -> usize {
        packet_len(self)
    }

    /// A short name for logs and the raw-bytes view.
    pub fn name(self) -> &'static str {
        match self.0 {
            100 => "group 100 (7–58)",
            101 => "group 101 (43–58)",
            106 => "group 106 (46–51)",
            107 => "group 107 (54–58)",
            id => PACKET_NAMES.get(id as usize).copied().unwrap_or("packet"),
        }
    }
}

impl Model {
    /// Packet (or group) `id` if this model has it; the error names the model's valid ids.
    pub fn packet(self, id: u8) -> Result<PacketId, OiError> {
        if self.has_packet(id) {
            Ok(PacketId(id))
        } else {
            Err(OiError::UnknownPacket { id, model: self })
        }
    }

    /// Every single packet of this model, in id order.
    pub fn single_packets(self) -> &'static [PacketId] {
        &ALL_SINGLE[..=(self.spec().max_packet - 7) as usize]
    }
}

/// Serialised ids are read as a packet of any model (the reader's model checks it where it matters).
impl TryFrom<u8> for PacketId {
    type Error = OiError;
    fn try_from(id: u8) -> Result<Self, OiError> {
        Model::ALL
            .into_iter()
            .find_map(|m| m.packet(id).ok())
            .ok_or(OiError::UnknownPacket { id, model: Model::Create2 })
    }
}

impl From<PacketId> for u8 {
    fn from(p: PacketId) -> u8 {
        p.0
    }
}

const PACKET_NAMES: [&str; 59] = [
    "group 0 (7–26)", "group 1 (7–16)", "group 2 (17–20)", "group 3 (21–26)", "group 4 (27–34)",
    "group 5 (35–42)", "group 6 (7–42)", "bumps and wheel drops", "wall", "cliff left",
    "cliff front left", "cliff front right", "cliff right", "virtual wall", "overcurrents", "unused 15",
    "unused 16", "IR byte", "buttons", "distance", "angle", "charging state", "voltage", "current",
    "battery temperature", "battery charge", "battery capacity", "wall signal", "cliff left signal",
    "cliff front left signal", "cliff front right signal", "cliff right signal",
    "cargo bay digital inputs", "cargo bay analog", "charging sources", "OI mode", "song number",
    "song playing", "stream packet count", "requested velocity", "requested radius",
    "requested right velocity", "requested left velocity", "left encoder counts",
    "right encoder counts", "light bumper", "light bump left signal", "light bump front left signal",
    "light bump center left signal", "light bump center right signal", "light bump front right signal",
    "light bump right signal", "IR byte left", "IR byte right", "left motor current",
    "right motor current", "main brush current", "side brush current", "stasis",
];

/// Data bytes of the single packets 7–58 (index = id − 7), from the specs' tables (7–42 are the same
/// size on both models).
const SINGLE_LEN: [u8; 52] = [
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, // 7–16
    1, 1, 2, 2, // 17–20
    1, 2, 2, 1, 2, 2, // 21–26
    2, 2, 2, 2, 2, 1, 2, 1, // 27–34
    1, 1, 1, 1, 2, 2, 2, 2, // 35–42
    2, 2, // 43–44 encoder counts
    1, 2, 2, 2, 2, 2, 2, // 45–51 light bumper
    1, 1, // 52–53 IR left/right
    2, 2, 2, 2, 1, // 54–58 currents, stasis
];

/// Every single packet in id order; groups are contiguous runs of it.
const ALL_SINGLE: [PacketId; 52] = {
    let mut all = [PacketId(7); 52];
    let mut i = 0;
    while i < 52 {
        all[i] = PacketId(7 + i as u8);
        i += 1;
    }
    all
};

/// The single packets a group stands for, in the order their bytes appear; a single packet is its own
/// one-element group. (A group means the same packets on every model that has it, so the Create 2's
/// table, which has them all, answers.)
pub fn group_members(id: PacketId) -> &'static [PacketId] {
    let (first, last) = Model::Create2.group_range(id.0).unwrap_or((id.0, id.0));
    &ALL_SINGLE[(first - 7) as usize..=(last - 7) as usize]
}

/// Bytes of a packet or a whole group.
pub fn packet_len(id: PacketId) -> usize {
    group_members(id).iter().map(|m| SINGLE_LEN[(m.0 - 7) as usize] as usize).sum()
}

/// OI mode (packet 35).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum OiMode {
    #[default]
    Off,
    Passive,
    Safe,
    Full,
}

impl OiMode {
    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Result<OiMode, OiError> {
        match code {
            0 => Ok(OiMode::Off),
            1 => Ok(OiMode::Passive),
            2 => Ok(OiMode::Safe),
            3 => Ok(OiMode::Full),
            _ => Err(OiError::range("OI mode", code.into(), "", 0, 3)),
        }
    }
}

/// Charging state (packet 21).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ChargingState {
    #[default]
    NotCharging,
    Reconditioning,
    Full,
    Trickle,
    Waiting,
    Fault,
}

impl ChargingState {
    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Result<ChargingState, OiError> {
        use ChargingState::*;
        [NotCharging, Reconditioning, Full, Trickle, Waiting, Fault]
            .get(code as usize)
            .copied()
            .ok_or_else(|| OiError::range("charging state", code.into(), "", 0, 5))
    }
}

/// The [`SensorFrame`] fields (their serialised names) that single packet `id` (7–42) fills; empty for
/// a group or an unknown id. Lets a reader show only what was actually received.
pub fn fields_of(id: PacketId) -> &'static [&'static str] {
    match id.0 {
        7 => &["bump_right", "bump_left", "wheel_drop_right", "wheel_drop_left", "wheel_drop_caster"],
        8 => &["wall"],
        9 => &["cliff_left"],
        10 => &["cliff_front_left"],
        11 => &["cliff_front_right"],
        12 => &["cliff_right"],
        13 => &["virtual_wall"],
        14 => &["overcurrents"],
        15 => &["unused_15"],
        16 => &["unused_16"],
        17 => &["ir_byte"],
        18 => &["play_button", "advance_button"],
        19 => &["distance_mm"],
        20 => &["angle_deg"],
        21 => &["charging_state"],
        22 => &["voltage_mv"],
        23 => &["current_ma"],
        24 => &["battery_temperature_c"],
        25 => &["battery_charge_mah"],
        26 => &["battery_capacity_mah"],
        27 => &["wall_signal"],
        28 => &["cliff_left_signal"],
        29 => &["cliff_front_left_signal"],
        30 => &["cliff_front_right_signal"],
        31 => &["cliff_right_signal"],
        32 => &["cargo_bay_digital_inputs"],
        33 => &["cargo_bay_analog"],
        34 => &["internal_charger_available", "home_base_available"],
        35 => &["oi_mode"],
        36 => &["song_number"],
        37 => &["song_playing"],
        38 => &["stream_packet_count"],
        39 => &["requested_velocity_mm_s"],
        40 => &["requested_radius_mm"],
        41 => &["requested_right_velocity_mm_s"],
        42 => &["requested_left_velocity_mm_s"],
        43 => &["left_encoder_counts"],
        44 => &["right_encoder_counts"],
        45 => &[
            "light_bump_left",
            "light_bump_front_left",
            "light_bump_center_left",
            "light_bump_center_right",
            "light_bump_front_right",
            "light_bump_right",
        ],
        46 => &["light_bump_left_signal"],
        47 => &["light_bump_front_left_signal"],
        48 => &["light_bump_center_left_signal"],
        49 => &["light_bump_center_right_signal"],
        50 => &["light_bump_front_right_signal"],
        51 => &["light_bump_right_signal"],
        52 => &["ir_byte_left"],
        53 => &["ir_byte_right"],
        54 => &["left_motor_current_ma"],
        55 => &["right_motor_current_ma"],
        56 => &["main_brush_current_ma"],
        57 => &["side_brush_current_ma"],
        58 => &["stasis_toggling", "stasis_disabled"],
        _ => &[],
    }
}

/// Every sensor packet 7–58 of either model as one typed value, in the spec's units. No Options: a packet
/// that was never read is 0/false, so a frame is always complete and merging updates is a copy.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SensorFrame {
    // 7 — bumps and wheel drops
    pub bump_right: bool,
    pub bump_left: bool,
    pub wheel_drop_right: bool,
    pub wheel_drop_left: bool,
    pub wheel_drop_caster: bool,
    /// 8
    pub wall: bool,
    /// 9–12
    pub cliff_left: bool,
    pub cliff_front_left: bool,
    pub cliff_front_right: bool,
    pub cliff_right: bool,
    /// 13
    pub virtual_wall: bool,
    /// 14: bit 0 low side driver 1, bit 1 LD0, bit 2 LD2, bit 3 right wheel, bit 4 left wheel.
    pub overcurrents: u8,
    /// 15, 16: unused by the Create, kept so bytes round-trip.
    pub unused_15: u8,
    pub unused_16: u8,
    /// 17: 255 = nothing received; Home Base and remote codes otherwise.
    pub ir_byte: u8,
    /// 18
    pub play_button: bool,
    pub advance_button: bool,
    /// 19: mean of both wheels since the last read.
    pub distance_mm: i16,
    /// 20: since the last read, counter-clockwise positive.
    pub angle_deg: i16,
    /// 21
    pub charging_state: ChargingState,
    /// 22
    pub voltage_mv: u16,
    /// 23: negative = discharging.
    pub current_ma: i16,
    /// 24
    pub battery_temperature_c: i8,
    /// 25, 26
    pub battery_charge_mah: u16,
    pub battery_capacity_mah: u16,
    /// 27: 0–4095
    pub wall_signal: u16,
    /// 28–31: 0–4095
    pub cliff_left_signal: u16,
    pub cliff_front_left_signal: u16,
    pub cliff_front_right_signal: u16,
    pub cliff_right_signal: u16,
    /// 32
    pub cargo_bay_digital_inputs: u8,
    /// 33: 10-bit (0–1023); the emss IR range finder is wired here.
    pub cargo_bay_analog: u16,
    /// 34
    pub internal_charger_available: bool,
    pub home_base_available: bool,
    /// 35
    pub oi_mode: OiMode,
    /// 36, 37, 38
    pub song_number: u8,
    pub song_playing: bool,
    pub stream_packet_count: u8,
    /// 39–42: what the last drive command asked for.
    pub requested_velocity_mm_s: i16,
    pub requested_radius_mm: i16,
    pub requested_right_velocity_mm_s: i16,
    pub requested_left_velocity_mm_s: i16,
    // ---- Create 2 (43–58); 0 on the Create, which never sends them ----
    /// 43, 44: raw wheel encoder counts, signed 16-bit, wrapping (508.8 counts per wheel turn).
    #[serde(default)]
    pub left_encoder_counts: i16,
    #[serde(default)]
    pub right_encoder_counts: i16,
    /// 45: the light bumper's six detections, left to right.
    #[serde(default)]
    pub light_bump_left: bool,
    #[serde(default)]
    pub light_bump_front_left: bool,
    #[serde(default)]
    pub light_bump_center_left: bool,
    #[serde(default)]
    pub light_bump_center_right: bool,
    #[serde(default)]
    pub light_bump_front_right: bool,
    #[serde(default)]
    pub light_bump_right: bool,
    /// 46–51: the six light bump signal strengths, 0–4095.
    #[serde(default)]
    pub light_bump_left_signal: u16,
    #[serde(default)]
    pub light_bump_front_left_signal: u16,
    #[serde(default)]
    pub light_bump_center_left_signal: u16,
    #[serde(default)]
    pub light_bump_center_right_signal: u16,
    #[serde(default)]
    pub light_bump_front_right_signal: u16,
    #[serde(default)]
    pub light_bump_right_signal: u16,
    /// 52, 53: the left and right dock IR receivers (17 is the omni one); 0 = nothing received.
    #[serde(default)]
    pub ir_byte_left: u8,
    #[serde(default)]
    pub ir_byte_right: u8,
    /// 54–57: motor currents, mA.
    #[serde(default)]
    pub left_motor_current_ma: i16,
    #[serde(default)]
    pub right_motor_current_ma: i16,
    #[serde(default)]
    pub main_brush_current_ma: i16,
    #[serde(default)]
    pub side_brush_current_ma: i16,
    /// 58: bit 0 the caster wheel turns (the robot really moves forward), bit 1 stasis disabled.
    #[serde(default)]
    pub stasis_toggling: bool,
    #[serde(default)]
    pub stasis_disabled: bool,
}

impl SensorFrame {
    /// The light bumper's six signals, left to right (packets 46–51).
    pub fn light_bump_signals(&self) -> [u16; 6] {
        [
            self.light_bump_left_signal,
            self.light_bump_front_left_signal,
            self.light_bump_center_left_signal,
            self.light_bump_center_right_signal,
            self.light_bump_front_right_signal,
            self.light_bump_right_signal,
        ]
    }

    /// The light bumper's six detections, left to right (packet 45).
    pub fn light_bumps(&self) -> [bool; 6] {
        [
            self.light_bump_left,
            self.light_bump_front_left,
            self.light_bump_center_left,
            self.light_bump_center_right,
            self.light_bump_front_right,
            self.light_bump_right,
        ]
    }

    pub fn set_light_bump_signals(&mut self, s: [u16; 6]) {
        [
            self.light_bump_left_signal,
            self.light_bump_front_left_signal,
            self.light_bump_center_left_signal,
            self.light_bump_center_right_signal,
            self.light_bump_front_right_signal,
            self.light_bump_right_signal,
        ] = s;
    }

    pub fn set_light_bumps(&mut self, b: [bool; 6]) {
        [
            self.light_bump_left,
            self.light_bump_front_left,
            self.light_bump_center_left,
            self.light_bump_center_right,
            self.light_bump_front_right,
            self.light_bump_right,
        ] = b;
    }
}

fn bit(byte: u8, n: u8) -> bool {
    byte & (1 << n) != 0
}

fn bits(flags: &[bool]) -> u8 {
    flags.iter().enumerate().fold(0, |acc, (i, &on)| acc | ((on as u8) << i))
}

/// Appends the bytes of packet (or group) `id` as the robot would send them for `frame`.
pub fn encode_packet(id: PacketId, frame: &SensorFrame, out: &mut Vec<u8>) {
    for m in group_members(id) {
        encode_single(m.0, frame, out);
    }
}

fn encode_single(id: u8, f: &SensorFrame, out: &mut Vec<u8>) {
    let u16be = |v: u16, out: &mut Vec<u8>| out.extend_from_slice(&v.to_be_bytes());
    let i16be = |v: i16, out: &mut Vec<u8>| out.extend_from_slice(&v.to_be_bytes());
    match id {
        7 => out.push(bits(&[
            f.bump_right,
            f.bump_left,
            f.wheel_drop_right,
            f.wheel_drop_left,
            f.wheel_drop_caster,
        ])),
        8 => out.push(f.wall as u8),
        9 => out.push(f.cliff_left as u8),
        10 => out.push(f.cliff_front_left as u8),
        11 => out.push(f.cliff_front_right as u8),
        12 => out.push(f.cliff_right as u8),
        13 => out.push(f.virtual_wall as u8),
        14 => out.push(f.overcurrents),
        15 => out.push(f.unused_15),
        16 => out.push(f.unused_16),
        17 => out.push(f.ir_byte),
        // Play is bit 0, Advance bit 2.
        18 => out.push(bits(&[f.play_button, false, f.advance_button])),
        19 => i16be(f.distance_mm, out),
        20 => i16be(f.angle_deg, out),
        21 => out.push(f.charging_state.code()),
        22 => u16be(f.voltage_mv, out),
        23 => i16be(f.current_ma, out),
        24 => out.push(f.battery_temperature_c as u8),
        25 => u16be(f.battery_charge_mah, out),
        26 => u16be(f.battery_capacity_mah, out),
        27 => u16be(f.wall_signal, out),
        28 => u16be(f.cliff_left_signal, out),
        29 => u16be(f.cliff_front_left_signal, out),
        30 => u16be(f.cliff_front_right_signal, out),
        31 => u16be(f.cliff_right_signal, out),
        32 => out.push(f.cargo_bay_digital_inputs),
        33 => u16be(f.cargo_bay_analog, out),
        34 => out.push(bits(&[f.internal_charger_available, f.home_base_available])),
        35 => out.push(f.oi_mode.code()),
        36 => out.push(f.song_number),
        37 => out.push(f.song_playing as u8),
        38 => out.push(f.stream_packet_count),
        39 => i16be(f.requested_velocity_mm_s, out),
        40 => i16be(f.requested_radius_mm, out),
        41 => i16be(f.requested_right_velocity_mm_s, out),
        42 => i16be(f.requested_left_velocity_mm_s, out),
        43 => i16be(f.left_encoder_counts, out),
        44 => i16be(f.right_encoder_counts, out),
        45 => out.push(bits(&f.light_bumps())),
        46 => u16be(f.light_bump_left_signal, out),
        47 => u16be(f.light_bump_front_left_signal, out),
        48 => u16be(f.light_bump_center_left_signal, out),
        49 => u16be(f.light_bump_center_right_signal, out),
        50 => u16be(f.light_bump_front_right_signal, out),
        51 => u16be(f.light_bump_right_signal, out),
        52 => out.push(f.ir_byte_left),
        53 => out.push(f.ir_byte_right),
        54 => i16be(f.left_motor_current_ma, out),
        55 => i16be(f.right_motor_current_ma, out),
        56 => i16be(f.main_brush_current_ma, out),
        57 => i16be(f.side_brush_current_ma, out),
        58 => out.push(bits(&[f.stasis_toggling, f.stasis_disabled])),
        _ => {} // unreachable for a PacketId; groups are expanded by the caller
    }
}

/// Decodes exactly `packet_len(id)` bytes of packet (or group) `id` into `frame`. On an error the
/// frame is left untouched, so a half-valid group never leaks into the caller's state.
pub fn decode_packet(id: PacketId, data: &[u8], frame: &mut SensorFrame) -> Result<(), OiError> {
    let expected = packet_len(id);
    if data.len() != expected {
        return Err(OiError::WrongLength { what: id.name(), expected, got: data.len() });
    }
    let mut next = frame.clone();
    decode_in_place(id, data, &mut next)?;
    *frame = next;
    Ok(())
}

/// Like `decode_packet` for a caller that already works on a scratch copy: `data` must have the
/// packet's length, and on an error `frame` may be partly updated.
pub(crate) fn decode_in_place(id: PacketId, data: &[u8], frame: &mut SensorFrame) -> Result<(), OiError> {
    let mut at = 0;
    for m in group_members(id) {
        let n = SINGLE_LEN[(m.0 - 7) as usize] as usize;
        let Some(bytes) = data.get(at..at + n) else {
            return Err(OiError::WrongLength { what: id.name(), expected: packet_len(id), got: data.len() });
        };
        decode_single(m.0, bytes, frame)?;
        at += n;
    }
    Ok(())
}

/// `d` has exactly the packet's length (checked by the caller).
fn decode_single(id: u8, d: &[u8], f: &mut SensorFrame) -> Result<(), OiError> {
    let b = d[0];
    let u16v = || u16::from_be_bytes([d[0], d.get(1).copied().unwrap_or(0)]);
    let i16v = || u16v() as i16;
    // The robot only sends 0/1 for its flag packets; any other value is read as "on".
    let flag = b != 0;
    match id {
        7 => {
            f.bump_right = bit(b, 0);
            f.bump_left = bit(b, 1);
            f.wheel_drop_right = bit(b, 2);
            f.wheel_drop_left = bit(b, 3);
            f.wheel_drop_caster = bit(b, 4);
        }
        8 => f.wall = flag,
        9 => f.cliff_left = flag,
        10 => f.cliff_front_left = flag,
        11 => f.cliff_front_right = flag,
        12 => f.cliff_right = flag,
        13 => f.virtual_wall = flag,
        14 => f.overcurrents = b,
        15 => f.unused_15 = b,
        16 => f.unused_16 = b,
        17 => f.ir_byte = b,
        18 => {
            f.play_button = bit(b, 0);
            f.advance_button = bit(b, 2);
        }
        19 => f.distance_mm = i16v(),
        20 => f.angle_deg = i16v(),
        21 => f.charging_state = ChargingState::from_code(b)?,
        22 => f.voltage_mv = u16v(),
        23 => f.current_ma = i16v(),
        24 => f.battery_temperature_c = b as i8,
        25 => f.battery_charge_mah = u16v(),
        26 => f.battery_capacity_mah = u16v(),
        27 => f.wall_signal = u16v(),
        28 => f.cliff_left_signal = u16v(),
        29 => f.cliff_front_left_signal = u16v(),
        30 => f.cliff_front_right_signal = u16v(),
        31 => f.cliff_right_signal = u16v(),
        32 => f.cargo_bay_digital_inputs = b,
        33 => f.cargo_bay_analog = u16v(),
        34 => {
            f.internal_charger_available = bit(b, 0);
            f.home_base_available = bit(b, 1);
        }
        35 => f.oi_mode = OiMode::from_code(b)?,
        36 => f.song_number = b,
        37 => f.song_playing = flag,
        38 => f.stream_packet_count = b,
        39 => f.requested_velocity_mm_s = i16v(),
        40 => f.requested_radius_mm = i16v(),
        41 => f.requested_right_velocity_mm_s = i16v(),
        42 => f.requested_left_velocity_mm_s = i16v(),
        43 => f.left_encoder_counts = i16v(),
        44 => f.right_encoder_counts = i16v(),
        45 => f.set_light_bumps([bit(b, 0), bit(b, 1), bit(b, 2), bit(b, 3), bit(b, 4), bit(b, 5)]),
        46 => f.light_bump_left_signal = u16v(),
        47 => f.light_bump_front_left_signal = u16v(),
        48 => f.light_bump_center_left_signal = u16v(),
        49 => f.light_bump_center_right_signal = u16v(),
        50 => f.light_bump_front_right_signal = u16v(),
        51 => f.light_bump_right_signal = u16v(),
        52 => f.ir_byte_left = b,
        53 => f.ir_byte_right = b,
        54 => f.left_motor_current_ma = i16v(),
        55 => f.right_motor_current_ma = i16v(),
        56 => f.main_brush_current_ma = i16v(),
        57 => f.side_brush_current_ma = i16v(),
        58 => {
            f.stasis_toggling = bit(b, 0);
            f.stasis_disabled = bit(b, 1);
        }
        _ => {}
    }
    Ok(())
}
