// Issue 13: recordings read with @mcap/core's reader list their channels with the schemas Foxglove
// needs, and a replay through the page's ReplayLoop (the real WASM Core in Node) rebuilds the recorded
// Core's maps bit for bit — for the bundled demo, recorded by `emss-sim run --record`, so the Rust
// recorder and the page's replay agree byte for byte.
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { loadWasmInNode } from '../support/wasm-node';
import type { Wasm } from '../../web/src/core/load';
import { coreFrom, startPoseOf } from '../../web/src/core/robot';
import { readRecording, type Recording } from '../../web/src/recording/reader';
import { CHANNELS } from '../../web/src/recording/format';
import { ReplayLoop } from '../../web/src/runtime/replay-loop';
import type { FromCore } from '../../web/src/runtime/messages';

const DEMO = new URL('../../public/recordings/demo.mcap', import.meta.url);

let wasmMod: Wasm;
beforeAll(async () => {
  wasmMod = await loadWasmInNode();
});

/** A clock the test turns by hand: timers never fire by themselves. */
function handClock(): { now: () => number; every: (ms: number, fn: () => void) => () => void } {
  return { now: () => 0, every: () => () => undefined };
}

async function replayToEnd(rec: Recording, module: Wasm): Promise<{ loop: ReplayLoop; posted: FromCore[] }> {
  const posted: FromCore[] = [];
  const loop = new ReplayLoop(rec, async (config) => coreFrom(module, config, startPoseOf(config)), handClock(), (m) => posted.push(m));
  await loop.start();
  await loop.control({ seek_ms: rec.durationMs });
  return { loop, posted };
}

describe('the bundled demo recording', () => {
  it('lists every channel with its encoding and schema through @mcap/core', async () => {
    const rec = await readRecording(new Uint8Array(readFileSync(DEMO)));
    const got = rec.channels.map((c) => [c.topic, c.encoding, c.schema]).sort();
    const want = CHANNELS.map((c) => [c.topic, c.encoding, c.schema ?? '']).sort();
    expect(got).toEqual(want);
    expect(rec.start.source).toBe('emss-sim');
    expect(rec.durationMs).toBeGreaterThan(60_000);
    expect(rec.events.filter((e) => e.kind === 'tick').length).toBeGreaterThan(4000);
  });

  it('replays into a fresh WASM Core that ends with the recorded maps, bit for bit', async () => {
    const rec = await readRecording(new Uint8Array(readFileSync(DEMO)));
    expect(rec.finalMaps).not.toBeNull();
    const { loop, posted } = await replayToEnd(rec, wasmMod);
    const core = loop.replayCore!;
    const maps = core.exportMaps();
    expect(maps.length).toBe(rec.finalMaps!.length);
    expect(Buffer.from(maps).equals(Buffer.from(rec.finalMaps!))).toBe(true);
    // Something was mapped, and the page was told the replay ended.
    expect(core.snapshot().exploration_known_cells).toBeGreaterThan(500);
    const last = posted.filter((m) => m.type === 'replay-state').at(-1);
    expect(last).toMatchObject({ type: 'replay-state', done: true, map: { name: 'turtlebot3_world' } });
    loop.stop();
  });

  it('a seek back re-runs from the start and arrives at the same state', async () => {
    const rec = await readRecording(new Uint8Array(readFileSync(DEMO)));
    const { loop } = await replayToEnd(rec, wasmMod);
    const end = loop.replayCore!.snapshot().pose;
    await loop.control({ seek_ms: rec.durationMs / 2 });
    const mid = loop.replayCore!.snapshot().pose;
    expect(mid).not.toEqual(end);
    await loop.control({ seek_ms: rec.durationMs });
    expect(loop.replayCore!.snapshot().pose).toEqual(end);
    loop.stop();
  });

  it('refuses a file that is not an MCAP recording, naming why', async () => {
    await expect(readRecording(new TextEncoder().encode('not an mcap file at all'))).rejects.toThrow(/not a readable MCAP file/);
    const truncated = new Uint8Array(readFileSync(DEMO)).subarray(0, 5000);
    await expect(readRecording(truncated)).rejects.toThrow(/MCAP/);
  });
});
