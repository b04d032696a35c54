// The core worker's loop, free of worker globals so it runs in Node tests: bytes from the transport go
// into the core and each chunk advances it (the sensor stream is the heartbeat); a slow timer ticks the
// core when bytes stop so its watchdog can stop the robot, and checks that the robot answered at all.
//
// Faults (docs/RELIABILITY.md): a core that fails (a WASM trap, a Rust panic, an exception) sends the
// stop at once and closes the port; a link lost with a way to reopen it (`reopen`, the serial port)
// keeps the same Core and retries with back-off; the Core's log is drained on the loop's own timer, so
// a hidden page that asks for no frames loses none of it.
import type { CoreLike } from '../core/robot';
import type { CoreSnapshot, ExplorationTiles, HeatTiles } from '../core/types';
import type { FromCore, LinkState, SerialTraffic, TickStats } from './messages';
import { STOP_BYTES, TransportError, type Transport } from '../transport/transport';
import { MESSAGES, classifySerialError } from '../transport/messages';

export const NO_ANSWER_MS = 1000;
/** Bytes arrive but none of them make a valid sensor frame for this long: wrong device or baud rate. */
export const NO_FRAME_MS = 2000;
/** The idle tick keeps the core's 200 ms watchdog honest when no frame comes. */
export const IDLE_TICK_MS = 50;
/** The Core's log is taken into the worker's buffer this often, whether or not the page asks. */
export const LOG_DRAIN_MS = 250;
/** The worker's log buffer holds this many entries for a page that is away (ten Core rings). */
export const LOG_BUFFER_CAP = 20_000;
/** Waits between reconnection attempts, ms; the last repeats. */
export const RECONNECT_BACKOFF_MS = [500, 1000, 2000, 4000] as const;
const TRAFFIC_CAP_BYTES = 2048;
const TICK_SAMPLES = 2048; // ~30 s of 15 ms frames: enough for a p99

export interface LoopClock {
  now(): number;
  every(ms: number, fn: () => void): () => void;
}

export interface LoopOptions {
  /** A fresh transport to the same robot (the serial port found again); without it a lost link ends the session. */
  reopen?: () => Promise<Transport>;
  /** Said when bytes arrive but no valid frame: names the chosen robot model and its baud. */
  noFramesMessage?: string;
}

type LogEntry = CoreSnapshot['log'][number];
type Phase = LinkState | 'reconnecting';

export class CoreLoop {
  private state: Phase = 'idle';
  private lastTickMs = 0;
  private firstByteSeen = false;
  private firstFrameSeen = false;
  private openedAtMs = 0;
  /** When `start` ran: the session's elapsed time for the view feed counts from here. */
  private startedAtMs = 0;
  private firstByteAtMs = 0;
  private stopTimer: (() => void) | null = null;
  private stopDrain: (() => void) | null = null;
  private stopRetry: (() => void) | null = null;
  private rx: number[] = [];
  private tx: number[] = [];
  private rxTotal = 0;
  private txTotal = 0;
  private ticks = 0;
  private tickMs: number[] = [];
  private frameMs: number[] = [];
  private writing: Promise<void> = Promise.resolve();
  /** Bumped by an urgent write: chained writes queued before it are dropped, never sent after it. */
  private generation = 0;
  private log: LogEntry[] = [];
  private logDropped = 0;
  private dead = false;
  private attempt = 0;
  private attempting = false;
  private transport: Transport;
  private modelMismatch: string | null = null;

  constructor(
    private readonly core: CoreLike,
    transport: Transport,
    private readonly clock: LoopClock,
    private readonly post: (m: FromCore) => void,
    private readonly options: LoopOptions = {},
  ) {
    this.transport = transport;
  }

  get linkState(): LinkState {
    return this.state === 'reconnecting' ? 'connecting' : this.state;
  }

  /** The core failed (a trap, a panic): it must not be called again. */
  get failed(): boolean {
    return this.dead;
  }

  /** Reconnection attempts since the link was lost (0 while connected). */
  get reconnectAttempt(): number {
    return this.attempt;
  }

  async start(): Promise<void> {
    this.setState('connecting');
    this.startedAtMs = this.clock.now();
    this.stopDrain = this.clock.every(LOG_DRAIN_MS, () => this.drainLog());
    this.wire(this.transport);
    try {
      await this.transport.open();
    } catch (e) {
      const err = classifySerialError(e, 'open');
      this.fail(err.kind, err.message);
      return;
    }
    this.linkUp();
  }

  async stop(): Promise<void> {
    const wasReconnecting = this.state === 'reconnecting';
    this.stopRetry?.();
    this.stopRetry = null;
    this.stopDrain?.();
    this.stopDrain = null;
    if (this.state === 'error') await this.transport.close().catch(() => undefined);
    if (this.state !== 'connected' && this.state !== 'connecting' && !wasReconnecting) return;
    this.stopTimer?.();
    this.stopTimer = null;
    this.setState('idle');
    await this.writing;
    if (!wasReconnecting) await this.transport.close().catch(() => undefined);
  }

