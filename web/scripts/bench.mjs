// `npm run bench`: every workload of core-rs/sim/src/bench/ timed natively (the release `emss-bench`
// binary) and as WASM under Node (the same code through `bench_run`), printed side by side.
// The WASM side is a module of its own: emss-wasm built with its `bench` feature (in
// core-rs/target/bench-wasm/), so the app's module does not carry the workloads.
//
// Usage: node web/scripts/bench.mjs [--min-ms N] [--rounds R] [--json] [workload …]   (`ticks` alone: only the tick budget)
//   --min-ms N   time each workload for at least N ms per side and round (default 500)
//   --rounds R   alternate native and WASM runs R times (default 3) and report the median round, so
//                that a burst of load from other processes on the machine does not favour one side
//   --json       print one JSON object per workload instead of the table
//
// Both sides measure the same way: one warm-up iteration, then timed samples until min-ms has passed
// and at least 5 samples exist; the figure is the median time per iteration. The WASM side times a
// batch of k iterations per sample when one iteration is very short (so that the cost of the JS→WASM
// call and the timer's granularity do not dominate); the per-iteration figure is the batch time / k.
import { spawnSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import { join } from 'node:path';
import { performance } from 'node:perf_hooks';
import { pathToFileURL } from 'node:url';
import { CORE, ROOT, WASM_OPT_ARGS, WASM_TARGET, capture, log, optimiseWasm, run, wasmBindgenBin } from './toolchain.mjs';

const args = process.argv.slice(2);
let minMs = 500;
let rounds = 3;
let asJson = false;
const only = [];
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--min-ms') {
    minMs = Number(args[++i]);
    if (!Number.isFinite(minMs) || minMs <= 0) fail(`--min-ms needs a positive number of milliseconds, got '${args[i]}'`);
  } else if (a === '--rounds') {
    rounds = Number(args[++i]);
    if (!Number.isInteger(rounds) || rounds < 1 || rounds > 50) fail(`--rounds needs a whole number from 1 to 50, got '${args[i]}'`);
  } else if (a === '--json') asJson = true;
  else if (a.startsWith('-')) fail(`unknown option '${a}' (known: --min-ms N, --rounds R, --json)`);
  else only.push(a);
}

function fail(msg) {
  console.error(`\x1b[31m[emss bench] ${msg}\x1b[0m`);
  process.exit(1);
}

const NATIVE_BIN = join(CORE, 'target', 'release', process.platform === 'win32' ? 'emss-bench.exe' : 'emss-bench');

/** Builds emss-bench in release (LTO, as Cargo.toml's profile says). */
function nativeBuild() {
  log('bench', 'building emss-bench (native, release)');
  run('cargo', ['build', '--release', '--bin', 'emss-bench', '--manifest-path', join(CORE, 'Cargo.toml')]);
}

/** One round of native figures: emss-bench prints a JSON line per workload. */
function nativeRun() {
  const r = spawnSync(NATIVE_BIN, ['--min-ms', String(minMs), ...only], { encoding: 'utf8', cwd: ROOT, stdio: ['ignore', 'pipe', 'inherit'] });
  if (r.error || r.status !== 0) fail(`emss-bench failed: ${r.error?.message ?? `exit code ${r.status}`}`);
  const byName = new Map();
  for (const line of r.stdout.split('\n')) {
    if (!line.trim()) continue;
    let row;
    try {
      row = JSON.parse(line);
    } catch {
      fail(`emss-bench printed a line that is not JSON: ${line}`);
    }
    byName.set(row.name, row);
  }
  return byName;
}

const BENCH_TARGET = join(CORE, 'target', 'bench-wasm');
const BENCH_BINDINGS = join(BENCH_TARGET, 'bindings');

/**
 * The bench module: the same release build as the app's (profile, LTO), plus the `bench` feature's
 * `bench_names` / `bench_run`, in a target folder of its own so the app's build is left as it is.
 */
