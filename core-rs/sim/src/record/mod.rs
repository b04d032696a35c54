//! MCAP recordings of a headless run (`emss-sim run --record`), and their replay.
//!
//! A recording is the Core's whole input — the constructor JSON (`/core/start`), every sensor byte
//! (`/serial/rx`), every tick with its time (`/core/tick`) and every other call into the Core
//! (`/core/input`), in the order they happened — so a fresh Core fed it again ends bit for bit where
//! the recorded one did ([`replay`]). Beside it, for people and Foxglove: the command bytes
//! (`/serial/tx`), the snapshot at 4 Hz, the tracked and true pose (`foxglove.PoseInFrame`), the log
//! (`foxglove.Log`), the settings in force, both maps as `foxglove.Grid` every 30 s and at the end,
//! and the final EMSSMAPS blob. Chunked and zstd-compressed as it goes (the file is streamed, never
//! held whole). The page's recorder (`web/src/recording/`) writes the same layout.
//!
//! The Core's thread only hands owned copies (the bytes, a tick's time, a snapshot struct, the maps
//! blob every 30 s) to a writer thread, which encodes, compresses and writes them: recording must not
//! slow the Core's tick (`emss-bench --record` measures it).

pub mod bench;
pub mod format;
mod replay;

pub use replay::{replay, Replayed, ReplayError};

use crate::fixture::LoopTap;
use emss_emulator::EmulatedCreate;
use emss_engine::brain::{Core, CoreConfig};
use emss_engine::geometry::Pose;
use emss_engine::tasks::TaskInfo;
use format::*;
use mcap::records::MessageHeader;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::mpsc;

struct Channels {
    start: u16,
    rx: u16,
    tx: u16,
    tick: u16,
    input: u16,
    snapshot: u16,
    pose: u16,
    true_pose: u16,
    log: u16,
    settings: u16,
    exploration: u16,
    heat: u16,
    blob: u16,
}

/// What the Core's thread hands the writer thread.
enum Event {
    Rx(f64, Vec<u8>),
    Tx(f64, Vec<u8>),
    Tick(f64),
    Input(f64, String, Value),
    Snapshot(f64, Box<RecordedState>, Option<Pose>),
    Log(Vec<emss_engine::brain::LogEntry>),
    Settings(f64, String),
    Maps(f64, Vec<u8>, bool),
    Grid(f64, BlobMap),
}

/// Events are handed over in batches of this many (about 5 s of a run): a hand-over wakes the writer
/// thread, a system call that would cost the Core's thread more than the events themselves.
const BATCH: usize = 1024;

/// The `/core/snapshot` of a headless run: the page's snapshot's fields that are plain copies (the
/// full `CoreSnapshot` builds its sensor map as JSON, too slow to take 5 times a second on the Core's
/// thread); the sensor frame itself is serialised on the writer thread.
#[derive(serde::Serialize)]
struct RecordedState {
    time_ms: f64,
    pose: Pose,
    wheels: emss_engine::kinematics::WheelSpeeds,
    mode: emss_engine::controller::EmssMode,
    emergency_stop: bool,
    emergency_stop_reason: Option<String>,
    ir_range_mm: Option<f64>,
    distance_total_mm: f64,
    battery: Option<emss_engine::power::BatteryView>,
    sensors: emss_oi::SensorFrame,
    task: Option<TaskInfo>,
}

/// The log is drained (through the Core's snapshot) this often.
const LOG_EVERY_MS: f64 = 1000.0;

/// Writes a recording to `W` (a file) as the loop runs, on a thread of its own. Errors are kept and
/// reported by `finish`, so a full disk ends the recording, not the run.
pub struct Recorder {
    tx: Option<mpsc::Sender<Vec<Event>>>,
    batch: Vec<Event>,
    writer: Option<std::thread::JoinHandle<Result<(), String>>>,
    next_snapshot_ms: f64,
    next_log_ms: f64,
    next_maps_ms: f64,
    settings_written: bool,
}

