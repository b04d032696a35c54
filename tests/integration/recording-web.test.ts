// Issue 13: the page's recorder (the core worker's journal, web/src/recording/, with the file written by
// the recording worker's host) writes a live session — the real WASM Core in the worker loop against
// the real WASM Emulator, driven by the joystick and then a discovery task from the Task Editor's
// command — as an MCAP file whose replay in a fresh Core ends with the live Core's maps bit for bit and
// its tracked pose exactly. A recording worker that fails ends the recording with a clear error, the
// pieces it had, and a Core that goes on unaffected.
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, startPoseOf } from '../../web/src/core/robot';
import { runEditorCommand } from '../../web/src/runtime/editor-messages';
import { mcapRecords, readRecording } from '../../web/src/recording/reader';
import { TOPIC, parseMapsBlob } from '../../web/src/recording/format';
import { ReplayLoop } from '../../web/src/runtime/replay-loop';
import { RESEND_MS } from '../../web/src/ui/interface/drive/driver';
import { RecordedSession, START } from '../support/recording-session';
import { WRITER_TIMEOUT_MS } from '../../web/src/runtime/recording-control';

let wasmMod: Wasm;
beforeAll(async () => {
  wasmMod = await loadWasmInNode();
});

/** The recording replayed to its end in a fresh Core. */
async function replayed(file: Uint8Array): Promise<{ replay: ReplayLoop; rec: Awaited<ReturnType<typeof readRecording>> }> {
  const rec = await readRecording(file);
  const replay = new ReplayLoop(rec, async (c) => coreFrom(wasmMod, c, startPoseOf(c)), { now: () => 0, every: () => () => undefined }, () => undefined);
  await replay.start();
  await replay.control({ seek_ms: rec.durationMs });
  return { replay, rec };
}

