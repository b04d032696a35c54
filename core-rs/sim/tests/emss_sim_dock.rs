//! End-to-end: a third-party OI client sends Cover and Dock (143) to `emss-sim stdio` through pipes
//! and reads packet 34 until the Home Base bit says the robot is on the contacts.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};


/// Simulated seconds per wall second: a Cover and Dock of tens of simulated seconds takes a second
/// or two of the test.
const TIME_SCALE: &str = "20";

mod common;
use common::{finish, reader};

fn room_png() -> PathBuf {
    common::room_png("dock")
}

fn spawn(map: &std::path::Path, args: &[&str]) -> Child {
    common::spawn_stdio(map, args)
}

/// Ask for one one-byte packet and wait for its byte.
fn query_byte(child: &mut Child, rx: &mpsc::Receiver<Vec<u8>>, id: u8) -> u8 {
    let stdin = child.stdin.as_mut().unwrap();
    stdin.write_all(&[142, id]).unwrap();
    stdin.flush().unwrap();
    match rx.recv_timeout(Duration::from_secs(5)) {
        Ok(b) if b.len() == 1 => b[0],
        other => panic!("packet {id}: expected one byte, got {other:?}"),
    }
}

#[test]
fn cover_and_dock_over_stdio_ends_on_the_contacts() {
    let map = room_png();
    // Home Base on the west wall, beams east; the robot 1.2 m out and 250 mm off the centre line,
    // facing across the room; a part-empty pack.
    let mut child = spawn(
        &map,
        &["--start", "1460,1250,120", "--dock", "60,1500,0", "--battery-mah", "1500", "--time-scale", TIME_SCALE, "--seed", "2"],
    );
    let rx = reader(&mut child);
    child.stdin.as_mut().unwrap().write_all(&[128, 143]).unwrap();
    assert_eq!(query_byte(&mut child, &rx, 35), 1, "Passive while the demo runs");
    assert_eq!(query_byte(&mut child, &rx, 34) & 0b10, 0, "not on the base yet");
    let started = Instant::now();
    let mut sources = 0;
    while started.elapsed() < Duration::from_secs(15) {
        sources = query_byte(&mut child, &rx, 34);
        if sources & 0b10 != 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let wall_s = started.elapsed().as_secs_f64();
    assert_eq!(sources, 0b10, "packet 34's Home Base bit within 15 s of wall time");
    // On the contacts in Passive: the charger's wait, then full charging (packet 21 = 2) at a
    // positive current (23).
    std::thread::sleep(Duration::from_millis(200)); // 4 simulated seconds
    assert_eq!(query_byte(&mut child, &rx, 35), 1);
    assert_eq!(query_byte(&mut child, &rx, 21), 2, "full charging on the base");
    let log = finish(child);
    eprintln!("docked after {wall_s:.2} s of wall time at ×{TIME_SCALE}\n{log}");
    assert!(log.contains("on the Home Base's contacts"), "{log}");
    let _ = std::fs::remove_file(map);
}

#[test]
fn battery_and_time_scale_arguments_are_checked() {
    let map = room_png();
    let run = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_emss-sim"))
            .args(["stdio", "--map", map.to_str().unwrap(), "--mm-per-px", "20", "--start", "1000,1500,0"])
            .args(extra)
            .stdin(Stdio::null())
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), out.stdout)
    };
    let (code, err, out) = run(&["--battery-mah", "3500"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--battery-mah 3500") && err.contains("0…3000"), "{err}");
    assert!(out.is_empty());
    let (code, err, _) = run(&["--battery-mah", "full"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--battery-mah \"full\"") && err.contains("0…3000"), "{err}");
    let (code, err, _) = run(&["--time-scale", "0"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--time-scale 0") && err.contains("0.01…100"), "{err}");
    // Valid values: it starts (and ends at once on the closed stdin), logging both.
    let (code, err, _) = run(&["--battery-mah", "1200", "--time-scale", "5"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("battery 1200 mAh, time ×5"), "{err}");
    // The default is a full pack.
    let (_, err, _) = run(&[]);
    assert!(err.contains("battery 3000 mAh, time ×1"), "{err}");
    let _ = std::fs::remove_file(map);
}

#[test]
fn packet_26_and_25_report_the_starting_charge() {
    let map = room_png();
    let mut child = spawn(&map, &["--start", "1000,1500,0", "--battery-mah", "1234"]);
    let rx = reader(&mut child);
    child.stdin.as_mut().unwrap().write_all(&[128, 149, 2, 25, 26]).unwrap();
    child.stdin.as_mut().unwrap().flush().unwrap();
    let mut got = Vec::new();
    while got.len() < 4 {
        got.extend(rx.recv_timeout(Duration::from_secs(5)).expect("reply"));
    }
    let charge = u16::from_be_bytes([got[0], got[1]]);
    assert!((1233..=1234).contains(&charge), "{charge} mAh");
    assert_eq!(u16::from_be_bytes([got[2], got[3]]), 3000);
    finish(child);
    let _ = std::fs::remove_file(map);
}
