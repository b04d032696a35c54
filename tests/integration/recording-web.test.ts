// Issue 13: the page's recorder (the core worker's taps, web/src/recording/) writes a live session —
// the real WASM Core in the worker loop against the real WASM Emulator, driven by the joystick and
// then a discovery task from the Task Editor's command — as an MCAP file whose replay in a fresh Core
// ends with the live Core's maps bit for bit and its tracked pose exactly.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, emulatorFrom, startPoseOf, type EmulatorLike } from '../../web/src/core/robot';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import { MessagePortTransport } from '../../web/src/transport/emulator';
import type { PortMessage } from '../../web/src/core/types';
import type { FromCore } from '../../web/src/runtime/messages';
import { runEditorCommand } from '../../web/src/runtime/editor-messages';
import { JournalingCore, TappedTransport } from '../../web/src/recording/journal';
import { WorkerRecording } from '../../web/src/runtime/recording-control';
import { readRecording } from '../../web/src/recording/reader';
import { ReplayLoop } from '../../web/src/runtime/replay-loop';
import { RESEND_MS } from '../../web/src/ui/interface/drive/driver';
import { squareRoomRgba } from '../support/rooms';

const MM_PER_PX = 20;
const SIZE_PX = 200; // a 4 m × 4 m room with a pillar
const START = { x_mm: 1000, y_mm: 2000, heading_deg: 0 };

const room = (): Uint8Array => squareRoomRgba(SIZE_PX, 5, (r, c) => r > 80 && r < 110 && c > 120 && c < 150);

let wasmMod: Wasm;
beforeAll(async () => {
  wasmMod = await loadWasmInNode();
});

