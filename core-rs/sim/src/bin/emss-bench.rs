//! Native side of `npm run bench`: times every workload and prints one JSON line per workload, so the
//! Node script can put native and WASM figures side by side.
//! Usage: emss-bench [--min-ms N] [name …]

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut min_ms = 1000.0;
    let mut names = Vec::new();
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
