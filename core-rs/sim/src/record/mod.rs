//! MCAP recordings of a headless run (`emss-sim run --record`), and their replay.
//!
//! A recording is the Core's whole input — the constructor JSON (`/core/start`), every sensor byte
//! (`/serial/rx`), every tick with its time (`/core/tick`) and every other call into the Core
//! (`/core/input`), in the order they happened — so a fresh Core fed it again ends bit for bit where
//! the recorded one did ([`replay`]). Beside it, for people and Foxglove: the command bytes
//! (`/serial/tx`), the snapshot at 5 Hz, the tracked and true pose (`foxglove.PoseInFrame`), the log
//! (`foxglove.Log`), the settings in force, both maps as `foxglove.Grid` every 30 s and at the end,
//! and the final EMSSMAPS blob. Chunked and zstd-compressed as it goes (the file is streamed, never
//! held whole). The page's recorder (`web/src/recording/`) writes the same layout.

pub mod format;
mod replay;

pub use replay::{replay, Replayed, ReplayError};

use emss_emulator::EmulatedCreate;
use emss_engine::brain::{Core, CoreConfig};
use format::*;
use mcap::records::MessageHeader;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// What the closed loop tells an observer of its run ([`crate::fixture::ClosedLoop::tap`]).
pub trait LoopTap {
    /// Bytes from the robot, before the Core reads them.
    fn rx(&mut self, t_ms: f64, bytes: &[u8]);
    /// Bytes to the robot.
    fn tx(&mut self, t_ms: f64, bytes: &[u8]);
    /// `Core::tick(now_ms)`, before the call.
    fn tick(&mut self, now_ms: f64);
    /// Any other call into the Core, by the wasm Core's method name (`emss.CoreInput`).
    fn input(&mut self, t_ms: f64, op: &str, args: Value);
    /// After each step: the Core and the robot's world as they are now.
    fn observe(&mut self, t_ms: f64, core: &mut Core, emu: &EmulatedCreate);
    /// The run is over: last maps, settings, summary; the file is complete after this.
    fn finish(&mut self, t_ms: f64, core: &mut Core) -> Result<(), String>;
}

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

/// Writes a recording to `W` (a file) as the loop runs. Errors are kept and reported by `finish`, so
/// a full disk ends the recording, not the run.
pub struct Recorder<W: Write + Seek> {
    w: Option<mcap::Writer<W>>,
    ch: Channels,
    seq: u32,
    error: Option<String>,
    next_snapshot_ms: f64,
    next_maps_ms: f64,
}

/// The recording's time of core time `t_ms` (the sim's clock starts at 0).
fn ns(t_ms: f64) -> u64 {
    (t_ms.max(0.0) * 1e6).round() as u64
}

impl<W: Write + Seek> Recorder<W> {
    /// Starts a recording of a Core created with `config`; `source` names the program, `map` the
    /// bundled floor plan it runs on (the page's replay shows it).
    pub fn new(out: W, config: &CoreConfig, source: &str, map: Option<&str>) -> Result<Self, String> {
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
        let mut r = Recorder { w: Some(w), ch, seq: 0, error: None, next_snapshot_ms: 0.0, next_maps_ms: MAPS_EVERY_MS };
        let start = json!({
            "format": FORMAT_VERSION,
            "source": source,
            "config": serde_json::to_value(config).map_err(|e| e.to_string())?,
            "maps": "",
            "mid_session": false,
            "map": map.map(|name| json!({ "name": name })),
        });
        r.json(r.ch.start, 0.0, &start);
        Ok(r)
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

    fn snapshot(&mut self, t_ms: f64, core: &mut Core) {
        let snap = core.snapshot();
        for e in &snap.log {
            let m = log_message(ns(e.time_ms), e);
            self.json(self.ch.log, e.time_ms.max(0.0), &m);
        }
        let mut v = serde_json::to_value(&snap).unwrap_or(Value::Null);
        if let Some(o) = v.as_object_mut() {
            o.remove("log");
            let list = core.tasks().list();
            let task = core.tasks().running().and_then(|id| list.iter().find(|t| t.id == id)).or(list.last());
            o.insert("task".into(), serde_json::to_value(task).unwrap_or(Value::Null));
        }
        self.json(self.ch.snapshot, t_ms, &v);
        let pose = pose_in_frame(ns(t_ms), snap.pose);
        self.json(self.ch.pose, t_ms, &pose);
    }

    fn maps(&mut self, t_ms: f64, core: &Core) {
        let blob = core.export_maps();
        for m in parse_maps_blob(&blob).unwrap_or_default() {
            let channel = if &m.tag == b"HEAT" { self.ch.heat } else { self.ch.exploration };
            if let Some(g) = grid_message(ns(t_ms), &m) {
                self.json(channel, t_ms, &g);
            }
        }
    }

    fn settings(&mut self, t_ms: f64, core: &Core) {
        let v: Value = serde_json::from_str(&core.config().to_json()).unwrap_or(Value::Null);
        self.json(self.ch.settings, t_ms, &v);
    }
}

impl<W: Write + Seek> LoopTap for Recorder<W> {
    fn rx(&mut self, t_ms: f64, bytes: &[u8]) {
        self.put(self.ch.rx, t_ms, bytes);
    }

    fn tx(&mut self, t_ms: f64, bytes: &[u8]) {
        if !bytes.is_empty() {
            self.put(self.ch.tx, t_ms, bytes);
        }
    }

    fn tick(&mut self, now_ms: f64) {
        self.put(self.ch.tick, now_ms, &tick_payload(now_ms, None));
    }

    fn input(&mut self, t_ms: f64, op: &str, args: Value) {
        let v = json!({ "op": op, "args": args });
        self.json(self.ch.input, t_ms, &v);
    }

    fn observe(&mut self, t_ms: f64, core: &mut Core, emu: &EmulatedCreate) {
        if t_ms >= self.next_snapshot_ms {
            if self.next_snapshot_ms == 0.0 {
                self.settings(t_ms, core);
            }
            self.next_snapshot_ms = t_ms + SNAPSHOT_EVERY_MS;
            self.snapshot(t_ms, core);
            let truth = pose_in_frame(ns(t_ms), emu.true_pose());
            self.json(self.ch.true_pose, t_ms, &truth);
        }
        if t_ms >= self.next_maps_ms {
            self.next_maps_ms = t_ms + MAPS_EVERY_MS;
            self.maps(t_ms, core);
        }
    }

    fn finish(&mut self, t_ms: f64, core: &mut Core) -> Result<(), String> {
        self.snapshot(t_ms, core);
        self.settings(t_ms, core);
        self.maps(t_ms, core);
        let blob = core.export_maps();
        self.put(self.ch.blob, t_ms, &blob);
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