/// The recording's time of core time `t_ms` (the sim's clock starts at 0).
fn ns(t_ms: f64) -> u64 {
    (t_ms.max(0.0) * 1e6).round() as u64
}

impl Recorder {
    /// Starts a recording of a Core created with `config`; `source` names the program, `map` the
    /// bundled floor plan it runs on (the page's replay shows it).
    pub fn new<W: Write + Seek + Send + 'static>(out: W, config: &CoreConfig, source: &str, map: Option<&str>) -> Result<Self, String> {
        let start = json!({
            "format": FORMAT_VERSION,
            "source": source,
            "config": serde_json::to_value(config).map_err(|e| e.to_string())?,
            "maps": "",
            "mid_session": false,
            "map": map.map(|name| json!({ "name": name })),
        });
        let mut file = FileWriter::new(out)?;
        file.json(file.ch.start, 0.0, &start);
        let (tx, rx) = mpsc::channel::<Vec<Event>>();
        let writer = std::thread::Builder::new()
            .name("emss-recorder".into())
            .spawn(move || {
                for batch in rx {
                    for ev in batch {
                        file.event(ev);
                    }
                }
                file.finish()
            })
            .map_err(|e| format!("cannot start the recording's writer: {e}"))?;
        Ok(Recorder { tx: Some(tx), batch: Vec::with_capacity(BATCH), writer: Some(writer), next_snapshot_ms: 0.0, next_log_ms: 0.0, next_maps_ms: MAPS_EVERY_MS, settings_written: false })
    }

    fn send(&mut self, ev: Event) {
        self.batch.push(ev);
        if self.batch.len() >= BATCH {
            self.hand_over();
        }
    }

    fn hand_over(&mut self) {
        if let Some(tx) = &self.tx {
            // A writer that stopped (a write failed) keeps its error for `finish`.
            let _ = tx.send(std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH)));
        }
    }

    fn snapshot(&mut self, t_ms: f64, core: &Core, truth: Option<Pose>) {
        // The running task (or the last one), with its figures (the phase is among them).
        let mut list = core.tasks().list();
        let running = core.tasks().running();
        let at = running.and_then(|id| list.iter().position(|t| t.id == id)).or(list.len().checked_sub(1));
        let task = at.map(|i| list.swap_remove(i));
        let c = core.controller();
        let reason = c.emergency_stop_reason().map(|r| r.to_string());
        let state = RecordedState {
            time_ms: t_ms,
            pose: core.pose(),
            wheels: c.last_output(),
            mode: c.mode(),
            emergency_stop: reason.is_some(),
            emergency_stop_reason: reason,
            ir_range_mm: core.ir_range_mm(),
            distance_total_mm: core.tracker().total_distance_mm(),
            battery: core.battery(),
            sensors: core.sensors().clone(),
            task,
        };
        self.send(Event::Snapshot(t_ms, Box::new(state), truth));
    }

    fn log(&mut self, core: &mut Core) {
        let log = core.snapshot().log;
        if !log.is_empty() {
            self.send(Event::Log(log));
        }
    }
}

impl LoopTap for Recorder {
    fn rx(&mut self, t_ms: f64, bytes: &[u8]) {
        self.send(Event::Rx(t_ms, bytes.to_vec()));
    }

    fn tx(&mut self, t_ms: f64, bytes: &[u8]) {
        if !bytes.is_empty() {
            self.send(Event::Tx(t_ms, bytes.to_vec()));
        }
    }

    fn tick(&mut self, now_ms: f64) {
        self.send(Event::Tick(now_ms));
    }

    fn input(&mut self, t_ms: f64, op: &str, args: Value) {
        self.send(Event::Input(t_ms, op.to_string(), args));
    }

