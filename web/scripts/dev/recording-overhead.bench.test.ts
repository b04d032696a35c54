// What the page's recorder costs the Core's thread: the real WASM Core in the worker loop against the
// real WASM Emulator (a 4 m room, noise on, a discovery task; tests/support/recording-session.ts), 10
// simulated minutes, run without and with a recording (the same deterministic session), alternately,
// REPEATS times each. The recording's file is written on a worker thread of its own (the recording
// worker's host, bundled here with rolldown), as the page's recording worker does; the Core's thread
// keeps the journal. Each run times every call into the Core (bytes in, tick) and the whole of each
// step on the Core's thread, in wall time and in the thread's own CPU time (Linux schedstat, so the
// writer's thread and the other processes on the machine do not count); the recorder's cost there is
// the difference of the steps' totals (medians of the repeats), against the Core's own time; and the
// recorder's own code timed apart by part. Then the figure docs/BENCHMARKS.md quotes: the first
// session's input replayed tight in short segments (`replayAB`), in rounds of three — no recording,
// a recording whose writer only answers, the real writer — the median of the rounds' differences.
// Stop's one-off cost (the final maps, the last batch) is reported apart. Prints it all and the file's
// size per hour. Run (EMSS_BENCH_REPEATS, EMSS_BENCH_PAIRS, EMSS_BENCH_SEGMENT_TICKS, EMSS_BENCH_SIM_S):
//   npx vitest run --config web/scripts/dev/vitest.bench.config.ts
import { it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { isMainThread, MessageChannel, Worker } from 'node:worker_threads';
import { rolldown } from 'rolldown';
import { loadWasmInNode } from '../../../tests/support/wasm-node';
import { RecordedSession } from '../../../tests/support/recording-session';
import { runEditorCommand } from '../../src/runtime/editor-messages';
import { WorkerRecording, type WriterLink } from '../../src/runtime/recording-control';
import { EventJournal } from '../../src/recording/batch';
import { JournalingCore, TappedTransport } from '../../src/recording/journal';
import { readRecording } from '../../src/recording/reader';
import { REPLAYED_OPS } from '../../src/runtime/replay-loop';
import { coreFrom, startPoseOf } from '../../src/core/robot';

const SIM_S = Number(process.env.EMSS_BENCH_SIM_S ?? 600);
const REPEATS = Number(process.env.EMSS_BENCH_REPEATS ?? 3);
const PAIRS = Number(process.env.EMSS_BENCH_PAIRS ?? 60);
/** Ticks of each A/B replay (2 simulated minutes): short runs, many of them, so a burst of the
 * machine's other load spoils a few pairs, not the figure. */
const SEGMENT_TICKS = Number(process.env.EMSS_BENCH_SEGMENT_TICKS ?? 8000);
const BUNDLE = fileURLToPath(new URL('../../../node_modules/.cache/emss-bench/recording-writer.mjs', import.meta.url));

/** The writer thread's code as one ES module (the schemas' `?raw` imports inlined, packages external). */
async function bundleWriter(): Promise<void> {
  const build = await rolldown({
    input: fileURLToPath(new URL('./recording-writer-thread.ts', import.meta.url)),
    platform: 'node',
    external: [/^@mcap\//, /^@bokuweb\//, /^node:/],
    plugins: [{
      name: 'raw',
      load(id: string) {
        return id.endsWith('?raw') ? `export default ${JSON.stringify(readFileSync(id.slice(0, -4), 'utf8'))};` : null;
      },
      resolveId(source: string, importer: string | undefined) {
        return source.endsWith('?raw') && importer ? fileURLToPath(new URL(source, `file://${importer}`)) : null;
      },
    }],
  });
  await build.write({ file: BUNDLE, format: 'es' });
}

/** CPU time of this thread so far, ns (vitest's forks pool: the test runs on its process's main thread). */
function threadCpuNs(): number {
  if (!isMainThread) throw new Error('the bench must run on its process main thread (vitest pool: forks)');
  return Number(readFileSync(`/proc/self/task/${process.pid}/schedstat`, 'utf8').split(' ')[0]);
}

/** A writer thread that only answers as the real one does (each batch's buffer back, a ~44 kB piece
 * of file per batch — the real one's 16 MB an hour in 10 s batches —, the end on Stop) and writes
 * nothing: the Core's thread pays for the messages, and no writer's work runs beside it. */
const ANSWERING_WRITER = `
const { parentPort } = require('node:worker_threads');
let total = 0;
parentPort.on('message', (m) => {
  if (m.type === 'batch') {
    parentPort.postMessage({ type: 'ack', seq: m.seq, buffer: m.buffer }, [m.buffer]);
    const bytes = new Uint8Array(44000);
    total += bytes.length;
    parentPort.postMessage({ type: 'data', bytes, total }, [bytes.buffer]);
  } else if (m.type === 'finish') {
    parentPort.postMessage({ type: 'done', bytes: new Uint8Array(8), total: total + 8 });
  }
});`;

function threadWriter(answerOnly = false): WriterLink {
  const w = answerOnly ? new Worker(ANSWERING_WRITER, { eval: true }) : new Worker(BUNDLE);
  const link: WriterLink = { post: (m, transfer) => w.postMessage(m, (transfer ?? []) as ArrayBuffer[]), onMessage: null, onError: null, terminate: () => void w.terminate() };
  w.on('message', (m) => link.onMessage?.(m));
  w.on('error', (e) => link.onError?.(e.message));
  return link;
}

/** Wall time spent inside the recorder's own code on this thread, ms: the journal's appends and
 * hand-overs, the recorder's timer and its handling of the writer's messages, and the Core calls only
 * a recording makes (`tasks_json`, `exploration_section`). Nested calls count once. */
let recorderMs = 0;
let depth = 0;
const byName = new Map<string, number>();
const callsByName = new Map<string, number>();
function timeMethods(target: object, names: string[]): () => void {
  const t = target as Record<string, unknown>;
  const saved = names.map((n) => [n, t[n]] as const);
  for (const [n, f] of saved) {
    const fn = f as (...a: unknown[]) => unknown;
    t[n] = function (this: unknown, ...a: unknown[]) {
      const outer = depth++ === 0;
      const t0 = performance.now();
      try {
        return fn.apply(this, a);
      } finally {
        depth--;
        const dt = performance.now() - t0;
        if (outer) recorderMs += dt;
        byName.set(n, (byName.get(n) ?? 0) + dt);
        callsByName.set(n, (callsByName.get(n) ?? 0) + 1);
      }
    };
  }
  return () => {
    for (const [n, f] of saved) t[n] = f;
  };
}

async function session(wasm: Awaited<ReturnType<typeof loadWasmInNode>>, record: boolean): Promise<{ coreMs: number; stepMs: number; cpuMs: number; recorderMs: number; stopMs: number; steps: number; fileBytes: number; file: Uint8Array }> {
  let coreMs = 0;
  const S = new RecordedSession(wasm, {
    seed: 5,
    noise: true,
    exactEncoders: false,
    writer: () => threadWriter(),
    // The session runs ~15× faster than real time: the writer's timeout is in its clock.
    writerTimeoutMs: SIM_S * 1000,
    instrument: (inner) => {
      for (const k of ['onSerialBytes', 'tick'] as const) {
        const f = inner[k].bind(inner) as (...a: unknown[]) => unknown;
        (inner as unknown as Record<string, unknown>)[k] = (...a: unknown[]) => {
          const t0 = performance.now();
          try {
            return f(...a);
          } finally {
            coreMs += performance.now() - t0;
          }
        };
      }
    },
  });
  const undo: (() => void)[] = [];
  if (record) {
    undo.push(timeMethods(EventJournal.prototype, ['rx', 'tx', 'tick', 'input', 'snapshot', 'settings', 'explorationMap', 'camera', 'flush']));
    undo.push(timeMethods(WorkerRecording.prototype, ['onTimer', 'fromWriter', 'handOver', 'state']));
    undo.push(timeMethods(S.core.inner.wasm, ['tasks_json', 'exploration_section']));
    await S.recording.set(true, null, null);
    await S.recording.connected(S.core, S.config, undefined);
  }
  await S.loop.start();
  runEditorCommand(S.core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: SIM_S }, start: true });
  let stepMs = 0;
  let steps = 0;
  recorderMs = 0;
  const cpu0 = threadCpuNs();
  for (let d = 0; d < SIM_S * 1000; d += 15) {
    const s0 = performance.now();
    await S.step(d);
    stepMs += performance.now() - s0;
    steps++;
  }
  const cpuMs = (threadCpuNs() - cpu0) / 1e6;
  const stepsRecorderMs = recorderMs;
  for (const u of undo) u();
  const e0 = performance.now();
  await S.recording.ending(S.core);
  const stopMs = performance.now() - e0;
  // The writer's end of the file is its own thread's: waited for, not counted.
  await S.recording.settled();
  await S.loop.stop();
  if (record && !S.done) throw new Error('the recording did not complete');
  if (S.states().some((m) => m.error)) throw new Error(`the recording failed: ${S.states().find((m) => m.error)!.error}`);
  return { coreMs, stepMs, cpuMs, recorderMs: stepsRecorderMs, stopMs, steps, fileBytes: S.file().length, file: S.file() };
}