  /** The serial port came back (`navigator.serial` 'connect'): try now instead of waiting out the back-off. */
  retryNow(): void {
    if (this.state !== 'reconnecting' || this.attempting) return;
    this.stopRetry?.();
    this.stopRetry = null;
    void this.tryReconnect();
  }

  /** Commands from the page act at once: the next bytes go out on this very call, not the next frame. */
  command(fn: (core: CoreLike) => Uint8Array | void, opts: { urgent?: boolean } = {}): void {
    if (this.dead) return;
    let out: Uint8Array | void;
    try {
      out = fn(this.core);
    } catch (e) {
      if (isTrap(e)) return this.coreFailed(e);
      // A rejected command (a value out of range) is the user's to see, not a reason to drop the link.
      this.post({ type: 'notice', level: 'warning', message: String((e as Error).message ?? e) });
      return;
    }
    // While reconnecting the command reaches the Core (an emergency stop is kept) but nothing is sent.
    if (this.state !== 'connected' && this.state !== 'connecting') return;
    if (out && out.length) {
      // An emergency stop jumps the queue: written now, and the commands still waiting behind a slow
      // write are dropped (they were decided before the stop and must not restart the robot).
      if (opts.urgent) this.sendUrgent(out);
      else this.send(out);
    }
    this.advance();
  }

