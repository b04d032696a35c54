//! `emss-sim stdio`: an emulated Create on stdin/stdout, paced in real time, so that
//! `socat PTY,link=/tmp/ttyCreate,raw,echo=0 EXEC:"emss-sim stdio …"` gives any OI client a serial
//! port. stdout carries only the robot's bytes; every log line goes to stderr.
//!
//! `--battery-mah` sets the charge the run starts with (default a full pack, 3000 mAh), `--dock`
//! puts a Home Base down, and `--time-scale k` runs k simulated seconds per wall second (default 1,
//! real time), so a test can watch a whole Cover and Dock in a few seconds.

use std::io::{Read, Write};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

use emss_emulator::{EmulatedCreate, EmulatorConfig, BATTERY_CAPACITY_MAH};
use emss_engine::geometry::Pose;

const HELP: &str = "usage: emss-sim stdio --map <png|yaml> [--mm-per-px <n>] --start <x_mm>,<y_mm>,<heading_deg>\n\
                   \x20                   [--seed <n>] [--noise on|off] [--dock <x_mm>,<y_mm>,<heading_deg>]\n\
                   \x20                   [--cliff <r>,<g>,<b>,<a>] [--coarse-angle] [--battery-mah <n>]\n\
                   \x20                   [--time-scale <k>]\n\
Reads OI command bytes on stdin and writes the robot's bytes to stdout in real time.\n\
Coordinates: mm from the map image's top-left corner, x right, y down. Heading: degrees,\n\
0 = +x (east on screen), counter-clockwise on screen positive (90 = up the image), as the\n\
Create's angle packet counts. The robot starts in Off mode: send 128 (Start) first.\n\
Alpha 255 pixels are walls; --cliff names an RGBA colour whose pixels are drops.\n\
--map may also be a ROS map_server YAML (its image beside it, the scale its resolution: no --mm-per-px).\n\
--battery-mah: the pack's charge at the start, 0…3000 mAh (default 3000, full).\n\
--time-scale: simulated seconds per wall-clock second, 0.01…100 (default 1, real time).\n\
--model: the robot to emulate, create (the original Create, OI v2, 57600 baud) or create2 (the\n\
Create 2 / Roomba 600, 115200 baud); default create. The baud setting of the port is ignored.\n";

/// Allowed `--time-scale`, simulated seconds per wall second: slower than a hundredth is no use, and
/// beyond a hundred the stream (a frame every 15 ms simulated) outruns a pipe's reader.
const TIME_SCALE_RANGE: (f64, f64) = (0.01, 100.0);

/// How often the loop wakes to advance the robot when no bytes arrive, ms. Well under the 15 ms
/// stream period so frames leave on time.
const TICK_MS: u64 = 2;

struct Args {
    map: String,
    mm_per_px: Option<f64>,
    start: Pose,
    seed: u64,
    noise: bool,
    dock: Option<Pose>,
    cliff: Option<[u8; 4]>,
    coarse_angle: bool,
    battery_mah: f64,
    time_scale: f64,
    model: emss_oi::Model,
}

fn parse_pose(flag: &str, v: &str) -> Result<Pose, String> {
    let parts: Vec<&str> = v.split(',').map(str::trim).collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.parse::<f64>()).collect();
    match nums {
        Ok(n) if n.len() == 3 && n.iter().all(|x| x.is_finite()) => Ok(Pose { x_mm: n[0], y_mm: n[1], heading_deg: n[2] }),
        _ => Err(format!("{flag} {v:?}: expected three finite numbers <x_mm>,<y_mm>,<heading_deg>, e.g. 2425,2375,90")),
    }
}

