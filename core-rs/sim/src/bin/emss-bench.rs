//! Native side of `npm run bench`: times every workload and prints one JSON line per workload, so the
//! Node script can put native and WASM figures side by side.
//! Usage: emss-bench [--min-ms N] [name …]
//!        emss-bench --ticks [simulated s]   the Core's step times during exploration on nav2_depot
//!        emss-bench --record [simulated s]  an MCAP recording's size per hour and its cost per tick
//!        emss-bench --explore [--sim-s S] [--seeds N] [--maps a,b] [--tasks t,u] [--index index.json …]
//!                   CPU seconds of whole exploration runs (noise on), one JSON line per map, task and seed

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut min_ms = 1000.0;
    let mut names = Vec::new();
    if args.first().is_some_and(|a| a == "--ticks") {
        let sim_s = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(1800.0);
        let started = Instant::now();
        let mut now_ms = || started.elapsed().as_secs_f64() * 1000.0;
        for task in ["spline-discovery", "frontier", "mission"] {
            match emss_sim::bench::tick_budget::exploration_tick_times(task, sim_s, &mut now_ms) {
                Ok(t) => println!("{}", serde_json::to_string(&t).unwrap_or_default()),
                Err(e) => {
                    eprintln!("emss-bench: {task}: {e}");
                    std::process::exit(1)
                }
            }
        }
        return;
    }
    if args.first().is_some_and(|a| a == "--record") {
        let sim_s = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(3600.0);
        // This thread's CPU time: the recorder's writer thread (and a shared machine's other
        // processes) do not count against the Core's thread, as they do not delay its tick.
        let mut now_ms = thread_cpu_ms;
        let path = std::env::temp_dir().join(format!("emss-bench-{}.mcap", std::process::id()));
        let r = emss_sim::record::bench::recording_cost("discovery", sim_s, &path, &mut now_ms);
        let _ = std::fs::remove_file(&path);
        match r {
            Ok(c) => println!("{}", serde_json::to_string(&c).unwrap_or_default()),
            Err(e) => {
                eprintln!("emss-bench: --record: {e}");
                std::process::exit(1)
            }
        }
        return;
    }
    if args.first().is_some_and(|a| a == "--explore") {
        if let Err(e) = explore(&args[1..]) {
            eprintln!("emss-bench: --explore: {e}");
            std::process::exit(2)
        }
        return;
    }
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--min-ms" {
            min_ms = it.next().and_then(|v| v.parse().ok()).unwrap_or_else(|| {
                eprintln!("emss-bench: --min-ms needs a number of milliseconds");
                std::process::exit(2)
            });
        } else {
            names.push(a.clone());
        }
    }
    for w in emss_sim::bench::workloads() {
        if !names.is_empty() && !names.iter().any(|n| n == w.name) {
            continue;
        }
        let mut sink = (w.run)(); // warm-up
        let (mut iterations, mut samples_ms) = (0u32, Vec::new());
        let started = Instant::now();
        while started.elapsed().as_secs_f64() * 1000.0 < min_ms || samples_ms.len() < 5 {
            let t = Instant::now();
            sink += (w.run)();
            samples_ms.push(t.elapsed().as_secs_f64() * 1000.0);
            iterations += 1;
        }
        samples_ms.sort_by(|a, b| a.total_cmp(b));
        let median = samples_ms[samples_ms.len() / 2];
        println!(
            "{{\"name\":\"{}\",\"unit\":\"{}\",\"iterations\":{},\"median_ms\":{},\"sink\":{}}}",
            w.name, w.unit, iterations, median, sink
        );
    }
}

