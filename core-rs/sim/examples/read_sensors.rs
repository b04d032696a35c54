//! The Open Interface by hand: Start, Safe and a sensor stream written to the emulated Create as
//! bytes, a Drive Direct straight at a wall, and the stream parsed back frame by frame until the
//! bumper reports the contact.
//!
//! `cargo run --example read_sensors`

use emss_emulator::physical::PhysicalMap;
use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::geometry::Pose;
use emss_oi::{Command, PacketId, StreamEvent, StreamParser};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let start = Pose { x_mm: 3400.0, y_mm: 1500.0, heading_deg: 0.0 };
    let mut robot = EmulatedCreate::new(PhysicalMap::test_room(), EmulatorConfig { start, ..Default::default() })?;
    let packets = vec![PacketId::BUMPS_WHEEL_DROPS, PacketId::DISTANCE, PacketId::CARGO_BAY_ANALOG];
    for c in [Command::Start, Command::Safe, Command::Stream { packets: packets.clone() }, Command::drive_direct(200, 200)] {
        robot.write(&c.encode()?);
    }
    let mut parser = StreamParser::expecting(&packets);
    let mut travelled_mm = 0i64;
    for frame in 0..400 {
        for event in parser.push(&robot.advance(15.0)) {
            let StreamEvent::Frame(f) = event else { continue };
            travelled_mm += i64::from(f.sensors.distance_mm);
            if frame % 20 == 0 || f.sensors.bump_left || f.sensors.bump_right {
                println!("t {:5} ms: distance {travelled_mm:5} mm, IR analog {:4}, bump L/R {}/{}", frame * 15, f.sensors.cargo_bay_analog, f.sensors.bump_left, f.sensors.bump_right);
            }
            if f.sensors.bump_left || f.sensors.bump_right {
                robot.write(&Command::drive_direct(0, 0).encode()?);
                println!("bumped: stop sent");
                return Ok(());
            }
        }
    }
    println!("no contact within 6 s");
    Ok(())
}
