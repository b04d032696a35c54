//! What the sensor frames between two ticks add up to: odometry readings for the tracker (with the
//! wheel speeds each was driven at, for the table 7-1 calibration), and bumps, wheel drops and cliffs
//! that count even if they came and went between two ticks.

use crate::encoders::EncoderOdometry;
use emss_oi::{Model, PacketId, SensorFrame};

/// One odometry reading: packets 19/20 of a frame and the wheel speeds it was driven at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryReading {
    pub distance_mm: f64,
    pub angle_deg: f64,
    pub left_mm_s: f64,
    pub right_mm_s: f64,
}

/// Sensor state accumulated between ticks.
#[derive(Debug, Clone, Copy, Default)]
pub struct SinceTick {
    pub frames: u32,
    pub distance_mm: f64,
    pub angle_deg: f64,
    pub bump_left: bool,
    pub bump_right: bool,
    pub wheel_drop: bool,
    pub cliffs: [bool; 4],
}

#[derive(Debug, Default)]
pub struct Intake {
    /// On a robot with encoder packets (the Create 2), odometry comes from 43/44, not 19/20.
    encoders: Option<EncoderOdometry>,
    since: SinceTick,
    /// Packets 42 and 41 of the last frame (left, right), mm/s.
    requested_wheels_mm_s: (f64, f64),
}

impl Intake {
    pub fn for_model(model: Model) -> Self {
        let spec = model.spec();
        Intake { encoders: spec.encoders.map(|e| EncoderOdometry::new(e, spec.wheel_base_mm)), ..Intake::default() }
    }

    /// A new connection: the encoder baseline is the robot's next frame, not the last one seen.
    pub fn reconnected(&mut self) {
        if let Some(e) = &mut self.encoders {
            e.reset();
        }
    }

    /// Takes in one frame; returns its odometry reading when it carried packet 19 or 20 (or, on a
    /// robot with encoders, 43 and 44 after a first baseline frame).
    pub fn frame(&mut self, packets: &[PacketId], s: &SensorFrame) -> Option<OdometryReading> {
        self.since.frames += 1;
        let has = |p: PacketId| packets.contains(&p);
        if has(PacketId::BUMPS_WHEEL_DROPS) {
            self.since.bump_left |= s.bump_left;
            self.since.bump_right |= s.bump_right;
            self.since.wheel_drop |= s.wheel_drop_left || s.wheel_drop_right || s.wheel_drop_caster;
        }
        for (i, (id, seen)) in [
            (PacketId::CLIFF_LEFT, s.cliff_left),
            (PacketId::CLIFF_FRONT_LEFT, s.cliff_front_left),
            (PacketId::CLIFF_FRONT_RIGHT, s.cliff_front_right),
            (PacketId::CLIFF_RIGHT, s.cliff_right),
        ]
        .into_iter()
        .enumerate()
        {
            self.since.cliffs[i] |= has(id) && seen;
        }
        if let Some(enc) = &mut self.encoders {
            if !(has(PacketId::LEFT_ENCODER_COUNTS) && has(PacketId::RIGHT_ENCODER_COUNTS)) {
                return None;
            }
            let r = enc.reading(s.left_encoder_counts, s.right_encoder_counts);
            let (left_mm_s, right_mm_s) = self.reading_wheel_speeds(packets, s);
            return r.map(|r| OdometryReading { distance_mm: r.distance_mm, angle_deg: r.angle_deg, left_mm_s, right_mm_s });
        }
        if !(has(PacketId::DISTANCE) || has(PacketId::ANGLE)) {
            return None;
        }
        let (left_mm_s, right_mm_s) = self.reading_wheel_speeds(packets, s);
        Some(OdometryReading {
            distance_mm: if has(PacketId::DISTANCE) { f64::from(s.distance_mm) } else { 0.0 },
            angle_deg: if has(PacketId::ANGLE) { f64::from(s.angle_deg) } else { 0.0 },
            left_mm_s,
            right_mm_s,
        })
    }

    /// The tracker's corrected reading, summed for the controller's block moves.
    pub fn add_motion(&mut self, distance_mm: f64, angle_deg: f64) {
        self.since.distance_mm += distance_mm;
        self.since.angle_deg += angle_deg;
    }

    /// Everything since the previous tick; starts the next interval.
    pub fn take(&mut self) -> SinceTick {
        std::mem::take(&mut self.since)
    }

    /// The wheel speeds a reading was driven at. The distance and angle cover the time since the last
    /// frame, the requested velocities are the robot's now: across a speed change the larger of the two
    /// is the one the wheels mostly ran at (a start or a stop mid-interval moved only at the fast one).
    fn reading_wheel_speeds(&mut self, packets: &[PacketId], s: &SensorFrame) -> (f64, f64) {
        let prev = self.requested_wheels_mm_s;
        let cur = (
            if packets.contains(&PacketId::REQUESTED_LEFT_VELOCITY) { f64::from(s.requested_left_velocity_mm_s) } else { prev.0 },
            if packets.contains(&PacketId::REQUESTED_RIGHT_VELOCITY) { f64::from(s.requested_right_velocity_mm_s) } else { prev.1 },
        );
        self.requested_wheels_mm_s = cur;
        let larger = |a: f64, b: f64| if a.abs() >= b.abs() { a } else { b };
        (larger(prev.0, cur.0), larger(prev.1, cur.1))
    }
}
