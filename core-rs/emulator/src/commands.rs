//! What each OI command does to the robot: modes, actuators, queries, stream control, scripts, waits,
//! and starting or stopping the built-in demos (`demo`).

use super::*;
use crate::demo::{Demo, DemoKind};

/// What the emulated Create 2 prints after Reset (7), as a real one prints its boot messages.
pub(crate) const RESET_BANNER: &[u8] = b"bl-start\r\nemss emulated Create 2 (Roomba 600)\r\nbattery-current-zero 0\r\n";

impl EmulatedCreate {
    /// Run queued commands until the queue is empty or a Wait starts. A script that ends with Play
    /// Script loops as on the robot, but each further pass is queued behind whatever arrived on the
    /// serial line and starts at the next step, so a loop can neither starve the client nor spin.
    pub(super) fn run_queue(&mut self) {
        let mut budget = MAX_COMMANDS_PER_RUN;
        self.yield_run = false;
        while self.wait.is_none() && budget > 0 && !self.yield_run {
            let Some((cmd, from_script)) = self.queue.pop_front() else { break };
            self.execute(cmd, from_script);
            budget -= 1;
        }
    }

    pub(super) fn enqueue_back(&mut self, item: (Command, bool)) {
        if self.queue.len() < MAX_QUEUED_COMMANDS {
            self.queue.push_back(item);
        } else {
            self.dropped_commands = self.dropped_commands.saturating_add(1);
        }
    }

    pub(super) fn actuators_enabled(&self) -> bool {
        matches!(self.mode, OiMode::Safe | OiMode::Full)
    }

    pub(super) fn stop_motors(&mut self) {
        self.requested = WheelSpeeds::default();
        self.requested_velocity = 0;
        self.requested_radius = 0;
        self.requested_right = 0;
        self.requested_left = 0;
    }

