//! Random-input fuzzing of the emulated Create: random well-framed OI commands with random values and
//! some raw byte soup, in random chunks, with random time steps, on the generated test room.
//! Usage: cargo run --release --example fuzz_emulator -- [thousands of inputs, default 10] [seed]
//! Oracles: no panic; the robot never ends inside a wall; simulated time is exactly what was asked;
//! a query for group 6 in Passive/Safe/Full always gets 52 bytes. Prints inputs tried; exits 1 on a
//! failure.

use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::geometry::Pose;
use emss_emulator::physical::PhysicalMap;
use emss_oi::{fuzz, OiMode};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let thousands: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let seed: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0xC12E);
    let total = (thousands * 1000.0) as u64;
    let map = PhysicalMap::test_room();
    let mut rng = Pcg64::seed_from_u64(seed);
    let started = Instant::now();
    let (mut bytes_in, mut bytes_out, mut failures, mut replies_checked) = (0u64, 0u64, 0u64, 0u64);
    for input in 0..total {
        let config = EmulatorConfig {
            start: Pose { x_mm: rng.random_range(300.0..2500.0), y_mm: rng.random_range(300.0..2700.0), heading_deg: rng.random_range(-180.0..180.0) },
            seed: input,
            noise: rng.random(),
            dock: if rng.random() { Some(Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 0.0 }) } else { None },
            ..EmulatorConfig::default()
        };
        let Ok(mut emu) = EmulatedCreate::new(map.clone(), config) else { continue };
        // Most inputs start the robot as a client would, so the byte soup reaches every mode.
        match rng.random_range(0..4) {
            0 => {}
            1 => emu.write(&[128]),
            2 => emu.write(&[128, 131]),
            _ => emu.write(&[128, 132]),
        }
        let mut expected_ms = 0.0;
        for _ in 0..rng.random_range(1..20) {
            // Mostly well-framed commands with random values (the oi fuzzer's generator), sometimes
            // raw byte soup.
            let mut chunk = Vec::new();
            if rng.random_bool(0.8) {
                for _ in 0..rng.random_range(1..6) {
                    fuzz::random_command_bytes(&mut rng, &mut chunk);
                }
            } else {
                let n = rng.random_range(0..40);
                chunk.extend((0..n).map(|_| if rng.random_bool(0.3) { rng.random_range(128..=158) } else { rng.random::<u8>() }));
            }
            bytes_in += chunk.len() as u64;
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                emu.write(&chunk);
                let dt = rng.random_range(0.0..200.0);
                expected_ms += dt;
                emu.advance(dt).len()
            }));
            match outcome {
                Ok(n) => bytes_out += n as u64,
                Err(_) => {
                    eprintln!("fuzz_emulator: PANIC on input {input} (seed {seed})");
                    std::process::exit(1);
                }
            }
            let p = emu.true_pose();
            if map.disc_collides(p.x_mm, p.y_mm, 165.0) {
                eprintln!("fuzz_emulator: input {input}: robot inside a wall at {p:?}");
                failures += 1;
            }
        }
        if (emu.time_ms() - expected_ms).abs() > 0.002 {
            eprintln!("fuzz_emulator: input {input}: time {} ms, asked for {expected_ms} ms", emu.time_ms());
            failures += 1;
        }
        // Ask for group 6 once the line is clean (no half-received command, no Wait, no script loop), with
        // any stream paused so the reply stands alone.
        emu.advance(1.0);
        let s = emu.state();
        if emu.mode() != OiMode::Off && !s.waiting && s.pending_command_bytes == 0 && s.queued_commands == 0 {
            emu.write(&[150, 0]);
            emu.advance(0.0);
            emu.write(&[142, 6]);
            let r = emu.advance(0.0);
            replies_checked += 1;
            if r.len() != 52 {
                eprintln!("fuzz_emulator: input {input}: group 6 reply of {} bytes", r.len());
                failures += 1;
            }
        }
    }
    println!(
        "fuzz_emulator: {total} inputs ({bytes_in} bytes in, {bytes_out} bytes out, {replies_checked} group-6 replies checked) in {:.1} s, {failures} failures",
        started.elapsed().as_secs_f64()
    );
    if failures > 0 {
        std::process::exit(1);
    }
}