fn parse_args(args: &[String]) -> Result<Option<Args>, String> {
    let (mut map, mut mm_per_px, mut start) = (None, None, None);
    let mut a = Args {
        map: String::new(),
        mm_per_px: None,
        start: Pose::default(),
        seed: 1,
        noise: false,
        dock: None,
        cliff: None,
        coarse_angle: false,
        battery_mah: BATTERY_CAPACITY_MAH,
        time_scale: 1.0,
        model: emss_oi::Model::Create,
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        // A flag is never another flag's value: `--map --seed 3` says --map has none.
        let mut value = || match it.next() {
            Some(v) if v.starts_with("--") => Err(format!("{flag} needs a value, found the option {v:?}")),
            Some(v) => Ok(v.clone()),
            None => Err(format!("{flag} needs a value")),
        };
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--map" => map = Some(value()?),
            "--mm-per-px" => {
                let v = value()?;
                let n: f64 = v.parse().map_err(|_| format!("--mm-per-px {v:?}: expected a number of millimetres per pixel in 0.1…1000"))?;
                mm_per_px = Some(n);
            }
            "--start" => start = Some(parse_pose("--start", &value()?)?),
            "--dock" => a.dock = Some(parse_pose("--dock", &value()?)?),
            "--seed" => {
                let v = value()?;
                a.seed = v.parse().map_err(|_| format!("--seed {v:?}: expected an integer 0…18446744073709551615"))?;
            }
            "--noise" => {
                a.noise = match value()?.as_str() {
                    "on" => true,
                    "off" => false,
                    other => return Err(format!("--noise {other:?}: expected on or off")),
                }
            }
            "--cliff" => {
                let v = value()?;
                let parts: Result<Vec<u8>, _> = v.split(',').map(|p| p.trim().parse::<u8>()).collect();
                match parts {
                    Ok(p) if p.len() == 4 => a.cliff = Some([p[0], p[1], p[2], p[3]]),
                    _ => return Err(format!("--cliff {v:?}: expected four integers 0…255 <r>,<g>,<b>,<a>")),
                }
            }
            "--coarse-angle" => a.coarse_angle = true,
            "--model" => a.model = emss_oi::Model::parse(&value()?).map_err(|e| format!("--model: {e}"))?,
            "--battery-mah" => {
                let v = value()?;
                let range = format!("0…{BATTERY_CAPACITY_MAH:.0}");
                match v.parse::<f64>() {
                    Ok(n) if (0.0..=BATTERY_CAPACITY_MAH).contains(&n) => a.battery_mah = n,
                    Ok(n) => return Err(format!("--battery-mah {n}: outside {range} mAh (0 to the pack's capacity)")),
                    Err(_) => return Err(format!("--battery-mah {v:?}: expected a number of mAh in {range}")),
                }
            }
            "--time-scale" => {
                let v = value()?;
                let (lo, hi) = TIME_SCALE_RANGE;
                match v.parse::<f64>() {
                    Ok(k) if (lo..=hi).contains(&k) => a.time_scale = k,
                    Ok(k) => return Err(format!("--time-scale {k}: outside {lo}…{hi} simulated seconds per second")),
                    Err(_) => return Err(format!("--time-scale {v:?}: expected a number of simulated seconds per second in {lo}…{hi}")),
                }
            }
            other => return Err(format!("unknown option {other:?}")),
        }
    }
    a.map = map.ok_or("--map <png> is required")?;
    a.mm_per_px = mm_per_px;
    a.start = start.ok_or("--start <x_mm>,<y_mm>,<heading_deg> is required")?;
    Ok(Some(a))
}

pub fn main(args: &[String]) -> i32 {
    let a = match parse_args(args) {
        Ok(Some(a)) => a,
        Ok(None) => {
            eprint!("{HELP}");
            return 0;
        }
        Err(e) => {
            eprintln!("emss-sim stdio: {e}\n{HELP}");
            return 2;
        }
    };
    let map = match emss_sim::map_file::load_floor_plan(&a.map, a.mm_per_px, a.cliff) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("emss-sim stdio: {e}\n{HELP}");
            return 2;
        }
    };
    let (w_mm, h_mm, mm_per_px) = (map.width_mm(), map.height_mm(), map.mm_per_px());
    let config = EmulatorConfig {
        start: a.start,
        seed: a.seed,
        noise: a.noise,
        coarse_angle: a.coarse_angle,
        dock: a.dock,
        initial_charge_mah: a.battery_mah,
        model: a.model,
        ..EmulatorConfig::default()
    };
    let mut emu = match EmulatedCreate::new(map, config) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("emss-sim stdio: --start: {e}");
            return 2;
        }
    };
    eprintln!(
        "emss-sim stdio: map {:?} {:.0}×{:.0} mm at {} mm/px, start ({:.0}, {:.0}) mm heading {:.1}°, seed {}, noise {}, battery {:.0} mAh, time ×{}{}, {}",
        a.map,
        w_mm,
        h_mm,
        mm_per_px,
        a.start.x_mm,
        a.start.y_mm,
        a.start.heading_deg,
        a.seed,
        if a.noise { "on" } else { "off" },
        a.battery_mah,
        a.time_scale,
        a.dock.map(|d| format!(", Home Base at ({:.0}, {:.0}) facing {:.1}°", d.x_mm, d.y_mm, d.heading_deg)).unwrap_or_default(),
        a.model
    );
    serve(&mut emu, a.time_scale)
}

