//! The random-input harness as a test. `OI_FUZZ_CASES` sets how many inputs (default 2000, quick);
//! `OI_FUZZ_SEED` picks the seed. For millions use `cargo run --release --example fuzz_oi`.

use crate::fuzz;

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

#[test]
fn stream_parser_and_command_decoder_survive_random_inputs() {
    let cases = env_u64("OI_FUZZ_CASES", 2000);
    let seed = env_u64("OI_FUZZ_SEED", 0x0E55);
    let r = fuzz::run(seed, cases);
    eprintln!("oi fuzz: {r:?}");
    assert_eq!(r.inputs, cases);
    assert_eq!(r.oracle_failures, 0, "{r:?}");
    assert_eq!(r.bound_violations, 0, "{r:?}");
    // Resync after damage may only miss when the damage itself forms a valid frame (rare: about
    // 1 in 256 false headers passes the checksum, and most fail the structure check first).
    assert!(r.resync_missed * 100 <= r.resync_checked, "{r:?}");
    if cases >= 1000 {
        // The mix really reaches both readers' interesting paths.
        assert!(r.stream_frames > 0 && r.stream_bad_frames > 0 && r.commands > 0 && r.command_errors > 0, "{r:?}");
    }
}

#[test]
fn the_parser_expecting_a_known_stream_survives_random_inputs() {
    // The Core's kind of stream: many single packets, of one and two bytes.
    let ids: Vec<crate::PacketId> = [7u8, 9, 10, 11, 12, 8, 13, 18, 19, 20, 42, 41, 33, 35, 22, 23, 25, 26, 21, 34, 17]
        .into_iter()
        .map(|i| crate::PacketId::new(i).unwrap())
        .collect();
    let cases = env_u64("OI_FUZZ_CASES", 2000);
    let r = fuzz::run_expecting(env_u64("OI_FUZZ_SEED", 0x0E55), cases, &ids);
    eprintln!("oi fuzz (expecting): {r:?}");
    assert_eq!((r.inputs, r.oracle_failures, r.bound_violations), (cases, 0, 0), "{r:?}");
    assert!(r.resync_missed * 100 <= r.resync_checked, "{r:?}");
    if cases >= 1000 {
        assert!(r.stream_frames > 0 && r.stream_bad_frames > 0, "{r:?}");
    }
}
