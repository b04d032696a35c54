//! End-to-end: `emss-sim run` for every task prints one valid JSON object and writes its trace;
//! bad input exits with code 2 and a message naming the problem.

use std::path::PathBuf;
use std::process::Command;

use emss_emulator::physical::test_room_png;
use emss_sim::headless::TRACE_HEADER;

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("emss_run_{}_{name}", std::process::id()))
}

/// Each test writes its own copy: tests run in parallel in one process, and a shared file could be
/// read while another test is still rewriting it.
fn room_png(test: &str) -> PathBuf {
    let path = temp(&format!("room_{test}.png"));
    std::fs::write(&path, test_room_png().expect("encode test room")).expect("write temp map");
    path
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim")).arg("run").args(args).output().expect("spawn emss-sim");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn every_task_prints_json_and_writes_a_trace() {
    let map = room_png("every_task");
    let map = map.to_str().unwrap();
    let cases: &[(&str, &[&str])] = &[
        ("test-move", &["--param", "pattern=triangle", "--param", "size_mm=600", "--param", "speed_mm_s=250"]),
        ("straight-path", &["--param", "x_mm=2000", "--param", "y_mm=2200"]),
        ("spline-navigation", &["--nav", "1500,1900;2200,2300"]),
        ("discovery", &["--param", "max_s=20"]),
        ("weighted", &["--nav", "1800,1500;1400,2200"]),
        ("dock", &["--dock", "60,1500,0", "--set", "home_base.pose=60,1500,0", "--battery-mah", "1500"]),
    ];
    for (task, extra) in cases {
        let trace = temp(&format!("{task}.csv"));
        let mut args = vec!["--map", map, "--mm-per-px", "20", "--start", "1000,1500,0", "--task", task, "--noise", "on", "--seed", "5",
            "--max-sim-s", "60", "--trace", trace.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 0, "{task}: {stderr}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{task}: not JSON ({e}): {stdout}"));
        for key in ["task", "finished", "sim_s", "wall_s", "path_mm", "collisions", "final_pose", "final_tracked_pose"] {
            assert!(v.get(key).is_some(), "{task}: no {key} in {v}");
        }
        assert_eq!(v["task"], *task);
        assert_eq!(v["finished"], true, "{task}: {v}");
        assert!(v["final_pose"]["x_mm"].is_number());
        let csv = std::fs::read_to_string(&trace).expect("trace written");
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(TRACE_HEADER));
        let rows: Vec<&str> = lines.collect();
        assert!(rows.len() > 10, "{task}: {} rows", rows.len());
        for r in &rows {
            let cols: Vec<f64> = r.split(',').map(|c| c.parse::<f64>().expect("numeric column")).collect();
            assert_eq!(cols.len(), 12, "today's 9 columns, then battery_mah, charging_sources, oi_mode");
        }
        if *task == "dock" {
            // Docked is the emulator's contact state; the trace's last rows show the Home Base bit.
            assert_eq!(v["docked"], true, "{v}");
            assert!(v["attempts"].as_u64().is_some_and(|n| n >= 1), "{v}");
            assert!(v["docks"].as_u64() == Some(1) && v["strandings"] == 0, "{v}");
            let last: Vec<f64> = rows.last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
            assert_eq!(last[10], 2.0, "packet 34: Home Base");
            assert!(last[9] > 1400.0 && last[9] <= 1500.0, "battery {}", last[9]);
        }
        let _ = std::fs::remove_file(&trace);
    }
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let map = room_png("bad_input");
    let map = map.to_str().unwrap();
    let base = ["--map", map, "--mm-per-px", "20", "--json"];
    let cases: &[(&[&str], &str)] = &[
        (&["--start", "1000,1500,0", "--task", "fly"], "unknown task \"fly\""),
        (&["--start", "1000,1500,0", "--task", "test-move", "--param", "colour=red"], "colour"),
        (&["--start", "1000,1500,0", "--task", "test-move", "--param", "speed_mm_s=900"], "[20, 500] mm/s"),
        (&["--start", "10,10,0", "--task", "discovery"], "start pose"),
        (&["--start", "1000,1500", "--task", "discovery"], "x_mm,y_mm,heading_deg"),
        (&["--start", "1000,1500,0", "--task", "dock", "--battery-mah", "5000"], "[0, 3000] mAh"),
        (&["--start", "1000,1500,0", "--task", "dock", "--dock", "60,1500"], "--dock \"60,1500\""),
        (&["--start", "1000,1500,0", "--task", "dock", "--set", "home_base.pose=1,2"], "x_mm,y_mm,heading_deg"),
        (&["--start", "1000,1500,0", "--task", "discovery", "--noise", "maybe"], "on | off"),
        (&["--start", "1000,1500,0", "--task", "discovery", "--bogus", "1"], "--bogus"),
        (&["--start", "1000,1500,0", "--task", "discovery", "--set", "navigation.target_speed_mm_s=900"], "900"),
    ];
    for (extra, needle) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{extra:?}: stdout {stdout} stderr {stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(stdout.is_empty(), "{extra:?}: {stdout}");
    }
}

