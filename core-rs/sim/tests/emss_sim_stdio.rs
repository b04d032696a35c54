//! End-to-end: spawn `emss-sim stdio`, talk OI to it through pipes as a serial client would.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Child, Command};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use emss_oi::{decode_query_reply, OiMode, PacketId, SensorFrame, StreamEvent, StreamParser};

mod common;
use common::{finish, reader};

fn room_png() -> PathBuf {
    common::room_png("stdio")
}

fn spawn(map: &std::path::Path, extra: &[&str]) -> Child {
    let mut args = vec!["--start", "1000,1500,0"];
    args.extend_from_slice(extra);
    common::spawn_stdio(map, &args)
}

fn read_exactly(rx: &mpsc::Receiver<Vec<u8>>, n: usize, timeout: Duration) -> Vec<u8> {
    let deadline = Instant::now() + timeout;
    let mut got = Vec::new();
    while got.len() < n {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(b) => got.extend(b),
            Err(_) => panic!("only {} of {n} bytes within {timeout:?}: {got:?}", got.len()),
        }
    }
    got
}

#[test]
fn sensors_group_6_through_a_pipe() {
    let map = room_png();
    let mut child = spawn(&map, &[]);
    let rx = reader(&mut child);
    child.stdin.as_mut().unwrap().write_all(&[128, 131, 142, 6]).unwrap();
    child.stdin.as_mut().unwrap().flush().unwrap();
    let reply = read_exactly(&rx, 52, Duration::from_secs(5));
    assert_eq!(reply.len(), 52, "group 6 is 52 bytes and nothing else comes unasked");
    let mut f = SensorFrame::default();
    decode_query_reply(&[PacketId::new(6).unwrap()], &reply, &mut f).unwrap();
    assert_eq!(f.oi_mode, OiMode::Safe);
    assert_eq!(f.battery_capacity_mah, 3000);
    assert_eq!(f.ir_byte, 255);
    assert!(!f.bump_left && !f.bump_right);
    // Drive Direct (right 100, left 150 — right first on the wire), then group 6 again.
    child.stdin.as_mut().unwrap().write_all(&[145, 0, 100, 0, 150, 142, 6]).unwrap();
    child.stdin.as_mut().unwrap().flush().unwrap();
    let reply = read_exactly(&rx, 52, Duration::from_secs(5));
    decode_query_reply(&[PacketId::new(6).unwrap()], &reply, &mut f).unwrap();
    assert_eq!((f.requested_right_velocity_mm_s, f.requested_left_velocity_mm_s), (100, 150));
    let log = finish(child);
    assert!(log.contains("emss-sim stdio: map"), "start-up log on stderr: {log}");
    let _ = std::fs::remove_file(map);
}

#[test]
fn streams_frames_in_real_time_while_driving() {
    let map = room_png();
    let mut child = spawn(&map, &["--seed", "3", "--noise", "off"]);
    let rx = reader(&mut child);
    let stdin = child.stdin.as_mut().unwrap();
    // Start, Safe, drive 200 mm/s straight, stream bumps (7), distance (19) and mode (35).
    stdin.write_all(&[128, 131, 137, 0, 200, 0x80, 0x00, 148, 3, 7, 19, 35]).unwrap();
    stdin.flush().unwrap();
    let started = Instant::now();
    let mut parser = StreamParser::new();
    let (mut frames, mut distance_mm) = (0u32, 0i64);
    while started.elapsed() < Duration::from_millis(600) {
        if let Ok(bytes) = rx.recv_timeout(Duration::from_millis(50)) {
            for ev in parser.push(&bytes) {
                match ev {
                    StreamEvent::Frame(f) => {
                        frames += 1;
                        distance_mm += i64::from(f.sensors.distance_mm);
                        assert_eq!(f.sensors.oi_mode, OiMode::Safe);
                    }
                    other => panic!("bad frame from the simulator: {other:?}"),
                }
            }
        }
    }
    let elapsed_ms = started.elapsed().as_secs_f64() * 1000.0;
    // One frame per 15 ms of (real) time: allow for start-up and scheduling on a busy machine.
    assert!(frames >= 20 && f64::from(frames) <= elapsed_ms / 15.0 + 2.0, "{frames} frames in {elapsed_ms:.0} ms");
    // 200 mm/s: distance tracks the frames' 15 ms each, to within a frame of start-up.
    let expected = f64::from(frames) * 3.0;
    assert!((distance_mm as f64 - expected).abs() <= 4.0, "{distance_mm} mm over {frames} frames");
    finish(child);
    let _ = std::fs::remove_file(map);
}

#[test]
fn bad_arguments_are_named() {
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim"))
        .args(["stdio", "--map", "x.png", "--mm-per-px", "abc", "--start", "1,2,3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--mm-per-px \"abc\""));
    assert!(out.stdout.is_empty(), "nothing but robot bytes on stdout");
    let map = room_png();
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim"))
        .args(["stdio", "--map", map.to_str().unwrap(), "--mm-per-px", "20", "--start", "10,10,0"])
        .output()
        .unwrap();
    // Every input error exits with 2, in both subcommands.
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("obstacle"));
    // A flag is never another flag's value.
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim"))
        .args(["stdio", "--map", "--mm-per-px", "20", "--start", "10,10,0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--map needs a value, found the option \"--mm-per-px\""));
    let _ = std::fs::remove_file(map);
}