    fn observe(&mut self, t_ms: f64, core: &mut Core, emu: &EmulatedCreate) {
        if t_ms >= self.next_snapshot_ms {
            if !self.settings_written {
                self.settings_written = true;
                self.send(Event::Settings(t_ms, core.config().to_json()));
            }
            self.next_snapshot_ms = t_ms + SNAPSHOT_EVERY_MS;
            self.snapshot(t_ms, core, Some(emu.true_pose()));
        }
        if t_ms >= self.next_log_ms {
            self.next_log_ms = t_ms + LOG_EVERY_MS;
            self.log(core);
        }
        if t_ms >= self.next_maps_ms {
            // The robot map every 30 s, straight from its tiles (100 mm cells, cheap); the heat map's
            // millions of 10 mm cells only at the end, where a copy once does not slow the run.
            self.next_maps_ms = t_ms + MAPS_EVERY_MS;
            let m = core.exploration().map();
            let tiles = m.changed_tiles_since(0).into_iter().map(|(c, r)| (c, r, m.tile_bytes(c, r))).collect();
            let side = emss_engine::maps::exploration::TILE_CELLS as usize;
            self.send(Event::Grid(t_ms, BlobMap { tag: *b"EXPL", cell_mm: m.cell_mm(), channels: 1, side, tiles }));
        }
    }

    fn finish(&mut self, t_ms: f64, core: &mut Core) -> Result<(), String> {
        self.log(core);
        self.snapshot(t_ms, core, None);
        self.send(Event::Settings(t_ms, core.config().to_json()));
        self.send(Event::Maps(t_ms, core.export_maps(), true));
        self.hand_over();
        drop(self.tx.take());
        let writer = self.writer.take().ok_or("the recording was already finished")?;
        writer.join().map_err(|_| "the recording's writer failed".to_string())?
    }
}

/// The writer thread's side: the MCAP file and its channels.
struct FileWriter<W: Write + Seek> {
    w: Option<mcap::Writer<W>>,
    ch: Channels,
    seq: u32,
    error: Option<String>,
}

