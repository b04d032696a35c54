//! A random-input harness for the two byte-stream readers (`StreamParser`, `CommandDecoder`), since
//! `cargo fuzz` needs a nightly toolchain. Inputs mix pure noise with well-formed frames and commands
//! that are then damaged (flipped, dropped, inserted, duplicated bytes, truncation), fed in random
//! chunk sizes. Checked on every input: no panic (the caller wraps it in `catch_unwind`), pending
//! buffers stay within one frame/command, and undamaged inputs decode exactly (an oracle, so the
//! harness can fail on wrong answers, not just crashes). Used by the `fuzz` tests (case count from
//! `OI_FUZZ_CASES`) and `examples/fuzz_oi.rs` (millions of inputs).

use super::command::{CommandKind, Framing};
use super::decoder::MAX_COMMAND_LEN;
use super::model::Model;
use super::packet::{decode_packet, PacketId, SensorFrame};
use super::stream::{encode_stream_frame, StreamEvent, StreamParser, MAX_FRAME_LEN};
use super::CommandDecoder;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Totals over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FuzzReport {
    pub inputs: u64,
    pub bytes: u64,
    pub stream_frames: u64,
    pub stream_bad_frames: u64,
    pub commands: u64,
    pub command_errors: u64,
    /// Undamaged inputs whose decode differed from what was encoded (must be 0).
    pub oracle_failures: u64,
    /// Times a pending buffer exceeded one frame / command (must be 0).
    pub bound_violations: u64,
    /// Damaged frame inputs followed by intact frames of the same stream (at least one maximal frame
    /// long, as a live stream gives): how many, and in how many the last intact frame did not come
    /// out last. A miss means the damage itself formed a frame that passed the structure and checksum
    /// checks and ran over the intact ones — expected to be rare, not impossible.
    pub resync_checked: u64,
    pub resync_missed: u64,
}

impl FuzzReport {
    pub fn ok(&self) -> bool {
        self.oracle_failures == 0 && self.bound_violations == 0
    }
}

/// What one generated input is, so the oracle knows what to expect.
enum Kind {
    Noise,
    /// `n` intact stream frames (undamaged: expect exactly n frames and no bad ones). If damaged,
    /// followed by intact copies of `marker`, which must be the last frame out.
    Frames { n: usize, damaged: bool, marker: Vec<u8> },
    /// `n` well-formed commands (undamaged: expect n commands, no errors).
    Commands { n: usize, damaged: bool },
}

/// Runs `inputs` random inputs from `seed`. Deterministic for a given seed.
pub fn run(seed: u64, inputs: u64) -> FuzzReport {
    run_with(Model::Create, seed, inputs, None)
}

/// The same for `model`'s parser and decoder, with that model's packets and commands.
pub fn run_for(model: Model, seed: u64, inputs: u64) -> FuzzReport {
    run_with(model, seed, inputs, None)
}

/// The same, with the parser in the mode a client uses when it knows its stream
/// (`StreamParser::expecting(expected)`, as the Core does): the generated frames carry exactly the
/// packets `expected`, so the oracle holds for that mode too.
pub fn run_expecting(seed: u64, inputs: u64, expected: &[PacketId]) -> FuzzReport {
    run_with(Model::Create, seed, inputs, Some(expected))
}

/// `run_expecting` for `model`.
pub fn run_expecting_for(model: Model, seed: u64, inputs: u64, expected: &[PacketId]) -> FuzzReport {
    run_with(model, seed, inputs, Some(expected))
}

fn run_with(model: Model, seed: u64, inputs: u64, expected: Option<&[PacketId]>) -> FuzzReport {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut report = FuzzReport::default();
    let mut buf = Vec::with_capacity(2048);
    for _ in 0..inputs {
        buf.clear();
        let kind = generate(model, &mut rng, &mut buf, expected);
        check_one(model, &mut rng, &buf, &kind, expected, &mut report);
    }
    report
}