/**
 * The session's Core input replayed in a tight loop (no emulator; the event loop turns once a simulated
 * second), its first `maxTicks` ticks: a Core behind the journal's taps with no recording (`off`) or
 * with one (`answering`, `mcap`: see `ANSWERING_WRITER`); the loop's snapshots every 250 ms and the
 * recorder's 1 s timer as in the worker.
 */
type Side = 'off' | 'answering' | 'mcap';

async function replayAB(wasm: Awaited<ReturnType<typeof loadWasmInNode>>, rec: Awaited<ReturnType<typeof readRecording>>, side: Side, maxTicks: number): Promise<{ ms: number; cpuMs: number; processCpuMs: number; ticks: number }> {
  const config = rec.start.config;
  const timers: (() => void)[] = [];
  const record = side !== 'off';
  // The file's pieces go on to the page as in the worker (a real post, its buffer transferred).
  const toPage = new MessageChannel();
  toPage.port2.on('message', () => undefined);
  const recording = new WorkerRecording((m, transfer) => toPage.port1.postMessage(m, (transfer ?? []) as ArrayBuffer[]), (_ms, fn) => (timers.push(fn), () => undefined), () => threadWriter(side === 'answering'), 1e12);
  let now = 0;
  // The page's hub reads performance.now() at every call; the replay's clock is the recorded one, so
  // the read is made (and paid for) and its value dropped.
  recording.hub.now = () => (performance.now(), now);
  const core = new JournalingCore(coreFrom(wasm, config, startPoseOf(config)), recording.hub);
  const out = new TappedTransport({ open: async () => undefined, write: async () => undefined, onBytes: () => undefined, onDisconnect: () => undefined, close: async () => undefined }, recording.hub);
  if (record) {
    await recording.set(true, null, null);
    await recording.connected(core, config, undefined);
  }
  const wasmCalls = core.wasm as unknown as Record<string, (...a: unknown[]) => unknown>;
  let ticks = 0;
  const t0 = performance.now();
  const c0 = threadCpuNs();
  const p0 = process.cpuUsage();
  for (const e of rec.events) {
    if (ticks >= maxTicks) break;
    if (e.kind === 'rx') core.onSerialBytes(e.bytes, e.nowMs); // the loop's own clock reading, as in the worker
    else if (e.kind === 'tick') {
      now = e.nowMs;
      if (e.wallMs !== null) core.setWallClock(e.wallMs);
      const bytes = core.tick(e.nowMs);
      if (bytes.length) void out.write(bytes);
      ticks++;
      if (ticks % 17 === 0) core.snapshot(); // the loop's log drain, 250 ms
      if (ticks % 67 === 0) {
        for (const f of timers) f(); // the recorder's 1 s timer
        // The worker's event loop turns between frames: the writer's answers (the batch buffers given
        // back for reuse) are taken in, as in the page. Both sides yield alike.
        await new Promise<void>((r) => setImmediate(r));
      }
    } else if (e.kind === 'input' && REPLAYED_OPS.has(e.input.op) && e.input.op in wasmCalls) {
      try {
        wasmCalls[e.input.op]!.apply(core.wasm, e.input.args);
      } catch {
        // refused live too
      }
    }
  }
  const cpuMs = (threadCpuNs() - c0) / 1e6;
  const p1 = process.cpuUsage(p0);
  const ms = performance.now() - t0;
  await recording.ending(core);
  await recording.settled();
  toPage.port1.close();
  core.free();
  return { ms, cpuMs, processCpuMs: (p1.user + p1.system) / 1000, ticks };
}

