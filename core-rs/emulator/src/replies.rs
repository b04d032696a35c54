//! The robot's replies: sensor frames built from its state, encoded by the `oi` encoders.

use super::*;

impl EmulatedCreate {
    /// The sensor frame as of now. Distance and angle are read (and reset) only when `ids` include
    /// them, directly or through a group.
    pub(super) fn frame_for(&mut self, ids: &[PacketId]) -> SensorFrame {
        let wants = |n: u8| ids.iter().any(|&id| oi::group_members(id).iter().any(|m| m.id() == n));
        let distance = if wants(19) { self.odometry.take_distance_mm() } else { 0 };
        let angle = if wants(20) { self.odometry.take_angle_deg() } else { 0 };
        let drops = (self.lifted.0 || self.terrain_drop.0, self.lifted.1 || self.terrain_drop.1, self.lifted.2 || self.terrain_drop.2);
        let overcurrent_wheels = if self.stalled { 0b1_1000 } else { 0 };
        let cliff_signal = |c: bool| if c { body::CLIFF_SIGNAL_DROP } else { body::CLIFF_SIGNAL_FLOOR };
        SensorFrame {
            bump_right: self.bump_right,
            bump_left: self.bump_left,
            wheel_drop_right: drops.1,
            wheel_drop_left: drops.0,
            wheel_drop_caster: drops.2,
            wall: self.wall,
            cliff_left: self.cliffs[0],
            cliff_front_left: self.cliffs[1],
            cliff_front_right: self.cliffs[2],
            cliff_right: self.cliffs[3],
            virtual_wall: false,
            overcurrents: overcurrent_wheels,
            unused_15: 0,
            unused_16: 0,
            ir_byte: self.ir_byte,
            play_button: self.play_button,
            advance_button: self.advance_button,
            distance_mm: distance,
            angle_deg: angle,
            charging_state: self.battery.state,
            voltage_mv: self.battery.voltage_mv().round().clamp(0.0, 65535.0) as u16,
            current_ma: clamp_i16(self.battery.current_ma),
            battery_temperature_c: self.battery.temperature_c.round().clamp(-128.0, 127.0) as i8,
            battery_charge_mah: self.battery.charge_mah.round().clamp(0.0, 65535.0) as u16,
            battery_capacity_mah: self.battery.capacity_mah.round().clamp(0.0, 65535.0) as u16,
            wall_signal: self.wall_signal,
            cliff_left_signal: cliff_signal(self.cliffs[0]),
            cliff_front_left_signal: cliff_signal(self.cliffs[1]),
            cliff_front_right_signal: cliff_signal(self.cliffs[2]),
            cliff_right_signal: cliff_signal(self.cliffs[3]),
            cargo_bay_digital_inputs: 0,
            cargo_bay_analog: self.ir_analog,
            internal_charger_available: self.internal_charger,
            home_base_available: self.docked(),
            oi_mode: self.mode,
            song_number: self.last_song,
            song_playing: self.song.is_some(),
            stream_packet_count: self.stream.len().min(255) as u8,
            requested_velocity_mm_s: self.requested_velocity,
            requested_radius_mm: self.requested_radius,
            requested_right_velocity_mm_s: self.requested_right,
            requested_left_velocity_mm_s: self.requested_left,
            ..self.create2_packets()
        }
    }

    /// Packets 43–58 (zero on the original Create, which has none of them).
    fn create2_packets(&self) -> SensorFrame {
        let mut f = SensorFrame::default();
        if self.config.model == Model::Create {
            return f;
        }
        let (l, r) = self.odometry.encoder_counts();
        f.left_encoder_counts = l;
        f.right_encoder_counts = r;
        f.set_light_bump_signals(self.light_signals);
        f.set_light_bumps(self.light_signals.map(|s| s >= emss_engine::light_bumper::DETECT_SIGNAL));
        f.ir_byte_left = self.ir_byte_left;
        f.ir_byte_right = self.ir_byte_right;
        // Drive motor current: a running wheel draws about 100 mA plus its share of the load, a
        // stalled one about 1 A; the brushes draw only when switched on.
        let wheel_ma = |v: f64| {
            if self.stalled && v != 0.0 {
                1000.0 * v.signum()
            } else if v == 0.0 {
                0.0
            } else {
                v.signum() * 100.0 + v * 0.4
            }
        };
        f.left_motor_current_ma = clamp_i16(wheel_ma(self.wheels.left_mm_s));
        f.right_motor_current_ma = clamp_i16(wheel_ma(self.wheels.right_mm_s));
        let brush_on = |bit: u8, pwm: i32| self.motors & (1 << bit) != 0 || pwm != 0;
        f.main_brush_current_ma = if brush_on(2, self.pwm_motors.0) { 300 } else { 0 };
        f.side_brush_current_ma = if brush_on(0, self.pwm_motors.1) { 100 } else { 0 };
        // Stasis: the front caster turns while the robot really moves forward.
        f.stasis_toggling = !self.stalled && self.wheels.linear_mm_s() > 0.0;
        f
    }

    /// Reply to 142/149: the packets' bytes back to back, no header, no checksum.
    pub(super) fn reply(&mut self, ids: &[PacketId]) -> Vec<u8> {
        let mut frame = self.frame_for(ids);
        if ids.len() == 1 {
            return oi::encode_query_reply(ids, &frame);
        }
        // Each read resets the counters, so a list naming distance or angle twice (say 149 2 19 19)
        // gets the movement once and 0 the second time.
        let mut out = Vec::with_capacity(oi::query_reply_len(ids));
        for &id in ids {
            oi::encode_packet(id, &frame, &mut out);
            let members = oi::group_members(id);
            if members.iter().any(|m| m.id() == 19) {
                frame.distance_mm = 0;
            }
            if members.iter().any(|m| m.id() == 20) {
                frame.angle_deg = 0;
            }
        }
        out
    }

    pub(super) fn emit_frame(&mut self) {
        let ids = self.stream.clone();
        let frame = self.frame_for(&ids);
        let bytes = oi::encode_stream_frame(&ids, &frame);
        self.out.extend_from_slice(&bytes);
        self.frames_sent += 1;
    }
}