#[test]
fn exploration_tasks_report_the_exploration_figures_and_write_the_robot_map() {
    let map = room_png("exploration");
    let map = map.to_str().unwrap();
    for task in ["discovery", "spline-discovery", "frontier"] {
        let png_out = temp(&format!("{task}_map.png"));
        let (code, stdout, stderr) = run(&["--map", map, "--mm-per-px", "20", "--start", "1000,1500,0", "--task", task, "--noise", "on",
            "--seed", "3", "--max-sim-s", "40", "--map-out", png_out.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{task}: {stderr}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{task}: not JSON ({e}): {stdout}"));
        for key in ["swept_coverage", "mapped_coverage", "map_accuracy", "wall_recall"] {
            let x = v[key].as_f64().unwrap_or_else(|| panic!("{task}: no {key} in {v}"));
            assert!((0.0..=1.0).contains(&x), "{task}: {key} = {x}");
        }
        // The robot moved and sensed something in 40 s, and its map mostly agrees with the room.
        assert!(v["swept_coverage"].as_f64().unwrap() > 0.05, "{task}: {v}");
        assert!(v["mapped_coverage"].as_f64().unwrap() > 0.05, "{task}: {v}");
        assert!(v["map_accuracy"].as_f64().unwrap() > 0.6, "{task}: {v}");
        assert!(v["path_mm"].as_f64().unwrap() > 500.0, "{task}: {v}");
        assert!(v["sim_s"].as_f64().unwrap() <= 40.2, "{task}: {v}");
        assert!(v["collisions"].is_u64() && v["finished"].is_boolean(), "{task}: {v}");
        let reason = v["stop_reason"].as_str().unwrap_or_default();
        assert!(!reason.is_empty(), "{task}: {v}");
        if v["finished"] == false {
            assert!(reason.contains("--max-sim-s 40"), "{task}: {reason}");
        }
        // The scorer's true path and the emulator's odometer measure the same drive.
        let (p, tp) = (v["path_mm"].as_f64().unwrap(), v["true_path_mm"].as_f64().unwrap());
        assert!((p - tp).abs() < 0.05 * p + 50.0, "{task}: path {p} vs scored {tp}");
        let bytes = std::fs::read(&png_out).unwrap_or_else(|e| panic!("{task}: no map written: {e}"));
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let reader = decoder.read_info().expect("a valid PNG");
        let info = reader.info();
        // One pixel per 100 mm cell over what the robot knows: inside the 3.2 m × 3 m room plus a ray's reach.
        assert!(info.width >= 5 && info.width <= 60 && info.height >= 5 && info.height <= 60, "{task}: {}×{}", info.width, info.height);
        let _ = std::fs::remove_file(&png_out);
    }
    // A task without a map of its own cannot write one.
    let (code, _, stderr) = run(&["--map", map, "--mm-per-px", "20", "--start", "1000,1500,0", "--task", "test-move", "--map-out", "/tmp/x.png", "--json"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("keeps no map"), "{stderr}");
}

#[test]
fn a_flag_is_never_another_flags_value_and_a_closed_stdout_is_no_crash() {
    let (code, _, stderr) = run(&["--map", "--json", "--mm-per-px", "20"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--map needs a value, found the option \"--json\""), "{stderr}");
    // stdout is a pipe whose reader has gone (`emss-sim run … | head -c0`): a message and a clean exit,
    // no panic. The reader closes its end at once; the run takes far longer than that to print.
    let map = room_png("closed_stdout");
    let out = Command::new("bash")
        .args(["-c", "\"$0\" \"$@\" | { exec <&-; sleep 1; }; echo \"exit=${PIPESTATUS[0]}\" >&2", env!("CARGO_BIN_EXE_emss-sim"),
            "run", "--map", map.to_str().unwrap(), "--mm-per-px", "20", "--start", "1000,1500,0", "--task", "discovery", "--max-sim-s", "60", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("stdout is closed") && stderr.contains("exit=1"), "{stderr}");
    let _ = std::fs::remove_file(map);
}

#[test]
fn the_pose_error_figures_are_those_of_the_trace() {
    let map = room_png("pose_error");
    let trace = temp("pose_error_trace.csv");
    let (code, stdout, stderr) = run(&["--map", map.to_str().unwrap(), "--mm-per-px", "20", "--start", "1000,1500,30", "--task", "discovery",
        "--noise", "on", "--seed", "5", "--max-sim-s", "60", "--trace", trace.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("JSON");
    let pe = &v["pose_error"];
    let f = |k: &str| pe[k].as_f64().unwrap_or_else(|| panic!("no pose_error.{k} in {v}"));
    // The odometry frame starts on the true start here, so the trace's own columns give the error.
    let text = std::fs::read_to_string(&trace).expect("trace written");
    let errors: Vec<(f64, f64)> = text.lines().skip(1).map(|l| {
        let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let d = (c[1] - c[4]).hypot(c[2] - c[5]);
        let a = ((c[3] - c[6] + 540.0).rem_euclid(360.0) - 180.0).abs();
        (d, a)
    }).collect();
    let (d_last, a_last) = *errors.last().unwrap();
    // The figures' last sample is taken once the robot came to rest, a few steps after the trace's.
    assert!((f("final_mm") - d_last).abs() < 5.0, "final {} vs trace {d_last}", f("final_mm"));
    assert!((f("final_deg") - a_last).abs() < 0.5, "final {}° vs trace {a_last}°", f("final_deg"));
    let d_max = errors.iter().map(|e| e.0).fold(0.0, f64::max);
    assert!((f("max_mm") - d_max).abs() < 0.05 * d_max + 5.0, "max {} vs trace {d_max}", f("max_mm"));
    let d_mean = errors.iter().map(|e| e.0).sum::<f64>() / errors.len() as f64;
    assert!((f("mean_mm") - d_mean).abs() < 0.05 * d_mean + 2.0, "mean {} vs trace {d_mean}", f("mean_mm"));
    assert!(f("mean_mm") <= f("p95_mm") && f("p95_mm") <= f("max_mm"), "{pe}");
    // Noise on: odometry drifts, so there is an error to report.
    assert!(f("max_mm") > 1.0, "{pe}");
    let _ = std::fs::remove_file(&trace);
}
