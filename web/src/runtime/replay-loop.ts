// Replays a recording in the core worker: a fresh Core is fed the recorded Core input (sensor bytes,
// ticks with their recorded times, the user's commands) in the recorded order, paced by the recorded
// times at 1×, 10× or as fast as the machine goes. The page asks for frames as in a live session, so
// the viewport, panels and plots behave the same. The Core's commands go nowhere: there is no port.
// Seeking back re-runs the recording from its start (a Core has no snapshot to resume from).
import type { RobotCore } from '../core/robot';
import type { CoreSnapshot, ExplorationTiles, HeatTiles } from '../core/types';
import { fromBase64 } from '../recording/format';
import { JOURNALED_WASM_METHODS } from '../recording/journal';
import type { Recording, ReplayEvent } from '../recording/reader';
import type { LoopClock } from './core-loop';
import type { FromCore, ReplaySpeed, SerialTraffic } from './messages';

const STEP_MS = 15;
/** At "as fast as possible", one timer turn works this long before the worker answers messages again. */
const MAX_TURN_MS = 30;
const TRAFFIC_CAP_BYTES = 2048;

/** The recorded ops a replay performs: the wasm Core's own method names. */
export const REPLAYED_OPS = new Set([
  ...JOURNALED_WASM_METHODS,
  'startup_bytes',
  'set_joystick',
  'emergency_stop',
  'release_emergency_stop',
  'block_move',
  'block_turn',
  'disconnected',
  'stop_motion',
]);

type LogEntry = CoreSnapshot['log'][number];

export class ReplayLoop {
  private core: RobotCore | null = null;
  private next = 0;
  private positionMs = 0;
  private playing = false;
  private speed: ReplaySpeed = 1;
  private lastWallMs = 0;
  private stopTimer: (() => void) | null = null;
  private rx: number[] = [];
  private tx: number[] = [];
  private rxTotal = 0;
  private txTotal = 0;
  private ticks = 0;
  private log: LogEntry[] = [];
  private seeking = false;
  /** Set when the Core was created anew (a seek back): the page drops its maps and path. */
  private restarted = false;
  private unknownOps = new Set<string>();

  constructor(
    private readonly recording: Recording,
    private readonly makeCore: (config: Record<string, unknown>) => Promise<RobotCore>,
    private readonly clock: LoopClock,
    private readonly post: (m: FromCore) => void,
  ) {}

  get durationMs(): number {
    return this.recording.durationMs;
  }

  get position(): number {
    return this.positionMs;
  }

  /** The Core being replayed (the editors read its task list). */
  get replayCore(): RobotCore | null {
    return this.core;
  }

  async start(): Promise<void> {
    await this.freshCore();
    this.post({ type: 'link', state: 'connected', message: 'Replaying a recording: no robot is connected; commands go nowhere.' });
    if (!this.recording.complete) {
      const s = (this.recording.durationMs / 1000).toFixed(1);
      this.post({ type: 'notice', level: 'warning', message: `This recording ends early (its recorder failed or the page closed while recording): it replays the ${s} s it holds, without the maps of its end.` });
    }
    this.stopTimer = this.clock.every(STEP_MS, () => this.turn());
    this.playing = true;
    this.lastWallMs = this.clock.now();
    this.report();
  }

  stop(): void {
    this.stopTimer?.();
    this.stopTimer = null;
    this.playing = false;
    try {
      this.core?.free();
    } catch {
      // a core that trapped cannot be freed
    }
    this.core = null;
  }

  async control(c: { playing?: boolean; speed?: ReplaySpeed; seek_ms?: number }): Promise<void> {
    if (c.speed !== undefined) this.speed = c.speed;
    if (c.playing !== undefined) {
      this.playing = c.playing && this.next < this.recording.events.length;
      this.lastWallMs = this.clock.now();
    }
    if (c.seek_ms !== undefined) await this.seek(c.seek_ms);
    this.report();
  }

  /** Runs to `ms` (from the start again when that is behind the Core). */
  async seek(ms: number): Promise<void> {
    const target = Math.max(0, Math.min(this.recording.durationMs, ms));
    this.seeking = true;
    try {
      if (target < this.positionMs) await this.freshCore();
      // In slices, the worker answering between them: a long re-run must not look like a hung core
      // (the page's backstop acts after 300 ms without a heartbeat).
      const events = this.recording.events;
      while (this.next < events.length && events[this.next]!.atMs <= target) {
        const until = this.clock.now() + MAX_TURN_MS;
        do {
          const stop = Math.min(events.length, this.next + 200);
          while (this.next < stop && events[this.next]!.atMs <= target) this.apply(events[this.next++]!);
        } while (this.next < events.length && events[this.next]!.atMs <= target && this.clock.now() < until);
        this.positionMs = this.next < events.length ? Math.min(target, events[this.next]!.atMs) : target;
        this.report();
        await new Promise((r) => setTimeout(r, 0));
      }
      this.positionMs = target;
      this.lastWallMs = this.clock.now();
    } finally {
      this.seeking = false;
    }
  }

