//! `emss-sim` with map_server files: a floor plan given as PGM + YAML runs like the PNG one, the robot
//! map exported as PGM + YAML puts its walls where the floor plan has them (read back the way
//! map_server reads a map, frame flip included), and bad files exit with code 2 and a message.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The L-shaped room: 3.6 m × 3.0 m at 20 mm/px, 60 mm walls, and the top-right 1.6 m × 1.4 m
/// (x > 2000, y < 1400 mm, y down) solid, so nothing about it is symmetric.
pub const L_W_PX: u32 = 180;
pub const L_H_PX: u32 = 150;
pub const L_MM_PER_PX: f64 = 20.0;

pub fn l_room_wall(x_mm: f64, y_mm: f64) -> bool {
    let inside = (0.0..3600.0).contains(&x_mm) && (0.0..3000.0).contains(&y_mm);
    inside && (x_mm < 60.0 || y_mm < 60.0 || x_mm > 3540.0 || y_mm > 2940.0 || (x_mm > 2000.0 && y_mm < 1400.0))
}

/// The L room as a P5 PGM (wall 0, floor 254) and the YAML naming it.
fn l_room_files(dir: &Path) -> PathBuf {
    let mut pgm = format!("P5\n{L_W_PX} {L_H_PX}\n255\n").into_bytes();
    for row in 0..L_H_PX {
        for col in 0..L_W_PX {
            let (x, y) = ((f64::from(col) + 0.5) * L_MM_PER_PX, (f64::from(row) + 0.5) * L_MM_PER_PX);
            pgm.push(if l_room_wall(x, y) { 0 } else { 254 });
        }
    }
    std::fs::write(dir.join("l_room.pgm"), pgm).unwrap();
    let yaml = "image: l_room.pgm\nresolution: 0.02\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::fs::write(dir.join("l_room.yaml"), yaml).unwrap();
    dir.join("l_room.yaml")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("emss_mapfiles_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn emss_sim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_emss-sim")).args(args).stdin(Stdio::null()).output().expect("spawn emss-sim");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// A map read as map_server reads one (YAML origin and resolution, the image's rows top-down, the
/// trinary rule), written here independently of the exporter: each occupied pixel's centre in the
/// y-up world, metres.
fn occupied_world_m(yaml_path: &Path) -> (f64, Vec<(f64, f64)>) {
    let text = std::fs::read_to_string(yaml_path).unwrap();
    let field = |k: &str| text.lines().find_map(|l| l.strip_prefix(&format!("{k}:"))).unwrap_or_else(|| panic!("no {k}")).trim().to_string();
    let res: f64 = field("resolution").parse().unwrap();
    let origin: Vec<f64> = field("origin").trim_matches(['[', ']']).split(',').map(|v| v.trim().parse().unwrap()).collect();
    let (occ_t, neg): (f64, bool) = (field("occupied_thresh").parse().unwrap(), field("negate") == "1");
    let bytes = std::fs::read(yaml_path.parent().unwrap().join(field("image"))).unwrap();
    // P5 header: four whitespace-separated tokens (no comments in ours but the exporter's one line).
    let text_head: String = bytes.iter().take(64).map(|&b| b as char).collect();
    let toks: Vec<&str> = text_head.lines().filter(|l| !l.starts_with('#')).flat_map(|l| l.split_whitespace()).take(4).collect();
    assert_eq!(toks[0], "P5");
    let (w, h, max): (usize, usize, f64) = (toks[1].parse().unwrap(), toks[2].parse().unwrap(), toks[3].parse().unwrap());
    let raster = &bytes[bytes.len() - w * h..];
    let mut out = Vec::new();
    for row in 0..h {
        for col in 0..w {
            let shade = f64::from(raster[row * w + col]) / max;
            let occ = if neg { shade } else { 1.0 - shade };
            if occ > occ_t {
                out.push((origin[0] + (col as f64 + 0.5) * res, origin[1] + ((h - row) as f64 - 0.5) * res));
            }
        }
    }
    (res, out)
}