/// The floor plans' index files `--explore` reads by default: the bundled maps, and the shared ones
/// beside the checkout (or beside the main checkout of a git worktree) when they are there.
fn default_indexes() -> Vec<std::path::PathBuf> {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("..");
    let mut out = vec![repo.join("public/maps/index.json"), repo.join("../shared/maps/index.json")];
    if let Ok(o) = std::process::Command::new("git").args(["rev-parse", "--path-format=absolute", "--git-common-dir"]).current_dir(&repo).output() {
        let common = String::from_utf8_lossy(&o.stdout).trim().to_string();
        if o.status.success() && !common.is_empty() {
            out.push(std::path::Path::new(&common).join("../../shared/maps/index.json"));
        }
    }
    out.into_iter().filter(|p| p.exists()).collect()
}

/// `--explore`: every listed map (first index wins a name) × task × seed, timed in this thread's CPU
/// time (the run is single-threaded), printed as it finishes.
fn explore(args: &[String]) -> Result<(), String> {
    let (mut sim_s, mut seeds) = (7200.0, 1u64);
    let mut maps: Option<Vec<String>> = None;
    let mut tasks: Vec<String> = ["spline-discovery", "discovery", "frontier"].map(String::from).to_vec();
    let mut indexes = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--sim-s" => {
                let v = value()?;
                sim_s = v.parse().ok().filter(|s: &f64| *s > 0.0 && *s <= 86_400.0).ok_or(format!("--sim-s {v:?}: allowed (0, 86400] s"))?;
            }
            "--seeds" => {
                let v = value()?;
                seeds = v.parse().ok().filter(|n| (1..=100).contains(n)).ok_or(format!("--seeds {v:?}: allowed 1..=100"))?;
            }
            "--maps" => maps = Some(value()?.split(',').filter(|s| !s.is_empty()).map(String::from).collect()),
            "--tasks" => tasks = value()?.split(',').filter(|s| !s.is_empty()).map(String::from).collect(),
            "--index" => indexes.push(std::path::PathBuf::from(value()?)),
            other => return Err(format!("unknown option {other:?}")),
        }
    }
    if indexes.is_empty() {
        indexes = default_indexes();
    }
    let mut seen = std::collections::HashSet::new();
    let mut plans = Vec::new();
    for index in &indexes {
        let text = std::fs::read_to_string(index).map_err(|e| format!("{}: {e}", index.display()))?;
        let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", index.display()))?;
        for m in json["maps"].as_array().into_iter().flatten() {
            let (Some(name), Some(file)) = (m["name"].as_str(), m["file"].as_str()) else { continue };
            let png = index.with_file_name(file);
            if maps.as_ref().is_some_and(|f| !f.iter().any(|n| n == name)) || !png.exists() || !seen.insert(name.to_string()) {
                continue;
            }
            let num = |k: &str| m[k].as_f64().ok_or(format!("{}: map {name} has no number {k}", index.display()));
            let start = emss_engine::geometry::Pose { x_mm: num("start_x_mm")?, y_mm: num("start_y_mm")?, heading_deg: 0.0 };
            plans.push((name.to_string(), png, num("mm_per_px")?, start));
        }
    }
    if let Some(wanted) = &maps {
        if let Some(missing) = wanted.iter().find(|n| !seen.contains(*n)) {
            return Err(format!("no map {missing:?} in {}", indexes.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")));
        }
    }
    let mut clock_s = || thread_cpu_ms() / 1000.0;
    for (name, png_path, mm_per_px, start) in &plans {
        let png = std::fs::read(png_path).map_err(|e| format!("{}: {e}", png_path.display()))?;
        for task in &tasks {
            for seed in 1..=seeds {
                let t = emss_sim::bench::explore::timed_run(name, &png, *mm_per_px, *start, task, seed, sim_s, &mut clock_s)?;
                println!("{}", serde_json::to_string(&t).unwrap_or_default());
            }
        }
    }
    Ok(())
}

/// The calling thread's CPU time, ms (CLOCK_THREAD_CPUTIME_ID).
#[cfg(unix)]
fn thread_cpu_ms() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given and nothing else.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1000.0 + ts.tv_nsec as f64 / 1e6
}

#[cfg(not(unix))]
fn thread_cpu_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1000.0
}
