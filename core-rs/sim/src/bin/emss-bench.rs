//! Native side of `npm run bench`: times every workload and prints one JSON line per workload, so the
//! Node script can put native and WASM figures side by side.
//! Usage: emss-bench [--min-ms N] [name …]
//!        emss-bench --ticks [simulated s]   the Core's step times during exploration on nav2_depot
//!        emss-bench --record [simulated s]  an MCAP recording's size per hour and its cost per tick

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