#[test]
fn a_pgm_yaml_floor_plan_runs_and_the_exported_robot_map_has_its_walls_within_a_cell() {
    let dir = temp_dir("roundtrip");
    let yaml = l_room_files(&dir);
    let out = dir.join("robot.yaml");
    let (code, stdout, stderr) = emss_sim(&["run", "--map", yaml.to_str().unwrap(), "--start", "1000,2000,0", "--task", "discovery",
        "--noise", "off", "--seed", "2", "--max-sim-s", "120", "--map-out", out.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert!(v["path_mm"].as_f64().unwrap() > 2000.0, "{v}");
    assert!(dir.join("robot.pgm").exists());
    let (res, walls) = occupied_world_m(&out);
    assert!(walls.len() > 40, "only {} occupied cells", walls.len());
    // The robot's frame is its odometry's, which a headless run starts at the true start pose, so it
    // is the floor's. map_server's y is up, ours down: world (X, Y) m is floor (1000·X, −1000·Y) mm.
    let cell_mm = res * 1000.0;
    let near_wall = |x: f64, y: f64| {
        let steps = (cell_mm / 10.0) as i32;
        (-steps..=steps).any(|i| (-steps..=steps).any(|j| l_room_wall(x + f64::from(i) * 10.0, y + f64::from(j) * 10.0)))
    };
    let within: usize = walls.iter().filter(|(x, y)| near_wall(x * 1000.0, -y * 1000.0)).count();
    let share = within as f64 / walls.len() as f64;
    assert!(share >= 0.95, "{within} of {} occupied cells lie within one cell of a wall", walls.len());
    // The L's notch (the block's lower face y = 1400 mm, x 2000…3540) is seen where it is: at world
    // Y ≈ −1.4 m; mirrored it would be at +1.4 m, outside the room.
    assert!(walls.iter().any(|(x, y)| *x > 2.1 && (y + 1.4).abs() < 0.1), "no wall cell on the notch's lower face");
    assert!(walls.iter().all(|(_, y)| *y < 0.0), "a wall above the image's top edge: y not flipped");
}

#[test]
fn map_out_by_extension_and_bad_map_files_exit_with_code_2() {
    let dir = temp_dir("bad");
    let yaml = l_room_files(&dir);
    let y = yaml.to_str().unwrap();
    for (ext, magic) in [("pgm", b"P5".as_slice()), ("png", b"\x89PNG".as_slice())] {
        let out = dir.join(format!("m.{ext}"));
        let (code, _, stderr) = emss_sim(&["run", "--map", y, "--start", "1000,2000,0", "--task", "frontier", "--max-sim-s", "5",
            "--map-out", out.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{stderr}");
        assert!(std::fs::read(&out).unwrap().starts_with(magic), "{ext}");
    }
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let good = std::fs::read_to_string(&yaml).unwrap();
    let missing = write("missing.yaml", &good.replace("l_room.pgm", "nowhere.pgm"));
    let zero_res = write("zero.yaml", &good.replace("0.02", "0"));
    let neg_thresh = write("neg.yaml", &good.replace("free_thresh: 0.196", "free_thresh: -0.2"));
    std::fs::write(dir.join("short.pgm"), b"P5\n180 150\n255\n\x00\x00").unwrap();
    let truncated = write("trunc.yaml", &good.replace("l_room.pgm", "short.pgm"));
    std::fs::write(dir.join("huge.pgm"), b"P5\n30000 30000\n255\n").unwrap();
    let huge = write("huge.yaml", &good.replace("l_room.pgm", "huge.pgm"));
    let garbage = write("garbage.yaml", "\u{1}\u{2}: [: :");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![missing.clone()], "names the image \"nowhere.pgm\", which cannot be read"),
        (vec![zero_res.clone()], "`resolution` is 0; allowed: metres per pixel in 0.0001…1"),
        (vec![neg_thresh], "`free_thresh` is -0.2; allowed: a number in 0…1"),
        (vec![truncated], "truncated: its header promises 27000 samples, the file holds 2"),
        (vec![huge], "too large; allowed up to 16384 px a side"),
        (vec![garbage], "cannot be read"),
        (vec![y.to_string(), "--mm-per-px".into(), "50".into()], "--mm-per-px 50 disagrees with the YAML's resolution 0.02 m (20 mm/px)"),
    ];
    for (map_args, needle) in &cases {
        for sub in ["run", "stdio"] {
            let mut args: Vec<&str> = vec![sub, "--map"];
            args.extend(map_args.iter().map(String::as_str));
            args.extend(["--start", "1000,2000,0"]);
            if sub == "run" {
                args.extend(["--task", "frontier", "--json"]);
            }
            let (code, _, stderr) = emss_sim(&args);
            assert_eq!(code, 2, "{sub} {map_args:?}: {stderr}");
            assert!(stderr.contains(needle), "{sub} {map_args:?}: {stderr}");
            assert!(!stderr.contains("panicked"), "{stderr}");
        }
    }
    let (code, _, stderr) = emss_sim(&["run", "--map", y, "--start", "1000,2000,0", "--task", "frontier", "--map-out", "/tmp/x.jpg", "--json"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("allowed .yaml (PGM + YAML pair), .pgm, .png"), "{stderr}");
    // A PNG still needs its scale.
    let (code, _, stderr) = emss_sim(&["run", "--map", "/tmp/whatever.png", "--start", "1000,2000,0", "--task", "frontier", "--json"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--mm-per-px <n> is required for a PNG map"), "{stderr}");
}

#[test]
fn stdio_serves_a_robot_on_a_yaml_floor_plan() {
    let dir = temp_dir("stdio");
    let yaml = l_room_files(&dir);
    // stdin is closed at once: the emulator reports its map and ends cleanly.
    let (code, stdout, stderr) = emss_sim(&["stdio", "--map", yaml.to_str().unwrap(), "--start", "1000,2000,0"]);
    assert!(stderr.contains("3600×3000 mm at 20 mm/px"), "{stderr}");
    assert!(code == 0, "{code}: {stderr} {stdout}");
}

/// The committed output of `scripts/map_server_reference.py` (PyYAML + Pillow + numpy, reading as
/// map_server does) on the committed exported robot map: our readers agree with it cell for cell.
#[test]
fn the_python_reference_readers_figures_match_ours() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/map_server");
    let reference: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap()).unwrap();
    let theirs: Vec<(f64, f64)> = reference["occupied_world_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert_eq!(reference["share_within_one_cell"].as_f64(), Some(1.0), "the reference found walls off the floor plan's");
    // The test's own map_server reading.
    let (res, ours) = occupied_world_m(&dir.join("robot_map.yaml"));
    assert_eq!(res, reference["resolution_m"].as_f64().unwrap());
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6, "{a:?} vs {b:?}");
    }
    // The importer the app and emss-sim use reads the same occupied cells at the same places.
    use emss_emulator::map_files::{floor_plan, Occupancy};
    let yaml = std::fs::read_to_string(dir.join("robot_map.yaml")).unwrap();
    let pgm = std::fs::read(dir.join("robot_map.pgm")).unwrap();
    let plan = floor_plan::from_files(&yaml, &[("robot_map.pgm", &pgm)]).unwrap();
    let g = &plan.grid;
    let mut imported = Vec::new();
    for row in 0..g.height_px {
        for col in 0..g.width_px {
            if g.get(col, row) == Occupancy::Occupied {
                imported.push(g.pixel_center_world_m(col, row));
            }
        }
    }
    assert_eq!(imported.len(), theirs.len());
    for (a, b) in imported.iter().zip(&theirs) {
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6, "{a:?} vs {b:?}");
    }
    // The same count of free cells too (trinary: 254 free, 205 unknown).
    let free = g.cells.iter().filter(|c| **c == Occupancy::Free).count();
    assert_eq!(free as u64, reference["free_cells"].as_u64().unwrap());
    // And the fixture's L room read by the same importer is the room the test draws.
    let room_yaml = std::fs::read_to_string(dir.join("l_room.yaml")).unwrap();
    let room = floor_plan::from_files(&room_yaml, &[("l_room.pgm", &std::fs::read(dir.join("l_room.pgm")).unwrap())]).unwrap();
    let world = room.physical_map().unwrap();
    for (x, y) in [(30.0, 30.0), (2500.0, 1000.0), (1000.0, 2000.0), (2500.0, 1500.0), (3570.0, 2990.0)] {
        assert_eq!(world.cell_at(x, y) == emss_emulator::physical::Cell::Obstacle, l_room_wall(x, y), "({x}, {y})");
    }
}
