//! Replays a recording's Core input into a fresh Core, in the recorded order: what the Core builds
//! from it (maps, tracked path) is what the recorded Core built, bit for bit, because the Core is a
//! deterministic function of its inputs. Commands it emits go nowhere.

use super::format::*;
use emss_engine::brain::{Core, CoreConfig};
use emss_engine::geometry::Pose;
use serde_json::Value;

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("not a readable MCAP recording: {0}")]
    Mcap(String),
    #[error("the recording has no {TOPIC_START} message before its first input: it was not made by emss")]
    NoStart,
    #[error("{TOPIC_START}: {0}")]
    Start(String),
    #[error("{topic} message {index}: {what}")]
    Bad { topic: &'static str, index: u64, what: String },
}

/// The replayed Core and what it did.
pub struct Replayed {
    pub core: Core,
    /// The tracked pose after every tick.
    pub tracked_path: Vec<Pose>,
    /// The last `/maps/blob` in the file (the recorded Core's maps at the end), if any.
    pub recorded_maps: Option<Vec<u8>>,
    pub ticks: u64,
}

pub fn replay(mcap_bytes: &[u8]) -> Result<Replayed, ReplayError> {
    let stream = mcap::MessageStream::new(mcap_bytes).map_err(|e| ReplayError::Mcap(e.to_string()))?;
    let mut core: Option<Core> = None;
    let mut tracked_path = Vec::new();
    let mut recorded_maps = None;
    let mut ticks = 0u64;
    let mut inputs = 0u64;
    for m in stream {
        let m = m.map_err(|e| ReplayError::Mcap(e.to_string()))?;
        let topic = m.channel.topic.as_str();
        if topic == TOPIC_START {
            core = Some(start(&m.data)?);
            continue;
        }
        if topic == TOPIC_MAPS_BLOB {
            recorded_maps = Some(m.data.to_vec());
            continue;
        }
        let needs_core = matches!(topic, TOPIC_RX | TOPIC_TICK | TOPIC_INPUT);
        if !needs_core {
            continue;
        }
        let c = core.as_mut().ok_or(ReplayError::NoStart)?;
        match topic {
            TOPIC_RX => c.on_serial_bytes(&m.data),
            TOPIC_TICK => {
                let (now, wall) = parse_tick(&m.data).ok_or_else(|| ReplayError::Bad {
                    topic: TOPIC_TICK,
                    index: ticks,
                    what: format!("{} bytes, a tick is 16", m.data.len()),
                })?;
                if let Some(w) = wall {
                    c.set_wall_clock_ms(w);
                }
                let _ = c.tick(now);
                ticks += 1;
                tracked_path.push(c.pose());
            }
            _ => {
                apply_input(c, &m.data).map_err(|what| ReplayError::Bad { topic: TOPIC_INPUT, index: inputs, what })?;
                inputs += 1;
            }
        }
    }
    let core = core.ok_or(ReplayError::NoStart)?;
    Ok(Replayed { core, tracked_path, recorded_maps, ticks })
}

fn start(data: &[u8]) -> Result<Core, ReplayError> {
    let v: Value = serde_json::from_slice(data).map_err(|e| ReplayError::Start(e.to_string()))?;
    let format = v.get("format").and_then(Value::as_u64).unwrap_or(0);
    if format != u64::from(FORMAT_VERSION) {
        return Err(ReplayError::Start(format!("format {format}; this replay reads format {FORMAT_VERSION}")));
    }
    let config: CoreConfig = serde_json::from_value(v.get("config").cloned().unwrap_or(Value::Null))
        .map_err(|e| ReplayError::Start(format!("config: {e}")))?;
    let mut core = Core::new(config).map_err(|e| ReplayError::Start(e.to_string()))?;
    if let Some(maps) = v.get("maps").and_then(Value::as_str).filter(|s| !s.is_empty()) {
        let blob = unbase64(maps).ok_or_else(|| ReplayError::Start("maps is not base64".into()))?;
        core.import_maps(&blob).map_err(|e| ReplayError::Start(e.to_string()))?;
    }
    Ok(core)
}

/// One `emss.CoreInput` call. The calls a headless run makes, and the page's that the engine has
/// directly; the page's settings editor calls are replayed by the page's replay.
fn apply_input(c: &mut Core, data: &[u8]) -> Result<(), String> {
    let v: Value = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    let op = v.get("op").and_then(Value::as_str).ok_or("no op")?;
    let args = v.get("args").and_then(Value::as_array).cloned().unwrap_or_default();
    let num = |i: usize| args.get(i).and_then(Value::as_f64).ok_or_else(|| format!("{op}: argument {i} is not a number"));
    let text = |i: usize| args.get(i).and_then(Value::as_str).map(str::to_string).ok_or_else(|| format!("{op}: argument {i} is not a string"));
    // A refused call (a joystick during an emergency stop) was refused when recorded too.
    match op {
        "startup_bytes" => {
            let _ = c.startup_bytes();
        }
        "set_joystick" => {
            let _ = c.set_joystick(num(0)?, num(1)?);
        }
        "emergency_stop" => {
            let _ = c.emergency_stop();
        }
        "release_emergency_stop" => c.release_emergency_stop(),
        "block_move" => {
            let _ = c.block_move(num(0)?, num(1)?);
        }
        "block_turn" => {
            let _ = c.block_turn(num(0)?, num(1)?);
        }
        "disconnected" => c.disconnected(),
        "stop_motion" => {
            c.tasks_mut().stop();
            c.stop();
        }
        "set_wall_clock_ms" => c.set_wall_clock_ms(num(0)?),
        "add_task" => {
            let params: Value = serde_json::from_str(&text(1)?).map_err(|e| format!("add_task parameters: {e}"))?;
            let pairs: Vec<(String, String)> = params
                .as_object()
                .ok_or("add_task parameters are not an object")?
                .iter()
                .map(|(k, v)| (k.clone(), v.as_str().map_or_else(|| v.to_string(), str::to_string)))
                .collect();
            let _ = c.add_task(&text(0)?, &pairs, &[]);
        }
        "start_tasks" => c.tasks_mut().start(),
        "stop_tasks" => c.tasks_mut().stop(),
        "clear_tasks" => c.tasks_mut().clear(),
        "remove_task" => {
            let _ = c.tasks_mut().remove(num(0)? as u64);
        }
        "import_settings_json" => {
            let _ = c.import_settings_json(&text(0)?);
        }
        "dock_now" => {
            let _ = c.dock_now();
        }
        other => return Err(format!("op {other:?} is not one this replay knows")),
    }
    Ok(())
}