  frame(heatVersion: number, explorationVersion?: number): Extract<FromCore, { type: 'frame' }> {
    let snapshot: CoreSnapshot | null = null;
    let heat: HeatTiles | null = null;
    let exploration: ExplorationTiles | null = null;
    if (this.ticks > 0 && !this.dead) {
      try {
        snapshot = this.takeSnapshot();
        heat = this.core.heatTilesSince(heatVersion);
        if (explorationVersion !== undefined) exploration = this.core.explorationTilesSince?.(explorationVersion) ?? null;
      } catch (e) {
        this.coreFailed(e);
        snapshot = null;
        heat = null;
        exploration = null;
      }
    }
    if (snapshot) {
      // Every entry since the page's previous frame, the ones the drain timer took meanwhile first.
      snapshot.log = this.log;
      this.log = [];
      if (this.logDropped) {
        this.post({ type: 'notice', level: 'warning', message: `${this.logDropped} older log entries were dropped while the page was away.` });
        this.logDropped = 0;
      }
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

  /**
   * A frame for a view fed by the core worker (runtime/view-feed.ts): the snapshot without its log
   * (the log stays in the buffer for the Interface) and the tiles changed since the view's versions.
   * Null before the first tick or after the core failed.
   */
  viewFrame(heatVersion: number, explorationVersion: number): { snapshot: CoreSnapshot; heat: HeatTiles; exploration: ExplorationTiles | null; session_ms: number | null } | null {
    if (this.ticks === 0 || this.dead) return null;
    try {
      const snapshot = this.takeSnapshot();
      const heat = this.core.heatTilesSince(heatVersion);
      const exploration = this.core.explorationTilesSince?.(explorationVersion) ?? null;
      const live = this.state === 'connected' || this.state === 'connecting' || this.state === 'reconnecting';
      return { snapshot, heat, exploration, session_ms: live ? this.clock.now() - this.startedAtMs : null };
    } catch (e) {
      this.coreFailed(e);
      return null;
    }
  }

  /**
   * The core failed outside the loop's own calls (an uncaught error or rejection in the worker): the same
   * path as a trap in a tick — stop, close the port, tell the page.
   */
  coreFailed(e: unknown): void {
    if (this.dead) return;
    this.dead = true;
    let panic: string | null = null;
    try {
      panic = this.core.takePanicMessage?.() ?? null;
    } catch {
      // the module itself is gone; the trap's own text is all there is
    }
    const live = this.state === 'connected' || this.state === 'connecting';
    // The stop goes first, then the port is let go so the next Connect can open it.
    if (live) this.sendNow(STOP_BYTES);
    const what = panic ? `the core panicked: ${panic}` : `the core failed: ${errorText(e)}`;
    const stopped = live ? 'The robot was sent a stop and the port was closed.' : 'The robot was not connected.';
    this.fail('failed', `${capitalise(what)}. ${stopped} Click Connect to start again (a fresh core).`);
    if (live) void this.writing.then(() => this.transport.close()).catch(() => undefined);
  }

  private wire(t: Transport): void {
    t.onBytes((b) => {
      if (t === this.transport) this.onBytes(b);
    });
    t.onDisconnect((reason) => {
      if (t === this.transport) this.lost(reason);
    });
    t.onNotice?.((message) => {
      if (t === this.transport) this.post({ type: 'notice', level: 'warning', message });
    });
  }

  /** The transport is open: send the start-up, wait for the first valid frame. */
  private linkUp(): void {
    this.openedAtMs = this.clock.now();
    this.lastTickMs = this.openedAtMs;
    this.firstByteSeen = false;
    this.firstFrameSeen = false;
    const startup = this.guard(() => this.core.startupBytes());
    if (!startup) return;
    this.send(startup);
    if (this.attempt > 0) {
      // After a reconnection the robot starts stopped whatever it last obeyed before the cable went, and
      // the Core is ticked now, before the first frame: its watchdog sees the outage as a link that was
      // closed (it was), not as a Core that was not ticked, so no emergency stop is latched for it.
      this.send(STOP_BYTES);
      this.advance();
    }
    this.stopTimer = this.clock.every(IDLE_TICK_MS, () => this.onTimer());
  }

  private onBytes(bytes: Uint8Array): void {
    if (this.state !== 'connecting' && this.state !== 'connected') return;
    if (this.dead) return;
    // One clock reading for the frame's timing and the bytes' arrival (a recording's journal stamps them
    // with it instead of reading the clock again).
    const t0 = this.clock.now();
    this.rxTotal += bytes.length;
    pushCapped(this.rx, bytes);
    this.guard(() => this.core.onSerialBytes(bytes, t0));
    if (this.dead) return;
    if (!this.firstByteSeen) {
      this.firstByteSeen = true;
      this.firstByteAtMs = this.clock.now();
    }
    this.advance();
    if (!this.firstFrameSeen && !this.dead) {
      // "Connected" is the first valid sensor frame, not the first byte (a wrong device also sends bytes).
      const snap = this.guard(() => this.takeSnapshot());
      // The Core names frames of the other model's stream length (issue 15).
      if (snap) this.modelMismatch = snap.model_mismatch ?? null;
      if (snap && snap.frames > 0) {
        this.firstFrameSeen = true;
        const back = this.attempt > 0;
        this.attempt = 0;
        this.setState('connected', back ? 'Reconnected: the same session goes on (the robot starts stopped).' : undefined);
      }
    }
    keepRecent(this.frameMs, this.clock.now() - t0);
  }

  private onTimer(): void {
    if (this.dead) return;
    const now = this.clock.now();
    if (!this.firstByteSeen && now - this.openedAtMs >= NO_ANSWER_MS) {
      this.giveUpOnLink('no-answer', MESSAGES['no-answer']);
      return;
    }
    if (this.firstByteSeen && !this.firstFrameSeen && now - this.firstByteAtMs >= NO_FRAME_MS) {
      this.giveUpOnLink('no-frames', this.modelMismatch ?? this.options.noFramesMessage ?? MESSAGES['no-frames']);
      return;
    }
    if (now - this.lastTickMs >= IDLE_TICK_MS) this.advance();
  }

  /** The port is open but the robot does not talk: a failed attempt while reconnecting, the end otherwise. */
  private giveUpOnLink(kind: 'no-answer' | 'no-frames', message: string): void {
    const t = this.transport;
    if (this.attempt > 0) {
      this.stopTimer?.();
      this.stopTimer = null;
      this.state = 'reconnecting';
      void t.close().catch(() => undefined);
      this.post({ type: 'notice', level: 'warning', message });
      this.scheduleRetry();
      return;
    }
    this.fail(kind, message);
    void t.close().catch(() => undefined);
  }

  private advance(): void {
    if (this.dead) return;
    const t0 = performance.now();
    const now = this.clock.now();
    let out: Uint8Array;
    try {
      this.core.setWallClock?.(Date.now());
      out = this.core.tick(now);
    } catch (e) {
      // A trap or panic in the core must still stop the robot.
      this.coreFailed(e);
      return;
    }
    this.lastTickMs = now;
    this.ticks += 1;
    keepRecent(this.tickMs, performance.now() - t0);
    if (out.length) this.send(out);
  }

  /** Runs a call into the core; a throw is the core failing (stop, close, report). */
  private guard<T>(fn: () => T): T | undefined {
    try {
      return fn();
    } catch (e) {
      this.coreFailed(e);
      return undefined;
    }
  }

  private takeSnapshot(): CoreSnapshot {
    const s = this.core.snapshot();
    this.keepLog(s.log);
    s.log = [];
    return s;
  }

  private drainLog(): void {
    if (this.dead || this.ticks === 0) return;
    try {
      this.takeSnapshot();
    } catch (e) {
      this.coreFailed(e);
    }
  }

  private keepLog(entries: readonly LogEntry[]): void {
    for (const e of entries) this.log.push(e);
    const over = this.log.length - LOG_BUFFER_CAP;
    if (over > 0) {
      this.log.splice(0, over);
      this.logDropped += over;
    }
  }

  private send(bytes: Uint8Array): void {
    if (!bytes.length) return;
    this.txTotal += bytes.length;
    pushCapped(this.tx, bytes);
    const t = this.transport;
    const gen = this.generation;
    // Writes are chained so commands reach the robot in the order the core produced them.
    this.writing = this.writing
      .then(() => (gen === this.generation ? t.write(bytes) : undefined))
      .catch((e: unknown) => {
        if (t !== this.transport) return;
        const err = e instanceof TransportError ? e : classifySerialError(e, 'write');
        if (err.kind === 'disconnected') this.lost(err.message);
        else this.fail(err.kind, err.message);
      });
  }

  /** The user's emergency stop: the queue is dropped and the bytes written now. */
  private sendUrgent(bytes: Uint8Array): void {
    this.generation += 1;
    this.sendNow(bytes);
  }

  /** The stop after a failure: written now, not after a queue of writes that may be stuck. */
  private sendNow(bytes: Uint8Array): void {
    this.txTotal += bytes.length;
    pushCapped(this.tx, bytes);
    void this.transport.write(bytes).catch(() => undefined);
  }

  /** The link went away under us (cable pulled, robot off). With a way to reopen it, the session waits. */
  private lost(reason: string): void {
    if (this.state !== 'connected' && this.state !== 'connecting') return;
    if (!this.options.reopen || this.dead) return this.fail('disconnected', reason);
    this.stopTimer?.();
    this.stopTimer = null;
    this.state = 'reconnecting';
    this.guard(() => {
      this.core.disconnected?.();
      this.core.stopMotion?.();
    });
    if (this.dead) return;
    this.post({ type: 'notice', level: 'error', message: reason });
    this.scheduleRetry();
  }

  private scheduleRetry(): void {
    const wait = RECONNECT_BACKOFF_MS[Math.min(this.attempt, RECONNECT_BACKOFF_MS.length - 1)]!;
    this.attempt += 1;
    this.post({
      type: 'link',
      state: 'connecting',
      kind: 'disconnected',
      message: `Reconnecting… (attempt ${this.attempt}, in ${wait / 1000} s): plug the cable back in or switch the robot on. The session is kept.`,
    });
    this.stopRetry = once(this.clock, wait, () => {
      this.stopRetry = null;
      void this.tryReconnect();
    });
  }

  private async tryReconnect(): Promise<void> {
    if (this.state !== 'reconnecting' || !this.options.reopen) return;
    this.attempting = true;
    let t: Transport;
    try {
      t = await this.options.reopen();
      if (this.state !== 'reconnecting') return;
      this.transport = t;
      this.writing = Promise.resolve();
      this.wire(t);
      await t.open();
    } catch {
      if (this.state === 'reconnecting') this.scheduleRetry();
      return;
    } finally {
      this.attempting = false;
    }
    if (this.state !== 'reconnecting') {
      void t.close().catch(() => undefined);
      return;
    }
    this.state = 'connecting';
    this.linkUp();
  }

  private fail(kind: TransportError['kind'], message: string): void {
    if (this.state === 'disconnected' || this.state === 'error' || this.state === 'idle') return;
    this.stopTimer?.();
    this.stopTimer = null;
    this.stopRetry?.();
    this.stopRetry = null;
    this.state = kind === 'disconnected' ? 'disconnected' : 'error';
    if (!this.dead) {
      try {
        this.core.disconnected?.();
      } catch {
        // the core's bookkeeping must not hide the link failure from the user
      }
    }
    this.post({ type: 'link', state: this.state, kind, message });
  }

  private setState(s: LinkState, message?: string): void {
    this.state = s;
    this.post(message ? { type: 'link', state: s, message } : { type: 'link', state: s });
  }
}

function once(clock: LoopClock, ms: number, fn: () => void): () => void {
  let cancel: (() => void) | null = null;
  cancel = clock.every(ms, () => {
    cancel?.();
    fn();
  });
  return () => cancel?.();
}

/** A WebAssembly trap (RuntimeError: unreachable, out of bounds…), not a JsError the core returned. */
function isTrap(e: unknown): boolean {
  return typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError;
}

function errorText(e: unknown): string {
  if (e instanceof Error) return `${e.name}: ${e.message}`;
  return String(e);
}

function capitalise(s: string): string {
  return s.charAt(0).toUpperCase() + s.slice(1);
}

function keepRecent(into: number[], ms: number): void {
  into.push(ms);
  if (into.length > TICK_SAMPLES) into.splice(0, into.length - TICK_SAMPLES);
}

function pushCapped(into: number[], bytes: Uint8Array): void {
  for (const b of bytes) into.push(b);
  if (into.length > TRAFFIC_CAP_BYTES) into.splice(0, into.length - TRAFFIC_CAP_BYTES);
}