function wasmBuild() {
  run('node', [join(ROOT, 'web', 'scripts', 'prepare.mjs')]); // the toolchain (wasm target, wasm-bindgen CLI)
  log('bench', 'building emss-wasm with the `bench` feature (its own module; the app\'s has no workloads)');
  run('cargo', [
    'build', '--release', '-p', 'emss-wasm', '--lib', '--features', 'bench', '--target', WASM_TARGET,
    '--target-dir', BENCH_TARGET, '--manifest-path', join(CORE, 'Cargo.toml'),
  ]);
  mkdirSync(BENCH_BINDINGS, { recursive: true });
  run(wasmBindgenBin(), [join(BENCH_TARGET, WASM_TARGET, 'release', 'emss_wasm.wasm'), '--target', 'web', '--out-dir', BENCH_BINDINGS, '--out-name', 'emss_core']);
}

/**
 * Two instances of the bench module in Node: as cargo and wasm-bindgen build it (as `npm start`
 * serves the app's) and the same through wasm-opt as `npm run build` ships it. A query string makes
 * Node load the glue twice, so each instance has its own memory.
 */
async function wasmLoad() {
  wasmBuild();
  const glueUrl = pathToFileURL(join(BENCH_BINDINGS, 'emss_core.js')).href;
  const plain = await import(`${glueUrl}?plain`);
  plain.initSync({ module: readFileSync(join(BENCH_BINDINGS, 'emss_core_bg.wasm')) });
  const dir = mkdtempSync(join(tmpdir(), 'emss-bench-'));
  const optPath = join(dir, 'emss_core_opt.wasm');
  log('bench', 'optimising a copy of the core with wasm-opt, as `npm run build` does');
  optimiseWasm(join(BENCH_BINDINGS, 'emss_core_bg.wasm'), optPath);
  const opt = await import(`${glueUrl}?opt`);
  opt.initSync({ module: readFileSync(optPath) });
  rmSync(dir, { recursive: true, force: true });
  return { plain, opt };
}

/** One round of WASM figures, timed like emss-bench times natively. */
function wasmRun(glue) {
  const names = glue.bench_names().filter((n) => only.length === 0 || only.includes(n));
  const byName = new Map();
  for (const name of names) {
    let sink = glue.bench_run(name, 1); // warm-up (and the JIT's first compile of the call path)
    const t0 = performance.now();
    sink += glue.bench_run(name, 1);
    const once = performance.now() - t0;
    const k = once >= 0.02 ? 1 : Math.min(100_000, Math.ceil(0.2 / Math.max(once, 1e-4)));
    const samples = [];
    const started = performance.now();
    while (performance.now() - started < minMs || samples.length < 5) {
      const t = performance.now();
      sink += glue.bench_run(name, k);
      samples.push((performance.now() - t) / k);
    }
    samples.sort((a, b) => a - b);
    byName.set(name, { name, iterations: samples.length * k, batch: k, median_ms: samples[samples.length >> 1], sink });
  }
  return byName;
}

function fmtTime(ms) {
  if (ms === undefined) return '–';
  if (ms >= 1000) return `${(ms / 1000).toFixed(2)} s`;
  if (ms >= 1) return `${ms.toFixed(2)} ms`;
  if (ms >= 1e-3) return `${(ms * 1e3).toFixed(2)} µs`;
  return `${(ms * 1e6).toFixed(0)} ns`;
}

const fmtRatio = (x) => (x === undefined ? '–' : `${x.toFixed(2)}×`);

function table(rows) {
  const head = ['workload', 'unit', 'native median', 'WASM median', 'WASM / native', 'wasm-opt median', 'wasm-opt / native'];
  const body = rows.map((r) => [r.name, r.unit, fmtTime(r.native_ms), fmtTime(r.wasm_ms), fmtRatio(r.ratio), fmtTime(r.wasm_opt_ms), fmtRatio(r.ratio_opt)]);
  const widths = head.map((h, i) => Math.max(h.length, ...body.map((b) => b[i].length)));
  const line = (cells) => cells.map((c, i) => (i < 2 ? c.padEnd(widths[i]) : c.padStart(widths[i]))).join('  ');
  console.log(`\n${line(head)}\n${widths.map((w) => '─'.repeat(w)).join('  ')}`);
  for (const b of body) console.log(line(b));
}

