// What the page's recorder costs the core worker: the real WASM Core in the worker loop against the
// real WASM Emulator (a 4 m room, noise on, a discovery task), 10 simulated minutes, run without and
// with a recording (the same deterministic session). Each run times every call into the Core (bytes
// in, tick) and the whole of each step (emulator, messages, Core, and with a recording its journal,
// its writes, compression); the recorder's cost is the difference of the steps' totals, all of it on
// the worker's one thread, against the Core's own time. Prints that and the file's size per hour. Run:
//   npx vitest run --config web/scripts/dev/vitest.bench.config.ts
import { it } from 'vitest';
import { loadWasmInNode } from '../../../tests/support/wasm-node';
import { coreFrom, emulatorFrom } from '../../src/core/robot';
import { CoreLoop } from '../../src/runtime/core-loop';
import { MessagePortTransport } from '../../src/transport/emulator';
import type { PortMessage } from '../../src/core/types';
import { runEditorCommand } from '../../src/runtime/editor-messages';
import { JournalingCore, TappedTransport } from '../../src/recording/journal';
import { WorkerRecording } from '../../src/runtime/recording-control';

const SIM_S = 600;

async function session(wasm: Awaited<ReturnType<typeof loadWasmInNode>>, record: boolean): Promise<{ coreMs: number; stepMs: number; steps: number; fileBytes: number }> {
  const size = 200;
  const rgba = new Uint8Array(size * size * 4);
  for (let r = 0; r < size; r++) for (let c = 0; c < size; c++) if (r < 5 || c < 5 || r >= size - 5 || c >= size - 5 || (r > 80 && r < 110 && c > 120 && c < 150)) rgba[(r * size + c) * 4 + 3] = 255;
  const start = { x_mm: 1000, y_mm: 2000, heading_deg: 0 };
  let t = 0;
  const timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];
  const clock = { now: () => t, every: (ms: number, fn: () => void) => { const x = { every: ms, next: t + ms, fn, on: true }; timers.push(x); return () => void (x.on = false); } };
  let fileBytes = 0;
  const recording = new WorkerRecording((m) => { if (m.type === 'record-data') fileBytes += m.bytes.length; }, clock.every);
  recording.hub.now = () => t;
  const emu = emulatorFrom(wasm, { rgba, width_px: size, height_px: size, mm_per_px: 20, start, seed: 5, noise: true });
  const ch = new MessageChannel();
  ch.port1.onmessage = (ev: MessageEvent<PortMessage>) => { if (ev.data.type === 'bytes') emu.write(ev.data.bytes); };
  const config = { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: false, start_pose: start };
  const inner = coreFrom(wasm, config, start);
  let coreMs = 0;
  let stepMs = 0;
  for (const k of ['onSerialBytes', 'tick'] as const) {
    const f = inner[k].bind(inner) as (...a: unknown[]) => unknown;
    (inner as unknown as Record<string, unknown>)[k] = (...a: unknown[]) => { const t0 = performance.now(); try { return f(...a); } finally { coreMs += performance.now() - t0; } };
  }
  const core = new JournalingCore(inner, recording.hub);
  const loop = new CoreLoop(core, new TappedTransport(new MessagePortTransport(ch.port2), recording.hub), clock, () => undefined);
  if (record) {
    await recording.set(true, null, null);
    await recording.connected(core, config, undefined);
  }
  await loop.start();
  runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: SIM_S }, start: true });
  let steps = 0;
  let heatVersion = 0;
  let explorationVersion = 0;
  for (let d = 0; d < SIM_S * 1000; d += 15) {
    const s0 = performance.now();
    t += 15;
    const out = emu.advance(15);
    if (out.length) ch.port1.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage);
    await new Promise((r) => setImmediate(r));
    await new Promise((r) => setImmediate(r));
    for (const x of timers) while (x.on && x.next <= t) { x.next += x.every; x.fn(); }
    if (d % 150 === 0) {
      // The page's frame: the tiles changed since the versions it holds, as Session asks.
      const f = loop.frame(heatVersion, explorationVersion);
      heatVersion = f.heat?.version ?? heatVersion;
      explorationVersion = f.exploration?.version ?? explorationVersion;
    }
    stepMs += performance.now() - s0;
    steps++;
  }
  const e0 = performance.now();
  await recording.ending(core);
  stepMs += performance.now() - e0;
  await loop.stop();
  return { coreMs, stepMs, steps, fileBytes };
}

it(`recording ${SIM_S} s of a session in the worker loop`, async () => {
  const wasm = await loadWasmInNode();
  const off = await session(wasm, false);
  const on = await session(wasm, true);
  const recMs = on.stepMs - off.stepMs;
  console.log(JSON.stringify({
    sim_s: SIM_S,
    steps: on.steps,
    core_ms_per_step: on.coreMs / on.steps,
    step_ms_without: off.stepMs / off.steps,
    step_ms_with: on.stepMs / on.steps,
    record_ms_per_step: recMs / on.steps,
    overhead_percent: (100 * recMs) / on.coreMs,
    file_bytes: on.fileBytes,
    mb_per_hour: (on.fileBytes / 1e6) * (3600 / SIM_S),
  }));
});