    pub(super) fn execute(&mut self, cmd: Command, from_script: bool) {
        if self.mode == OiMode::Off && cmd != Command::Start {
            self.ignored_commands = self.ignored_commands.saturating_add(1);
            return; // Off listens for Start only
        }
        let is_actuator = matches!(
            cmd,
            Command::Drive { .. }
                | Command::DriveDirect { .. }
                | Command::LowSideDrivers { .. }
                | Command::Leds { .. }
                | Command::PlaySong { .. }
                | Command::PwmLowSideDrivers { .. }
                | Command::DigitalOutputs { .. }
                | Command::SendIr { .. }
                | Command::Motors { .. }
                | Command::PwmMotors { .. }
                | Command::DrivePwm { .. }
                | Command::SchedulingLeds { .. }
                | Command::DigitLedsRaw { .. }
                | Command::DigitLedsAscii { .. }
        );
        if is_actuator && !self.actuators_enabled() {
            self.ignored_commands = self.ignored_commands.saturating_add(1);
            return;
        }
        match cmd {
            // Start, Safe and Full each stop a running demo (the OI manual).
            Command::Start => {
                self.end_demo();
                self.mode = OiMode::Passive;
                self.stop_motors();
            }
            Command::Baud { code } => self.baud_code = Some(code),
            Command::Control | Command::Safe => {
                self.end_demo();
                self.mode = OiMode::Safe;
                // Safe reacts to the charger being plugged in, not to it already being there.
                self.charger_was_available = self.charger_available();
            }
            Command::Full => {
                self.end_demo();
                self.mode = OiMode::Full;
            }
            Command::Spot => self.start_demo(DemoKind::Spot),
            Command::Cover => self.start_demo(DemoKind::Cover),
            Command::CoverAndDock => self.start_demo(DemoKind::CoverAndDock),
            Command::Demo { demo } => {
                if demo == 255 {
                    self.end_demo();
                } else if let Some(kind) = DemoKind::from_number(demo) {
                    self.start_demo(kind);
                } else {
                    // Demos 3–9 (and undefined numbers) are not emulated: refused, counted.
                    self.ignored_commands = self.ignored_commands.saturating_add(1);
                }
            }
            Command::Drive { velocity_mm_s, radius } => {
                self.requested = drive_wheels(velocity_mm_s, radius, self.body.wheel_base_mm);
                self.requested_velocity = velocity_mm_s.clamp(-500, 500) as i16;
                self.requested_radius = radius_word(radius);
                self.requested_right = clamp_i16(self.requested.right_mm_s);
                self.requested_left = clamp_i16(self.requested.left_mm_s);
            }
            Command::DriveDirect { right_mm_s, left_mm_s } => {
                self.requested = WheelSpeeds::new(f64::from(left_mm_s), f64::from(right_mm_s)).clamped(CREATE_MAX_WHEEL_SPEED_MM_S);
                self.requested_right = clamp_i16(self.requested.right_mm_s);
                self.requested_left = clamp_i16(self.requested.left_mm_s);
            }
            Command::LowSideDrivers { bits } => self.low_side_drivers = bits & 0x07,
            Command::Leds { play, advance, power_color, power_intensity } => {
                self.leds = Leds { play, advance, power_color, power_intensity }
            }
            Command::Song { number, notes } => {
                if let Some(slot) = self.songs.get_mut(usize::from(number)) {
                    *slot = Some(notes);
                }
            }
            Command::PlaySong { number } => {
                if let Some(Some(notes)) = self.songs.get(usize::from(number)) {
                    let len_us: u64 = notes.iter().map(|n| u64::from(n.duration_64ths) * 1_000_000 / 64).sum();
                    self.song = Some((number, self.time_us + len_us.max(1)));
                    self.last_song = number;
                }
            }
            Command::Sensors { packet } => {
                let bytes = self.reply(&[packet]);
                self.out.extend_from_slice(&bytes);
            }
            Command::QueryList { packets } => {
                let bytes = self.reply(&packets);
                self.out.extend_from_slice(&bytes);
            }
            Command::PwmLowSideDrivers { ld2, ld1, ld0 } => self.pwm_low_side = [ld2.min(128), ld1.min(128), ld0.min(128)],
            Command::DigitalOutputs { bits } => self.digital_outputs = bits & 0x07,
            Command::Stream { packets } => {
                // An empty list stops the stream (there is nothing to send).
                self.stream = packets;
                self.stream_paused = false;
                self.next_frame_us = self.time_us + STREAM_PERIOD_US;
            }
            Command::PauseResumeStream { resume } => {
                if resume && self.stream_paused {
                    self.next_frame_us = self.time_us + STREAM_PERIOD_US;
                }
                self.stream_paused = !resume;
            }
            Command::SendIr { byte } => self.last_sent_ir = Some(byte),
            Command::Script { bytes } => self.script = bytes,
            Command::PlayScript => {
                let mut d = CommandDecoder::for_model(self.config.model);
                let cmds: Vec<Command> = d.push(&self.script).into_iter().filter_map(Result::ok).collect();
                if from_script {
                    // Another pass of a looping script: behind anything received meanwhile.
                    for c in cmds {
                        self.enqueue_back((c, true));
                    }
                    self.yield_run = true;
                } else {
                    // The script runs before anything received after Play Script.
                    for c in cmds.into_iter().rev() {
                        if self.queue.len() < MAX_QUEUED_COMMANDS {
                            self.queue.push_front((c, true));
                        } else {
                            self.dropped_commands = self.dropped_commands.saturating_add(1);
                        }
                    }
                }
            }
            Command::ShowScript => {
                self.out.push(self.script.len().min(255) as u8);
                self.out.extend_from_slice(&self.script);
            }
            Command::WaitTime { tenths_s } => {
                self.wait = Some(Wait::Time { until_us: self.time_us + u64::from(tenths_s) * 100_000 });
            }
            Command::WaitDistance { distance_mm } => {
                self.wait = Some(Wait::Distance { target_mm: f64::from(distance_mm), done_mm: 0.0 })
            }
            Command::WaitAngle { angle_deg } => {
                self.wait = Some(Wait::Angle { target_deg: f64::from(angle_deg), done_deg: 0.0 })
            }
            Command::WaitEvent { event } => self.wait = Some(Wait::Event { event }),
            // ---- Create 2 ----
            Command::Reset => {
                // As if the battery were taken out: everything stops, the robot prints its boot
                // text at the OI's baud and waits in Off for Start.
                self.end_demo();
                self.stop_motors();
                self.stream.clear();
                self.stream_paused = false;
                self.wait = None;
                self.mode = OiMode::Off;
                self.out.extend_from_slice(RESET_BANNER);
            }
            // Power: "powers down"; the OI stays reachable in Passive.
            Command::Power => {
                self.end_demo();
                self.stop_motors();
                self.mode = OiMode::Passive;
            }
            // Stop: the OI stops — streams too — and the robot answers nothing until Start.
            Command::Stop => {
                self.end_demo();
                self.stop_motors();
                self.stream.clear();
                self.mode = OiMode::Off;
            }
            // The cleaning cycles and Seek Dock are the firmware's own driving, like the Create's
            // demos: Clean and Max cover the room, Seek Dock homes on the base.
            Command::Clean | Command::Max => self.start_demo(DemoKind::Cover),
            Command::SeekDock => self.start_demo(DemoKind::CoverAndDock),
            Command::Motors { bits } => self.motors = bits & 0x1F,
            Command::PwmMotors { main_brush, side_brush, vacuum } => {
                self.pwm_motors = (main_brush.clamp(-127, 127), side_brush.clamp(-127, 127), vacuum.min(127))
            }
            Command::DrivePwm { right_pwm, left_pwm } => {
                // Full duty cycle (255) is taken as the wheels' 500 mm/s on a level floor; the
                // requested-velocity packets report what the wheels were asked to do.
                let speed = |pwm: i32| f64::from(pwm.clamp(-255, 255)) * 500.0 / 255.0;
                self.requested = WheelSpeeds::new(speed(left_pwm), speed(right_pwm));
                self.requested_velocity = clamp_i16(self.requested.linear_mm_s());
                self.requested_radius = 0;
                self.requested_right = clamp_i16(self.requested.right_mm_s);
                self.requested_left = clamp_i16(self.requested.left_mm_s);
            }
            // The schedule, clock, buttons and displays do not change what the emulator senses or does.
            Command::SchedulingLeds { .. }
            | Command::DigitLedsRaw { .. }
            | Command::DigitLedsAscii { .. }
            | Command::Buttons { .. }
            | Command::Schedule { .. }
            | Command::SetDayTime { .. } => {}
        }
        self.check_wait();
    }

