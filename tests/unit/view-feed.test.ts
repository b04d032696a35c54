// The view feed (runtime/view-feed.ts, viewport/view-feed-client.ts): a view pulls, the core worker
// answers that view only, with the tiles changed since the view's versions; a view follows one feed and
// takes another only after that one fell silent; a view's frame never takes the Interface's log; and
// the running task is the one a watcher sees.
import { describe, expect, it } from 'vitest';
import { CoreLoop } from '../../web/src/runtime/core-loop';
import type { CoreSnapshot, HeatTiles, TaskInfo } from '../../web/src/core/types';
import type { FromCore } from '../../web/src/runtime/messages';
import { FEED_SILENT_MS, PULL_RETRY_MS, ViewFeedServer, currentTask, type ChannelLike, type FeedSource } from '../../web/src/runtime/view-feed';
import { ViewFeedClient } from '../../web/src/ui/interface/viewport/view-feed-client';
import { WebSerialTransport } from '../../web/src/transport/webserial';
import { FakePort, streamFrame, tick } from './webserial-fake';
import { ManualClock, ScriptedCore } from './loop-fixtures';

/** A BroadcastChannel bus in memory: a message reaches every other end, not its sender (as the real one). */
class Bus {
  readonly ends: FakeChannel[] = [];
  open(): FakeChannel {
    const c = new FakeChannel(this);
    this.ends.push(c);
    return c;
  }
}
class FakeChannel implements ChannelLike {
  onmessage: ((ev: MessageEvent) => void) | null = null;
  sent: unknown[] = [];
  constructor(private readonly bus: Bus) {}
  postMessage(m: unknown): void {
    this.sent.push(m);
    const copy = structuredClone(m);
    for (const e of this.bus.ends) if (e !== this) e.onmessage?.({ data: copy } as MessageEvent);
  }
  close(): void {
    this.bus.ends.splice(this.bus.ends.indexOf(this), 1);
  }
}

(globalThis as Record<string, unknown>).ImageData ??= class {
  readonly data: Uint8ClampedArray;
  constructor(readonly width: number, readonly height: number) {
    this.data = new Uint8ClampedArray(width * height * 4);
  }
};
const canvas = () => ({ getContext: () => ({ putImageData: () => undefined, drawImage: () => undefined }) }) as unknown as HTMLCanvasElement;

function snapshot(over: Partial<CoreSnapshot> = {}): CoreSnapshot {
  return {
    time_ms: 0, pose: { x_mm: 1000, y_mm: 2000, heading_deg: 90 }, wheels: { left_mm_s: 0, right_mm_s: 0 }, controller: 'Emss', tracker: 'Arc', mode: 'Idle',
    emergency_stop: false, emergency_stop_reason: null, watchdog: { tripped: false, reason: null, timeout_ms: 200, frame_age_ms: 0 }, connected: true, full_mode: false,
    sensors: {}, ir_range_mm: null, frames: 1, bad_frames: 0, distance_total_mm: 0, block: null, joystick: [0, 0], task_running: false, heat_version: 0,
    exploration_version: 0, exploration_known_cells: 0, battery: null, battery_warning: null, home_base: null, log: [], ...over,
  } as CoreSnapshot;
}

/** A feed whose heat map holds tiles at versions 1…n: `since(v)` returns the tiles newer than v. */
function scriptedSource(): FeedSource & { heatTiles: { col: number; row: number; version: number }[]; asked: number[]; pose: { x_mm: number }; stops: number } {
  const src = {
    stops: 0,
    estop: () => void (src.stops += 1),
    heatTiles: [] as { col: number; row: number; version: number }[],
    asked: [] as number[],
    pose: { x_mm: 1000 },
    link: () => 'connected' as const,
    frame(heatVersion: number) {
      src.asked.push(heatVersion);
      const version = src.heatTiles.reduce((m, t) => Math.max(m, t.version), 0);
      const heat: HeatTiles = { version, cell_mm: 10, tile_cells: 2, tiles: src.heatTiles.filter((t) => t.version > heatVersion).map((t) => ({ col: t.col, row: t.row, rgba: new Uint8ClampedArray(16) })) };
      return { snapshot: snapshot({ pose: { x_mm: src.pose.x_mm, y_mm: 2000, heading_deg: 90 }, heat_version: version }), heat, exploration: null, session_ms: 42_000 };
    },
    tasks: () => [{ id: 1, name: 'dock', progress: 0.25, figures: {}, state: 'Running' } as TaskInfo],
  };
  return src;
}