describe('recording a live session in the core worker', () => {
  it('replays into a fresh Core with the same maps, bit for bit, and the same tracked pose', async () => {
    let t = 0;
    const timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];
    const clock = {
      now: () => t,
      every: (ms: number, fn: () => void) => {
        const timer = { every: ms, next: t + ms, fn, on: true };
        timers.push(timer);
        return () => void (timer.on = false);
      },
    };
    const pieces: Uint8Array[] = [];
    let done = false;
    const recording = new WorkerRecording((m) => {
      if (m.type === 'record-data') {
        pieces.push(m.bytes);
        done ||= m.done;
      }
    }, clock.every);
    recording.hub.now = () => t;

    const emu: EmulatorLike = emulatorFrom(wasmMod, { rgba: room(), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: 5, noise: true });
    const ch = new MessageChannel();
    ch.port1.onmessage = (ev: MessageEvent<PortMessage>) => {
      if (ev.data.type === 'bytes') emu.write(ev.data.bytes);
    };
    const config = { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: false, start_pose: START };
    const core = new JournalingCore(coreFrom(wasmMod, config, START), recording.hub);
    const posted: FromCore[] = [];
    const loop = new CoreLoop(core, new TappedTransport(new MessagePortTransport(ch.port2), recording.hub), clock, (m) => posted.push(m));
    // Armed before the Core's first byte, as Record before Connect.
    await recording.set(true, { name: 'room' }, null);
    await recording.connected(core, config, undefined);
    expect(recording.recording).toBe(true);
    await loop.start();

    let held: [number, number] | null = null;
    let heldAt = 0;
    const run = async (ms: number): Promise<void> => {
      for (let d = 0; d < ms; d += 15) {
        t += 15;
        if (held && t - heldAt >= RESEND_MS) {
          heldAt = t;
          const [x, y] = held;
          loop.command((c) => c.setJoystick(x, y));
        }
        const out = emu.advance(15);
        if (out.length) ch.port1.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage);
        await new Promise((r) => setImmediate(r));
        await new Promise((r) => setImmediate(r));
        for (const timer of timers) {
          while (timer.on && timer.next <= t) {
            timer.next += timer.every;
            timer.fn();
          }
        }
        if (d % 150 === 0) loop.frame(0, 0); // the page's frames: snapshots (5 Hz into the file) and the log
      }
    };
    await run(300);
    held = [0.3, 0.8];
    heldAt = t;
    loop.command((c) => c.setJoystick(0.3, 0.8));
    await run(3000);
    held = null;
    loop.command((c) => c.setJoystick(0, 0));
    await run(300);
    // The Task Editor's command, through the journaled generated Core, as the worker runs it.
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: 40 }, start: true });
    loop.command(() => undefined);
    await run(42_000);
    const liveMaps = core.exportMaps();
    const livePose = core.inner.snapshot().pose;
    const liveTasks = core.inner.wasm.tasks_json();
    expect(liveTasks).toContain('discovery');
    expect(core.inner.snapshot().exploration_known_cells).toBeGreaterThan(300);
    await recording.ending(core);
    await loop.stop();
    expect(done).toBe(true);

    const file = new Uint8Array(pieces.reduce((n, p) => n + p.length, 0));
    pieces.reduce((at, p) => (file.set(p, at), at + p.length), 0);
    const rec = await readRecording(file);
    // The size the page's recorder writes (docs/BENCHMARKS.md quotes it per hour).
    console.log(`web recording: ${file.length} bytes for ${(rec.durationMs / 1000).toFixed(1)} s = ${((file.length / rec.durationMs) * 3600 / 1000).toFixed(1)} MB/h`);
    expect(rec.start).toMatchObject({ source: 'emss-web', mid_session: false, map: { name: 'room' } });
    expect(rec.events.some((e) => e.kind === 'input' && e.input.op === 'add_task')).toBe(true);
    expect(rec.events.some((e) => e.kind === 'tx')).toBe(true);
    expect(Buffer.from(rec.finalMaps!).equals(Buffer.from(liveMaps))).toBe(true);

    const replay = new ReplayLoop(rec, async (c) => coreFrom(wasmMod, c, startPoseOf(c)), { now: () => 0, every: () => () => undefined }, () => undefined);
    await replay.start();
    await replay.control({ seek_ms: rec.durationMs });
    const replayed = replay.replayCore!;
    expect(Buffer.from(replayed.exportMaps()).equals(Buffer.from(liveMaps))).toBe(true);
    expect(replayed.snapshot().pose).toEqual(livePose);
    // The task ran in the replay as it did live: same state, progress and figures.
    expect(replayed.wasm.tasks_json()).toBe(liveTasks);
    replay.stop();
  }, 120_000);

  it('a recording started mid-session starts from the maps and pose the Core had then', async () => {
    let t = 0;
    const timers: { every: number; next: number; fn: () => void; on: boolean }[] = [];
    const clock = {
      now: () => t,
      every: (ms: number, fn: () => void) => {
        const timer = { every: ms, next: t + ms, fn, on: true };
        timers.push(timer);
        return () => void (timer.on = false);
      },
    };
    const pieces: Uint8Array[] = [];
    const states: string[] = [];
    const recording = new WorkerRecording((m) => {
      if (m.type === 'record-data') pieces.push(m.bytes);
      if (m.type === 'record-state') states.push(m.state);
    }, clock.every);
    recording.hub.now = () => t;
    const emu: EmulatorLike = emulatorFrom(wasmMod, { rgba: room(), width_px: SIZE_PX, height_px: SIZE_PX, mm_per_px: MM_PER_PX, start: START, seed: 2, noise: false });
    const ch = new MessageChannel();
    ch.port1.onmessage = (ev: MessageEvent<PortMessage>) => {
      if (ev.data.type === 'bytes') emu.write(ev.data.bytes);
    };
    const config = { controller: 'emss', tracker: 'arc', fullMode: false, exactEncoders: true, start_pose: START };
    const core = new JournalingCore(coreFrom(wasmMod, config, START), recording.hub);
    const loop = new CoreLoop(core, new TappedTransport(new MessagePortTransport(ch.port2), recording.hub), clock, () => undefined);
    await loop.start();
    const run = async (ms: number): Promise<void> => {
      for (let d = 0; d < ms; d += 15) {
        t += 15;
        const out = emu.advance(15);
        if (out.length) ch.port1.postMessage({ type: 'bytes', bytes: out } satisfies PortMessage);
        await new Promise((r) => setImmediate(r));
        await new Promise((r) => setImmediate(r));
        for (const timer of timers) {
          while (timer.on && timer.next <= t) {
            timer.next += timer.every;
            timer.fn();
          }
        }
        if (d % 150 === 0) loop.frame(0, 0);
      }
    };
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'test-move', params: { pattern: 'straight', size_mm: 600, speed_mm_s: 200 }, start: true });
    loop.command(() => undefined);
    await run(4000);
    const poseThen = core.inner.snapshot().pose;
    await recording.set(true, null, { core, config });
    expect(states.at(-1)).toBe('on');
    await run(2000);
    await recording.set(false, null, { core, config });
    await loop.stop();
    const file = new Uint8Array(pieces.reduce((n, p) => n + p.length, 0));
    pieces.reduce((at, p) => (file.set(p, at), at + p.length), 0);
    const rec = await readRecording(file);
    expect(rec.start.mid_session).toBe(true);
    expect(rec.start.maps.length).toBeGreaterThan(0);
    const sp = rec.start.config.start_pose as { x_mm: number };
    expect(sp.x_mm).toBeCloseTo(poseThen.x_mm, 0);
    expect(sp.x_mm).toBeGreaterThan(START.x_mm + 100); // the robot had moved before Record
    const replay = new ReplayLoop(rec, async (c) => coreFrom(wasmMod, c, startPoseOf(c)), { now: () => 0, every: () => () => undefined }, () => undefined);
    await replay.start();
    await replay.control({ seek_ms: rec.durationMs });
    // The replay starts from the maps of that moment: it knows at least what the Core knew then.
    const replayedKnown = replay.replayCore!.snapshot().exploration_known_cells;
    expect(replayedKnown).toBeGreaterThan(0);
    expect(states.at(-1)).toBe('off');
    replay.stop();
  }, 120_000);
});
