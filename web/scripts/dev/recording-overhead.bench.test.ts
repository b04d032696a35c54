// What the page's recorder costs the Core's thread: the real WASM Core in the worker loop against the
// real WASM Emulator (a 4 m room, noise on, a discovery task; tests/support/recording-session.ts), 10
// simulated minutes, run without and with a recording (the same deterministic session), alternately,
// REPEATS times each. The recording's file is written on a worker thread of its own (the recording
// worker's host, bundled here with rolldown), as the page's recording worker does; the Core's thread
// keeps the journal. Each run times every call into the Core (bytes in, tick) and the whole of each
// step on the Core's thread; the recorder's cost there is the difference of the steps' totals
// (medians of the repeats), against the Core's own time. Stop's one-off cost (the final maps, the last
// batch) is reported apart. Prints that and the file's size per hour. Run:
//   npx vitest run --config web/scripts/dev/vitest.bench.config.ts
import { it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import { rolldown } from 'rolldown';
import { loadWasmInNode } from '../../../tests/support/wasm-node';
import { RecordedSession } from '../../../tests/support/recording-session';
import { runEditorCommand } from '../../src/runtime/editor-messages';
import type { WriterLink } from '../../src/runtime/recording-control';

const SIM_S = Number(process.env.EMSS_BENCH_SIM_S ?? 600);
const REPEATS = Number(process.env.EMSS_BENCH_REPEATS ?? 3);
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

function threadWriter(): WriterLink {
  const w = new Worker(BUNDLE);
  const link: WriterLink = { post: (m, transfer) => w.postMessage(m, (transfer ?? []) as ArrayBuffer[]), onMessage: null, onError: null, terminate: () => void w.terminate() };
  w.on('message', (m) => link.onMessage?.(m));
  w.on('error', (e) => link.onError?.(e.message));
  return link;
}

async function session(wasm: Awaited<ReturnType<typeof loadWasmInNode>>, record: boolean): Promise<{ coreMs: number; stepMs: number; stopMs: number; steps: number; fileBytes: number }> {
  let coreMs = 0;
  const S = new RecordedSession(wasm, {
    seed: 5,
    noise: true,
    exactEncoders: false,
    writer: threadWriter,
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
  if (record) {
    await S.recording.set(true, null, null);
    await S.recording.connected(S.core, S.config, undefined);
  }
  await S.loop.start();
  runEditorCommand(S.core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: SIM_S }, start: true });
  let stepMs = 0;
  let steps = 0;
  for (let d = 0; d < SIM_S * 1000; d += 15) {
    const s0 = performance.now();
    await S.step(d);
    stepMs += performance.now() - s0;
    steps++;
  }
  const e0 = performance.now();
  await S.recording.ending(S.core);
  const stopMs = performance.now() - e0;
  // The writer's end of the file is its own thread's: waited for, not counted.
  await S.recording.settled();
  await S.loop.stop();
  if (record && !S.done) throw new Error('the recording did not complete');
  if (S.states().some((m) => m.error)) throw new Error(`the recording failed: ${S.states().find((m) => m.error)!.error}`);
  return { coreMs, stepMs, stopMs, steps, fileBytes: S.file().length };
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
  const steps = on[0]!.steps;
  const perStep = (xs: number[]) => (1000 * median(xs)) / steps; // µs
  const coreUs = perStep(on.map((x) => x.coreMs));
  const withoutUs = perStep(off.map((x) => x.stepMs));
  const withUs = perStep(on.map((x) => x.stepMs));
  const recUs = withUs - withoutUs;
  console.log(JSON.stringify({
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
    stop_ms: median(on.map((x) => x.stopMs)),
    file_bytes: on[0]!.fileBytes,
    mb_per_hour: (on[0]!.fileBytes / 1e6) * (3600 / SIM_S),
  }));
});