describe('the view feed', () => {
  it('answers each view with its own frame: tiles since its versions, the task, the elapsed time, the map once', () => {
    const bus = new Bus();
    const src = scriptedSource();
    const server = new ViewFeedServer(bus.open(), src, 'feed-A');
    server.setMap({ kind: 'bundled', name: 'turtlebot3_world', file: 'turtlebot3_world.png', mm_per_px: 50 });
    let now = 0;
    const a = new ViewFeedClient(bus.open(), canvas, () => now, 'view-a');
    const b = new ViewFeedClient(bus.open(), canvas, () => now, 'view-b');
    src.heatTiles.push({ col: 0, row: 0, version: 1 }, { col: 1, row: 0, version: 2 });
    a.pull();
    expect(a.framesReceived).toBe(1);
    expect(b.framesReceived).toBe(0); // b's frames are b's: a's reply is not taken for one
    expect([...a.heat.tiles.keys()]).toEqual(['0,0', '1,0']);
    expect(a.heat.version).toBe(2);
    expect(a.task).toEqual({ name: 'dock', state: 'Running', progress: 0.25 });
    expect(a.session_ms).toBe(42_000);
    expect(a.scene?.map).toMatchObject({ name: 'turtlebot3_world' });
    expect(a.live).toBe(true);
    src.heatTiles.push({ col: 2, row: 0, version: 3 });
    now += 16;
    a.pull();
    expect(src.asked.at(-1)).toBe(2); // only what changed since the version it holds
    expect(a.heat.version).toBe(3);
    const last = bus.ends[0]!.sent.at(-1) as { scene?: unknown; heat: HeatTiles };
    expect(last.scene).toBeUndefined(); // the map went once
    expect(last.heat.tiles.map((t) => t.col)).toEqual([2]);
    b.pull();
    expect([...b.heat.tiles.keys()]).toEqual(['0,0', '1,0', '2,0']); // a new view gets all of it
  });

  it('one pull in flight at a time, sent again after PULL_RETRY_MS without an answer', () => {
    const bus = new Bus();
    let now = 0;
    const view = new ViewFeedClient(bus.open(), canvas, () => now, 'v');
    const seen = bus.open(); // stands for a core worker that does not answer
    const pulls: unknown[] = [];
    seen.onmessage = (ev) => pulls.push(ev.data);
    view.pull();
    view.pull();
    now += PULL_RETRY_MS - 1;
    view.pull();
    expect(pulls).toHaveLength(1);
    now += 2;
    view.pull();
    expect(pulls).toHaveLength(2);
    expect(view.live).toBe(false);
  });

  it('follows the first feed, and another only after FEED_SILENT_MS of silence, starting over', () => {
    const bus = new Bus();
    const one = scriptedSource();
    const two = scriptedSource();
    two.pose.x_mm = 5000;
    const serverA = new ViewFeedServer(bus.open(), one, 'A');
    let now = 0;
    const view = new ViewFeedClient(bus.open(), canvas, () => now, 'v');
    one.heatTiles.push({ col: 0, row: 0, version: 1 });
    view.pull();
    expect(view.feedId).toBe('A');
    const serverB = new ViewFeedServer(bus.open(), two, 'B'); // a second Interface in the browser
    two.heatTiles.push({ col: 9, row: 9, version: 7 });
    now += 16;
    view.pull(); // both answer
    expect(view.feedId).toBe('A');
    expect([...view.heat.tiles.keys()]).toEqual(['0,0']);
    expect(view.snapshot?.pose.x_mm).toBe(1000);
    // A goes away (its Interface closed): after the silence the view takes B, from scratch.
    bus.ends.splice(bus.ends.indexOf((serverA as unknown as { channel: FakeChannel }).channel), 1);
    now += FEED_SILENT_MS + 1;
    expect(view.live).toBe(false);
    view.pull(); // B's answer to versions held from A: dropped, the view starts over
    expect(view.feedId).toBe('B');
    expect(view.heat.tiles.size).toBe(0);
    now += 16;
    view.pull();
    expect([...view.heat.tiles.keys()]).toEqual(['9,9']);
    expect(view.snapshot?.pose.x_mm).toBe(5000);
    void serverB;
  });

  it('a new Core (map versions start again) clears what the view held', () => {
    const bus = new Bus();
    const src = scriptedSource();
    new ViewFeedServer(bus.open(), src, 'A');
    let now = 0;
    const view = new ViewFeedClient(bus.open(), canvas, () => now, 'v');
    src.heatTiles.push({ col: 0, row: 0, version: 5 });
    view.pull();
    expect(view.heat.version).toBe(5);
    src.heatTiles.length = 0;
    src.heatTiles.push({ col: 3, row: 3, version: 1 }); // reconnected: a fresh Core
    now += 16;
    view.pull();
    expect(view.heat.tiles.size).toBe(0);
    now += 16;
    view.pull();
    expect([...view.heat.tiles.keys()]).toEqual(['3,3']);
  });

  it('a view\'s E-STOP reaches every core worker at once, whichever the view follows', () => {
    const bus = new Bus();
    const one = scriptedSource();
    const two = scriptedSource();
    new ViewFeedServer(bus.open(), one, 'A');
    new ViewFeedServer(bus.open(), two, 'B');
    const view = new ViewFeedClient(bus.open(), canvas, () => 0, 'v');
    view.estop(); // before it followed any feed
    expect([one.stops, two.stops]).toEqual([1, 1]);
    expect(one.asked).toEqual([]); // a stop is not a pull
  });

  it('the watcher sees the running task, else the last one that ended, else the next one', () => {
    const t = (id: number, state: string, reason?: string) => ({ id, name: `t${id}`, progress: id / 10, figures: {}, state, ...(reason ? { reason } : {}) }) as TaskInfo;
    expect(currentTask(null)).toBeNull();
    expect(currentTask([])).toBeNull();
    expect(currentTask([t(1, 'Finished'), t(2, 'Running'), t(3, 'Waiting')])?.name).toBe('t2');
    expect(currentTask([t(1, 'Finished'), t(2, 'Failed', 'blocked'), t(3, 'Waiting')])).toEqual({ name: 't2', state: 'Failed', progress: 0.2, reason: 'blocked' });
    expect(currentTask([t(1, 'Waiting'), t(2, 'Waiting')])?.name).toBe('t1');
  });
});

describe('the core loop\'s view frames', () => {
  it('carry the snapshot without taking the Interface\'s log, and the time since connect', async () => {
    const port = new FakePort();
    const core = new ScriptedCore();
    const clock = new ManualClock();
    const posted: FromCore[] = [];
    const loop = new CoreLoop(core, new WebSerialTransport(port), clock, (m) => posted.push(m));
    expect(loop.viewFrame(0, 0)).toBeNull(); // nothing before the first tick
    await loop.start();
    await tick();
    port.send(streamFrame([7, 0]));
    await tick();
    clock.advance(1500);
    core.logLine('seen by the Interface'); // after the drain timer's last turn: the view frame's snapshot has it first
    const v = loop.viewFrame(0, 0)!;
    expect(v.snapshot.log).toEqual([]);
    expect(v.session_ms).toBe(1500);
    const f = loop.frame(0, 0);
    expect(f.snapshot!.log.map((e) => e.message)).toContain('seen by the Interface');
    await loop.stop();
    expect(loop.viewFrame(0, 0)?.session_ms ?? null).toBeNull(); // not connected: no elapsed time
  });
});
