//! Third-party Create 2 clients against `emss-sim stdio --model create2`, through a pseudo-terminal
//! as they would drive a real robot: `scripts/pycreate2_client.py` runs pycreate2 (PyPI) — start,
//! safe, the 80-byte sensor read, Drive Direct with the encoder counts checked against the distance,
//! a checksummed stream, pause, its own shutdown. The Python side needs pycreate2; where it is not
//! installed the test says so and is skipped, not failed (`npm test` installs it with
//! `scripts/pycreate2-venv.sh` into `.tools/pycreate2-venv`).
//! Which Python: `EMSS_PYCREATE2_PYTHON`, else the venv the script makes, else `python3`.

use std::path::PathBuf;
use std::process::Command;

mod common;

fn python_with_pycreate2() -> Option<PathBuf> {
    let venv = std::env::var("EMSS_PYCREATE2_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.tools/pycreate2-venv"));
    let candidates: Vec<PathBuf> = std::env::var("EMSS_PYCREATE2_PYTHON")
        .ok()
        .map(PathBuf::from)
        .into_iter()
        .chain([venv.join("bin/python"), PathBuf::from("python3")])
        .collect();
    candidates.into_iter().find(|py| {
        Command::new(py).args(["-c", "import pycreate2, serial"]).output().map(|o| o.status.success()).unwrap_or(false)
    })
}

#[test]
fn pycreate2_drives_the_emulated_create_2_through_a_pty() {
    let Some(python) = python_with_pycreate2() else {
        eprintln!(
            "SKIPPED pycreate2_drives_the_emulated_create_2_through_a_pty: no Python with pycreate2 and pyserial \
             (run core-rs/sim/scripts/pycreate2-venv.sh, or set EMSS_PYCREATE2_PYTHON)"
        );
        return;
    };
    let map = common::room_png("pycreate2");
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/pycreate2_client.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_emss-sim"))
        .arg(&map)
        .arg("20")
        .output()
        .expect("run the pycreate2 client");
    let _ = std::fs::remove_file(&map);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("pycreate2 client ({}): {stdout}", python.display());
    assert!(out.status.success(), "pycreate2 client failed: {stdout}\n{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim().lines().last().unwrap_or("")).expect("one JSON line");
    assert_eq!(v["ok"], true, "{v}");
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim")).arg("run").args(args).output().expect("spawn emss-sim");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn emss_sim_run_model_create2_runs_the_tasks_on_a_create_2() {
    let map = common::room_png("run_create2");
    let map_s = map.to_str().unwrap();
    let cases: &[(&str, &[&str])] = &[
        ("test-move", &["--param", "pattern=square", "--param", "size_mm=600"]),
        ("spline-navigation", &["--nav", "1500,1900;2200,2300"]),
        ("dock", &["--dock", "60,1500,0", "--set", "home_base.pose=60,1500,0", "--battery-mah", "1500"]),
    ];
    for (task, extra) in cases {
        let mut args = vec!["--map", map_s, "--mm-per-px", "20", "--start", "1000,1500,0", "--task", task, "--noise", "on", "--seed", "5",
            "--max-sim-s", "120", "--model", "create2", "--json"];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 0, "{task}: {stderr}");
        let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{task}: not JSON ({e}): {stdout}"));
        eprintln!("create2 {task}: finished {} sim {} s collisions {} docks {}", v["finished"], v["sim_s"], v["collisions"], v["docks"]);
        assert_eq!(v["model"], "create2", "{task}: {v}");
        assert_eq!(v["finished"], true, "{task}: {v}");
        assert_eq!(v["collisions"], 0, "{task}: {v}");
    }
    let _ = std::fs::remove_file(map);
}

#[test]
fn a_model_emss_does_not_know_is_refused_with_exit_code_2() {
    let (code, _, stderr) = run(&["--model", "roomba980", "--map", "x.png", "--mm-per-px", "20", "--start", "0,0,0", "--task", "test-move", "--json"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--model: robot model \"roomba980\" is not one of create, create2"), "{stderr}");
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim")).args(["stdio", "--model", "create3"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not one of create, create2"));
}

#[test]
fn the_mission_on_a_create_2_goes_home_docks_and_charges() {
    // A bundled house, a small battery: the Create 2 explores, prices the way home, homes on the
    // Roomba 600 base's codes with its three receivers and charges (no stranding, no collision).
    let map = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../public/maps/aws_small_house.png");
    let (code, stdout, stderr) = run(&[
        "--map", map.to_str().unwrap(), "--mm-per-px", "50", "--start", "9725,6075,0", "--task", "mission",
        "--param", "explore=frontier", "--dock", "9725,5675,270", "--set", "home_base.pose=9725,5675,270",
        "--battery-mah", "900", "--noise", "on", "--seed", "3", "--max-sim-s", "1800", "--model", "create2", "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).expect("JSON");
    eprintln!("create2 mission: docks {} attempts {} charge cycles {} strandings {} min {}%", v["docks"], v["dock_attempts"], v["charge_cycles"], v["strandings"], v["battery_min_percent"]);
    assert_eq!(v["model"], "create2");
    assert!(v["docks"].as_u64().unwrap_or(0) >= 1, "{v}");
    assert!(v["charge_cycles"].as_u64().unwrap_or(0) >= 1, "{v}");
    assert_eq!(v["strandings"], 0, "{v}");
    assert_eq!(v["collisions"], 0, "{v}");
}