    /// A demo puts the robot in Passive and drives it from the next physics step (`demo`). A new
    /// demo replaces a running one.
    pub(super) fn start_demo(&mut self, kind: DemoKind) {
        self.mode = OiMode::Passive;
        self.stop_motors();
        self.demo = Some(Demo::new(kind, self.body.wheel_base_mm));
    }

    pub(super) fn check_wait(&mut self) {
        let done = match self.wait {
            None => return,
            Some(Wait::Time { until_us }) => self.time_us >= until_us,
            Some(Wait::Distance { target_mm, done_mm }) => {
                if target_mm >= 0.0 {
                    done_mm >= target_mm
                } else {
                    done_mm <= target_mm
                }
            }
            Some(Wait::Angle { target_deg, done_deg }) => {
                if target_deg >= 0.0 {
                    done_deg >= target_deg
                } else {
                    done_deg <= target_deg
                }
            }
            Some(Wait::Event { event }) => {
                let happened = self.event(event.unsigned_abs());
                if event < 0 {
                    !happened
                } else {
                    happened
                }
            }
        };
        if done {
            self.wait = None;
        }
    }

    /// Wait Event ids of the OI spec; an id it does not define counts as having happened, so a
    /// mistaken wait cannot hang the robot.
    pub(super) fn event(&self, id: u32) -> bool {
        let drops = (self.lifted.0 || self.terrain_drop.0, self.lifted.1 || self.terrain_drop.1, self.lifted.2 || self.terrain_drop.2);
        match id {
            1 => drops.0 || drops.1 || drops.2,
            2 => drops.2,
            3 => drops.0,
            4 => drops.1,
            5 => self.bump_left || self.bump_right,
            6 => self.bump_left,
            7 => self.bump_right,
            8 => false, // virtual wall: none in the emulated world
            9 => self.wall,
            10..=13 => self.cliffs[(id - 10) as usize],
            14 => self.ir_byte != home_base::IR_NOTHING && self.ir_byte >= home_base::IR_HOME_BASE,
            15 => self.advance_button,
            16 => self.play_button,
            17..=20 => false, // cargo bay digital inputs: nothing connected
            21 => self.mode == OiMode::Passive,
            _ => true,
        }
    }

}