/// Feeds one input to a fresh parser and decoder, returning how it went in `report`.
fn check_one(model: Model, rng: &mut Pcg64Mcg, input: &[u8], kind: &Kind, expected: Option<&[PacketId]>, report: &mut FuzzReport) {
    report.inputs += 1;
    report.bytes += input.len() as u64;
    let max_chunk = 1 + rng.random_range(0..input.len().max(1));
    let mut parser = match expected {
        Some(ids) => StreamParser::expecting_on(model, ids),
        None => StreamParser::for_model(model),
    };
    let mut decoder = CommandDecoder::for_model(model);
    let (mut frames, mut bad, mut cmds, mut errs) = (0u64, 0u64, 0u64, 0u64);
    let mut last_frame = None;
    let mut rest = input;
    while !rest.is_empty() {
        let take = rng.random_range(1..=max_chunk.min(rest.len()));
        let (piece, later) = rest.split_at(take);
        rest = later;
        for e in parser.push(piece) {
            match e {
                StreamEvent::Frame(f) => {
                    frames += 1;
                    last_frame = Some(f);
                }
                StreamEvent::BadFrame { .. } => bad += 1,
            }
        }
        for c in decoder.push(piece) {
            match c {
                Ok(_) => cmds += 1,
                Err(_) => errs += 1,
            }
        }
        if parser.pending_len() >= MAX_FRAME_LEN || decoder.pending_len() >= MAX_COMMAND_LEN {
            report.bound_violations += 1;
        }
    }
    match kind {
        Kind::Frames { n, damaged: false, .. } if frames != *n as u64 || bad != 0 => report.oracle_failures += 1,
        Kind::Frames { damaged: true, marker, .. } => {
            report.resync_checked += 1;
            let last = last_frame.map(|f| encode_stream_frame(&f.packets, &f.sensors));
            if last.as_ref() != Some(marker) {
                report.resync_missed += 1;
            }
        }
        Kind::Commands { n, damaged: false } if cmds != *n as u64 || errs != 0 || decoder.pending_len() != 0 => {
            report.oracle_failures += 1
        }
        _ => {}
    }
    report.stream_frames += frames;
    report.stream_bad_frames += bad;
    report.commands += cmds;
    report.command_errors += errs;
}

fn generate(model: Model, rng: &mut Pcg64Mcg, out: &mut Vec<u8>, expected: Option<&[PacketId]>) -> Kind {
    match rng.random_range(0..10) {
        0 => {
            let len = rng.random_range(0..600);
            out.extend((0..len).map(|_| rng.random::<u8>()));
            Kind::Noise
        }
        1 => {
            // Noise made of the bytes the readers branch on.
            const HOT: [u8; 8] = [19, 0, 255, 128, 140, 148, 152, 6];
            let len = rng.random_range(0..600);
            out.extend((0..len).map(|_| if rng.random_bool(0.5) { HOT[rng.random_range(0..HOT.len())] } else { rng.random() }));
            Kind::Noise
        }
        2..=5 => {
            let n = rng.random_range(1..6);
            let ids = match expected {
                Some(ids) => {
                    for _ in 0..n {
                        out.extend(encode_stream_frame(ids, &random_sensor_frame_for(model, rng)));
                    }
                    ids.to_vec()
                }
                None => random_frames_for(model, rng, n, out),
            };
            let damaged = rng.random_bool(0.7);
            let mut marker = Vec::new();
            if damaged {
                damage(rng, out);
                marker = encode_stream_frame(&ids, &random_sensor_frame_for(model, rng));
                let mut tail = 0;
                while tail < MAX_FRAME_LEN + marker.len() {
                    out.extend_from_slice(&marker);
                    tail += marker.len();
                }
            }
            Kind::Frames { n, damaged, marker }
        }
        _ => {
            let n = rng.random_range(1..12);
            for _ in 0..n {
                random_command_bytes_for(model, rng, out);
            }
            let damaged = rng.random_bool(0.7);
            if damaged {
                damage(rng, out);
            }
            Kind::Commands { n, damaged }
        }
    }
}

/// A sensor frame with every byte random except the two enumerations, which must be in range.
pub fn random_sensor_frame(rng: &mut impl Rng) -> SensorFrame {
    random_sensor_frame_for(Model::Create, rng)
}

