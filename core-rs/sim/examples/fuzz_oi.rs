//! Random-input fuzzing of the OI stream parser and command decoder (cargo fuzz needs nightly), in
//! two modes: the plain parser on random streams, and the parser expecting the Core's own stream
//! (`StreamParser::expecting(STREAM_PACKETS)`, as the Core reads the robot). Half the inputs each.
//! Usage: cargo run --release --example fuzz_oi -- [millions of inputs, default 1] [seed]
//! Prints inputs tried, bytes, frames/commands/errors seen; exits 1 on a panic, an oracle mismatch
//! (an undamaged input decoded wrongly) or a pending buffer beyond one frame/command.

use emss_engine::brain::STREAM_PACKETS;
use emss_oi::fuzz;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let millions: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let seed: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0x0E55);
    let total = (millions * 1e6) as u64;
    // In batches, so a panic names the batch seed to replay and progress shows on long runs.
    const BATCH: u64 = 100_000;
    let started = Instant::now();
    let mut sum = fuzz::FuzzReport::default();
    let mut batch = 0u64;
    while sum.inputs < total {
        let n = BATCH.min(total - sum.inputs);
        let batch_seed = seed.wrapping_mul(1_000_003).wrapping_add(batch);
        // Even batches: the plain parser; odd batches: the Core's expecting parser.
        let expecting = batch % 2 == 1;
        let r = match std::panic::catch_unwind(|| if expecting { fuzz::run_expecting(batch_seed, n, &STREAM_PACKETS) } else { fuzz::run(batch_seed, n) }) {
            Ok(r) => r,
            Err(_) => {
                eprintln!("fuzz_oi: PANIC in batch {batch} (seed {batch_seed}, {n} inputs, expecting {expecting})");
                std::process::exit(1);
            }
        };
        sum.inputs += r.inputs;
        sum.bytes += r.bytes;
        sum.stream_frames += r.stream_frames;
        sum.stream_bad_frames += r.stream_bad_frames;
        sum.commands += r.commands;
        sum.command_errors += r.command_errors;
        sum.oracle_failures += r.oracle_failures;
        sum.bound_violations += r.bound_violations;
        sum.resync_checked += r.resync_checked;
        sum.resync_missed += r.resync_missed;
        if !r.ok() {
            eprintln!("fuzz_oi: failure in batch {batch} (seed {batch_seed}): {r:?}");
        }
        batch += 1;
    }
    let s = started.elapsed().as_secs_f64();
    println!(
        "{{\"inputs\":{},\"bytes\":{},\"stream_frames\":{},\"stream_bad_frames\":{},\"commands\":{},\"command_errors\":{},\"oracle_failures\":{},\"bound_violations\":{},\"resync_checked\":{},\"resync_missed\":{},\"seconds\":{:.1}}}",
        sum.inputs, sum.bytes, sum.stream_frames, sum.stream_bad_frames, sum.commands, sum.command_errors,
        sum.oracle_failures, sum.bound_violations, sum.resync_checked, sum.resync_missed, s
    );
    if !sum.ok() {
        std::process::exit(1);
    }
}