/** Per workload, the round whose median is the median of the rounds' medians. */
function medianRound(roundsOfMaps) {
  const out = new Map();
  for (const name of new Set(roundsOfMaps.flatMap((m) => [...m.keys()]))) {
    const rows = roundsOfMaps.map((m) => m.get(name)).filter(Boolean).sort((a, b) => a.median_ms - b.median_ms);
    out.set(name, { ...rows[rows.length >> 1], rounds: rows.map((r) => r.median_ms) });
  }
  return out;
}

nativeBuild();
const glue = await wasmLoad();
const nativeRounds = [];
const wasmRounds = [];
const optRounds = [];
for (let round = 1; round <= rounds; round++) {
  log('bench', `round ${round}/${rounds}: native, WASM, wasm-opt'd WASM under Node ${process.version} (≥ ${minMs} ms per workload each)`);
  nativeRounds.push(nativeRun());
  wasmRounds.push(wasmRun(glue.plain));
  optRounds.push(wasmRun(glue.opt));
}
const native = medianRound(nativeRounds);
const wasm = medianRound(wasmRounds);
const wasmOpt = medianRound(optRounds);
const names = [...new Set([...native.keys(), ...wasm.keys()])];
if (names.length === 0 && !only.includes('ticks')) {
  console.log('\nNo benchmark workloads match (core-rs/sim/src/bench/<area>.rs `workloads()`; `ticks` is the tick budget).');
  process.exit(0);
}
const rows = names.map((name) => {
  const n = native.get(name);
  const w = wasm.get(name);
  const o = wasmOpt.get(name);
  return {
    name,
    unit: n?.unit ?? '',
    native_ms: n?.median_ms,
    native_iterations: n?.iterations,
    wasm_ms: w?.median_ms,
    wasm_iterations: w?.iterations,
    wasm_batch: w?.batch,
    ratio: n && w ? w.median_ms / n.median_ms : undefined,
    wasm_opt_ms: o?.median_ms,
    ratio_opt: n && o ? o.median_ms / n.median_ms : undefined,
    native_rounds_ms: n?.rounds,
    wasm_rounds_ms: w?.rounds,
    wasm_opt_rounds_ms: o?.rounds,
  };
});

if (asJson) {
  for (const r of rows) console.log(JSON.stringify(r));
} else {
  table(rows);
  const rustc = capture('rustc', ['--version'])?.trim() ?? 'rustc ?';
  console.log(
    `\nmedian time per iteration (median of ${rounds} alternating rounds); native: ${rustc}, release + LTO; WASM: Node ${process.version}, ` +
      `cargo release, and the same through wasm-opt ${WASM_OPT_ARGS.join(' ')}; CPU: ${cpus()[0]?.model ?? '?'} (${cpus().length} logical)`,
  );
}

// The tick budget: the Core's worst step during exploration on the largest bundled map, natively
// (`emss-bench --ticks`) and in WASM (`bench_ticks`, timed with performance.now()). Safety runs inside
// `tick`, so this is how late a watchdog or E-STOP can be; the budget is 10 ms.
if (!asJson && (only.length === 0 || only.includes('ticks'))) {
  const simS = 1800;
  const nativeTicks = capture(join(CORE, 'target', 'release', 'emss-bench'), ['--ticks', String(simS)])
    ?.trim().split('\n').map((l) => JSON.parse(l)) ?? [];
  const ticks = [];
  for (const t of nativeTicks) {
    const w = JSON.parse(glue.opt.bench_ticks(t.task, simS));
    ticks.push([t.task, t, w]);
  }
  const f = (ms) => `${ms.toFixed(2)} ms`;
  console.log(`\ntick budget, nav2_depot, ${simS} simulated s, noise on (least of 3 identical runs per step):`);
  for (const [task, n, w] of ticks) {
    console.log(`  ${task.padEnd(17)} native: median ${f(n.median_ms)}, p99 ${f(n.p99_ms)}, max ${f(n.max_ms)} | WASM (wasm-opt): median ${f(w.median_ms)}, p99 ${f(w.p99_ms)}, max ${f(w.max_ms)}`);
  }
}