const median = (xs: number[]): number => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)]!;

it(`recording ${SIM_S} s of a session in the worker loop, the writer on its own thread`, async () => {
  await bundleWriter();
  const wasm = await loadWasmInNode();
  const off: Awaited<ReturnType<typeof session>>[] = [];
  const on: Awaited<ReturnType<typeof session>>[] = [];
  for (let r = 0; r < REPEATS; r++) {
    off.push(await session(wasm, false));
    on.push(await session(wasm, true));
  }
  // The Core's and the recorder's thread CPU time, from the recorded session replayed tight: PAIRS
  // rounds of three runs — no recording (off), a recording whose writer only answers (answering: the
  // Core's thread's own cost, the writer's work absent as it nearly is in the page, where it runs
  // ~1 ms a second on another core), and the real writer on its thread (mcap: its work crowded 60×
  // denser beside the Core's than in real time, so the machine's shared caches and cores count too) —,
  // the order rotating so drifts in the machine's load fall on all alike. The figures are the medians
  // of the rounds' differences against off.
  const rec = await readRecording(on[0]!.file);
  const sides: Side[] = ['off', 'answering', 'mcap'];
  const cpu: Record<Side, number[]> = { off: [], answering: [], mcap: [] };
  const others: Record<Side, number[]> = { off: [], answering: [], mcap: [] };
  let ticks = 0;
  for (const side of sides) await replayAB(wasm, rec, side, SEGMENT_TICKS); // warm-up: the JIT's tiers, the writer's bundle
  for (let r = 0; r < PAIRS; r++) {
    for (let k = 0; k < 3; k++) {
      const side = sides[(r + k) % 3]!;
      const x = await replayAB(wasm, rec, side, SEGMENT_TICKS);
      cpu[side].push(x.cpuMs);
      others[side].push(x.processCpuMs - x.cpuMs);
      ticks = x.ticks;
    }
  }
  const usPerTick = (ms: number) => (1000 * ms) / ticks;
  const diffs = (side: Side) => cpu[side].map((x, i) => x - cpu.off[i]!);
  const aUs = usPerTick(median(cpu.off));
  const recUsOf = (side: Side) => usPerTick(median(diffs(side)));
  const steps = on[0]!.steps;
  const perStep = (xs: number[]) => (1000 * median(xs)) / steps; // µs
  const coreUs = perStep(on.map((x) => x.coreMs));
  const withoutUs = perStep(off.map((x) => x.stepMs));
  const withUs = perStep(on.map((x) => x.stepMs));
  const recUs = withUs - withoutUs;
  console.log(JSON.stringify({
    replay_ticks: ticks,
    replay_rounds: PAIRS,
    replay_core_us_per_tick: aUs,
    replay_recorder_us_per_tick: recUsOf('answering'),
    replay_overhead_percent: (100 * recUsOf('answering')) / aUs,
    replay_overhead_percent_by_round: diffs('answering').map((d, i) => Math.round((1000 * d) / cpu.off[i]!) / 10),
    replay_with_writer_beside_us_per_tick: recUsOf('mcap'),
    replay_with_writer_beside_overhead_percent: (100 * recUsOf('mcap')) / aUs,
    // The process's other threads (the writer's, V8's helpers), less their share without a recording.
    replay_writer_thread_us_per_tick: usPerTick(median(others.mcap) - median(others.off)),
    replay_off_cpu_ms: cpu.off.map(Math.round),
    replay_answering_cpu_ms: cpu.answering.map(Math.round),
    replay_mcap_cpu_ms: cpu.mcap.map(Math.round),
    sim_s: SIM_S,
    repeats: REPEATS,
    steps,
    core_us_per_step: coreUs,
    core_us_per_step_without: perStep(off.map((x) => x.coreMs)),
    step_us_without: withoutUs,
    step_us_with: withUs,
    step_us_without_runs: off.map((x) => (1000 * x.stepMs) / steps),
    step_us_with_runs: on.map((x) => (1000 * x.stepMs) / steps),
    record_us_per_step: recUs,
    overhead_percent: (100 * recUs) / coreUs,
    recorder_direct_us_per_step: perStep(on.map((x) => x.recorderMs)),
    overhead_direct_percent: (100 * perStep(on.map((x) => x.recorderMs))) / coreUs,
    recorder_ms_by_part: Object.fromEntries([...byName].map(([k, v]) => [k, Math.round(v)])),
    recorder_calls_by_part: Object.fromEntries(callsByName),
    overhead_direct_runs: on.map((x) => (100 * x.recorderMs) / x.coreMs),
    cpu_us_per_step_without: perStep(off.map((x) => x.cpuMs)),
    cpu_us_per_step_with: perStep(on.map((x) => x.cpuMs)),
    cpu_us_without_runs: off.map((x) => (1000 * x.cpuMs) / steps),
    cpu_us_with_runs: on.map((x) => (1000 * x.cpuMs) / steps),
    record_cpu_us_per_step: perStep(on.map((x) => x.cpuMs)) - perStep(off.map((x) => x.cpuMs)),
    overhead_cpu_percent: (100 * (perStep(on.map((x) => x.cpuMs)) - perStep(off.map((x) => x.cpuMs)))) / coreUs,
    stop_ms: median(on.map((x) => x.stopMs)),
    file_bytes: on[0]!.fileBytes,
    mb_per_hour: (on[0]!.fileBytes / 1e6) * (3600 / SIM_S),
  }));
});
