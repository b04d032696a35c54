// The core worker's loop, free of worker globals so it runs in Node tests: bytes from the transport go
// into the core and each chunk advances it (the sensor stream is the heartbeat); a slow timer ticks the
// core when bytes stop so its watchdog can stop the robot, and checks that the robot answered at all.
import type { CoreLike } from '../core/robot';
import type { CoreSnapshot, ExplorationTiles, HeatTiles } from '../core/types';
import type { FromCore, LinkState, SerialTraffic, TickStats } from './messages';
import { STOP_BYTES, TransportError, type Transport } from '../transport/transport';
import { MESSAGES, classifySerialError } from '../transport/messages';

export const NO_ANSWER_MS = 1000;
/** The idle tick keeps the core's 200 ms watchdog honest when no frame comes. */
export const IDLE_TICK_MS = 50;
const TRAFFIC_CAP_BYTES = 2048;
const TICK_SAMPLES = 2048; // ~30 s of 15 ms frames: enough for a p99

export interface LoopClock {
  now(): number;
  every(ms: number, fn: () => void): () => void;
}

export class CoreLoop {
  private state: LinkState = 'idle';
  private lastTickMs = 0;
  private firstByteSeen = false;
  private openedAtMs = 0;
  private stopTimer: (() => void) | null = null;
  private rx: number[] = [];
  private tx: number[] = [];
  private rxTotal = 0;
  private txTotal = 0;
  private ticks = 0;
  private tickMs: number[] = [];
  private frameMs: number[] = [];
  private writing: Promise<void> = Promise.resolve();

  constructor(
    private readonly core: CoreLike,
    private readonly transport: Transport,
    private readonly clock: LoopClock,
    private readonly post: (m: FromCore) => void,
  ) {}

  get linkState(): LinkState {
    return this.state;
  }

  async start(): Promise<void> {
    this.setState('connecting');
    this.transport.onBytes((b) => this.onBytes(b));
    this.transport.onDisconnect((reason) => this.fail('disconnected', reason));
    try {
      await this.transport.open();
    } catch (e) {
      const err = classifySerialError(e, 'open');
      this.fail(err.kind, err.message);
      return;
    }
    this.openedAtMs = this.clock.now();
    this.lastTickMs = this.openedAtMs;
    this.send(this.core.startupBytes());
    this.stopTimer = this.clock.every(IDLE_TICK_MS, () => this.onTimer());
  }

  async stop(): Promise<void> {
    if (this.state !== 'connected' && this.state !== 'connecting') return;
    this.stopTimer?.();
    this.stopTimer = null;
    this.setState('idle');
    await this.writing;
    await this.transport.close().catch(() => undefined);
  }

  /** Commands from the page act at once: the next bytes go out on this very call, not the next frame. */
  command(fn: (core: CoreLike) => Uint8Array | void): void {
    let out: Uint8Array | void;
    try {
      out = fn(this.core);
    } catch (e) {
      // A rejected command (a value out of range) is the user's to see, not a reason to drop the link.
      this.post({ type: 'notice', level: 'warning', message: String((e as Error).message ?? e) });
      return;
    }
    if (this.state !== 'connected' && this.state !== 'connecting') return;
    if (out && out.length) this.send(out);
    this.advance();
  }

  frame(heatVersion: number, explorationVersion?: number): Extract<FromCore, { type: 'frame' }> {
    let snapshot: CoreSnapshot | null = null;
    let heat: HeatTiles | null = null;
    let exploration: ExplorationTiles | null = null;
    if (this.ticks > 0) {
      // Only frames take snapshots, so the core's "log entries since the last snapshot" all reach the page.
      snapshot = this.core.snapshot();
      heat = this.core.heatTilesSince(heatVersion);
      if (explorationVersion !== undefined) exploration = this.core.explorationTilesSince?.(explorationVersion) ?? null;
    }
    const serial: SerialTraffic = {
      rx: Uint8Array.from(this.rx),
      tx: Uint8Array.from(this.tx),
      rx_total: this.rxTotal,
      tx_total: this.txTotal,
    };
    this.rx = [];
    this.tx = [];
    const stats: TickStats = { ticks: this.ticks, recent_ms: this.tickMs.slice(), recent_frame_ms: this.frameMs.slice() };
    return { type: 'frame', snapshot, heat, exploration, serial, stats };
  }

  private onBytes(bytes: Uint8Array): void {
    if (this.state !== 'connecting' && this.state !== 'connected') return;
    const t0 = performance.now();
    this.rxTotal += bytes.length;
    pushCapped(this.rx, bytes);
    this.core.onSerialBytes(bytes);
    if (!this.firstByteSeen) {
      this.firstByteSeen = true;
      this.setState('connected');
    }
    this.advance();
    keepRecent(this.frameMs, performance.now() - t0);
  }

  private onTimer(): void {
    const now = this.clock.now();
    if (!this.firstByteSeen && now - this.openedAtMs >= NO_ANSWER_MS) {
      this.fail('no-answer', MESSAGES['no-answer']);
      void this.transport.close().catch(() => undefined);
      return;
    }
    if (now - this.lastTickMs >= IDLE_TICK_MS) this.advance();
  }

  private advance(): void {
    const t0 = performance.now();
    const now = this.clock.now();
    let out: Uint8Array;
    try {
      this.core.setWallClock?.(Date.now());
      out = this.core.tick(now);
    } catch (e) {
      // A panic in the core must still stop the robot.
      this.send(STOP_BYTES);
      this.fail('failed', `The core failed: ${String(e)}. The robot was sent a stop.`);
      return;
    }
    this.lastTickMs = now;
    this.ticks += 1;
    keepRecent(this.tickMs, performance.now() - t0);
    if (out.length) this.send(out);
  }

  private send(bytes: Uint8Array): void {
    if (!bytes.length) return;
    this.txTotal += bytes.length;
    pushCapped(this.tx, bytes);
    // Writes are chained so commands reach the robot in the order the core produced them.
    this.writing = this.writing
      .then(() => this.transport.write(bytes))
      .catch((e: unknown) => {
        const err = e instanceof TransportError ? e : classifySerialError(e, 'write');
        this.fail(err.kind, err.message);
      });
  }

  private fail(kind: TransportError['kind'], message: string): void {
    if (this.state === 'disconnected' || this.state === 'error' || this.state === 'idle') return;
    this.stopTimer?.();
    this.stopTimer = null;
    this.state = kind === 'disconnected' ? 'disconnected' : 'error';
    try {
      this.core.disconnected?.();
    } catch {
      // the core's bookkeeping must not hide the link failure from the user
    }
    this.post({ type: 'link', state: this.state, kind, message });
  }

  private setState(s: LinkState): void {
    this.state = s;
    this.post({ type: 'link', state: s });
  }
}

function keepRecent(into: number[], ms: number): void {
  into.push(ms);
  if (into.length > TICK_SAMPLES) into.splice(0, into.length - TICK_SAMPLES);
}

function pushCapped(into: number[], bytes: Uint8Array): void {
  for (const b of bytes) into.push(b);
  if (into.length > TRAFFIC_CAP_BYTES) into.splice(0, into.length - TRAFFIC_CAP_BYTES);
}