/// The real-time loop: bytes from stdin go in as soon as they arrive, simulated time follows the wall
/// clock (`time_scale` simulated seconds per wall second), and whatever the robot sends is written
/// and flushed at once.
fn serve(emu: &mut EmulatedCreate, time_scale: f64) -> i32 {
    let (tx, rx) = mpsc::channel::<Vec<u8>>();
    std::thread::spawn(move || {
        let mut stdin = std::io::stdin().lock();
        let mut buf = [0u8; 4096];
        loop {
            match stdin.read(&mut buf) {
                Ok(0) | Err(_) => break, // EOF: the client hung up
                Ok(n) => {
                    if tx.send(buf[..n].to_vec()).is_err() {
                        break;
                    }
                }
            }
        }
    });
    let mut stdout = std::io::stdout().lock();
    let mut last = Instant::now();
    let mut last_mode = emu.mode();
    let mut last_collisions = emu.collisions();
    let mut last_docked = emu.docked();
    let mut bytes_in = 0usize;
    let mut bytes_out = 0usize;
    let mut open = true;
    while open {
        match rx.recv_timeout(Duration::from_millis(TICK_MS)) {
            Ok(bytes) => {
                bytes_in += bytes.len();
                // Bring the robot up to now before it sees the command.
                let out = step(emu, &mut last, time_scale);
                bytes_out += out.len();
                if write_all(&mut stdout, &out).is_err() {
                    break;
                }
                emu.write(&bytes);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => open = false,
        }
        let out = step(emu, &mut last, time_scale);
        bytes_out += out.len();
        if write_all(&mut stdout, &out).is_err() {
            break;
        }
        if emu.mode() != last_mode {
            eprintln!("emss-sim stdio: t={:.3} s mode {:?} → {:?}", emu.time_ms() / 1000.0, last_mode, emu.mode());
            last_mode = emu.mode();
        }
        if emu.collisions() != last_collisions {
            let p = emu.true_pose();
            eprintln!("emss-sim stdio: t={:.3} s collision at ({:.0}, {:.0}) mm", emu.time_ms() / 1000.0, p.x_mm, p.y_mm);
            last_collisions = emu.collisions();
        }
        if emu.docked() != last_docked {
            last_docked = emu.docked();
            let what = if last_docked { "on" } else { "off" };
            eprintln!("emss-sim stdio: t={:.3} s {what} the Home Base's contacts, battery {:.0} mAh", emu.time_ms() / 1000.0, emu.battery_charge_mah());
        }
    }
    let p = emu.true_pose();
    eprintln!(
        "emss-sim stdio: stdin closed after {:.3} s; {} bytes in, {} bytes out; final pose ({:.1}, {:.1}) mm {:.1}°, path {:.0} mm, {} collisions",
        emu.time_ms() / 1000.0,
        bytes_in,
        bytes_out,
        p.x_mm,
        p.y_mm,
        p.heading_deg,
        emu.path_mm(),
        emu.collisions()
    );
    0
}

fn step(emu: &mut EmulatedCreate, last: &mut Instant, time_scale: f64) -> Vec<u8> {
    let now = Instant::now();
    let dt_ms = now.duration_since(*last).as_secs_f64() * 1000.0 * time_scale;
    *last = now;
    emu.advance(dt_ms)
}

fn write_all(out: &mut impl Write, bytes: &[u8]) -> std::io::Result<()> {
    if bytes.is_empty() {
        return Ok(());
    }
    out.write_all(bytes)?;
    out.flush()
}
