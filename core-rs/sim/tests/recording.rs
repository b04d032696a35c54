//! Issue 13 §3: a recorded emulator session with a task, replayed into a fresh Core with the same
//! settings, rebuilds the maps bit for bit and the tracked path pose for pose; and the file is an
//! MCAP a reader lists with the channels and schemas the page and Foxglove expect.

#![cfg(feature = "record")]

use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;
use emss_sim::headless::{self, RunOptions};
use emss_sim::record::{self, format};

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("emss_record_{}_{name}", std::process::id()))
}

const DEPOT_PNG: &[u8] = include_bytes!("../../../public/maps/nav2_depot.png");

/// A discovery run on the depot (too large to finish in 10 minutes) with encoder noise on, recorded;
/// the tracked pose the live run had after every step.
fn recorded_run(name: &str, sim_s: f64) -> (Vec<u8>, Vec<Pose>, headless::RunResult) {
    let path = temp(name);
    let mut opts = RunOptions::new("discovery", Pose { x_mm: 14675.0, y_mm: 7475.0, heading_deg: 0.0 });
    opts.noise = true;
    opts.seed = 7;
    opts.max_sim_s = sim_s;
    opts.params = vec![("max_s".into(), format!("{sim_s}"))];
    opts.record = Some(path.clone());
    let mut live = Vec::new();
    let result = headless::run_on_map(PhysicalMap::from_png(DEPOT_PNG, 50.0).unwrap(), &opts, &mut |row| live.push(row.odo_pose)).expect("run");
    let bytes = std::fs::read(&path).expect("read recording");
    let _ = std::fs::remove_file(&path);
    (bytes, live, result)
}

#[test]
fn a_ten_minute_replay_rebuilds_the_maps_bit_for_bit_and_the_tracked_path_exactly() {
    let (bytes, live, result) = recorded_run("ten_minutes.mcap", 600.0);
    let replayed = record::replay(&bytes).expect("replay");
    let recorded_maps = replayed.recorded_maps.clone().expect("the recording ends with the maps blob");
    let replay_maps = replayed.core.export_maps();
    // Something was mapped at all (a replay of an empty map would match trivially).
    let snapshot_known = replayed.core.exploration().known_cells();
    assert!(snapshot_known > 1000, "the run mapped only {snapshot_known} cells");
    assert_eq!(replay_maps.len(), recorded_maps.len(), "map blobs differ in length");
    assert!(replay_maps == recorded_maps, "the replayed maps differ from the recorded ones");
    // One tick per step, and after each the same tracked pose to the last bit.
    assert!(replayed.tracked_path.len() >= live.len(), "{} ticks replayed, {} steps live", replayed.tracked_path.len(), live.len());
    for (i, (a, b)) in live.iter().zip(&replayed.tracked_path).enumerate() {
        assert!(a == b, "tracked pose differs at tick {i}: live {a:?}, replay {b:?}");
    }
    assert_eq!(replayed.core.pose(), result.final_tracked_pose);
    assert!(result.sim_s >= 590.0, "the run lasted {} s", result.sim_s);
}

#[test]
fn a_recording_lists_its_channels_with_schemas_and_foxglove_messages_parse() {
    let (bytes, _, _) = recorded_run("channels.mcap", 20.0);
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("a summary section");
    let mut topics: Vec<(String, String, String)> = summary
        .channels
        .values()
        .map(|c| (c.topic.clone(), c.message_encoding.clone(), c.schema.as_ref().map_or(String::new(), |s| s.name.clone())))
        .collect();
    topics.sort();
    let want = [
        (format::TOPIC_TRUE_POSE, "json", "foxglove.PoseInFrame"),
        (format::TOPIC_LOG, "json", "foxglove.Log"),
        (format::TOPIC_MAPS_BLOB, format::ENCODING_MAPS, ""),
        (format::TOPIC_MAP_EXPLORATION, "json", "foxglove.Grid"),
        (format::TOPIC_MAP_HEAT, "json", "foxglove.Grid"),
        (format::TOPIC_INPUT, "json", "emss.CoreInput"),
        (format::TOPIC_SETTINGS, "json", "emss.Settings"),
        (format::TOPIC_SNAPSHOT, "json", "emss.CoreSnapshot"),
        (format::TOPIC_START, "json", "emss.CoreStart"),
        (format::TOPIC_TICK, format::ENCODING_TICK, ""),
        (format::TOPIC_POSE, "json", "foxglove.PoseInFrame"),
        (format::TOPIC_RX, format::ENCODING_BYTES, ""),
        (format::TOPIC_TX, format::ENCODING_BYTES, ""),
        (format::TOPIC_CAMERA, "json", "foxglove.CompressedImage"),
    ];
    let mut want: Vec<(String, String, String)> = want.iter().map(|(a, b, c)| (a.to_string(), b.to_string(), c.to_string())).collect();
    want.sort();
    assert_eq!(topics, want);
    // Compressed chunks, not one blob: the writer streams.
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    // 20 s of 15 ms frames: every rx frame and tick is there; Grid messages carry their cells.
    let mut rx = 0;
    let mut grid_cells = 0usize;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            format::TOPIC_RX => rx += 1,
            format::TOPIC_MAP_EXPLORATION => {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                let data = format::unbase64(v["data"].as_str().unwrap()).unwrap();
                let cols = v["column_count"].as_u64().unwrap() as usize;
                assert_eq!(data.len() % cols, 0);
                grid_cells = data.len();
            }
            _ => {}
        }
    }
    assert!((1300..=1400).contains(&rx), "{rx} rx messages for 20 s");
    assert!(grid_cells > 0, "no exploration grid at the end");
}
