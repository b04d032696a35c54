//! `emss-sim run`: one task, headless, the Core against the emulated Create through the OI bytes.
//! Parses the arguments, calls `tasks::headless::run`, times it and prints one JSON object.
//! Every input error is a message on stderr and exit code 2.

use emss_sim::headless::{self, RunOptions, TRACE_HEADER};
use emss_engine::registry;
use std::io::Write;

pub const USAGE: &str = "emss-sim run --map <png|yaml> [--mm-per-px <n>] --start <x_mm>,<y_mm>,<heading_deg> --task <name> \
[--param key=value …] [--nav <x_mm>,<y_mm>;…] [--seed <n>] [--noise on|off] [--max-sim-s <s>] \
[--set setting=value …] [--dock <x_mm>,<y_mm>,<heading_deg>] [--battery-mah <n>] [--trace <file.csv>] [--map-out <file.yaml|.pgm|.png>] [--record <file.mcap>] [--model create|create2] --json\n--map: a PNG (alpha 255 = wall; needs --mm-per-px) or a ROS map_server YAML (its image beside it; scale from its resolution).";

fn fail(msg: &str) -> i32 {
    eprintln!("emss-sim run: {msg}");
    eprintln!("usage: {USAGE}");
    2
}

fn split_kv(s: &str, flag: &str) -> Result<(String, String), String> {
    s.split_once('=')
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .ok_or_else(|| format!("{flag} {s:?} is not key=value"))
}