describe('recording a live session in the core worker', () => {
  it('replays into a fresh Core with the same maps, bit for bit, and the same tracked pose', async () => {
    let held: [number, number] | null = null;
    let heldAt = 0;
    const S: RecordedSession = new RecordedSession(wasmMod, {
      seed: 5,
      noise: true,
      exactEncoders: false,
      beforeStep: (t) => {
        if (held && t - heldAt >= RESEND_MS) {
          heldAt = t;
          const [x, y] = held;
          S.loop.command((c) => c.setJoystick(x, y));
        }
      },
    });
    const { recording, core, loop } = S;
    // Armed before the Core's first byte, as Record before Connect.
    await recording.set(true, { name: 'room' }, null);
    await recording.connected(core, S.config, undefined);
    expect(recording.recording).toBe(true);
    await loop.start();

    await S.run(300);
    held = [0.3, 0.8];
    heldAt = S.t;
    loop.command((c) => c.setJoystick(0.3, 0.8));
    await S.run(3000);
    held = null;
    loop.command((c) => c.setJoystick(0, 0));
    await S.run(300);
    // The Task Editor's command, through the journaled generated Core, as the worker runs it.
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: 40 }, start: true });
    loop.command(() => undefined);
    await S.run(42_000);
    const liveMaps = core.exportMaps();
    const livePose = core.inner.snapshot().pose;
    const liveTasks = core.inner.wasm.tasks_json();
    expect(liveTasks).toContain('discovery');
    expect(core.inner.snapshot().exploration_known_cells).toBeGreaterThan(300);
    await recording.ending(core);
    await loop.stop();
    await recording.settled();
    expect(S.done).toBe(true);
    expect(S.states().at(-1)).toMatchObject({ state: 'off' });
    expect(S.states().some((m) => m.error)).toBe(false);

    const file = S.file();
    const { replay, rec } = await replayed(file);
    // The size the page's recorder writes (docs/BENCHMARKS.md quotes it per hour).
    console.log(`web recording: ${file.length} bytes for ${(rec.durationMs / 1000).toFixed(1)} s = ${((file.length / rec.durationMs) * 3600 / 1000).toFixed(1)} MB/h`);
    expect(rec.complete).toBe(true);
    expect(rec.start).toMatchObject({ source: 'emss-web', mid_session: false, map: { name: 'room' } });
    expect(rec.events.some((e) => e.kind === 'input' && e.input.op === 'add_task')).toBe(true);
    expect(rec.events.some((e) => e.kind === 'tx')).toBe(true);
    expect(Buffer.from(rec.finalMaps!).equals(Buffer.from(liveMaps))).toBe(true);
    // The snapshot channel at 4 Hz, each with the running task (the task list is taken every 10 s or
    // on a change, and repeated by the writer in between).
    const records = await mcapRecords(file);
    const snapshotChannel = records.find((r) => r.type === 'Channel' && r.topic === TOPIC.snapshot)!;
    const snapshots = records.filter((r) => r.type === 'Message' && snapshotChannel.type === 'Channel' && r.channelId === snapshotChannel.id);
    const tasks = snapshots.map((r) => (r.type === 'Message' ? (JSON.parse(new TextDecoder().decode(r.data)) as { task: { name?: string } | null }).task : null));
    expect(snapshots.length).toBeGreaterThan(3 * 45); // 4 Hz at most: due at the loop's snapshots after 250 ms
    expect(tasks.filter((t) => t?.name === 'discovery').length).toBeGreaterThan(3 * 40);
    const replayedCore = replay.replayCore!;
    expect(Buffer.from(replayedCore.exportMaps()).equals(Buffer.from(liveMaps))).toBe(true);
    expect(replayedCore.snapshot().pose).toEqual(livePose);
    // The task ran in the replay as it did live: same state, progress and figures.
    expect(replayedCore.wasm.tasks_json()).toBe(liveTasks);
    replay.stop();
  }, 120_000);

  it('a recording started mid-session starts from the maps and pose the Core had then', async () => {
    const S = new RecordedSession(wasmMod, { seed: 2, noise: false, exactEncoders: true });
    const { recording, core, loop } = S;
    await loop.start();
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'test-move', params: { pattern: 'straight', size_mm: 600, speed_mm_s: 200 }, start: true });
    loop.command(() => undefined);
    await S.run(4000);
    const poseThen = core.inner.snapshot().pose;
    await recording.set(true, null, { core, config: S.config });
    expect(S.states().at(-1)!.state).toBe('on');
    await S.run(2000);
    await recording.set(false, null, { core, config: S.config });
    await loop.stop();
    await recording.settled();
    const { replay, rec } = await replayed(S.file());
    expect(rec.start.mid_session).toBe(true);
    expect(rec.start.maps.length).toBeGreaterThan(0);
    const sp = rec.start.config.start_pose as { x_mm: number };
    expect(sp.x_mm).toBeCloseTo(poseThen.x_mm, 0);
    expect(sp.x_mm).toBeGreaterThan(START.x_mm + 100); // the robot had moved before Record
    // The replay starts from the maps of that moment: it knows at least what the Core knew then.
    const replayedKnown = replay.replayCore!.snapshot().exploration_known_cells;
    expect(replayedKnown).toBeGreaterThan(0);
    expect(S.states().at(-1)!.state).toBe('off');
    replay.stop();
  }, 120_000);

  it('a mid-session recording is not an exact replay: the heat trail differs (the limit in docs/ARCHITECTURE.md)', async () => {
    // A fresh Core given the pose, settings and maps of Record's moment lacks the rest of the live
    // Core's state; the heat painter's last trail spot is one, so the replayed trail's spots fall
    // elsewhere. The pose and the robot map came out exact in this run, which the file does not promise.
    const S = new RecordedSession(wasmMod, { seed: 7, noise: true, exactEncoders: false });
    const { recording, core, loop } = S;
    await loop.start();
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: 90 }, start: true });
    loop.command(() => undefined);
    await S.run(20_007); // Record while the robot drives, mid-way between two trail spots
    await recording.set(true, null, { core, config: S.config });
    await S.run(20_000);
    await recording.set(false, null, { core, config: S.config });
    const live = parseMapsBlob(core.exportMaps())!;
    const livePose = core.inner.snapshot().pose;
    await loop.stop();
    await recording.settled();
    const { replay } = await replayed(S.file());
    const again = parseMapsBlob(replay.replayCore!.exportMaps())!;
    const differing = (tag: string): number => {
      const a = live.find((m) => m.tag === tag)!;
      const b = again.find((m) => m.tag === tag)!;
      expect(b.tiles.map((t) => [t.col, t.row])).toEqual(a.tiles.map((t) => [t.col, t.row]));
      return a.tiles.reduce((n, t, i) => n + t.cells.reduce((k, c, j) => k + (c !== b.tiles[i]!.cells[j] ? 1 : 0), 0), 0);
    };
    expect(differing('HEAT')).toBeGreaterThan(100);
    expect(differing('EXPL')).toBe(0);
    expect(replay.replayCore!.snapshot().pose).toEqual(livePose);
    replay.stop();
  }, 120_000);

  it('a recording worker that throws ends the recording with its error and a complete file; the Core goes on', async () => {
    const S = new RecordedSession(wasmMod, { seed: 3, noise: true, exactEncoders: false });
    const { recording, core, loop } = S;
    await recording.set(true, null, null);
    await recording.connected(core, S.config, undefined);
    await loop.start();
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: 60 }, start: true });
    loop.command(() => undefined);
    await S.run(20_000);
    const piecesBefore = S.pieces.length;
    recording.testFault('throw', 'injected: out of memory');
    await S.run(12_000); // a batch reaches the failing writer (the timer hands one over every 10 s)
    const failed = S.states().find((m) => m.error);
    expect(failed?.error).toMatch(/^The recording stopped: the recording worker failed: injected: out of memory\. The robot and the Core were not affected/);
    expect(failed?.error).toMatch(/saved as a complete file/);
    expect(recording.recording).toBe(false);
    expect(S.done).toBe(true);
    expect(S.pieces.length).toBeGreaterThan(piecesBefore);
    // The Core did not notice: the link is up, it ticks and drives on, the task runs.
    const ticks = S.loop.frame(0).stats.ticks;
    const distance = core.inner.snapshot().distance_total_mm;
    await S.run(3000);
    expect(S.loop.frame(0).stats.ticks).toBeGreaterThan(ticks + 150);
    expect(core.inner.snapshot().distance_total_mm).toBeGreaterThan(distance + 50);
    expect(loop.linkState).toBe('connected');
    expect(S.posted.some((m) => m.type === 'link' && m.state !== 'connected' && m.state !== 'connecting')).toBe(false);
    // What was recorded up to the failure is a complete file: it reads and replays.
    const { replay, rec } = await replayed(S.file());
    expect(rec.complete).toBe(true);
    // Up to the batch the writer failed on (a batch is at most ~11 s of events: the 10 s hand-over on a 1 s timer).
    expect(rec.durationMs).toBeGreaterThan(20_000 - 11_000);
    expect(replay.replayCore!.snapshot().exploration_known_cells).toBeGreaterThan(0);
    replay.stop();
    await loop.stop();
  }, 120_000);

  it('a recording worker that stops answering is given up after the timeout; what it wrote is offered', async () => {
    const S = new RecordedSession(wasmMod, { seed: 4, noise: true, exactEncoders: false });
    const { recording, core, loop } = S;
    await recording.set(true, null, null);
    await recording.connected(core, S.config, undefined);
    await loop.start();
    runEditorCommand(core.wasm, { cmd: 'add-task', name: 'discovery', params: { max_s: 90 }, start: true });
    loop.command(() => undefined);
    await S.run(40_000); // long enough for a chunk or two to be written
    const written = S.file().length;
    expect(written).toBeGreaterThan(0);
    recording.testFault('hang', 'gone');
    await S.run(WRITER_TIMEOUT_MS + 6000);
    const failed = S.states().find((m) => m.error);
    expect(failed?.error).toMatch(/^The recording stopped: the recording worker stopped answering: \d+ batch\(es\) of the journal unread for \d+ s/);
    expect(failed?.error).toMatch(/written before the failure were saved; the file has no index/);
    expect(S.done).toBe(true);
    expect(loop.linkState).toBe('connected');
    // The pieces it had are a valid start of a file: it reads (marked incomplete) and replays.
    const { replay, rec } = await replayed(S.file());
    expect(rec.complete).toBe(false);
    expect(rec.events.filter((e) => e.kind === 'tick').length).toBeGreaterThan(100);
    expect(replay.replayCore!.snapshot().frames).toBeGreaterThan(100);
    replay.stop();
    await loop.stop();
  }, 120_000);
});
