//! OI workloads: stream-parser and command-decoder throughput. One iteration reads one megabyte
//! (unit "MB", so iterations per second = MB/s), built once from a fixed seed so every run and both
//! targets (native, WASM) parse the very same bytes.

use super::Workload;
use emss_oi::fuzz::random_sensor_frame;
use emss_oi::{encode_stream_frame, Command, CommandDecoder, PacketId, StreamEvent, StreamParser};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::sync::OnceLock;

const MEGABYTE: usize = 1 << 20;
/// Serial reads hand over a few KB at a time; the parser sees them in chunks of this size.
const CHUNK: usize = 4096;

pub fn workloads() -> Vec<Workload> {
    vec![
        Workload { name: "stream_parser_1mb", unit: "MB", run: stream_parser_1mb },
        Workload { name: "command_decoder_1mb", unit: "MB", run: command_decoder_1mb },
    ]
}

/// 1 MB of group-6 frames (56 bytes each, random sensor values) with a burst of 1–16 garbage bytes
/// after every 20th frame, as a noisy line would give.
pub fn group_6_megabyte() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let mut rng = Pcg64Mcg::seed_from_u64(6);
        let mut out = Vec::with_capacity(MEGABYTE + 256);
        let mut n = 0u32;
        while out.len() < MEGABYTE {
            out.extend(encode_stream_frame(&[PacketId::GROUP_6], &random_sensor_frame(&mut rng)));
            n += 1;
            if n.is_multiple_of(20) {
                let junk = rng.random_range(1..=16);
                out.extend((0..junk).map(|_| rng.random::<u8>()));
            }
        }
        out.truncate(MEGABYTE);
        out
    })
}

fn stream_parser_1mb() -> f64 {
    let mut parser = StreamParser::new();
    let mut frames = 0usize;
    for chunk in group_6_megabyte().chunks(CHUNK) {
        frames += parser.push(chunk).iter().filter(|e| matches!(e, StreamEvent::Frame(_))).count();
    }
    frames as f64
}

/// 1 MB of what a controller sends: Drive Direct at varying speeds with an occasional Drive, Stream
/// and Song, as a 15 ms control loop produces.
pub fn commands_megabyte() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let mut rng = Pcg64Mcg::seed_from_u64(145);
        let mut out = Vec::with_capacity(MEGABYTE + 64);
        while out.len() < MEGABYTE {
            let c = match rng.random_range(0..20) {
                0 => Command::drive_radius(rng.random_range(-500..=500), rng.random_range(-2000..=2000)),
                1 => Command::Stream { packets: vec![PacketId::DISTANCE, PacketId::ANGLE, PacketId::BUMPS_WHEEL_DROPS] },
                2 => Command::Song { number: 0, notes: vec![emss_oi::Note { note: 72, duration_64ths: 16 }; 4] },
                _ => Command::drive_direct(rng.random_range(-500..=500), rng.random_range(-500..=500)),
            };
            // Values drawn within the spec, so encoding cannot fail; skip rather than unwrap anyway.
            let _ = c.encode_into(&mut out);
        }
        out.truncate(MEGABYTE);
        out
    })
}

fn command_decoder_1mb() -> f64 {
    let mut decoder = CommandDecoder::new();
    let mut ok = 0usize;
    for chunk in commands_megabyte().chunks(CHUNK) {
        ok += decoder.push(chunk).iter().filter(|r| r.is_ok()).count();
    }
    ok as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The workloads do the work they claim: nearly every frame / command in the megabyte is decoded.
    #[test]
    fn workloads_decode_what_they_were_built_from() {
        assert_eq!(group_6_megabyte().len(), MEGABYTE);
        // 56-byte frames plus on average 8.5 junk bytes per 20 frames: about 18 600 frames.
        let frames = stream_parser_1mb();
        let expected = MEGABYTE as f64 / (56.0 + 8.5 / 20.0);
        assert!((frames - expected).abs() < 200.0, "{frames} vs about {expected}");
        assert!(command_decoder_1mb() > (MEGABYTE / 8) as f64);
    }
}