  /** Everything the page draws, as `CoreLoop.frame` gives it in a live session. */
  frame(heatVersion: number, explorationVersion?: number): Extract<FromCore, { type: 'frame' }> {
    let snapshot: CoreSnapshot | null = null;
    let heat: HeatTiles | null = null;
    let exploration: ExplorationTiles | null = null;
    if (this.core && this.ticks > 0) {
      snapshot = this.core.snapshot();
      for (const e of snapshot.log) this.log.push(e);
      snapshot.log = this.log;
      this.log = [];
      heat = this.core.heatTilesSince(this.restarted ? 0 : heatVersion);
      if (explorationVersion !== undefined) exploration = this.core.explorationTilesSince(this.restarted ? 0 : explorationVersion);
      this.restarted = false;
    }
    const serial: SerialTraffic = { rx: Uint8Array.from(this.rx), tx: Uint8Array.from(this.tx), rx_total: this.rxTotal, tx_total: this.txTotal };
    this.rx = [];
    this.tx = [];
    return { type: 'frame', snapshot, heat, exploration, serial, stats: { ticks: this.ticks, recent_ms: [], recent_frame_ms: [] } };
  }

  private async freshCore(): Promise<void> {
    try {
      this.core?.free();
    } catch {
      // as in stop()
    }
    const { config, maps } = this.recording.start;
    const core = await this.makeCore(config);
    if (maps) core.importMaps(fromBase64(maps));
    this.core = core;
    this.next = 0;
    this.positionMs = 0;
    this.ticks = 0;
    this.rxTotal = 0;
    this.txTotal = 0;
    this.restarted = true;
    this.post({ type: 'replay-restarted' });
  }

  private turn(): void {
    if (!this.playing || this.seeking || !this.core) return;
    const now = this.clock.now();
    const dt = now - this.lastWallMs;
    this.lastWallMs = now;
    if (this.speed === 'max') {
      const until = now + MAX_TURN_MS;
      const events = this.recording.events;
      while (this.next < events.length && this.clock.now() < until) {
        const stop = Math.min(events.length, this.next + 200);
        while (this.next < stop) this.apply(events[this.next++]!);
      }
      this.positionMs = this.next < events.length ? events[this.next]!.atMs : this.recording.durationMs;
    } else {
      const target = Math.min(this.recording.durationMs, this.positionMs + dt * this.speed);
      this.runTo(target);
      this.positionMs = target;
    }
    if (this.next >= this.recording.events.length) {
      this.positionMs = this.recording.durationMs;
      this.playing = false;
    }
    this.report();
  }

  private runTo(ms: number): void {
    const events = this.recording.events;
    while (this.next < events.length && events[this.next]!.atMs <= ms) this.apply(events[this.next++]!);
  }

  private apply(ev: ReplayEvent): void {
    const core = this.core!;
    switch (ev.kind) {
      case 'rx':
        this.rxTotal += ev.bytes.length;
        pushCapped(this.rx, ev.bytes);
        core.onSerialBytes(ev.bytes);
        return;
      case 'tick': {
        if (ev.wallMs !== null) core.setWallClock(ev.wallMs);
        const out = core.tick(ev.nowMs);
        this.ticks += 1;
        this.txTotal += out.length;
        pushCapped(this.tx, out);
        return;
      }
      case 'input': {
        const { op, args } = ev.input;
        if (!REPLAYED_OPS.has(op)) {
          if (!this.unknownOps.has(op)) {
            this.unknownOps.add(op);
            this.post({ type: 'notice', level: 'warning', message: `The recording holds a call "${op}" this app does not replay; the replay may differ from the session from here on.` });
          }
          return;
        }
        try {
          const fn = (core.wasm as unknown as Record<string, (...a: unknown[]) => unknown>)[op]!;
          fn.apply(core.wasm, args);
        } catch {
          // The live Core refused the same call (a joystick during an emergency stop): so does this one.
        }
        return;
      }
      case 'tx':
        // What the live robot was sent; the replayed Core's own commands are shown (and go nowhere).
        return;
    }
  }

  private report(): void {
    this.post({
      type: 'replay-state',
      position_ms: this.positionMs,
      duration_ms: this.recording.durationMs,
      playing: this.playing,
      speed: this.speed,
      done: this.next >= this.recording.events.length,
      map: this.recording.start.map ?? null,
    });
  }
}

function pushCapped(into: number[], bytes: Uint8Array): void {
  for (const b of bytes) into.push(b);
  if (into.length > TRAFFIC_CAP_BYTES) into.splice(0, into.length - TRAFFIC_CAP_BYTES);
}