impl<W: Write + Seek> FileWriter<W> {
    fn new(out: W) -> Result<Self, String> {
        let opts = mcap::WriteOptions::new()
            .profile(PROFILE)
            .library(format!("emss-sim {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(512 * 1024));
        let mut w = opts.create(out).map_err(|e| format!("cannot start the recording: {e}"))?;
        let none = BTreeMap::new();
        let schema = |w: &mut mcap::Writer<W>, name: &str, text: &str| w.add_schema(name, "jsonschema", text.as_bytes());
        let e = |e: mcap::McapError| format!("cannot write the recording's channels: {e}");
        let s_start = schema(&mut w, "emss.CoreStart", SCHEMA_START).map_err(e)?;
        let s_input = schema(&mut w, "emss.CoreInput", SCHEMA_INPUT).map_err(e)?;
        let s_snap = schema(&mut w, "emss.CoreSnapshot", SCHEMA_SNAPSHOT).map_err(e)?;
        let s_pose = schema(&mut w, "foxglove.PoseInFrame", SCHEMA_POSE_IN_FRAME).map_err(e)?;
        let s_log = schema(&mut w, "foxglove.Log", SCHEMA_LOG).map_err(e)?;
        let s_settings = schema(&mut w, "emss.Settings", SCHEMA_SETTINGS).map_err(e)?;
        let s_grid = schema(&mut w, "foxglove.Grid", SCHEMA_GRID).map_err(e)?;
        let s_image = schema(&mut w, "foxglove.CompressedImage", SCHEMA_COMPRESSED_IMAGE).map_err(e)?;
        w.add_channel(s_image, TOPIC_CAMERA, "json", &none).map_err(e)?;
        let ch = Channels {
            start: w.add_channel(s_start, TOPIC_START, "json", &none).map_err(e)?,
            rx: w.add_channel(0, TOPIC_RX, ENCODING_BYTES, &none).map_err(e)?,
            tx: w.add_channel(0, TOPIC_TX, ENCODING_BYTES, &none).map_err(e)?,
            tick: w.add_channel(0, TOPIC_TICK, ENCODING_TICK, &none).map_err(e)?,
            input: w.add_channel(s_input, TOPIC_INPUT, "json", &none).map_err(e)?,
            snapshot: w.add_channel(s_snap, TOPIC_SNAPSHOT, "json", &none).map_err(e)?,
            pose: w.add_channel(s_pose, TOPIC_POSE, "json", &none).map_err(e)?,
            true_pose: w.add_channel(s_pose, TOPIC_TRUE_POSE, "json", &none).map_err(e)?,
            log: w.add_channel(s_log, TOPIC_LOG, "json", &none).map_err(e)?,
            settings: w.add_channel(s_settings, TOPIC_SETTINGS, "json", &none).map_err(e)?,
            exploration: w.add_channel(s_grid, TOPIC_MAP_EXPLORATION, "json", &none).map_err(e)?,
            heat: w.add_channel(s_grid, TOPIC_MAP_HEAT, "json", &none).map_err(e)?,
            blob: w.add_channel(0, TOPIC_MAPS_BLOB, ENCODING_MAPS, &none).map_err(e)?,
        };
        Ok(FileWriter { w: Some(w), ch, seq: 0, error: None })
    }

    fn event(&mut self, ev: Event) {
        match ev {
            Event::Rx(t, b) => self.put(self.ch.rx, t, &b),
            Event::Tx(t, b) => self.put(self.ch.tx, t, &b),
            Event::Tick(t) => self.put(self.ch.tick, t, &tick_payload(t, None)),
            Event::Input(t, op, args) => {
                let v = json!({ "op": op, "args": args });
                self.json(self.ch.input, t, &v);
            }
            Event::Log(entries) => {
                for e in &entries {
                    let m = log_message(ns(e.time_ms), e);
                    self.json(self.ch.log, e.time_ms.max(0.0), &m);
                }
            }
            Event::Snapshot(t, state, truth) => {
                self.snapshot(t, &state);
                if let Some(p) = truth {
                    let v = pose_in_frame(ns(t), p);
                    self.json(self.ch.true_pose, t, &v);
                }
            }
            Event::Settings(t, text) => {
                let v: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
                self.json(self.ch.settings, t, &v);
            }
            Event::Grid(t, m) => {
                if let Some(g) = grid_message(ns(t), &m) {
                    self.json(self.ch.exploration, t, &g);
                }
            }
            Event::Maps(t, blob, last) => {
                self.maps(t, &blob);
                if last {
                    self.put(self.ch.blob, t, &blob);
                }
            }
        }
    }

    fn put(&mut self, channel: u16, t_ms: f64, data: &[u8]) {
        let Some(w) = self.w.as_mut() else { return };
        if self.error.is_some() {
            return;
        }
        self.seq = self.seq.wrapping_add(1);
        let t = ns(t_ms);
        let header = MessageHeader { channel_id: channel, sequence: self.seq, log_time: t, publish_time: t };
        if let Err(e) = w.write_to_known_channel(&header, data) {
            self.error = Some(format!("writing the recording failed: {e}"));
        }
    }

    fn json(&mut self, channel: u16, t_ms: f64, v: &Value) {
        let text = v.to_string();
        self.put(channel, t_ms, text.as_bytes());
    }

    fn snapshot(&mut self, t_ms: f64, state: &RecordedState) {
        let v = serde_json::to_value(state).unwrap_or(Value::Null);
        self.json(self.ch.snapshot, t_ms, &v);
        let pose = pose_in_frame(ns(t_ms), state.pose);
        self.json(self.ch.pose, t_ms, &pose);
    }

    fn maps(&mut self, t_ms: f64, blob: &[u8]) {
        for m in parse_maps_blob(blob).unwrap_or_default() {
            let channel = if &m.tag == b"HEAT" { self.ch.heat } else { self.ch.exploration };
            if let Some(g) = grid_message(ns(t_ms), &m) {
                self.json(channel, t_ms, &g);
            }
        }
    }

    fn finish(&mut self) -> Result<(), String> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let mut w = self.w.take().ok_or("the recording was already finished")?;
        w.finish().map_err(|e| format!("cannot finish the recording: {e}"))?;
        let mut out = w.into_inner();
        out.flush().map_err(|e| format!("cannot finish the recording: {e}"))?;
        Ok(())
    }
}