/// The same with every packet `model` has (the Create 2's 43–58 too).
pub fn random_sensor_frame_for(model: Model, rng: &mut impl Rng) -> SensorFrame {
    let mut data: [u8; 52] = std::array::from_fn(|_| rng.random());
    data[16] = rng.random_range(0..=5); // packet 21, charging state
    data[40] = rng.random_range(0..=3); // packet 35, OI mode
    let mut f = SensorFrame::default();
    // Valid by construction (right length, enumerations in range); a failure would leave f default.
    let _ = decode_packet(PacketId::GROUP_6, &data, &mut f);
    if model.has_packet(PacketId::GROUP_101.id()) {
        let extra: [u8; 28] = std::array::from_fn(|_| rng.random());
        let _ = decode_packet(PacketId::GROUP_101, &extra, &mut f);
    }
    f
}

fn random_ids(model: Model, rng: &mut impl Rng) -> Vec<PacketId> {
    let count = rng.random_range(1..6);
    let spec = model.spec();
    let top = spec.groups.iter().map(|g| g.0).max().unwrap_or(0).max(spec.max_packet);
    let mut ids: Vec<PacketId> = (0..count).filter_map(|_| model.packet(rng.random_range(0..=top)).ok()).collect();
    if ids.is_empty() {
        ids.push(PacketId::DISTANCE);
    }
    while ids.iter().map(|&p| 1 + p.data_len()).sum::<usize>() > 255 {
        ids.pop();
    }
    ids
}

/// `n` frames of one random stream request, as the robot sends them; returns the request.
pub fn random_frames(rng: &mut impl Rng, n: usize, out: &mut Vec<u8>) -> Vec<PacketId> {
    random_frames_for(Model::Create, rng, n, out)
}

/// The same with `model`'s packets.
pub fn random_frames_for(model: Model, rng: &mut impl Rng, n: usize, out: &mut Vec<u8>) -> Vec<PacketId> {
    let ids = random_ids(model, rng);
    for _ in 0..n {
        let f = random_sensor_frame_for(model, rng);
        out.extend(encode_stream_frame(&ids, &f));
    }
    ids
}

/// One well-framed command of the original Create with random (possibly out-of-spec) values.
pub fn random_command_bytes(rng: &mut impl Rng, out: &mut Vec<u8>) {
    random_command_bytes_for(Model::Create, rng, out)
}

/// One well-framed command of `model` (any of its opcodes) with random values, as raw bytes.
pub fn random_command_bytes_for(model: Model, rng: &mut impl Rng, out: &mut Vec<u8>) {
    let kinds = model.spec().commands;
    let kind = kinds[rng.random_range(0..kinds.len())];
    out.push(kind.opcode());
    match kind.framing() {
        Framing::Fixed(_) if kind == CommandKind::Sensors => {
            let ids = random_ids(model, rng);
            out.push(ids[0].id());
        }
        Framing::Fixed(n) => push_random(rng, out, n),
        Framing::Song => {
            let notes = rng.random_range(1..=16usize);
            out.push(rng.random_range(0..model.spec().songs));
            out.push(notes as u8);
            push_random(rng, out, 2 * notes);
        }
        Framing::Counted => {
            let ids = random_ids(model, rng);
            out.push(ids.len() as u8);
            out.extend(ids.iter().map(|p| p.id()));
        }
        Framing::Script => {
            let n = rng.random_range(0..=100usize);
            out.push(n as u8);
            push_random(rng, out, n);
        }
    }
}

fn push_random(rng: &mut impl Rng, out: &mut Vec<u8>, n: usize) {
    out.extend((0..n).map(|_| rng.random::<u8>()));
}

/// One to four random edits of the kinds a serial line produces.
pub fn damage(rng: &mut impl Rng, v: &mut Vec<u8>) {
    for _ in 0..rng.random_range(1..=4) {
        if v.is_empty() {
            v.push(rng.random());
            continue;
        }
        let at = rng.random_range(0..v.len());
        match rng.random_range(0..5) {
            0 => v[at] ^= rng.random_range(1..=255u8),
            1 => {
                v.remove(at);
            }
            2 => {
                let junk: Vec<u8> = (0..rng.random_range(1..40)).map(|_| rng.random()).collect();
                v.splice(at..at, junk);
            }
            3 => {
                let end = (at + rng.random_range(1..60)).min(v.len());
                let copy = v[at..end].to_vec();
                v.splice(at..at, copy);
            }
            _ => v.truncate(at),
        }
    }
}