/// Runs the subcommand with the arguments after `run`; returns the process exit code.
pub fn main(args: &[String]) -> i32 {
    let mut map: Option<String> = None;
    let mut mm_per_px: Option<f64> = None;
    let mut start: Option<String> = None;
    let mut task: Option<String> = None;
    let mut params = Vec::new();
    let mut settings = Vec::new();
    let mut nav = Vec::new();
    let mut seed = 1u64;
    let mut noise = false;
    let mut max_sim_s = 600.0;
    let mut trace: Option<String> = None;
    let mut map_out: Option<String> = None;
    let mut json = false;
    let mut dock: Option<String> = None;
    let mut battery_mah: Option<f64> = None;
    let mut record: Option<String> = None;
    // --model: which robot is emulated and driven (issue 15).
    let mut model = emss_oi::Model::Create;
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        let needs_value = !matches!(flag, "--json" | "--help" | "-h");
        let value = if needs_value {
            match args.get(i + 1) {
                // A flag is never another flag's value: `--map --json` says --map has none.
                Some(v) if v.starts_with("--") => return fail(&format!("{flag} needs a value, found the option {v:?}")),
                Some(v) => v.clone(),
                None => return fail(&format!("{flag} needs a value")),
            }
        } else {
            String::new()
        };
        let r: Result<(), String> = match flag {
            "--map" => {
                map = Some(value);
                Ok(())
            }
            "--mm-per-px" => value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0 && *v <= 1000.0)
                .map(|v| mm_per_px = Some(v))
                .ok_or_else(|| format!("--mm-per-px {value:?} is outside the allowed range (0, 1000] mm/px")),
            "--start" => {
                start = Some(value);
                Ok(())
            }
            "--task" => {
                task = Some(value);
                Ok(())
            }
            "--param" => split_kv(&value, "--param").map(|kv| params.push(kv)),
            "--set" => split_kv(&value, "--set").map(|kv| settings.push(kv)),
            "--nav" => registry::parse_points(&value).map(|p| nav.extend(p)).map_err(|e| e.to_string()),
            "--seed" => value.parse::<u64>().map(|s| seed = s).map_err(|_| format!("--seed {value:?} is not a whole number in [0, 2^64)")),
            "--noise" => match value.as_str() {
                "on" => {
                    noise = true;
                    Ok(())
                }
                "off" => {
                    noise = false;
                    Ok(())
                }
                _ => Err(format!("--noise {value:?}: allowed on | off")),
            },
            "--max-sim-s" => value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0 && *v <= 86_400.0)
                .map(|v| max_sim_s = v)
                .ok_or_else(|| format!("--max-sim-s {value:?} is outside the allowed range (0, 86400] s")),
            "--dock" => {
                dock = Some(value);
                Ok(())
            }
            "--battery-mah" => value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (0.0..=headless::BATTERY_CAPACITY_MAH).contains(v))
                .map(|v| battery_mah = Some(v))
                .ok_or_else(|| format!("--battery-mah {value:?} is outside the allowed range [0, {}] mAh", headless::BATTERY_CAPACITY_MAH)),
            "--model" => emss_oi::Model::parse(&value).map(|m| model = m).map_err(|e| format!("--model: {e}")),
            "--trace" => {
                trace = Some(value);
                Ok(())
            }
            "--map-out" => emss_sim::map_file::check_map_out(&value).map(|()| map_out = Some(value)),
            "--record" => {
                record = Some(value);
                Ok(())
            }
            "--json" => {
                json = true;
                Ok(())
            }
            "--help" | "-h" => {
                let _ = writeln!(std::io::stdout(), "usage: {USAGE}\ntasks: {}", registry::specs_json());
                return 0;
            }
            other => Err(format!("unknown option {other:?}")),
        };
        if let Err(e) = r {
            return fail(&e);
        }
        i += if needs_value { 2 } else { 1 };
    }
    let (Some(map), Some(start), Some(task)) = (map, start, task) else {
        return fail("--map, --start and --task are required (and --mm-per-px for a PNG map)");
    };
    let start = match headless::parse_start(&start) {
        Ok(p) => p,
        Err(e) => return fail(&e.to_string()),
    };
    let world = match emss_sim::map_file::load_floor_plan(&map, mm_per_px, None) {
        Ok(w) => w,
        Err(e) => return fail(&e),
    };
    let mut opts = RunOptions::new(&task, start);
    opts.params = params;
    opts.settings = settings;
    opts.nav = nav;
    opts.seed = seed;
    opts.noise = noise;
    opts.max_sim_s = max_sim_s;
    if let Some(d) = &dock {
        match headless::parse_start(d) {
            Ok(p) => opts.dock = Some(p),
            Err(_) => return fail(&format!("--dock {d:?} is not x_mm,y_mm,heading_deg (three finite numbers): the Home Base's emitter, beams along the heading")),
        }
    }
    opts.battery_mah = battery_mah;
    opts.record = record.map(std::path::PathBuf::from);
    opts.map_name = std::path::Path::new(&map).file_stem().map(|s| s.to_string_lossy().into_owned());
    opts.model = model;

    let mut trace_out = match &trace {
        Some(path) => match std::fs::File::create(path) {
            Ok(f) => {
                let mut w = std::io::BufWriter::new(f);
                if writeln!(w, "{TRACE_HEADER}").is_err() {
                    return fail(&format!("cannot write trace {path:?}"));
                }
                Some(w)
            }
            Err(e) => return fail(&format!("cannot create trace {path:?}: {e}")),
        },
        None => None,
    };
    let mut write_err = false;
    let t0 = std::time::Instant::now();
    let result = headless::run_on_map(world, &opts, &mut |row| {
        if let Some(w) = trace_out.as_mut() {
            write_err |= writeln!(w, "{}", row.to_csv()).is_err();
        }
    });
    let wall_s = t0.elapsed().as_secs_f64();
    let mut result = match result {
        Ok(r) => r,
        Err(e) => return fail(&e.to_string()),
    };
    if let Some(mut w) = trace_out {
        if write_err || w.flush().is_err() {
            return fail("writing the trace failed");
        }
    }
    result.wall_s = Some(wall_s);
    if let Some(path) = &map_out {
        let Some(robot_map) = &result.robot_map else {
            return fail(&format!("--map-out: task {task:?} keeps no map of its own (exploration tasks: discovery, spline-discovery, frontier)"));
        };
        if let Err(e) = emss_sim::map_file::write_robot_map(path, robot_map) {
            return fail(&e);
        }
    }
    let mut v = serde_json::to_value(&result).unwrap_or_default();
    // The exploration figures sit at the top level (swept_coverage, mapped_coverage, …).
    if let (Some(obj), Some(ex)) = (v.as_object_mut(), result.exploration.and_then(|e| serde_json::to_value(e).ok())) {
        if let Some(ex) = ex.as_object() {
            for (k, f) in ex {
                obj.insert(k.clone(), f.clone());
            }
        }
    }
    // The self-sustaining figures (docks, strandings, charge cycles, …) too: they are the emulator's
    // truth, so they win over a task's own count of the same name (a dock task's `docked`).
    if let (Some(obj), Some(su)) = (v.as_object_mut(), result.sustain.as_ref().and_then(|s| serde_json::to_value(s).ok())) {
        if let Some(su) = su.as_object() {
            for (k, f) in su {
                obj.insert(k.clone(), f.clone());
            }
        }
    }
    // The task's own figures sit beside the common ones, as the issue asks.
    if let (Some(obj), Some(figs)) = (v.as_object_mut(), result.figures.as_object()) {
        for (k, f) in figs {
            obj.entry(k.clone()).or_insert_with(|| f.clone());
        }
    }
    let text = if json { v.to_string() } else { serde_json::to_string_pretty(&v).unwrap_or_default() };
    // A closed stdout (`| head`) is the reader's choice, not a crash: say so and exit cleanly.
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{text}").and_then(|_| out.flush()).is_err() {
        eprintln!("emss-sim run: stdout is closed; the result was not printed");
        return 1;
    }
    0
}
